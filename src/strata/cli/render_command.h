// `strata render SCENE` — the command the README opens with: the scene's settings under the
// preset and the flags, a progressive render (driver/renderer.h) with progress, Ctrl-C, time
// budget, checkpoints and replicates, then the images (every setting as metadata) and the stats.
#pragma once

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "strata/cli/technique_options.h"
#include "strata/image/tone_map.h"

namespace strata {

inline constexpr double kDefaultCheckpointSeconds = 60;

struct RenderArgs {
  std::string scene;
  std::vector<std::string> outputs;
  std::optional<int> spp, size, width, height, threads;
  std::optional<int64_t> seed;
  TechniqueArgs technique;
  std::string statsPath;
  bool quiet = false;
  double timeBudget = 0;
  std::string checkpointPath, resumePath;
  std::optional<double> checkpointEvery;  // default kDefaultCheckpointSeconds
  std::vector<int> debugPixel;
  std::optional<int64_t> debugSample;
  int replicates = 1;
  std::string sampleRange;  // "A:B" (--sample-range); empty: the whole render
  DisplayTransform display;  // the PNGs' exposure and tone curve
};

// The render's settings: the scene's (film, spp, seed, sampler, max depth), then the preset's

CLI::App* addRenderCommand(CLI::App& app, RenderArgs& args);
// `start`: when the process began, for the stats' total_seconds.
int renderCommand(RenderArgs& args, std::chrono::steady_clock::time_point start);

}  // namespace strata
