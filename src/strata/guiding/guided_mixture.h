// One-sample MIS between the path's own direction strategy (the BSDF's sample(), or the uniform
// hemisphere) and a guiding distribution (Müller et al. 2017, §5): with probability α the
// direction comes from the guide, otherwise from the path's own strategy, and either way its
// density is the mixture's, p = α p_guide + (1 − α) p_own. Weighting every sample by f cos θ / p
// is unbiased wherever p_own > 0 covers the integrand (α < 1); and p is what MIS against NEE must
// see.
//
// α is the SD-tree leaf's learned selection probability for the vertex's class
// (guiding/selection_probability.h): a function of the vertex and of the training iterations
// before, fixed while an iteration samples (or ½ everywhere: --guide-selection half, Müller 2017's
// rule). Where there is no guide (before the first training iteration, a spatial leaf that
// received no radiance) or α = 0, the mixture is the path's own strategy alone, p = p_own, and
// costs nothing.
#pragma once

#include <algorithm>

#include "strata/guiding/sd_tree.h"

namespace strata {

struct GuideMixture {
  const DirectionalQuadtree* guide = nullptr;  // null: the path's own strategy alone
  float alpha = 0;                             // the guide's selection probability

  GuideMixture() = default;
  GuideMixture(const DirectionalQuadtree* g, float selectionProbability)
      : guide(g && g->hasEnergy() && selectionProbability > 0 ? g : nullptr),
        alpha(guide ? selectionProbability : 0) {}

  // Whether the uniform number u picks the guide; if not, u is rescaled into [0, 1) for the
  // other strategy (so it stays uniform, and a stratified dimension stays stratified).
  bool picksGuide(float& u) const {
    if (!guide) return false;
    if (u < alpha) {
      u = std::min(u / alpha, 0x1.fffffep-1f);  // the quotient may round up to 1
      return true;
    }
    u = std::min((u - alpha) / (1 - alpha), 0x1.fffffep-1f);
    return false;
  }

  // The mixture's solid-angle density at world direction w, the own strategy's being pdfOwn.
  float pdf(const Vec3& w, float pdfOwn) const {
    if (!guide) return pdfOwn;
    return mix(guide->pdf(w), pdfOwn);
  }
  // The same from the guide's density there, where it is already known.
  float mix(float pdfGuide, float pdfOwn) const { return alpha * pdfGuide + (1 - alpha) * pdfOwn; }
};

}  // namespace strata
