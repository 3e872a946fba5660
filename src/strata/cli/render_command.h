// `strata render SCENE` — the command the README opens with: the scene's settings under the
// preset and the flags, a progressive render (driver/renderer.h) with progress, Ctrl-C, time
// budget, checkpoints and replicates, then the images (every setting as metadata) and the stats.
#pragma once

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "strata/cli/technique_options.h"
#include "strata/driver/renderer.h"
#include "strata/image/image.h"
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
// switches, then every switch given on the command line. Warns about given switches that change
// nothing for the result. Throws InputError for a film too large or an spp the sampler refuses.
Settings resolveSettings(const Scene& scene, const RenderArgs& args);

// Every setting, as typed EXR attributes: integers as int, switches as "true"/"false", names as
// strings; then what the render reached (`requested`: the spp asked for, if any).
std::map<std::string, MetadataValue> imageMetadata(const Scene& scene, const Settings& settings,
                                                   const RenderStats& stats, int replicates,
                                                   std::optional<int> requested);

// NAME of the default outputs out/NAME.*: the scene file's stem (its folder's name for a
// scene.json), or the built-in scene's name.
std::string sceneBaseName(const std::string& sceneName);

// The options render and view share: --spp (with its help), the film's size, the PNG's exposure
// and tone curve, the technique switches, --seed and --threads.
void addImageOptions(CLI::App* app, RenderArgs& args, const std::string& sppHelp);

CLI::App* addRenderCommand(CLI::App& app, RenderArgs& args);
// `start`: when the process began, for the stats' total_seconds.
int renderCommand(RenderArgs& args, std::chrono::steady_clock::time_point start);

}  // namespace strata
