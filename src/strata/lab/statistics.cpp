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
