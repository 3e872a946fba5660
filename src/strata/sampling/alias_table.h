// Walker's alias method (Walker 1977; Vose 1991's construction): a draw in proportion to n weights
// in O(1) — one bin, then the bin's own index or its alias. The light BVH draws a far group's
// lights with it (lights/light_bvh.cpp): a binary search of the power's prefix sums missed the
// cache at nearly every step, and was half of a pick at 16k lights (issue 24, eighth round).
//
// x ∈ [0, 1) falls in bin ⌊x · n⌋; the fraction f within the bin keeps the bin's own index where
// f < threshold / 2³² and takes its alias otherwise. Index i is drawn with probability
// (tᵢ + Σ over bins j aliased to i of (2³² − tⱼ)) / (n · 2³²) = wᵢ / Σ w, up to the thresholds'
// fixed point: at most 2⁻³² / n per bin, rounded so that a positive weight keeps a chance (a
// light that can contribute is never left out) and a zero weight is never drawn.
// χ²-tested, with a wrong twin, in alias_table_test.cpp.
#pragma once

#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

namespace strata {

struct AliasBin {
  uint32_t threshold;  // own index kept where the fraction in the bin is below threshold / 2³²
  uint32_t alias;      // index in [0, n) taken otherwise (the bin's own where it is full)
};

// Appends the n = weights.size() bins of weights (finite, ≥ 0) to `bins`; all zero: uniform.
void appendAliasTable(std::span<const double> weights, std::vector<AliasBin>& bins);

// The bin x ∈ [0, 1) falls in among n, and whether x keeps that bin's own index (true) or takes
// its alias. Bin: AliasBin, or a copy of its `threshold` beside what the two outcomes stand for
// (the light BVH's bins carry the light and its share: one cache line per draw).
struct AliasDraw {
  uint32_t bin;
  bool own;
};
template <class Bin>
inline AliasDraw drawAliasBin(const Bin* bins, uint32_t n, double x) {
  const double scaled = x * n;
  const uint32_t i = std::min(uint32_t(scaled), n - 1);
  return {i, uint64_t((scaled - i) * 0x1p32) < bins[i].threshold};
}

}  // namespace strata
