// Multiple importance sampling heuristics (Veach 1997, §9.2) for two strategies with densities
// pThis and pOther at the same sample. Written as functions of the ratio r = pOther / pThis:
//   balance w = 1 / (1 + r),   power (β = 2) w = 1 / (1 + r²)
// which equal p / (p + q) and p² / (p² + q²) but never form p² (inf beyond about 1.8e19, so
// inf / inf = NaN) nor underflow to 0 / 0 for tiny pdfs. w(pThis, pOther) + w(pOther, pThis) = 1
// whenever both are positive; a strategy with pThis = 0 gets weight 0.
#pragma once

#include <cmath>

namespace strata {

inline float balanceHeuristic(float pThis, float pOther) {
  if (!(pThis > 0)) return 0.0f;
  return 1.0f / (1.0f + pOther / pThis);
}

inline float powerHeuristic(float pThis, float pOther) {
  if (!(pThis > 0)) return 0.0f;
  const float r = pOther / pThis;
  return 1.0f / (1.0f + r * r);  // r² = inf for r > 1.8e19 gives w = 0, as it should
}

}  // namespace strata
