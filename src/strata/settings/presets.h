// Named integrator presets: each only sets switches of the one PathIntegrator.
#pragma once

#include <string>
#include <vector>

#include "strata/settings/settings.h"

namespace strata {

struct Preset {
  const char* name;
  const char* description;
  DirectionSampling directions;
  bool nee;
  MisMode mis;
  bool russianRoulette;
  // The sampler the preset renders with unless the scene file or --sampler names one: `sobol`
  // for the estimators with tricks (measured best at equal time among the progressive samplers,
  // README "Samplers"), `independent` for the reference (no tricks).
  const char* sampler;
};

// The first is the default (`mis`).
const std::vector<Preset>& integratorPresets();
const Preset* findPreset(const std::string& name);

// `settings` with the preset's switches, its sampler and its name set; everything else unchanged.
Settings withPreset(Settings settings, const Preset& preset);
// The same, by name; throws std::invalid_argument for an unknown name.
Settings withPreset(Settings settings, const std::string& name);

}  // namespace strata
