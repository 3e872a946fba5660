#include "strata/lab/statistics.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace strata {

double normalQuantile(double p) {
  if (!(p > 0 && p < 1)) throw std::domain_error("normalQuantile: p outside (0, 1)");
  // Bisection on Φ(x) = erfc(−x/√2)/2: slow but exact to double precision, and obviously right.
  double lo = -40, hi = 40;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double sidakAlpha(double alpha, int comparisons) {
  return -std::expm1(std::log1p(-alpha) / comparisons);
}

double zThreshold(double alpha, int comparisons) {
  return normalQuantile(1.0 - 0.5 * sidakAlpha(alpha, comparisons));
}

namespace {

// The regularized incomplete beta function I_x(a, b) by its continued fraction (Lentz's method;
// Numerical Recipes §6.4), used on the side where it converges fast.
double incompleteBetaFraction(double a, double b, double x) {
  constexpr double tiny = 1e-300;
  double c = 1, d = 1 - (a + b) * x / (a + 1);
  d = 1 / (std::fabs(d) < tiny ? tiny : d);
  double h = d;
  for (int m = 1; m < 10000; ++m) {
    for (int odd = 0; odd < 2; ++odd) {
      const double num = odd ? -(a + m) * (a + b + m) * x / ((a + 2 * m) * (a + 2 * m + 1))
                             : m * (b - m) * x / ((a + 2 * m - 1) * (a + 2 * m));
      d = 1 + num * d;
      d = 1 / (std::fabs(d) < tiny ? tiny : d);
      c = 1 + num / c;
      if (std::fabs(c) < tiny) c = tiny;
      h *= d * c;
      if (odd && std::fabs(d * c - 1) < 1e-15) return h;
    }
  }
  return h;
}

double regularizedIncompleteBeta(double a, double b, double x) {
  if (x <= 0) return 0;
  if (x >= 1) return 1;
  const double front = std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) +
                                a * std::log(x) + b * std::log1p(-x));
  if (x < (a + 1) / (a + b + 2)) return front * incompleteBetaFraction(a, b, x) / a;
  return 1 - front * incompleteBetaFraction(b, a, 1 - x) / b;
}

}  // namespace

double studentUpperTail(double t, double dof) {
  if (!(dof > 0)) throw std::domain_error("studentUpperTail: degrees of freedom must be > 0");
  if (std::isinf(dof)) return 0.5 * std::erfc(t / std::sqrt(2.0));
  // P(|T| > t) = I_{ν/(ν+t²)}(ν/2, 1/2).
  const double twoSided = regularizedIncompleteBeta(0.5 * dof, 0.5, dof / (dof + t * t));
  return t >= 0 ? 0.5 * twoSided : 1 - 0.5 * twoSided;
}

double equivalentZ(double t, double dof) {
  if (std::isinf(dof) || std::isinf(t)) return t;
  // Φ⁻¹ of the lower tail, computed where it is small, so tails down to 1e-300 keep their digits.
  const double tail = std::max(studentUpperTail(std::fabs(t), dof), 1e-300);
  return std::copysign(-normalQuantile(tail), t);
}

double welchDegreesOfFreedom(double v1, double dof1, double v2, double dof2) {
  const double part1 = std::isinf(dof1) ? 0 : v1 * v1 / dof1;
  const double part2 = std::isinf(dof2) ? 0 : v2 * v2 / dof2;
  if (part1 + part2 <= 0) return INFINITY;
  return (v1 + v2) * (v1 + v2) / (part1 + part2);
}

namespace {

// z of a difference of means with their variances; two exact (zero-variance) means must agree.
double zOf(double diff, double variance) {
  if (variance > 0) return diff / std::sqrt(variance);
  return std::fabs(diff) > 1e-9 ? std::copysign(INFINITY, diff) : 0.0;
}

}  // namespace

BlockZTest blockZTest(const Film& test, const Film& reference, int block) {
  if (test.width() != reference.width() || test.height() != reference.height() || block < 1)
    throw std::invalid_argument("blockZTest: films of different sizes, or block < 1");
  BlockZTest r;
  double image[3][4] = {};  // per channel: Σ test mean, Σ its variance, the same for the reference
  for (int by = 0; by < test.height(); by += block)
    for (int bx = 0; bx < test.width(); bx += block)
      for (int c = 0; c < 3; ++c) {
        double mt = 0, vt = 0, mr = 0, vr = 0, n = 0;
        for (int y = by; y < std::min(by + block, test.height()); ++y)
          for (int x = bx; x < std::min(bx + block, test.width()); ++x) {
            mt += test.at(x, y).mean[c];
            vt += test.at(x, y).varianceOfMean(c);
            mr += reference.at(x, y).mean[c];
            vr += reference.at(x, y).varianceOfMean(c);
            n += 1;
          }
        image[c][0] += mt, image[c][1] += vt, image[c][2] += mr, image[c][3] += vr;
        ++r.comparisons;
        const double z = zOf((mt - mr) / n, (vt + vr) / (n * n));
        if (std::fabs(z) > std::fabs(r.worstZ) || r.comparisons == 1) {
          r.worstZ = z;
          r.blockX = bx, r.blockY = by, r.channel = c;
          r.testMean = mt / n, r.referenceMean = mr / n;
        }
      }
  for (int c = 0; c < 3; ++c)
    r.imageZ[c] = zOf(image[c][0] - image[c][2], image[c][1] + image[c][3]);
  return r;
}

}  // namespace strata
