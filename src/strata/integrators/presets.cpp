#include "strata/integrators/presets.h"

namespace strata {

namespace {
IntegratorSettings makeSettings(DirectionSampling directions, bool nee, MisMode mis, bool rr) {
  IntegratorSettings s;
  s.directions = directions;
  s.nextEventEstimation = nee;
  s.mis = mis;
  s.lightSelection = LightSelection::Power;
  s.russianRoulette = rr;
  return s;
}
}  // namespace

const std::vector<Preset>& integratorPresets() {
  using D = DirectionSampling;
  static const std::vector<Preset> presets = {
      {"reference",
       "uniform hemisphere sampling, emission on hit, no Russian roulette: no tricks (slide 11)",
       makeSettings(D::UniformHemisphere, false, MisMode::None, false)},
      {"bsdf", "BSDF importance sampling (cosine-weighted for diffuse), emission on hit (slide 45)",
       makeSettings(D::Bsdf, false, MisMode::None, true)},
      {"nee",
       "next event estimation: a shadow ray per vertex; emission on hit only at the first vertex "
       "and after specular bounces (slides 28-29)",
       makeSettings(D::Bsdf, true, MisMode::None, true)},
      {"mis", "NEE and BSDF-sampled light hits, both weighted by MIS (balance heuristic)",
       makeSettings(D::Bsdf, true, MisMode::Balance, true)},
  };
  return presets;
}

const Preset* findPreset(const std::string& name) {
  for (const Preset& p : integratorPresets())
    if (name == p.name) return &p;
  return nullptr;
}

}  // namespace strata
