// `strata render SCENE` — the command the README opens with: the scene's settings under the
// preset and the flags, a progressive render (driver/renderer.h) with progress, Ctrl-C, time
// budget, checkpoints and replicates, then the images (every setting as metadata) and the stats.
#pragma once

#include <CLI/CLI.hpp>
#include <atomic>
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

// The steps of a render that the command and the Python module (python/) share, so that a render
// from Python is the command's render: the same settings, image and metadata.

// The render's settings: the scene's (film, spp, seed, sampler, max depth), then the preset's
// switches, then every switch given. Throws InputError for a film or spp the settings refuse;
// warns about given switches that change nothing for the result.
Settings resolveSettings(const Scene& scene, const RenderArgs& args);

// Threads and the time budget (counted from `start`) of the arguments; `stop` ends the render
// after the tiles in flight.
RenderControl renderControl(const RenderArgs& args, std::chrono::steady_clock::time_point start,
                            const std::atomic<bool>* stop);

// `film` (empty, or a resumed render's) brought up to the settings' spp (or --sample-range's
// share of it; across the ranks of an mpirun job when there are several), or args.replicates
// independent replicates; the image with every setting as metadata, as the EXR carries it.
struct RenderResult {
  Film film;
  Image image;
  RenderStats stats;
  int replicates = 1;  // finished
};
RenderResult renderImage(const RenderScene& scene, const RenderArgs& args, Film film,
                         const RenderControl& control, RenderProgress* progress = nullptr);

// The warnings of a finished render on stderr: interrupted, dropped samples, replicates missing,
// and (unless --quiet) the scene's: degenerate triangles, the loader's, no light, invisible
// punctual lights.
void printWarnings(const RenderScene& scene, const RenderResult& result, const RenderArgs& args);

// `start`: when the process began, for the stats' total_seconds.
int renderCommand(RenderArgs& args, std::chrono::steady_clock::time_point start);

}  // namespace strata
