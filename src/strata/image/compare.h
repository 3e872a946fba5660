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
#include <cstdint>
#include <string>
#include <vector>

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

// MSE and relMSE with the reference's own expected contribution removed: test and reference are
// independent, so E[(t − r)²] = E[(t − μ)²] + Var(r), and Var(r) is the reference's variance
// layer (none: taken as exact). Without it every convergence curve would flatten at the
// reference's noise. Over the pixels flagged in `mask` when one is given (one flag per pixel).
struct DebiasedError {
  double mse = 0, relMse = 0;
};
DebiasedError debiasedError(const Image& test, const Image& reference,
                            const std::vector<uint8_t>* mask = nullptr);

// Whether an EXR's variance layer is an error bar: s²/n of independent samples, or the spread of
// replicates (metadata strata:sampler, strata:replicates). The film's s²/n of a stratified or QMC
// render is not (driver/replicates.h); nor is a layer whose origin is not recorded.
bool varianceIsErrorBar(const Image& image);

// compareImages as `strata compare` reports it: z-scores only when every variance layer given is
// an error bar (varianceIsErrorBar) — a correlated sampler's s²/n gives z-scores that mean nothing.
bool varianceMisleads(const Image& image);  // a variance layer that is no error bar
ImageComparison compareWithHonestZ(Image test, Image reference,
                                   const std::string& testName = "test");

// Per-pixel relMSE (averaged over channels) as a false-colour image on a log scale from
// 1e-4 (black) to 10 (white) through blue, magenta, orange and yellow: relMseColour of each
// pixel's, a linear RGB colour (the PNG writer's sRGB curve then gives the stops' look).
std::array<float, 3> relMseColour(double relMse);
Image relMseHeatmap(const Image& test, const Image& reference);

}  // namespace strata
