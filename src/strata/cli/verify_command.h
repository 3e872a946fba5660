// `strata verify SCENE [--vary KEY=V1,V2]…` — the lecture's "compare your output to a reference
// frequently" as a command: each technique (the cartesian product of the --vary axes, written as
// render flags) is rendered and compared with the `reference` preset (independent samples, more
// spp, another seed) block by block and over the whole image (lab/statistics.h), at a Šidák-
// corrected threshold for false-alarm rate α over every comparison of the run. Correlated
// samplers (anything but `independent`) are rendered as K replicates, whose variance is honest
// (driver/replicates.h). Prints PASS/FAIL per technique with its worst block; exit 1 on any FAIL.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "strata/cli/technique_options.h"

namespace strata {

struct VerifyArgs {
  LabArgs lab;  // SCENE, --vary, --size, --threads
  int spp = 512, referenceSpp = 2048, block = 16, replicates = 8;
  double alpha = 0.01;
  int64_t seed = 1;
  double injectBias = 0;  // test only: every technique's image × (1 + bias)
};

CLI::App* addVerifyCommand(CLI::App& app, VerifyArgs& args);
int verifyCommand(const VerifyArgs& args);

}  // namespace strata
