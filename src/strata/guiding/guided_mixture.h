// One-sample MIS between the path's own direction strategy (the BSDF's sample(), or the uniform
// hemisphere) and a guiding distribution (Müller et al. 2017, §5): with probability α the
// direction comes from the guide, otherwise from the path's own strategy, and either way its
// density is the mixture's, p = α p_guide + (1 − α) p_own. Weighting every sample by f cos θ / p
// is unbiased wherever p_own > 0 covers the integrand; and p is what MIS against NEE must see.
//
// α = kGuideSelectionProbability = 0.5, the paper's fixed choice. Where there is no guide (before
// the first training iteration, or a spatial leaf that received no radiance) the mixture is the
// path's own strategy alone, p = p_own: α is a function of the position, fixed for an iteration.
#pragma once

#include <algorithm>

#include "strata/guiding/sd_tree.h"

namespace strata {

inline constexpr float kGuideSelectionProbability = 0.5f;

struct GuideMixture {
  const DirectionalQuadtree* guide = nullptr;  // null: the path's own strategy alone

  explicit GuideMixture(const DirectionalQuadtree* g = nullptr)
      : guide(g && g->hasEnergy() ? g : nullptr) {}

  // Whether the uniform number u picks the guide; if not, u is rescaled into [0, 1) for the
  // other strategy (so it stays uniform, and a stratified dimension stays stratified).
  bool picksGuide(float& u) const {
    if (!guide) return false;
    if (u < kGuideSelectionProbability) {
      u /= kGuideSelectionProbability;
      return true;
    }
    u = std::min((u - kGuideSelectionProbability) / (1 - kGuideSelectionProbability),
                 0x1.fffffep-1f);
    return false;
  }

  // The mixture's solid-angle density at world direction w, the own strategy's being pdfOwn.
  float pdf(const Vec3& w, float pdfOwn) const {
    if (!guide) return pdfOwn;
    return kGuideSelectionProbability * guide->pdf(w) + (1 - kGuideSelectionProbability) * pdfOwn;
  }
};

}  // namespace strata
