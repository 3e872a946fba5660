// The one shared χ² goodness-of-fit test for every sample()/pdf() pair (after Mitsuba 3's
// chi2.py): draw N samples over the sphere of directions, histogram them in (cos θ, φ) bins of
// equal solid angle, integrate the claimed pdf over each bin, pool bins with fewer than 5 expected
// samples, and compare. A sampler whose samples do not follow its pdf fails with p < α.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "strata/core/random.h"
#include "strata/core/vec.h"

namespace strata::test {

struct Chi2Options {
  int sampleCount = 1'000'000;
  int cosThetaBins = 20;  // even, so the horizon cos θ = 0 is a bin edge
  int phiBins = 40;
  int integrationResolution = 48;  // midpoint rule per bin and axis, for the expected counts
  uint64_t seed = 1;
};

struct Chi2Result {
  double statistic = 0;
  int degreesOfFreedom = 0;
  double pValue = 0;
  double pdfIntegral = 0;  // ∫ pdf dω over the sphere: ≤ 1, and 1 unless the sampler can fail
  std::string failure;     // non-empty when a sample landed where the pdf is zero, or similar

  bool passes(double alpha) const { return failure.empty() && pValue >= alpha; }
  std::string describe() const;
};

// `sample` maps two uniform numbers to a unit direction in the local frame, or nullopt when the
// sampler fails (that mass is compared against 1 − ∫pdf). `pdf` is in solid angle.
Chi2Result chi2TestDirections(const std::function<std::optional<Vec3>(Point2)>& sample,
                              const std::function<double(const Vec3&)>& pdf,
                              const Chi2Options& options = {});

}  // namespace strata::test
