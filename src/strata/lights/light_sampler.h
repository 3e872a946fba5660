// Light selection: which light the next shadow ray goes to. pick() is O(1); pmf() is the exact
// probability pick() returns that light, as MIS must use it.
//
// `uniform` — every light with probability 1/N.
// `power`   — the lecture's light array: M = kSlotsPerLight · N slots, each light owning a run of
//             slots proportional to its coarse importance (area × emitted luminance), at least one
//             slot each; a uniform slot is drawn, so pmf = slots / M.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "strata/lights/light.h"

namespace strata {

enum class LightSelection { Uniform, Power };

class LightSampler {
 public:
  static constexpr int kSlotsPerLight = 16;

  LightSampler(const std::vector<Light>& lights, LightSelection selection);

  bool empty() const { return lightCount_ == 0; }
  uint32_t pick(float u) const;
  float pmf(uint32_t light) const;

 private:
  uint32_t lightCount_ = 0;
  LightSelection selection_;
  std::vector<uint32_t> slots_;  // slot → light (power)
  std::vector<float> pmf_;       // light → probability
};

}  // namespace strata
