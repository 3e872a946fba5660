#include "strata/integrators/presets.h"

namespace strata {

const std::vector<Preset>& integratorPresets() {
  static const std::vector<Preset> presets = {
      {"reference",
       "uniform hemisphere sampling, emission on hit, no tricks (the lecture's slide 11)",
       IntegratorSettings{}},
  };
  return presets;
}

const Preset* findPreset(const std::string& name) {
  for (const Preset& p : integratorPresets())
    if (name == p.name) return &p;
  return nullptr;
}

}  // namespace strata
