// Image error metrics, as `strata compare` prints them and the studies use them.
//   MSE     = mean over pixels and channels of (t − r)²
//   relMSE  = mean over pixels and channels of (t − r)² / (r² + ε), ε = 0.01 — relative error
//             that stays finite on black pixels (the convention of Rousselle et al. 2011)
//   bias    = per-channel mean of (t − r) over pixels
//   z       = per-channel bias / its standard error from the variance layers (the test's, plus the
//             reference's if it has one): |z| beyond ~4 means the images do not estimate the same
//             thing.
#pragma once

#include <array>
#include <string>

#include "strata/image/image.h"

namespace strata {

inline constexpr double kRelMseEpsilon = 0.01;

struct ImageComparison {
  double mse = 0;
  double relMse = 0;
  std::array<double, 3> bias{};
  bool hasZ = false;
  std::array<double, 3> z{};
};

// Throws InputError when the sizes differ.
ImageComparison compareImages(const Image& test, const Image& reference,
                              const std::string& testName = "test");

// Per-pixel relMSE (averaged over channels) as a false-colour image on a log scale from
// 1e-4 (black) to 10 (white) through blue, magenta, orange and yellow.
Image relMseHeatmap(const Image& test, const Image& reference);

}  // namespace strata
