// The film: per-pixel running mean and variance of the radiance samples (Welford's algorithm, in
// double), so every image carries its own standard errors. One sample is uniform over its pixel
// (a box filter), so a pixel's value is simply the mean of its samples.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "strata/core/vec.h"

namespace strata {

struct PixelStats {
  uint64_t count = 0;    // samples added
  uint64_t dropped = 0;  // non-finite or negative samples left out (see renderer.h)
  double mean[3] = {0, 0, 0};
  double m2[3] = {0, 0, 0};  // Σ (x − mean)², Welford's running sum of squared deviations

  void add(const Color& c) { add(std::array<double, 3>{c.x, c.y, c.z}); }
  void add(const std::array<double, 3>& x) {
    ++count;
    for (int i = 0; i < 3; ++i) {
      const double delta = x[i] - mean[i];
      mean[i] += delta / static_cast<double>(count);
      m2[i] += delta * (x[i] - mean[i]);
    }
  }
  // Index of this pixel's next sample: samples are taken in index order, so a render can stop
  // anywhere and resume bit-identically.
  uint64_t nextSample() const { return count + dropped; }
  // Unbiased sample variance of one sample, s².
  double sampleVariance(int channel) const {
    return count > 1 ? m2[channel] / static_cast<double>(count - 1) : 0.0;
  }
  // Variance of the pixel's mean, s²/n: the squared standard error of its value.
  double varianceOfMean(int channel) const {
    return count > 0 ? sampleVariance(channel) / static_cast<double>(count) : 0.0;
  }
};

class Film {
 public:
  Film(int width, int height) : width_(width), height_(height), pixels_(size_t(width) * height) {}

  int width() const { return width_; }
  int height() const { return height_; }
  PixelStats& at(int x, int y) { return pixels_[size_t(y) * width_ + x]; }
  const PixelStats& at(int x, int y) const { return pixels_[size_t(y) * width_ + x]; }

  // Samples taken by the pixel that has taken the fewest / the most.
  uint64_t minSamples() const;
  uint64_t maxSamples() const;
  std::vector<PixelStats>& pixels() { return pixels_; }
  const std::vector<PixelStats>& pixels() const { return pixels_; }

  // Pixel means as float RGB rows (top row first), and the variance of each mean.
  std::vector<float> meanRgb() const;
  std::vector<float> varianceOfMeanRgb() const;

 private:
  int width_, height_;
  std::vector<PixelStats> pixels_;
};

}  // namespace strata
