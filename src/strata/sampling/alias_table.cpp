#include "strata/sampling/alias_table.h"

#include <algorithm>
#include <cmath>

namespace strata {

void appendAliasTable(std::span<const double> weights, std::vector<AliasBin>& bins) {
  const size_t n = weights.size(), base = bins.size();
  double sum = 0;
  for (double w : weights) sum += w;
  // Each bin holds mass 1 of n; pᵢ = n wᵢ / Σ w. Vose: a bin below 1 (small) is topped up by one
  // above (large), which then holds that much less. Zero weights go first, so that they are always
  // paired while a large bin is left (the rounding that leaves the last bins a hair off 1 must not
  // turn a zero into a full bin).
  std::vector<double> p(n);
  std::vector<uint32_t> small, large;
  for (size_t i = 0; i < n; ++i) {
    p[i] = sum > 0 ? weights[i] * double(n) / sum : 1;  // nothing to weigh by: uniform
    if (p[i] == 0) small.push_back(uint32_t(i));
  }
  for (size_t i = n; i-- > 0;)
    if (p[i] > 0) (p[i] < 1 ? small : large).push_back(uint32_t(i));
  std::reverse(small.begin(), small.end());  // zeros on top of the stack
  bins.resize(base + n);
  while (!small.empty() && !large.empty()) {
    const uint32_t s = small.back(), l = large.back();
    small.pop_back();
    // Rounded down, but not to 0 from a positive weight: that weight keeps a chance.
    const auto threshold = uint32_t(std::min(std::ldexp(p[s], 32), 0x1p32 - 1));
    bins[base + s] = {p[s] > 0 ? std::max(threshold, 1u) : 0u, l};
    p[l] -= 1 - p[s];
    if (p[l] < 1) {
      large.pop_back();
      small.push_back(l);
    }
  }
  // What is left holds 1 to rounding: full, its own alias.
  for (uint32_t i : small) bins[base + i] = {~0u, i};
  for (uint32_t i : large) bins[base + i] = {~0u, i};
}

}  // namespace strata
