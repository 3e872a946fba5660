// The studies' error measure: relMSE of a film against a reference film, minus the reference's own
// expected contribution (image/compare.h's debiasedError, which `strata study` uses too). With a
// mask (one flag per pixel), over the flagged pixels only.
#pragma once

#include <cstdint>
#include <vector>

#include "strata/image/compare.h"
#include "strata/image/image.h"

namespace strata {

inline double debiasedRelMse(const Film& test, const Film& reference,
                             const std::vector<uint8_t>* mask = nullptr) {
  return debiasedError(imageFromFilm(test), imageFromFilm(reference), mask).relMse;
}

}  // namespace strata
