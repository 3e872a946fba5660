// Light selection (see light_sampler.h). The power light array is built once per scene:
//
//   importance_i = area_i · luminance(emission_i)            (0 if negative or not finite)
//   quota_i      = M · importance_i / Σ importance,  M = kSlotsPerLight · N
//
// Every light gets at least one slot, so a light whose quota is below 1 is given exactly one and
// the remaining slots are shared out again among the others (repeated until every remaining quota
// is ≥ 1 — this terminates, and is feasible since M ≥ N). The rest receive ⌊quota⌋ slots and the
// slots still left over go one each to the largest fractional parts (largest-remainder rounding;
// ties to the lower index), so the counts sum to exactly M and each differs from its quota by
// less than one. Slots are laid out in light order, each light a contiguous run.
// If no light has positive importance the array degenerates to kSlotsPerLight slots per light,
// i.e. uniform selection.
#include "strata/lights/light_sampler.h"

#include <algorithm>
#include <cmath>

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

LightSampler::LightSampler(const std::vector<Light>& lights, LightSelection selection)
    : lightCount_(uint32_t(lights.size())), selection_(selection) {
  const uint32_t n = lightCount_;
  if (n == 0) return;
  pmf_.assign(n, 1.0f / float(n));
  if (selection_ == LightSelection::Uniform) return;

  std::vector<double> importance(n);
  double total = 0;
  for (uint32_t i = 0; i < n; ++i) {
    const double w = double(lights[i].area) * double(luminance(lights[i].emission));
    importance[i] = (std::isfinite(w) && w > 0) ? w : 0.0;
    total += importance[i];
  }
  if (!(total > 0) || !std::isfinite(total)) std::fill(importance.begin(), importance.end(), 1.0);

  const uint32_t m = uint32_t(kSlotsPerLight) * n;
  const std::vector<uint32_t> count = allocateSlots(importance, m);
  slots_.reserve(m);
  for (uint32_t i = 0; i < n; ++i) {
    slots_.insert(slots_.end(), count[i], i);
    pmf_[i] = float(count[i]) / float(m);
  }
}

uint32_t LightSampler::pick(float u) const {
  if (lightCount_ == 0) return 0;
  const uint32_t n = selection_ == LightSelection::Power ? uint32_t(slots_.size()) : lightCount_;
  const double x = double(u) * double(n);
  const uint32_t k = x > 0 ? uint32_t(std::min(double(n - 1), std::floor(x))) : 0;
  return selection_ == LightSelection::Power ? slots_[k] : k;
}

float LightSampler::pmf(uint32_t light) const { return light < lightCount_ ? pmf_[light] : 0.0f; }

}  // namespace strata
