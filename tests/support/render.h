// Renders a scene in-process for tests, and the statistics tests compare images with.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

#include "strata/driver/renderer.h"
#include "strata/image/film.h"
#include "strata/lab/statistics.h"
#include "strata/render/render_scene.h"
#include "strata/scene/scene.h"
#include "strata/settings/settings.h"

namespace strata::test {

struct Rendered {
  Film film;
  RenderStats stats;
};

// The scene's own settings (film, max depth, …) with the switches of `preset` — and the
// `independent` sampler whatever the preset's default: tests whose statistics rest on the film's
// s²/n need independent samples. Tests of other samplers set `sampler` themselves (and use
// replicates, samplers/sampler_consistency_test.cpp).
Settings presetSettings(const Scene& scene, const std::string& preset);

// Renders `scene` as the CLI does (RenderScene + render), with `settings` at spp and seed.
Rendered renderScene(const Scene& scene, Settings settings, int spp, int threads = 0,
                     int64_t seed = 0, const RenderScene::LightSamplerFactory& lightSampler = {});

// `scene` under the `mis` preset (presetSettings) at `spp` and `seed` against `reference`, in
// `block` × `block` pixel blocks (lab/statistics.h's blockZTest): how two loaders' scenes are
// shown to render one image.
BlockZTest misBlockZTest(const Scene& scene, const Film& reference, int spp, int block,
                         int64_t seed);

// Mean over all pixels and channel `c`, with the variance of that mean from the per-pixel
// variances (pixels are independent: Var(mean) = Σ Var(pixel) / N²).
struct Estimate {
  double mean;
  double variance;
};
Estimate imageMean(const Film& film, int channel);

// Runs the strata command line in-process (runCli) and captures what it printed.
struct CliResult {
  int code;
  std::string err, out;
};
CliResult runStrata(std::vector<std::string> args);

// The real process (the built binary), for signals: posix_spawn's result, and the exit code.
int spawnStrata(const std::vector<std::string>& args, pid_t* pid);
int waitExitCode(pid_t pid);

// Writes a scene file (and any extra files beside it) into a fresh temporary directory.
std::string makeTempDir();
void writeFile(const std::string& path, const std::string& content);

}  // namespace strata::test
