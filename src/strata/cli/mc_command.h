// `strata mc EXPERIMENT` — the lecture's Monte Carlo examples (lab/mc.h): a table of every
// estimator's measured mean and variance beside theory's, and with -o a plot of both
// (scripts/plot-mc.py, matplotlib) and with --csv the numbers.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>

namespace strata {

struct McArgs {
  std::string experiment, plotPath, csvPath;
  uint64_t samples = 1'000'000;
  uint64_t seed = 1;
};

CLI::App* addMcCommand(CLI::App& app, McArgs& args);
int mcCommand(const McArgs& args);

}  // namespace strata
