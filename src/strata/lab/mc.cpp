#include "strata/lab/mc.h"

#include <array>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <utility>

#include "strata/core/hash.h"
#include "strata/sampling/warps.h"

namespace strata {

double McEstimatorResult::standardError() const {
  return samples > 0 ? std::sqrt(variance / double(samples)) : 0.0;
}

namespace {

// A stream of doubles in [0, 1) with 53 random bits each, a pure function of (seed, estimator,
// sample, draw).
class Uniforms {
 public:
  Uniforms(uint64_t seed, uint64_t estimator, uint64_t sample)
      : key_(mix64(hashCombine(hashCombine(mix64(seed), estimator), sample))) {}
  double next() { return double(counterBits(key_, ++count_) >> 11) * 0x1p-53; }
  int die() { return 1 + int(next() * 6); }

 private:
  uint64_t key_, count_ = 0;
};

// Mean and central moments by Welford's / Terriberry's one-pass update, for the variance and the
// standard error of the variance: Var(s²) ≈ (μ₄ − σ⁴ (n − 3)/(n − 1)) / n.
struct Moments {
  double n = 0, mean = 0, m2 = 0, m3 = 0, m4 = 0;
  void add(double x) {
    const double n1 = n;
    n += 1;
    const double delta = x - mean, deltaN = delta / n, deltaN2 = deltaN * deltaN;
    const double term = delta * deltaN * n1;
    mean += deltaN;
    m4 += term * deltaN2 * (n * n - 3 * n + 3) + 6 * deltaN2 * m2 - 4 * deltaN * m3;
    m3 += term * deltaN * (n - 2) - 3 * deltaN * m2;
    m2 += term;
  }
  double variance() const { return n > 1 ? m2 / (n - 1) : 0; }
  double varianceError() const {
    if (n < 4) return 0;
    const double s2 = m2 / n, mu4 = m4 / n;
    return std::sqrt(std::max(0.0, (mu4 - s2 * s2 * (n - 3) / (n - 1)) / n));
  }
};

// The exact mean and variance of a discrete random variable given as (probability, value) pairs.
std::pair<double, double> exactMoments(const std::vector<std::pair<double, double>>& outcomes) {
  double e1 = 0, e2 = 0;
  for (const auto& [p, x] : outcomes) {
    e1 += p * x;
    e2 += p * x * x;
  }
  return {e1, e2 - e1 * e1};
}

// Composite Simpson's rule with 20000 intervals: exact to ~1e-12 for the smooth integrands here.
double integrate(const std::function<double(double)>& f, double a, double b) {
  constexpr int kIntervals = 20000;
  const double h = (b - a) / kIntervals;
  double sum = f(a) + f(b);
  for (int i = 1; i < kIntervals; ++i) sum += (i % 2 ? 4 : 2) * f(a + i * h);
  return sum * h / 3;
}

using Estimator = std::function<double(Uniforms&)>;

McEstimatorResult measure(std::string name, int cost, const Estimator& estimate,
                          std::pair<double, double> theory, uint64_t samples, uint64_t seed,
                          uint64_t index) {
  Moments m;
  for (uint64_t s = 0; s < samples; ++s) {
    Uniforms u(seed, index, s);
    m.add(estimate(u));
  }
  McEstimatorResult r;
  r.name = std::move(name);
  r.cost = cost;
  r.mean = m.mean;
  r.variance = m.variance();
  r.varianceError = m.varianceError();
  r.theoryMean = theory.first;
  r.theoryVariance = theory.second;
  r.samples = samples;
  return r;
}

// Slides 31–33. Two dice: X = 6·D1 + D2. One die: with probability p estimate the first term,
// 6·D/p, else the second, D/(1 − p) — half the rolls, unbiased for any p ∈ (0, 1), lowest
// variance where p follows the terms' share (6/7).
McExperiment dice(uint64_t samples, uint64_t seed) {
  McExperiment e{"dice", "E[6·D1 + D2] for two fair dice", 24.5, {}};
  std::vector<std::pair<double, double>> both;
  for (int a = 1; a <= 6; ++a)
    for (int b = 1; b <= 6; ++b) both.push_back({1.0 / 36, 6.0 * a + b});
  e.estimators.push_back(measure(
      "two dice: 6·D1 + D2", 2, [](Uniforms& u) { return 6.0 * u.die() + u.die(); },
      exactMoments(both), samples, seed, 0));
  for (const double p : {0.5, 0.8}) {
    std::vector<std::pair<double, double>> one;
    for (int d = 1; d <= 6; ++d) {
      one.push_back({p / 6, 6.0 * d / p});
      one.push_back({(1 - p) / 6, d / (1 - p)});
    }
    e.estimators.push_back(measure(
        p == 0.5 ? "one die, P(T = 1) = 0.5" : "one die, P(T = 1) = 0.8", 1,
        [p](Uniforms& u) {
          const bool first = u.next() < p;
          const int d = u.die();
          return first ? 6.0 * d / p : d / (1 - p);
        },
        exactMoments(one), samples, seed, e.estimators.size()));
  }
  return e;
}

// Slides 35–38: I = ∫₀^π sin x dx = 2, 8 evaluations per sample.
McExperiment integral(uint64_t samples, uint64_t seed) {
  constexpr int kN = 8;
  const double pi = M_PI;
  McExperiment e{"integral", "∫₀^π sin x dx, 8 evaluations per sample", 2.0, {}};
  const double uniformVariance =
      pi * integrate([](double x) { return std::sin(x) * std::sin(x); }, 0, pi) - 4;
  e.estimators.push_back(measure(
      "uniform", kN,
      [&](Uniforms& u) {
        double sum = 0;
        for (int i = 0; i < kN; ++i) sum += pi * std::sin(pi * u.next());
        return sum / kN;
      },
      {2.0, uniformVariance / kN}, samples, seed, 0));
  // One sample per stratum [kπ/8, (k+1)π/8): Var = Σ_k Var(π f(U_k)) / 8².
  double stratifiedVariance = 0;
  for (int k = 0; k < kN; ++k) {
    const double a = pi * k / kN, b = pi * (k + 1) / kN;
    const double m1 = integrate([](double x) { return std::sin(x); }, a, b) / (b - a);
    const double m2 = integrate([](double x) { return std::sin(x) * std::sin(x); }, a, b) / (b - a);
    stratifiedVariance += pi * pi * (m2 - m1 * m1) / (kN * kN);
  }
  e.estimators.push_back(measure(
      "8 strata", kN,
      [&](Uniforms& u) {
        double sum = 0;
        for (int k = 0; k < kN; ++k) sum += pi * std::sin(pi * (k + u.next()) / kN);
        return sum / kN;
      },
      {2.0, stratifiedVariance}, samples, seed, 1));
  // p(x) = sin x / 2, x = acos(1 − 2u): f/p = 2 for every x.
  e.estimators.push_back(measure(
      "pdf ∝ sin x", kN,
      [&](Uniforms& u) {
        double sum = 0;
        for (int i = 0; i < kN; ++i) {
          const double x = std::acos(1 - 2 * u.next());
          sum += std::sin(x) / (std::sin(x) / 2);
        }
        return sum / kN;
      },
      {2.0, 0.0}, samples, seed, 2));
  // The tent p(x) = (4/π²) min(x, π − x), by its inverse CDF.
  auto tent = [pi](double x) { return 4 / (pi * pi) * std::min(x, pi - x); };
  const double tentVariance =
      integrate(
          [&](double x) { return x > 0 && x < pi ? std::sin(x) * std::sin(x) / tent(x) : 0.0; }, 0,
          pi) -
      4;
  e.estimators.push_back(measure(
      "tent pdf (rough)", kN,
      [&](Uniforms& u) {
        double sum = 0;
        for (int i = 0; i < kN; ++i) {
          const double v = u.next();
          const double x = v < 0.5 ? pi * std::sqrt(v / 2) : pi - pi * std::sqrt((1 - v) / 2);
          if (x > 0 && x < pi) sum += std::sin(x) / tent(x);
        }
        return sum / kN;
      },
      {2.0, tentVariance / kN}, samples, seed, 3));
  return e;
}

// Slides 39–45: E = ∫ L(θ) cos θ dω over the hemisphere, L = (1 + 2 cos θ)/3 (CIE overcast sky,
// zenith luminance 1): E = 2π ∫₀¹ L(μ) μ dμ = 7π/9. Uniform directions have μ = cos θ uniform on
// [0, 1]; cosine-weighted ones density 2μ.
McExperiment hemisphere(uint64_t samples, uint64_t seed) {
  const double pi = M_PI;
  auto sky = [](double mu) { return (1 + 2 * mu) / 3; };
  McExperiment e{
      "hemisphere", "irradiance under a CIE overcast sky, L(θ) = (1 + 2 cos θ)/3", 7 * pi / 9, {}};
  const double truth = e.truth;
  auto uniformValue = [&](double mu) { return 2 * pi * sky(mu) * mu; };
  auto cosineValue = [&](double mu) { return pi * sky(mu); };
  e.estimators.push_back(measure(
      "uniform hemisphere", 1,
      [&](Uniforms& u) {
        const Vec3 w = sampleUniformHemisphere({float(u.next()), float(u.next())});
        return sky(w.z) * w.z / pdfUniformHemisphere(w);
      },
      {truth, integrate([&](double mu) { return uniformValue(mu) * uniformValue(mu); }, 0, 1) -
                  truth * truth},
      samples, seed, 0));
  e.estimators.push_back(measure(
      "cosine-weighted", 1,
      [&](Uniforms& u) {
        const Vec3 w = sampleCosineHemisphere({float(u.next()), float(u.next())});
        const float pdf = pdfCosineHemisphere(w);
        return pdf > 0 ? sky(w.z) * w.z / pdf : 0.0;
      },
      {truth,
       integrate([&](double mu) { return cosineValue(mu) * cosineValue(mu) * 2 * mu; }, 0, 1) -
           truth * truth},
      samples, seed, 1));
  return e;
}

// Slides 62–63 on four "lights": unshadowed contributions c (the target p̂ = c), a coarse pmf q
// that has them backwards (as area × brightness can), and visibility V that only the shadow ray
// sees (the third light is hidden). Estimate Σ c·V = 11 with M candidates drawn from q and one
// shadow ray (cost M + 1); weights as in integrators/ris.h.
enum class Weight { Talbot, Slide, SlideNormalized };
constexpr std::array<double, 4> kContribution = {1, 2, 4, 8}, kCoarse = {0.4, 0.3, 0.2, 0.1},
                                kVisible = {1, 1, 0, 1};

// The estimate for candidates x (indices) when candidate `chosen` is kept.
double risEstimate(const std::vector<int>& x, int chosen, Weight weight) {
  const double m = double(x.size());
  double sum = 0;
  for (int i : x)
    sum += weight == Weight::Talbot ? kContribution[i] / kCoarse[i] : kContribution[i];
  const int y = x[chosen];
  const double f = kContribution[y] * kVisible[y];
  switch (weight) {
    case Weight::Talbot:
      return f / kContribution[y] * sum / m;
    case Weight::Slide:
      return f / (kCoarse[y] * kContribution[y] / sum);
    case Weight::SlideNormalized:
      return f / (kCoarse[y] * kContribution[y] / sum) / m;
  }
  return 0;
}

// P(keep candidate i): ∝ p̂/q (Talbot) or ∝ p̂ (the slide's variants).
double keepProbability(const std::vector<int>& x, int i, Weight weight) {
  auto w = [&](int k) {
    return weight == Weight::Talbot ? kContribution[k] / kCoarse[k] : kContribution[k];
  };
  double sum = 0;
  for (int k : x) sum += w(k);
  return w(x[i]) / sum;
}

std::pair<double, double> risTheory(int m, Weight weight) {
  std::vector<std::pair<double, double>> outcomes;
  std::vector<int> x(m, 0);
  for (int tuple = 0; tuple < (1 << (2 * m)); ++tuple) {  // every candidate tuple, 4^M
    double p = 1;
    for (int i = 0; i < m; ++i) {
      x[i] = tuple >> (2 * i) & 3;
      p *= kCoarse[x[i]];
    }
    for (int i = 0; i < m; ++i)
      outcomes.push_back({p * keepProbability(x, i, weight), risEstimate(x, i, weight)});
  }
  return exactMoments(outcomes);
}

McExperiment ris(uint64_t samples, uint64_t seed) {
  McExperiment e{
      "ris", "Σ c·V over 4 lights, candidates from a coarse pmf, target p̂ = c", 11.0, {}};
  const std::pair<Weight, const char*> weights[] = {{Weight::Talbot, "talbot"},
                                                    {Weight::SlideNormalized, "slide-normalized"},
                                                    {Weight::Slide, "slide"}};
  for (const auto& entry : weights)  // not a structured binding: lambdas capture `weight`
    for (const int m : {1, 2, 4, 8}) {
      const Weight weight = entry.first;
      const char* name = entry.second;
      if (m == 1 && weight != Weight::Talbot) continue;  // with one candidate all three agree
      e.estimators.push_back(measure(
          std::string(name) + ", M = " + std::to_string(m), m + 1,
          [m, weight](Uniforms& u) {
            std::vector<int> x(m);
            for (int& k : x) {  // a draw from the coarse pmf, by its CDF
              double v = u.next();
              for (k = 0; k < 3 && v >= kCoarse[k]; ++k) v -= kCoarse[k];
            }
            double v = u.next();
            int chosen = m - 1;
            for (int i = 0; i < m; ++i) {
              v -= keepProbability(x, i, weight);
              if (v < 0) {
                chosen = i;
                break;
              }
            }
            return risEstimate(x, chosen, weight);
          },
          risTheory(m, weight), samples, seed, e.estimators.size()));
    }
  return e;
}

}  // namespace

McExperiment runMcExperiment(const std::string& name, uint64_t samples, uint64_t seed) {
  if (name == "dice") return dice(samples, seed);
  if (name == "integral") return integral(samples, seed);
  if (name == "hemisphere") return hemisphere(samples, seed);
  if (name == "ris") return ris(samples, seed);
  throw std::invalid_argument("unknown experiment '" + name + "'");
}

}  // namespace strata
