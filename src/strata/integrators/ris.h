// Resampled importance sampling of NEE's light sample — the lecture's slides 62–63 and Talbot et
// al. 2005, "Importance Resampling for Global Illumination".
//
// Parameters (settings/settings.h): `ris_candidates` M (≥ 1), `ris_source` (the light sampler the
// candidates come from) and `ris_weight`.
//
// M candidates xᵢ = (light, point) are drawn from the source, p_source = pmf(light) · pdf(point)
// (solid angle). The target p̂(x) = luminance(f · Le) · |cos θ| is the unshadowed contribution at
// the shading point — the "more accurate potential contribution" of slide 62. One candidate y is
// kept, by weighted reservoir sampling (one pass, O(1) memory), and gets one shadow ray; the
// estimate is f(y) · Le(y) · |cos| · V(y) · W with
//
//   talbot            pick ∝ p̂/p_source,  W = (1/p̂(y)) · (1/M) Σ p̂(xᵢ)/p_source(xᵢ)   unbiased
//   slide             pick ∝ p̂,           W = 1 / (p_source(y) · p̂(y)/Σ p̂(xᵢ))         biased
//   slide-normalized  pick ∝ p̂,           W = the same / M                               unbiased
//
// `slide` reads the lecture's "final probability = I_coarse · I_resampled" as a pmf. It is not
// one: the candidate set is random, and E[f/p] comes out M times the true value (with one light,
// every candidate is that light and I_resampled = 1/M). Dividing by M gives RIS with the target
// p̂ · p_source instead of p̂ — unbiased, but it resamples towards what the source already favours.
// `slide` is a teaching variant, rejected by the tests.
//
// RIS's density of y has no closed form, so MIS cannot use it. It does not need to: MIS weights
// need only sum to one for every direction (Veach's partition of unity), so both strategies weigh
// by the *source* density — NEE's sample at y by w(p_source(y), p_bsdf(y)), a BSDF-found light by
// w(p_bsdf, p_source) (PathIntegrator::emissionWeight, unchanged). Each estimator stays unbiased
// for its share: RIS's f · w · W has expectation ∫ f · w wherever p̂ > 0, which is wherever f > 0.
//
// Random numbers: candidate 0 takes the sampler's light-pick and light-point dimensions (so a
// stratified or QMC sampler still stratifies it); the others, and the reservoir's choices, are
// hashed from the light-pick bits — a pure function of the sample, as every number is.
#pragma once

#include <optional>

#include "strata/core/hash.h"
#include "strata/lights/light_sampler.h"
#include "strata/settings/settings.h"

namespace strata {

struct RisChoice {
  const Light* light;
  LightLiSample sample;
  float sourcePdf;           // p_source(y): pmf · solid-angle pdf, what MIS weighs by
  float contributionWeight;  // W
};

// `target(light, sample)` is p̂ for a candidate (0 where it cannot contribute).
template <class Target>
std::optional<RisChoice> resampleLight(const LightSampler& source, const LightSampleContext& ctx,
                                       uint64_t bits, Point2 uPoint, int candidates,
                                       RisWeight weighting, const Target& target) {
  const uint64_t key = mix64(bits);
  std::optional<RisChoice> chosen;
  float chosenTarget = 0;
  double weightSum = 0;  // Σ p̂/p_source (talbot) or Σ p̂ (slide variants)
  for (int i = 0; i < candidates; ++i) {
    const uint64_t n = 3 * uint64_t(i);
    const uint64_t pick = i == 0 ? bits : counterBits(key, n + 1);
    const Point2 u =
        i == 0 ? uPoint
               : Point2{toUnitFloat(counterBits(key, n + 2)), toUnitFloat(counterBits(key, n + 3))};
    // A source may fail to pick (the light BVH where every light is culled): that candidate
    // still counts in M, with weight 0 — skipping the rest would bias the estimate.
    const std::optional<SampledLight> light = source.sample(ctx, pick);
    if (!light) continue;
    const std::optional<LightLiSample> ls = light->light->sampleLi(ctx, u);
    if (!ls) continue;
    const float pdf = light->pmf * ls->pdf;
    const float pHat = target(*light->light, *ls);
    if (!(pHat > 0) || !(pdf > 0)) continue;
    const double w = weighting == RisWeight::Talbot ? double(pHat) / pdf : double(pHat);
    weightSum += w;
    // Keep candidate i with probability w / Σw so far: the kept one is ∝ w among all.
    const double uKeep = toUnitFloat(counterBits(key, 3 * uint64_t(candidates) + 1 + i));
    if (uKeep * weightSum < w) {
      chosen = RisChoice{light->light, *ls, pdf, 0};
      chosenTarget = pHat;
    }
  }
  if (!chosen) return std::nullopt;
  const double m = candidates;
  switch (weighting) {
    case RisWeight::Talbot:
      chosen->contributionWeight = float(weightSum / (m * chosenTarget));
      break;
    case RisWeight::Slide:
      chosen->contributionWeight = float(weightSum / (double(chosen->sourcePdf) * chosenTarget));
      break;
    case RisWeight::SlideNormalized:
      chosen->contributionWeight =
          float(weightSum / (m * double(chosen->sourcePdf) * chosenTarget));
      break;
  }
  return chosen;
}

}  // namespace strata
