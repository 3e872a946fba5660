#include "strata/image/film.h"

namespace strata {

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
