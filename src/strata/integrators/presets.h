// Named integrator presets: each only sets switches of the one PathIntegrator.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "strata/integrators/path_integrator.h"

namespace strata {

struct Preset {
  const char* name;
  const char* description;
  IntegratorSettings settings;
};

const std::vector<Preset>& integratorPresets();
const Preset* findPreset(const std::string& name);

}  // namespace strata
