#include "strata/image/film.h"

#include <algorithm>

namespace strata {

uint64_t Film::minSamples() const {
  uint64_t n = UINT64_MAX;
  for (const PixelStats& p : pixels_) n = std::min(n, p.nextSample());
  return pixels_.empty() ? 0 : n;
}

uint64_t Film::maxSamples() const {
  uint64_t n = 0;
  for (const PixelStats& p : pixels_) n = std::max(n, p.nextSample());
  return n;
}

std::vector<float> Film::meanRgb() const {
  std::vector<float> out(pixels_.size() * 3);
  for (size_t i = 0; i < pixels_.size(); ++i)
    for (int c = 0; c < 3; ++c) out[3 * i + c] = static_cast<float>(pixels_[i].mean[c]);
  return out;
}

std::vector<float> Film::varianceOfMeanRgb() const {
  std::vector<float> out(pixels_.size() * 3);
  for (size_t i = 0; i < pixels_.size(); ++i)
    for (int c = 0; c < 3; ++c) out[3 * i + c] = static_cast<float>(pixels_[i].varianceOfMean(c));
  return out;
}

}  // namespace strata
