#include "strata/cli/render_command.h"

#include <fmt/core.h>
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>

#include "strata/cli/cli.h"
#include "strata/cli/output_path.h"
#include "strata/cli/progress.h"
#include "strata/cli/signals.h"
#include "strata/core/atomic_file.h"
#include "strata/core/error.h"
#include "strata/distributed/distributed_render.h"
#include "strata/distributed/mpi.h"
#include "strata/driver/checkpoint.h"
#include "strata/driver/renderer.h"
#include "strata/driver/replicates.h"
#include "strata/driver/sample_merge.h"
#include "strata/image/image.h"
#include "strata/integrators/path_integrator.h"
#include "strata/scene/loader.h"

#ifndef STRATA_VERSION
#define STRATA_VERSION "0.0.0"
#endif

namespace strata {

Settings resolveSettings(const Scene& scene, const RenderArgs& args) {
  Settings s = withTechnique(scene, args.technique);
  // A time budget without an explicit --spp renders as many samples as the budget allows.
  s.spp = args.spp.value_or(args.timeBudget > 0 ? kMaxSpp : s.spp);
  const FilmSize film = resolveFilmSize(s, args.size, args.width, args.height);
  s.width = film.width;
  s.height = film.height;
  s.seed = args.seed.value_or(s.seed);
  if (static_cast<long long>(s.width) * s.height > kMaxFilmPixels)
    throw InputError("--width/--height", "",
                     "film exceeds the limit of " + std::to_string(kMaxFilmPixels) + " pixels");
  if (const auto problem = samplerConfigProblem(s.sampler, {0, s.spp, {s.width, s.height}})) {
    if (args.timeBudget > 0 && !args.spp)  // kMaxSpp is strata's ceiling, not the user's number
      throw InputError("--time-budget", "",
                       fmt::format("the {} sampler fixes its spp in advance ({}): give --spp as "
                                   "well",
                                   s.sampler, *problem));
    throw InputError(args.spp ? "--spp" : scene.name, args.spp ? "" : "render.spp",
                     fmt::format("{} spp: the {} sampler {}", s.spp, s.sampler, *problem));
  }
  // Guiding trains on the render's first sample indices (driver/guiding_training.h), which a
  // sample range without them, or another rank's share of the tiles, does not see.
  if (s.guiding && !args.sampleRange.empty())
    throw InputError("--guiding", "", "trains on the whole render: it cannot take --sample-range");
  if (s.guiding && mpi::size() > 1)
    throw InputError("--guiding", "", "trains in one process: run it without mpirun");
  if (mpi::rank() == 0) warnIneffective(s, args.technique);  // once per mpirun job, not per rank
  return s;
}

namespace {

// Replays one sample single-threaded and prints each vertex of its path: the same random numbers
// (seed, pixel, sample index) as in the render, so a firefly or a NaN can be examined.
int debugSampleCommand(const RenderScene& scene, const RenderArgs& args) {
  const Settings& s = scene.settings();
  const int x = args.debugPixel[0], y = args.debugPixel[1];
  if (x < 0 || y < 0 || x >= s.width || y >= s.height)
    throw InputError("--debug-pixel", "",
                     fmt::format("pixel {} {} is outside the {}x{} film", x, y, s.width, s.height));
  // A guided sample's path depends on the trees learned from every pixel's earlier samples
  // (driver/guiding_training.h), which one replayed sample does not have.
  if (s.guiding)
    throw InputError("--debug-pixel", "",
                     "cannot replay a guided sample (its guide is trained over the whole image); "
                     "drop --guiding");
  const uint64_t index = uint64_t(args.debugSample.value_or(0));
  std::vector<TraceVertex> trace;
  const Color L = PathIntegrator(scene).replaySample(makeSampler(s), {x, y}, index, trace);
  auto rgb = [](const Color& c) { return fmt::format("({:.6g}, {:.6g}, {:.6g})", c.x, c.y, c.z); };
  fmt::print("pixel {} {}, sample {}, seed {}, integrator {}, sampler {}\n", x, y, index, s.seed,
             s.integrator, s.sampler);
  for (const TraceVertex& v : trace)
    fmt::print(
        "  vertex {}: p {} material {} {}  emission {} (weight {:.4g})  nee {}  pdf {:.6g}{}  "
        "survival {:.4g}  throughput {}\n",
        v.depth, rgb(v.position), v.material, v.frontFace ? "front" : "back", rgb(v.emissionAdded),
        v.emissionWeight, rgb(v.directLight), v.directionPdf, v.specular ? " (specular)" : "",
        v.survival, rgb(v.throughput));
  fmt::print("radiance {}{}\n", rgb(L),
             isFinite(L) && minComponent(L) >= 0 ? "" : "  <- dropped in renders");
  return kExitOk;
}

// A directory strata made for the default outputs: removed again, if still empty, when the command
// ends — an error before the images are written leaves no empty out/ behind.
struct MadeDirectory {
  std::filesystem::path path;
  bool made = false;
  ~MadeDirectory() {
    std::error_code ec;
    if (made && std::filesystem::is_empty(path, ec)) std::filesystem::remove(path, ec);
  }
};

}  // namespace

std::string sceneBaseName(const std::string& sceneName) {
  const std::filesystem::path path(sceneName);
  return path.stem().string() == "scene" ? path.parent_path().filename().string()
                                         : path.stem().string();
}

namespace {

// out/NAME.exr and out/NAME.png.
std::vector<std::string> defaultOutputs(const Scene& scene, MadeDirectory& out) {
  const std::string base = sceneBaseName(scene.name);
  out.path = "out";
  out.made = std::filesystem::create_directories(out.path);
  return {"out/" + base + ".exr", "out/" + base + ".png"};
}

// What the variance layer holds: the film's s²/n, or the spread of independent replicates.
std::string varianceSource(int replicates) {
  return replicates > 1
             ? fmt::format("replicates (s^2/K over K = {} independent renders)", replicates)
             : "samples (s^2/n; overstates the error of stratified and QMC samplers)";
}

// The spp asked for: none under a time budget without --spp (the render's spp is then only the
// internal ceiling kMaxSpp, no request of the user's).
std::optional<int> sppRequested(const Settings& settings, const RenderArgs& args) {
  if (args.timeBudget > 0 && !args.spp) return std::nullopt;
  return settings.spp;
}

}  // namespace

std::map<std::string, MetadataValue> imageMetadata(const Scene& scene, const Settings& settings,
                                                   const RenderStats& stats, int replicates,
                                                   std::optional<int> requested) {
  std::map<std::string, MetadataValue> m;
  for (const SettingValue& setting : describeSettings(settings)) {
    const std::string name(setting.name);
    std::visit(
        [&](const auto& v) {
          using T = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<T, bool>)
            m[name] = std::string(v ? "true" : "false");
          else if constexpr (std::is_same_v<T, int64_t>)
            m[name] = int(v);  // every integer setting is int-sized (seeds: kMaxSeed)
          else
            m[name] = v;
        },
        setting.value);
  }
  if (requested) m["spp_requested"] = *requested;
  m["spp"] = stats.spp;
  m["spp_max"] = stats.sppMax;
  m["replicates"] = replicates;
  m["variance"] = varianceSource(replicates);
  m["interrupted"] = std::string(stats.interrupted ? "true" : "false");
  m["seconds"] = float(stats.seconds);
  m["scene"] = scene.name;
  m["version"] = std::string(STRATA_VERSION);
  return m;
}

namespace {

// Where the start-up went and what the process holds: the scene file's reading and decoding
// (meshes, textures), the render-time scene's build (Embree, lights), and the process's peak
// resident set (getrusage: everything — scene, film, libraries — not only the scene's buffers).
struct LoadStats {
  double loadSeconds = 0;
  double buildSeconds = 0;
  size_t triangles = 0;
  uint64_t peakResidentBytes = 0;
};

uint64_t peakResidentBytes() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return uint64_t(usage.ru_maxrss) * 1024;  // Linux counts ru_maxrss in KiB
}

double secondsSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

void writeStats(const std::string& path, const Scene& scene, const Settings& settings,
                const RenderStats& stats, int replicates, double totalSeconds,
                std::optional<int> requested, const LoadStats& load) {
  nlohmann::ordered_json j = {{"scene", scene.name}};
  for (const SettingValue& setting : describeSettings(settings))
    std::visit([&](const auto& v) { j[std::string(setting.name)] = v; }, setting.value);
  j["spp"] = stats.spp;
  j["spp_requested"] = requested ? nlohmann::ordered_json(*requested) : nullptr;
  j["replicates"] = replicates;
  j["variance"] = varianceSource(replicates);
  j["interrupted"] = stats.interrupted;
  j["time_budget_exhausted"] = stats.budgetExhausted;
  j["threads"] = stats.threads;
  j["samples"] = stats.samples;
  j["rays"] = stats.rays;
  j["shadow_rays"] = stats.shadowRays;
  j["render_seconds"] = stats.seconds;
  j["last_pass_start_seconds"] = stats.lastPassStartSeconds;
  j["total_seconds"] = totalSeconds;
  j["load_seconds"] = load.loadSeconds;
  j["build_seconds"] = load.buildSeconds;
  j["triangles"] = load.triangles;
  j["peak_resident_bytes"] = load.peakResidentBytes;
  j["samples_per_second"] = stats.samples / stats.seconds;
  j["rays_per_second"] = stats.rays / stats.seconds;
  j["skipped_degenerate_triangles"] = scene.skippedDegenerateTriangles;
  j["dropped_samples"] = stats.droppedSamples;
  if (settings.guiding) {
    j["guiding_training_seconds"] = stats.guidingTrainingSeconds;
    j["guide_bytes"] = stats.guideBytes;
    j["guide_leaves"] = stats.guideLeaves;
    j["guiding_iterations"] = stats.guidingIterations;
    // Per vertex class, the share of the last records in leaves whose learned α is each candidate
    // (learned also under --guide-selection half, which does not use it).
    nlohmann::ordered_json& shares = j["guide_selection_shares"];
    shares["alpha"] = SelectionProbability::kCandidates;
    shares["diffuse"] = stats.guideSelectionShares[0];
    shares["glossy"] = stats.guideSelectionShares[1];
  }
  writeFileAtomically(path, j.dump(2) + "\n");
}

// A finite number of seconds, > 0 (`strictlyPositive`) or ≥ 0, refused with a message that says
// so (CLI11's PositiveNumber prints its range as "0.000000 to 1.797…e308").
CLI::Validator seconds(bool strictlyPositive) {
  const std::string bound = strictlyPositive ? "> 0" : ">= 0";
  return CLI::Validator(
      [=](std::string& value) {
        double s = 0;
        const bool ok = CLI::detail::lexical_cast(value, s) && std::isfinite(s) &&
                        (strictlyPositive ? s > 0 : s >= 0);
        return ok ? std::string() : "must be a number of seconds " + bound + ", got " + value;
      },
      "SECONDS " + bound);
}

}  // namespace

RenderControl renderControl(const RenderArgs& args, std::chrono::steady_clock::time_point start,
                            const std::atomic<bool>* stop) {
  RenderControl control;
  control.threads = args.threads.value_or(0);
  // The budget is the run's, from its start: loading and the ray-query structure come out of it
  // (at least a nanosecond is left, so that a budget start-up spent renders nothing rather than
  // without a limit).
  if (args.timeBudget > 0)
    control.timeBudgetSeconds = std::max(1e-9, args.timeBudget - secondsSince(start));
  control.stop = stop;
  return control;
}

RenderResult renderImage(const RenderScene& scene, const RenderArgs& args, Film film,
                         const RenderControl& control, RenderProgress* progress) {
  const Settings& s = scene.settings();
  const std::optional<SampleRange> range =
      args.sampleRange.empty()
          ? std::nullopt
          : std::optional(parseSampleRange(args.sampleRange, s.spp, "--sample-range"));
  RenderResult r{std::move(film), {}, {}, 1};
  if (args.replicates > 1) {
    ReplicatedRender replicated = renderReplicates(scene, args.replicates, control, progress);
    r.film = std::move(replicated.film);
    r.stats = replicated.stats;
    r.replicates = replicated.replicates;
  } else if (mpi::size() > 1) {
    r.stats = renderAcrossRanks(scene, r.film, range.value_or(SampleRange{0, uint64_t(s.spp)}),
                                control, progress);
  } else if (range) {
    r.stats = renderSampleRange(scene, r.film, *range, control, progress);
  } else {
    r.stats = render(scene, r.film, control, progress);
  }
  r.image = imageFromFilm(r.film);
  r.image.metadata = imageMetadata(scene.scene(), s, r.stats, r.replicates, sppRequested(s, args));
  if (range) markPartialRender(r.image, r.film, *range, s.spp, renderFingerprint(scene.scene(), s));
  return r;
}

// Reads the settings the render used (the RenderScene's: the loaded Scene keeps its file's).
void printWarnings(const RenderScene& render, const RenderResult& result, const RenderArgs& args) {
  const Scene& scene = render.scene();
  const Settings& settings = render.settings();
  const RenderStats& stats = result.stats;
  const int width = settings.width;
  if (result.replicates < args.replicates)
    fmt::print(stderr, "strata: warning: {} of {} replicates finished; {}\n", result.replicates,
               args.replicates, varianceSource(result.replicates));
  if (stats.interrupted)
    fmt::print(stderr, "strata: interrupted: writing the image of {} spp{}\n", stats.spp,
               stats.sppMax > stats.spp ? fmt::format(" ({} in some pixels)", stats.sppMax) : "");
  if (stats.droppedSamples > 0)
    fmt::print(stderr,
               "strata: warning: dropped {} non-finite or negative samples (first: pixel {} {}, "
               "sample {})\n",
               stats.droppedSamples, stats.firstDroppedPixel % width,
               stats.firstDroppedPixel / width, stats.firstDroppedSample);
  if (args.quiet) return;
  if (scene.skippedDegenerateTriangles > 0)
    fmt::print(stderr,
               "strata: warning: skipped {} degenerate triangles (zero area or non-finite)\n",
               scene.skippedDegenerateTriangles);
  for (const std::string& warning : scene.warnings)
    fmt::print(stderr, "strata: warning: {}\n", warning);
  // Nothing emits: every path finds 0 (a glTF file without lights gets a sky; a JSON scene not).
  if (render.lights().empty())
    fmt::print(stderr,
               "strata: warning: the scene has no light (no emissive material, environment or "
               "punctual light): the image is black\n");
  if (stats.budgetExhausted && stats.spp == 0)
    fmt::print(stderr,
               "strata: warning: the time budget ended before every pixel had a sample; pixels "
               "without one are black\n");
  // Delta lights have no area a path could hit (lights/punctual_light.h).
  const auto deltaLights = std::count_if(scene.lights.begin(), scene.lights.end(), isDelta);
  if (deltaLights > 0 && !settings.nee)
    fmt::print(stderr,
               "strata: warning: the scene's {} punctual lights are invisible without next event "
               "estimation (integrator {})\n",
               deltaLights, settings.integrator);
}

int renderCommand(RenderArgs& args, std::chrono::steady_clock::time_point start) {
  LoadStats load;
  const auto loadStart = std::chrono::steady_clock::now();
  Scene loaded = loadSceneByPathOrName(args.scene);
  load.loadSeconds = secondsSince(loadStart);
  load.triangles = loaded.mesh.size();
  const Settings settings = resolveSettings(loaded, args);
  // Under mpirun every rank loads the scene and builds its own ray-query structure; rank 0 alone
  // checks and writes the outputs, the checkpoint and the stats (distributed/).
  const bool acrossRanks = mpi::size() > 1, leader = mpi::rank() == 0;
  if (acrossRanks && args.replicates > 1)
    throw InputError("--replicates", "", "renders one process at a time: run it without mpirun");
  if (acrossRanks && !args.debugPixel.empty())
    throw InputError("--debug-pixel", "", "replays one sample: run it without mpirun");
  if (!leader) {
    const RenderScene scene(std::move(loaded), settings);
    const SampleRange range =
        args.sampleRange.empty()
            ? SampleRange{0, uint64_t(settings.spp)}
            : parseSampleRange(args.sampleRange, settings.spp, "--sample-range");
    RenderControl control;
    control.threads = args.threads.value_or(0);
    control.stop = &gStopRequested;
    const SignalGuard signals;
    return serveRenderAcrossRanks(scene, range, control) ? kExitInterrupted : kExitOk;
  }
  MadeDirectory outDir;
  if (args.outputs.empty() && args.debugPixel.empty())
    args.outputs = defaultOutputs(loaded, outDir);
  for (const std::string& out : args.outputs) checkOutputPath(out, kImageExtensions);
  if (!args.statsPath.empty()) checkOutputPath(args.statsPath);
  if (!args.resumePath.empty() && !std::filesystem::is_regular_file(args.resumePath))
    throw InputError(args.resumePath, "", "no such checkpoint file (--resume)");
  const std::string checkpointPath =
      !args.checkpointPath.empty() ? args.checkpointPath : args.resumePath;
  if (!checkpointPath.empty()) checkOutputPath(checkpointPath);
  if (args.checkpointEvery && checkpointPath.empty())
    fmt::print(stderr,
               "strata: warning: --checkpoint-every does nothing without --checkpoint or "
               "--resume\n");

  const auto buildStart = std::chrono::steady_clock::now();
  const RenderScene scene(std::move(loaded), settings);
  load.buildSeconds = secondsSince(buildStart);
  if (!args.debugPixel.empty()) return debugSampleCommand(scene, args);
  const Settings& s = scene.settings();
  const std::optional<SampleRange> range =
      args.sampleRange.empty()
          ? std::nullopt
          : std::optional(parseSampleRange(args.sampleRange, s.spp, "--sample-range"));
  const uint64_t sppRendered = range ? range->end - range->begin : uint64_t(s.spp);

  Film film(s.width, s.height);
  const RenderIdentity identity = renderIdentity(scene.scene(), s);
  if (!args.resumePath.empty()) {
    loadCheckpoint(args.resumePath, film, identity);
    if (args.spp && film.minSamples() >= uint64_t(s.spp))
      fmt::print(stderr,
                 "strata: warning: {} already holds {} spp, --spp {} asks for no more: nothing is "
                 "rendered (a render cannot shed samples)\n",
                 args.resumePath, film.minSamples(), s.spp);
  }

  RenderControl control = renderControl(args, start, &gStopRequested);
  // The lights' visibility was measured after `start`, and the renderer counts it once more.
  if (control.timeBudgetSeconds > 0) control.timeBudgetSeconds += scene.lightVisibilitySeconds();
  auto lastCheckpoint = std::chrono::steady_clock::now();
  if (!checkpointPath.empty())
    control.afterPass = [&](const Film& f) {
      const auto now = std::chrono::steady_clock::now();
      if (std::chrono::duration<double>(now - lastCheckpoint).count() <
          args.checkpointEvery.value_or(kDefaultCheckpointSeconds))
        return;
      saveCheckpoint(checkpointPath, f, identity);
      lastCheckpoint = now;
    };
  RenderProgress progress;
  progress.samplesTotal = uint64_t(s.width) * s.height * sppRendered * uint64_t(args.replicates);
  progress.samplesDone = film.minSamples() * uint64_t(s.width) * s.height;
  progress.sppDone = int(film.minSamples());
  progress.timeBudgetSeconds = control.timeBudgetSeconds;

  // The guard lives until the last file is written: a second Ctrl-C while the image is written
  // removes the temporary files instead of leaving them in the output folder.
  std::vector<std::string> temporaries;
  for (const std::string& out : args.outputs) temporaries.push_back(temporaryPathFor(out));
  if (!args.statsPath.empty()) temporaries.push_back(temporaryPathFor(args.statsPath));
  if (!checkpointPath.empty()) temporaries.push_back(temporaryPathFor(checkpointPath));
  const SignalGuard signals(std::move(temporaries));

  const RenderResult result = [&] {
    ProgressReporter reporter(progress, ProgressReporter::modeFor(args.quiet));
    return renderImage(scene, args, std::move(film), control, &progress);
  }();
  const RenderStats& stats = result.stats;
  const int replicates = result.replicates;
  if (!checkpointPath.empty()) saveCheckpoint(checkpointPath, result.film, identity);
  printWarnings(scene, result, args);
  for (const std::string& out : args.outputs) writeImage(result.image, out, args.display);

  const double total = secondsSince(start);
  load.peakResidentBytes = peakResidentBytes();
  if (!args.statsPath.empty())
    writeStats(args.statsPath, scene.scene(), s, stats, replicates, total, sppRequested(s, args),
               load);
  if (!args.quiet) {
    std::string outs;
    for (const std::string& out : args.outputs) outs += (outs.empty() ? "" : ", ") + out;
    fmt::print(
        "{}: {} triangles, loaded in {:.2f} s + {:.2f} s build; {}x{}, {} spp{}, {}, {} threads, "
        "{:.2f} s, {:.2f} M samples/s, {:.2f} M rays/s; {:.1f} MB peak resident -> {}\n",
        scene.scene().name, load.triangles, load.loadSeconds, load.buildSeconds, s.width, s.height,
        stats.spp, replicates > 1 ? fmt::format(" x {} replicates", replicates) : "", s.integrator,
        acrossRanks ? fmt::format("{} processes x {}", mpi::size(), stats.threads)
                    : std::to_string(stats.threads),
        stats.seconds, stats.samples / stats.seconds * 1e-6, stats.rays / stats.seconds * 1e-6,
        load.peakResidentBytes * 1e-6, outs);
  }
  return stats.interrupted ? kExitInterrupted : kExitOk;
}

void addImageOptions(CLI::App* app, RenderArgs& args, const std::string& sppHelp) {
  app->add_option("--spp", args.spp, sppHelp)->check(CLI::Range(1, kMaxSpp));
  CLI::Option* size =
      app->add_option("--size", args.size,
                      "the film's longer side in pixels, the scene's aspect kept (as verify and "
                      "study take it)")
          ->check(CLI::Range(1, kMaxFilmSide));
  auto side = [&](const std::string& name, std::optional<int>& target, const std::string& other) {
    app->add_option("--" + name, target,
                    fmt::format("film {0} in pixels (overrides film.{0}; alone, the {1} follows "
                                "the scene's aspect)",
                                name, other))
        ->check(CLI::Range(1, kMaxFilmSide))
        ->excludes(size);
  };
  side("width", args.width, "height");
  side("height", args.height, "width");
  app->add_option("--exposure", args.display.exposure,
                  "exposure of the PNG in stops: radiance x 2^EV (default 0; the EXR and PFM "
                  "stay linear)")
      ->check(CLI::Range(-30.0, 30.0));
  app->add_option("--tone-map", args.display.curve,
                  "the PNG's tone curve: clamp (cut at 1, the default) or aces (a filmic curve "
                  "that rolls highlights off; the EXR and PFM stay linear)")
      ->transform(choices(kToneCurveNames));
  addTechniqueOptions(app, args.technique);
  app->add_option("--seed", args.seed,
                  "random seed, 0 to 2147483647 (overrides render.seed; default 0)")
      ->check(CLI::Range(int64_t(0), kMaxSeed));
  app->add_option("--threads", args.threads,
                  "worker threads (default: all cores); the image "
                  "does not depend on it")
      ->check(CLI::Range(1, 1024));
}

CLI::App* addRenderCommand(CLI::App& app, RenderArgs& args) {
  CLI::App* render = app.add_subcommand("render", "render a scene file or a built-in scene");
  render
      ->add_option("scene", args.scene,
                   "scene file (.json) or built-in scene name (see 'strata scenes')")
      ->required();
  render->add_option(
      "-o,--output", args.outputs,
      "output image, by extension: .exr (linear float RGB + variance layer + "
      "metadata), .png (sRGB; --exposure, --tone-map), .pfm; repeat for several. Default: "
      "out/NAME.exr and out/NAME.png");
  addImageOptions(render, args, "samples per pixel (overrides the scene's render.spp)");
  render->add_option("--stats", args.statsPath,
                     "write every setting of the render, timings and counts as JSON "
                     "(render_seconds, samples, rays, …)");
  render->add_flag("-q,--quiet", args.quiet, "no progress and no summary line");
  render
      ->add_option("--time-budget", args.timeBudget,
                   "finish within SECONDS of the start (plus writing the outputs): passes sized "
                   "to the time left at the measured rate, the last one cut between tiles; up to "
                   "--spp if given, else without an spp limit; stats report the spp reached")
      ->check(seconds(true));
  render->add_option("--checkpoint", args.checkpointPath,
                     "save the accumulation state to FILE (atomically) every --checkpoint-every "
                     "seconds and at the end, for --resume");
  render
      ->add_option("--checkpoint-every", args.checkpointEvery,
                   "seconds between checkpoints (default 60; 0: after every pass)")
      ->check(seconds(false));
  CLI::Option* debugPixel =
      render
          ->add_option("--debug-pixel", args.debugPixel,
                       "replay one sample of pixel X Y single-threaded and print every vertex "
                       "of its path (position, material, weights, pdfs); writes no image")
          ->expected(2);
  render
      ->add_option("--debug-sample", args.debugSample,
                   "the sample index for --debug-pixel (default 0)")
      ->check(CLI::Range(int64_t(0), std::numeric_limits<int64_t>::max()))
      ->needs(debugPixel);
  CLI::Option* resume =
      render->add_option("--resume", args.resumePath,
                         "continue the render saved in FILE (same scene and settings; --spp may "
                         "be larger); the result is bit-identical to an uninterrupted render");
  render
      ->add_option("--replicates", args.replicates,
                   "render K independent replicates (independent seeds: new scrambles and "
                   "random numbers) and write their mean; the EXR variance layer becomes the "
                   "variance of that mean over the replicates (s^2/K), the honest error bar for "
                   "stratified and QMC samplers, whose per-sample s^2/n is not (default 1)")
      ->check(CLI::Range(1, 4096))
      ->excludes(resume)
      ->excludes("--checkpoint")
      ->excludes("--time-budget");
  render
      ->add_option("--sample-range", args.sampleRange,
                   "render only sample indices A:B (A inclusive, B exclusive) of every pixel of "
                   "the --spp render, for 'strata merge': the sampler indexes the whole render's "
                   "sequence, and the EXR records the range, the spp and the render's fingerprint "
                   "and holds each pixel's sample count")
      ->excludes(resume)
      ->excludes("--checkpoint")
      ->excludes("--time-budget")
      ->excludes("--replicates")
      ->excludes(debugPixel);
  return render;
}

}  // namespace strata
