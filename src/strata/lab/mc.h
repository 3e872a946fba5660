// `strata mc` — the lecture's Monte Carlo examples as experiments with known answers. Each runs
// every estimator of one example for many independent samples and reports, beside the measured
// mean and variance per sample, what theory says they are; the theory is computed exactly
// (enumeration of outcomes, or composite Simpson quadrature to ~1e-12),
// never from the samples.
//
//   dice        slides 31–33: E[6·D1 + D2] = 24.5 from two dice; from one die per sample, picking
//               the term T ∈ {0, 1} with probability 0.5, and with 0.8 (near the optimum 6/7).
//   integral    slides 35–38: ∫₀^π sin x dx = 2 from 8 evaluations per sample: uniform, 8 strata,
//               a pdf ∝ sin x (zero variance) and a rough one (a tent).
//   hemisphere  slides 39–45: irradiance E = 7π/9 under a CIE overcast sky L(θ) = (1 + 2cos θ)/3,
//               with uniform and cosine-weighted directions (sampling/warps.h).
//   ris         slides 62–63: Σ c over four "lights" whose coarse pmf (area × brightness) is a poor
//               guess, resampled by their true contribution with M = 1, 2, 4, 8 candidates —
//               Talbot's weight and slide-normalized (unbiased) against the slide's formula (M×).
//
// A sample's variance is per sample; `cost` counts the function evaluations (die rolls, f(x),
// directions, candidates) a sample takes, so variance × cost compares at equal work.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace strata {

struct McEstimatorResult {
  std::string name;
  int cost = 1;                  // evaluations per sample
  double mean = 0;               // measured
  double variance = 0;           // measured, per sample (unbiased s²)
  double varianceError = 0;      // the standard error of `variance` (from the fourth moment)
  double theoryMean = 0;         // exact expectation of the estimator
  double theoryVariance = 0;     // exact variance per sample
  double standardError() const;  // of `mean`: sqrt(variance / samples)
  uint64_t samples = 0;
};

struct McExperiment {
  std::string name, question;
  double truth = 0;  // the quantity every unbiased estimator's theoryMean equals
  std::vector<McEstimatorResult> estimators;
};

inline constexpr const char* kMcExperiments[] = {"dice", "integral", "hemisphere", "ris"};

// Runs the named experiment (one of kMcExperiments; else std::invalid_argument) for `samples`
// samples per estimator; deterministic in seed.
McExperiment runMcExperiment(const std::string& name, uint64_t samples, uint64_t seed);

}  // namespace strata
