// `strata verify SCENE [--vary KEY=V1,V2]…` — the lecture's "compare your output to a reference
// frequently" as a command. Each technique (the cartesian product of the --vary axes, written as
// render flags) and the reference technique (`reference` unless --reference-technique; independent
// samples, 4 × --spp, another seed, as independent replicates) are rendered once
// (experiments/verification_renders.h) and judged block by block and over the image
// (lab/verification.h) against the combination of every independent estimate of each block (the
// ground truth, the techniques of the other strategy, and verify's own partner of that strategy):
// PASS, FAIL, or INCONCLUSIVE where none of them resolves a block, with what to run to decide it.
// Exit codes: 0 every technique PASSes, 1 some FAILs, 3 none fails but some are INCONCLUSIVE.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "strata/cli/technique_options.h"
#include "strata/experiments/verification_renders.h"

namespace strata {

struct VerifyArgs {
  LabArgs lab;  // SCENE, --vary, --size, --threads
  int spp = 512, block = 16, replicates = 8, referenceReplicates = 64;
  std::optional<int> referenceSpp;  // default 4 × spp
  std::optional<int> partnerSpp;    // verify's own cross-check partners; default 4 × spp, 0: none
  std::string referenceTechnique = "reference";
  double alpha = 0.01;
  int64_t seed = 1;
  // Tests and measurements: every technique's samples × (1 + bias), each bias judged in turn.
  std::vector<double> injectBias;
};

CLI::App* addVerifyCommand(CLI::App& app, VerifyArgs& args);

// What the arguments ask to render: every technique at --spp (in --replicates replicates), one
// reference per max depth among them, and per reference the cross-check partner of the other
// strategy (docs/techniques.md, "Verification"). Throws InputError for bad axes.
VerifyPlan verifyPlan(const Scene& scene, const VerifyArgs& args);

int verifyCommand(const VerifyArgs& args);

}  // namespace strata
