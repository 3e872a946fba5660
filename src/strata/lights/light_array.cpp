#include "strata/lights/light_array.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "strata/sampling/warps.h"

namespace strata {

namespace {

// Slot counts per light, summing to exactly `totalSlots` (≥ number of lights), each ≥ 1.
std::vector<uint32_t> allocateSlots(const std::vector<double>& importance, uint32_t totalSlots) {
  const size_t n = importance.size();
  std::vector<uint32_t> count(n, 0);
  std::vector<bool> fixed(n, false);
  uint32_t remainingSlots = totalSlots;

  // Lights whose share would be below one slot get exactly one; the others share the rest, and
  // their quotas are recomputed until none falls below one.
  std::vector<double> quota(n, 0.0);
  for (bool changed = true; changed;) {
    double sum = 0;
    for (size_t i = 0; i < n; ++i)
      if (!fixed[i]) sum += importance[i];
    for (size_t i = 0; i < n; ++i)
      if (!fixed[i]) quota[i] = sum > 0 ? remainingSlots * (importance[i] / sum) : 0.0;
    changed = false;
    for (size_t i = 0; i < n; ++i) {
      if (fixed[i] || quota[i] >= 1) continue;
      fixed[i] = true;
      count[i] = 1;
      --remainingSlots;
      changed = true;
    }
  }

  // Largest remainder among the lights not fixed at one slot (all their quotas are ≥ 1 now).
  uint32_t assigned = 0;
  std::vector<size_t> open;
  for (size_t i = 0; i < n; ++i) {
    if (fixed[i]) continue;
    count[i] = uint32_t(std::floor(quota[i]));
    assigned += count[i];
    open.push_back(i);
  }
  // Σ⌊quota⌋ ≤ Σ quota = remainingSlots (up to rounding of the quotas; guarded below).
  std::stable_sort(open.begin(), open.end(), [&](size_t a, size_t b) {
    return quota[a] - std::floor(quota[a]) > quota[b] - std::floor(quota[b]);
  });
  for (size_t k = 0; assigned < remainingSlots && !open.empty(); k = (k + 1) % open.size()) {
    ++count[open[k]];
    ++assigned;
  }
  // Rounding of the quotas could in principle leave one slot too many: take it from the largest.
  while (assigned > remainingSlots && !open.empty()) {
    const size_t big = *std::max_element(open.begin(), open.end(),
                                         [&](size_t a, size_t b) { return count[a] < count[b]; });
    --count[big];
    --assigned;
  }
  return count;
}

}  // namespace

LightArray::LightArray(LightList lights) : lights_(lights.begin(), lights.end()) {
  const size_t n = lights_.size();
  if (n == 0) return;
  // Slots are 32-bit: 2²⁸ lights of 16 slots each, 16 GiB of table, is beyond this machine anyway.
  if (n > UINT32_MAX / kSlotsPerLight)
    throw std::length_error("the light array holds at most 2^28 lights, not " + std::to_string(n));
  std::vector<double> importance(n);
  double total = 0;
  for (size_t i = 0; i < n; ++i) {
    const double w = double(luminance(lights_[i]->power())) * lights_[i]->visibility();
    importance[i] = (std::isfinite(w) && w > 0) ? w : 0.0;
    total += importance[i];
  }
  if (!(total > 0) || !std::isfinite(total)) std::fill(importance.begin(), importance.end(), 1.0);

  count_ = allocateSlots(importance, uint32_t(kSlotsPerLight * n));
  slots_.reserve(kSlotsPerLight * n);
  for (size_t i = 0; i < n; ++i) slots_.insert(slots_.end(), count_[i], uint32_t(i));
}

std::optional<SampledLight> LightArray::sample(const LightSampleContext&, uint64_t u) const {
  if (slots_.empty()) return std::nullopt;
  const uint32_t light = slots_[sampleUniformIndex(u, slots_.size())];
  return SampledLight{lights_[light], float(count_[light]) / float(slots_.size())};
}

float LightArray::pmf(const LightSampleContext&, const Light& light) const {
  if (light.index() >= count_.size()) return 0.0f;
  return float(count_[light.index()]) / float(slots_.size());
}

}  // namespace strata
