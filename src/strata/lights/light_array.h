// `power` — the lecture's light array (slides 54–56): M = kSlotsPerLight · N slots, each light
// owning a run of slots proportional to its coarse importance, its power Φ (area × brightness)
// as luminance, times the share of it that gets away from the light (Light::visibility(), 1 with
// --no-light-visibility: render/light_visibility.h); at least one slot each. A uniform slot is
// drawn, so pmf = slots / M exactly.
//
// The slots are shared out by largest remainder:
//   quota_i = M · importance_i / Σ importance
// Every light gets at least one slot, so a light whose quota is below 1 is given exactly one and
// the remaining slots are shared out again among the others (repeated until every remaining quota
// is ≥ 1 — this terminates, and is feasible since M ≥ N). The rest receive ⌊quota⌋ slots and the
// slots still left over go one each to the largest fractional parts (ties to the lower index), so
// the counts sum to exactly M and each differs from its quota by less than one. If no light has
// positive importance the array degenerates to uniform selection.
#pragma once

#include <vector>

#include "strata/lights/light_sampler.h"

namespace strata {

class LightArray : public LightSampler {
 public:
  static constexpr uint32_t kSlotsPerLight = 16;

  explicit LightArray(LightList lights);

  std::optional<SampledLight> sample(const LightSampleContext& ctx, uint64_t u) const override;
  float pmf(const LightSampleContext& ctx, const Light& light) const override;

  uint32_t slotCount(uint32_t lightIndex) const { return count_[lightIndex]; }

 private:
  std::vector<const Light*> lights_;
  std::vector<uint32_t> slots_;  // slot → light index
  std::vector<uint32_t> count_;  // light index → its slots
};

}  // namespace strata
