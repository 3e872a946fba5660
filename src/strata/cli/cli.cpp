#include "strata/cli/cli.h"

#include <fmt/core.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <thread>

#include "strata/cli/mc_command.h"
#include "strata/cli/output_path.h"
#include "strata/cli/progress.h"
#include "strata/cli/signals.h"
#include "strata/cli/study_command.h"
#include "strata/cli/technique_options.h"
#include "strata/cli/verify_command.h"
#include "strata/core/atomic_file.h"
#include "strata/core/error.h"
#include "strata/geometry/accel.h"
#include "strata/image/compare.h"
#include "strata/image/image.h"
#include "strata/integrators/path_integrator.h"
#include "strata/settings/presets.h"
#include "strata/lights/light_samplers.h"
#include "strata/driver/checkpoint.h"
#include "strata/driver/renderer.h"
#include "strata/driver/replicates.h"
#include "strata/scene/builtin_scenes.h"
#include "strata/scene/loader.h"
#include "strata/scene/printable.h"

#ifndef STRATA_VERSION
#define STRATA_VERSION "0.0.0"
#endif

namespace strata {

namespace {

struct RenderArgs {
  std::string scene;
  std::vector<std::string> outputs;
  std::optional<int> spp, width, height, threads;
  std::optional<int64_t> seed;
  TechniqueArgs technique;
  std::string statsPath;
  bool quiet = false;
  double timeBudget = 0;
  std::string checkpointPath, resumePath;
  double checkpointEvery = 60;
  std::vector<int> debugPixel;
  std::optional<int64_t> debugSample;
  int replicates = 1;
};

// The render's settings: the scene's (film, spp, seed, sampler, max depth), then the preset's
// switches, then every switch given on the command line. Warns about given switches that change
// nothing for the result.
Settings resolveSettings(const Scene& scene, const RenderArgs& args) {
  Settings s = withTechnique(scene, args.technique);
  // A time budget without an explicit --spp renders as many samples as the budget allows.
  s.spp = args.spp.value_or(args.timeBudget > 0 ? kMaxSpp : s.spp);
  s.width = args.width.value_or(s.width);
  s.height = args.height.value_or(s.height);
  s.seed = args.seed.value_or(s.seed);
  if (static_cast<long long>(s.width) * s.height > kMaxFilmPixels)
    throw InputError("--width/--height", "",
                     "film exceeds the limit of " + std::to_string(kMaxFilmPixels) + " pixels");
  if (const auto problem = samplerConfigProblem(s.sampler, {0, s.spp, {s.width, s.height}}))
    throw InputError(args.spp ? "--spp" : scene.name, args.spp ? "" : "render.spp",
                     fmt::format("{} spp: the {} sampler {}", s.spp, s.sampler, *problem));
  warnIneffective(s, args.technique);
  return s;
}

// Replays one sample single-threaded and prints each vertex of its path: the same random numbers
// (seed, pixel, sample index) as in the render, so a firefly or a NaN can be examined.
int debugSampleCommand(const RenderScene& scene, const RenderArgs& args) {
  const Settings& s = scene.settings();
  const int x = args.debugPixel[0], y = args.debugPixel[1];
  if (x < 0 || y < 0 || x >= s.width || y >= s.height)
    throw InputError("--debug-pixel", "",
                     fmt::format("pixel {} {} is outside the {}x{} film", x, y, s.width, s.height));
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

// out/NAME.exr and out/NAME.png, NAME from the scene file (its folder for scene.json).
std::vector<std::string> defaultOutputs(const Scene& scene) {
  const std::filesystem::path path(scene.name);
  const std::string base = path.stem().string() == "scene" ? path.parent_path().filename().string()
                                                           : path.stem().string();
  std::filesystem::create_directories("out");
  return {"out/" + base + ".exr", "out/" + base + ".png"};
}

// Every setting, as typed EXR attributes: integers as int, switches as "true"/"false", names as
// strings; then what the render reached.
// What the variance layer holds: the film's s²/n, or the spread of independent replicates.
std::string varianceSource(int replicates) {
  return replicates > 1
             ? fmt::format("replicates (s^2/K over K = {} independent renders)", replicates)
             : "samples (s^2/n; overstates the error of stratified and QMC samplers)";
}

std::map<std::string, MetadataValue> imageMetadata(const Scene& scene, const Settings& settings,
                                                   const RenderStats& stats, int replicates) {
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
  m["spp_requested"] = settings.spp;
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

void writeStats(const std::string& path, const Scene& scene, const Settings& settings,
                const RenderStats& stats, int replicates, double totalSeconds) {
  nlohmann::ordered_json j = {{"scene", scene.name}};
  for (const SettingValue& setting : describeSettings(settings))
    std::visit([&](const auto& v) { j[std::string(setting.name)] = v; }, setting.value);
  j["spp"] = stats.spp;
  j["spp_requested"] = settings.spp;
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
  j["samples_per_second"] = stats.samples / stats.seconds;
  j["rays_per_second"] = stats.rays / stats.seconds;
  j["skipped_degenerate_triangles"] = scene.skippedDegenerateTriangles;
  j["dropped_samples"] = stats.droppedSamples;
  writeFileAtomically(path, j.dump(2) + "\n");
}

void printWarnings(const Scene& scene, const RenderStats& stats, const RenderArgs& args) {
  const int width = scene.settings.width;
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
  // Delta lights have no area a path could hit (lights/punctual_light.h).
  if (!scene.punctualLights.empty() && !scene.settings.nee)
    fmt::print(stderr,
               "strata: warning: the scene's {} punctual lights are invisible without next event "
               "estimation (integrator {})\n",
               scene.punctualLights.size(), scene.settings.integrator);
}

int renderCommand(RenderArgs& args, const std::chrono::steady_clock::time_point start) {
  Scene loaded = loadSceneByPathOrName(args.scene);
  const Settings settings = resolveSettings(loaded, args);
  loaded.settings = settings;
  if (args.outputs.empty() && args.debugPixel.empty()) args.outputs = defaultOutputs(loaded);
  for (const std::string& out : args.outputs) checkOutputPath(out, kImageExtensions);
  if (!args.statsPath.empty()) checkOutputPath(args.statsPath);
  if (!args.resumePath.empty() && !std::filesystem::is_regular_file(args.resumePath))
    throw InputError(args.resumePath, "", "no such checkpoint file (--resume)");
  const std::string checkpointPath =
      !args.checkpointPath.empty() ? args.checkpointPath : args.resumePath;
  if (!checkpointPath.empty()) checkOutputPath(checkpointPath);

  const RenderScene scene(std::move(loaded), settings);
  if (!args.debugPixel.empty()) return debugSampleCommand(scene, args);
  const Settings& s = scene.settings();

  Film film(s.width, s.height);
  const uint64_t fingerprint = renderFingerprint(scene.scene(), s);
  if (!args.resumePath.empty()) loadCheckpoint(args.resumePath, film, fingerprint);

  RenderControl control;
  control.threads = args.threads.value_or(0);
  control.timeBudgetSeconds = args.timeBudget;
  control.stop = &gStopRequested;
  auto lastCheckpoint = std::chrono::steady_clock::now();
  if (!checkpointPath.empty())
    control.afterPass = [&](const Film& f) {
      const auto now = std::chrono::steady_clock::now();
      if (std::chrono::duration<double>(now - lastCheckpoint).count() < args.checkpointEvery)
        return;
      saveCheckpoint(checkpointPath, f, fingerprint);
      lastCheckpoint = now;
    };
  RenderProgress progress;
  progress.samplesTotal = uint64_t(s.width) * s.height * s.spp * uint64_t(args.replicates);
  progress.samplesDone = film.minSamples() * uint64_t(s.width) * s.height;
  progress.sppDone = int(film.minSamples());
  progress.timeBudgetSeconds = args.timeBudget;

  RenderStats stats;
  int replicates = 1;
  {
    const SignalGuard signals;
    ProgressReporter reporter(progress, ProgressReporter::modeFor(args.quiet));
    if (args.replicates > 1) {
      ReplicatedRender r = renderReplicates(scene, args.replicates, control, &progress);
      film = std::move(r.film);
      stats = r.stats;
      replicates = r.replicates;
    } else {
      stats = render(scene, film, control, &progress);
    }
  }
  if (replicates < args.replicates)
    fmt::print(stderr, "strata: warning: {} of {} replicates finished; {}\n", replicates,
               args.replicates, varianceSource(replicates));
  if (!checkpointPath.empty()) saveCheckpoint(checkpointPath, film, fingerprint);
  printWarnings(scene.scene(), stats, args);

  Image image = imageFromFilm(film);
  image.metadata = imageMetadata(scene.scene(), s, stats, replicates);
  for (const std::string& out : args.outputs) writeImage(image, out);

  const double total =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!args.statsPath.empty())
    writeStats(args.statsPath, scene.scene(), s, stats, replicates, total);
  if (!args.quiet) {
    std::string outs;
    for (const std::string& out : args.outputs) outs += (outs.empty() ? "" : ", ") + out;
    fmt::print(
        "{}: {}x{}, {} spp{}, {}, {} threads, {:.2f} s, {:.2f} M samples/s, {:.2f} M rays/s -> "
        "{}\n",
        scene.scene().name, s.width, s.height, stats.spp,
        replicates > 1 ? fmt::format(" x {} replicates", replicates) : "", s.integrator,
        stats.threads, stats.seconds, stats.samples / stats.seconds * 1e-6,
        stats.rays / stats.seconds * 1e-6, outs);
  }
  return stats.interrupted ? kExitInterrupted : kExitOk;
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

// Two renders of different scenes compare nothing: their strata:scene metadata says so.
void warnIfOtherScenes(const Image& a, const std::string& aPath, const Image& b,
                       const std::string& bPath) {
  const auto sa = a.metadata.find("scene"), sb = b.metadata.find("scene");
  if (sa == a.metadata.end() || sb == b.metadata.end() || sa->second == sb->second) return;
  const auto text = [](const MetadataValue& v) {
    return std::holds_alternative<std::string>(v) ? std::get<std::string>(v) : std::string("?");
  };
  fmt::print(stderr, "strata: warning: {} renders scene {}, {} renders scene {}\n", aPath,
             text(sa->second), bPath, text(sb->second));
}

int compareCommand(const std::string& testPath, const std::string& referencePath,
                   const std::string& heatmapPath) {
  if (!heatmapPath.empty()) checkOutputPath(heatmapPath, kImageExtensions);
  Image test = readExr(testPath), reference = readExr(referencePath);
  warnIfOtherScenes(test, testPath, reference, referencePath);
  // A variance layer that is not an error bar gives no z: the error of that image is unknown.
  for (const auto& [image, path] : {std::pair{&test, testPath}, {&reference, referencePath}})
    if (!image->variance.empty() && !varianceIsErrorBar(*image)) {
      fmt::print(stderr,
                 "strata: warning: {}: its variance layer is s^2/n of a correlated sampler (see "
                 "strata:variance), not an error bar; no z-scores (render it with --replicates)\n",
                 path);
      test.variance.clear();
      reference.variance.clear();
    }
  const ImageComparison c = compareImages(test, reference, testPath);
  fmt::print("MSE     {:.6g}\n", c.mse);
  fmt::print("relMSE  {:.6g}   (mean of (t-r)^2 / (r^2 + {}))\n", c.relMse, kRelMseEpsilon);
  fmt::print("bias    R {:+.6g}  G {:+.6g}  B {:+.6g}   (mean of t-r)\n", c.bias[0], c.bias[1],
             c.bias[2]);
  if (c.hasZ)
    fmt::print(
        "z       R {:+.3f}  G {:+.3f}  B {:+.3f}   (bias / its standard error from the variance "
        "layers)\n",
        c.z[0], c.z[1], c.z[2]);
  if (!heatmapPath.empty()) {
    writeImage(relMseHeatmap(test, reference), heatmapPath);
    fmt::print(
        "heatmap {}: per-pixel relMSE, log colour scale: 1e-4 black, 1e-3 blue, 1e-2 "
        "magenta, 1e-1 orange, 1 yellow, 10 and above white\n",
        heatmapPath);
  }
  return kExitOk;
}

}  // namespace

int runCli(int argc, char** argv) {
  const auto start = std::chrono::steady_clock::now();
  CLI::App app{"strata — a path tracer for studying variance reduction in Monte Carlo rendering"};
  app.set_version_flag("--version", std::string("strata ") + STRATA_VERSION);
  app.require_subcommand(1);

  RenderArgs args;
  CLI::App* render = app.add_subcommand("render", "render a scene file or a built-in scene");
  render
      ->add_option("scene", args.scene,
                   "scene file (.json) or built-in scene name (see 'strata scenes')")
      ->required();
  render->add_option("-o,--output", args.outputs,
                     "output image, by extension: .exr (linear float RGB + variance layer + "
                     "metadata), .png (sRGB, clamped), .pfm; repeat for several. Default: "
                     "out/NAME.exr and out/NAME.png");
  render->add_option("--spp", args.spp, "samples per pixel (overrides the scene's render.spp)")
      ->check(CLI::Range(1, kMaxSpp));
  render->add_option("--width", args.width, "film width in pixels (overrides film.width)")
      ->check(CLI::Range(1, kMaxFilmSide));
  render->add_option("--height", args.height, "film height in pixels (overrides film.height)")
      ->check(CLI::Range(1, kMaxFilmSide));
  addTechniqueOptions(render, args.technique);
  render
      ->add_option("--seed", args.seed,
                   "random seed, 0 to 2147483647 (overrides render.seed; default 0)")
      ->check(CLI::Range(int64_t(0), kMaxSeed));
  render
      ->add_option("--threads", args.threads,
                   "worker threads (default: all cores); the image "
                   "does not depend on it")
      ->check(CLI::Range(1, 1024));
  render->add_option("--stats", args.statsPath,
                     "write every setting of the render, timings and counts as JSON "
                     "(render_seconds, samples, rays, …)");
  render->add_flag("-q,--quiet", args.quiet, "no progress and no summary line");
  render
      ->add_option("--time-budget", args.timeBudget,
                   "render passes until SECONDS have passed (no pass starts after it), up to --spp "
                   "if given, else without an spp limit; stats report the spp reached")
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

  app.add_subcommand("scenes", "list the built-in scenes");
  McArgs mcArgs;
  addMcCommand(app, mcArgs);
  VerifyArgs verifyArgs;
  addVerifyCommand(app, verifyArgs);
  StudyArgs studyArgs;
  addStudyCommand(app, studyArgs);

  std::string compareTest, compareReference, heatmapPath;
  CLI::App* compare = app.add_subcommand(
      "compare",
      "compare an EXR with a reference EXR: MSE, relMSE = mean (t-r)^2/(r^2+0.01), per-channel "
      "mean bias and its z-score (when the test image carries a variance layer)");
  compare->add_option("test", compareTest, "the image under test (.exr)")->required();
  compare->add_option("reference", compareReference, "the reference image (.exr)")->required();
  compare->add_option("--heatmap", heatmapPath,
                      "write the per-pixel relMSE as a false-colour PNG (log scale 1e-4..10)");

  // CLI11 would answer a mistyped command with "A subcommand is required".
  std::string commands;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
    commands += (commands.empty() ? "" : ", ") + sub->get_name();
  if (argc < 2) {
    fmt::print(stderr, "strata: error: command line: no command given (commands: {}; see --help)\n",
               commands);
    return kExitBadInput;
  }
  const std::string first = argv[1];
  if (first.empty() || first[0] != '-') {
    bool known = false;
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
      known = known || sub->get_name() == first;
    if (!known) {
      fmt::print(stderr, "strata: error: command line: unknown command '{}' (commands: {})\n",
                 printable(first), commands);
      return kExitBadInput;
    }
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    fmt::print(stderr, "strata: error: command line: {}\n", e.what());
    return kExitBadInput;
  }

  try {
    if (app.got_subcommand("scenes")) {
      for (const std::string& name : builtinSceneNames()) fmt::print("{}\n", name);
      fmt::print("many-lights:N  (generated: N small lights, 1 <= N <= 65536)\n");
      fmt::print("many-lights-sun:N  (the same plus one large bright light)\n");
      return kExitOk;
    }
    if (app.got_subcommand("mc")) return mcCommand(mcArgs);
    if (app.got_subcommand("verify")) return verifyCommand(verifyArgs);
    if (app.got_subcommand("study")) {
      for (int i = 0; i < argc; ++i) studyArgs.commandLine += (i ? " " : "") + std::string(argv[i]);
      return studyCommand(studyArgs);
    }
    if (app.got_subcommand("compare"))
      return compareCommand(compareTest, compareReference, heatmapPath);
    return renderCommand(args, start);
  } catch (const InputError& e) {
    fmt::print(stderr, "strata: error: {}\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    fmt::print(stderr, "strata: internal error: {}\n", e.what());
    return kExitInternal;
  }
}

}  // namespace strata
