#include "strata/settings/presets.h"

#include <stdexcept>

namespace strata {

const std::vector<Preset>& integratorPresets() {
  using D = DirectionSampling;
  static const std::vector<Preset> presets = {
      {"mis", "NEE and BSDF-sampled light hits, both weighted by MIS (balance heuristic)", D::Bsdf,
       true, MisMode::Balance, true, "sobol"},
      {"nee",
       "next event estimation: a shadow ray per vertex; emission on hit only at the first vertex "
       "and after specular bounces (slides 28-29)",
       D::Bsdf, true, MisMode::None, true, "sobol"},
      {"bsdf", "BSDF importance sampling (cosine-weighted for diffuse), emission on hit (slide 45)",
       D::Bsdf, false, MisMode::None, true, "sobol"},
      {"reference",
       "uniform hemisphere sampling, emission on hit, no Russian roulette, independent samples: "
       "no tricks (slide 11)",
       D::Uniform, false, MisMode::None, false, "independent"},
  };
  return presets;
}

const Preset* findPreset(const std::string& name) {
  for (const Preset& p : integratorPresets())
    if (name == p.name) return &p;
  return nullptr;
}

Settings withPreset(Settings s, const Preset& p) {
  s.integrator = p.name;
  s.directions = p.directions;
  s.nee = p.nee;
  s.mis = p.mis;
  s.russianRoulette = p.russianRoulette;
  s.sampler = p.sampler;
  return s;
}

Settings withPreset(Settings settings, const std::string& name) {
  const Preset* preset = findPreset(name);
  if (!preset) throw std::invalid_argument("unknown integrator preset " + name);
  return withPreset(std::move(settings), *preset);
}

}  // namespace strata
