// The studies' error measure: relMSE of a film against a reference film, minus the reference's own
// expected contribution. Test and reference are independent, so E[(t − r)²] = E[(t − μ)²] +
// E[(r − μ)²], and the second term is known from the reference's variance (s²/n, valid for its
// independent samples) — without it every curve would flatten at the reference's noise. With a
// mask (one flag per pixel), over the flagged pixels only.
#pragma once

#include <cstdint>
#include <vector>

#include "strata/image/compare.h"
#include "strata/image/film.h"

namespace strata {

inline double debiasedRelMse(const Film& test, const Film& reference,
                             const std::vector<uint8_t>* mask = nullptr) {
  double sum = 0;
  size_t pixels = 0;
  for (size_t p = 0; p < test.pixels().size(); ++p) {
    if (mask && !(*mask)[p]) continue;
    ++pixels;
    for (int c = 0; c < 3; ++c) {
      const double r = reference.pixels()[p].mean[c], t = test.pixels()[p].mean[c];
      sum +=
          ((t - r) * (t - r) - reference.pixels()[p].varianceOfMean(c)) / (r * r + kRelMseEpsilon);
    }
  }
  return sum / (3.0 * double(pixels));
}

}  // namespace strata
