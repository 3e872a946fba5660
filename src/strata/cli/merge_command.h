// `strata merge PART.exr … -o OUT.exr` — the partial renders of `strata render --sample-range`
// combined into the whole render (driver/sample_merge.h), checked to be one render's disjoint
// ranges covering all of its samples.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace strata {

struct MergeArgs {
  std::vector<std::string> parts, outputs;
  bool quiet = false;
};

CLI::App* addMergeCommand(CLI::App& app, MergeArgs& args);
int mergeCommand(const MergeArgs& args);

}  // namespace strata
