// Partial renders and their exact merge. `strata render --sample-range A:B` renders sample indices
// [A, B) of every pixel of a render of S spp (renderSampleRange: the sampler is configured for the
// whole render, so the ranges of one render hold exactly its samples); its EXR records the range,
// S, the render's fingerprint (scene files and settings) and each pixel's sample count.
// `strata merge` combines such files: a pixel's mean is the count-weighted mean of the parts' and
// its sum of squared deviations is Chan, Golub & LeVeque's pairwise combination (1979)
//   M2 = M2_a + M2_b + δ² n_a n_b / (n_a + n_b),   δ = mean_b − mean_a,
// the exact M2 of the union, so the merged image is the whole render's to float rounding (the
// parts' means and variances are stored as float).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "strata/driver/renderer.h"
#include "strata/image/image.h"

namespace strata {

// Parses "A:B" (0 ≤ A < B ≤ sppTotal); throws InputError naming `flag` otherwise.
SampleRange parseSampleRange(const std::string& text, int sppTotal, const std::string& flag);

// Adds to `image` (made from `film`) what a merge needs: the range, the whole render's spp, the
// fingerprint (driver/checkpoint.h's renderFingerprint) and the count layer.
void markPartialRender(Image& image, const Film& film, SampleRange range, int sppTotal,
                       uint64_t fingerprint);

struct PartialRender {
  std::string path;  // named by every refusal
  Image image;
};

// The whole render the parts make up. Throws InputError naming the offending file when one is not
// a partial render, was interrupted, belongs to another render (scene, settings, spp or size: the
// first setting that differs is named) or when the ranges overlap or leave a gap in [0, S).
Image mergePartialRenders(const std::vector<PartialRender>& parts);

}  // namespace strata
