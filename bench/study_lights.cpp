// The many-lights study of the README: on many-lights:1024 and many-lights:16384, every light
// selector — uniform, power (the light array), the light BVH, RIS over power candidates (M = 1,
// 4, 8, 16, 32, Talbot's weight; M = 8 with slide-normalized) and RIS over BVH candidates — at
// equal samples (16 spp, mean relMSE over 3 seeds) and at equal time (5 s), against a 4096-spp
// reference; plus the BVH's build time, memory and pick cost for N = 1k … 64k lights; and issue
// 9's motivating case, veach-mis, per plate: direct light (max depth 1), `mis`, 32 spp,
// relMSE over each plate's pixels (mean of 4 seeds) and at equal time (2 s) over the image,
// against a 2048-spp render, for every selector under
// `independent` and `sobol` samples (veach.csv beside, plotted by scripts/plot-lights.py). Prints
// Markdown. Not a test: run by hand (`make study-lights`), about 20 minutes on 2 cores.
//
// `--only time` is issue 24's equal-time table: uniform, power (the lecture's light array: no
// light_visibility), power and bvh each with and without light_visibility, and RIS over BVH
// candidates on six scenes, each scene's own settings under `mis` with `independent` samples at ≤
// 128 pixels wide, efficiency = 1 / (relMSE × seconds) with the seconds each render measured (what
// the EXR's `strata:seconds` holds, not the budget), median of 3 seeds at 2 s each (`--seeds N`
// for more; `--scene NAME` for one of the six); references (2048 spp, bvh) are cached as EXRs in
// CSV_DIR so that two builds compare against the same ones.
//
//   strata_study_lights [--quick] [--only many|bvh|veach|time] [--seeds N] [--scene NAME] [CSV_DIR]
//
// Every render: the `mis` preset, `independent` samples (the selectors alone), spherical
// triangle sampling (the lights are small quads, often close to the surfaces they light: area
// sampling's 1/d² would turn every selector's relMSE into a firefly lottery).
#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "debiased_rel_mse.h"
#include "strata/driver/renderer.h"
#include "strata/geometry/accel.h"
#include "strata/geometry/interaction.h"
#include "strata/image/compare.h"
#include "strata/image/image.h"
#include "strata/lights/light_bvh.h"
#include "strata/render/render_scene.h"
#include "strata/scene/camera.h"
#include "strata/scene/loader.h"
#include "strata/settings/presets.h"

using namespace strata;

namespace {

struct Selector {
  std::string name, lightSelect, risSource;
  int candidates;
  RisWeight weight;
  bool visibility = true;  // light_visibility (render/light_visibility.h)
};

Settings settingsFor(const Scene& scene, const Selector& s, int spp, int64_t seed) {
  Settings settings = withPreset(scene.settings, "mis");
  settings.sampler = "independent";
  settings.triangleSampling = TriangleSampling::Spherical;
  settings.lightSelect = s.lightSelect;
  settings.risSource = s.risSource;
  settings.risCandidates = s.candidates;
  settings.risWeight = s.weight;
  settings.lightVisibility = s.visibility;
  settings.spp = spp;
  settings.seed = seed;
  return settings;
}

struct Rendered {
  Film film;
  RenderStats stats;
};

Rendered renderWith(const Scene& scene, const Settings& settings, double budget = 0) {
  const RenderScene rs(scene, settings);
  Rendered r{Film(settings.width, settings.height), {}};
  RenderControl control;
  control.timeBudgetSeconds = budget;
  control.maxSamplesPerPass = budget > 0 ? 1 : 1024;
  r.stats = render(rs, r.film, control);
  return r;
}

double seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// Per pixel: 1 where the ray through its centre first hits a surface of `material`.
std::vector<uint8_t> materialMask(const Scene& scene, const std::string& material) {
  const Accel accel(scene);
  const Camera camera(scene.camera, scene.settings.width, scene.settings.height);
  std::vector<uint8_t> mask;
  for (int y = 0; y < scene.settings.height; ++y)
    for (int x = 0; x < scene.settings.width; ++x) {
      const Ray ray = camera.generateRay({x, y}, {{0.5f, 0.5f}, {0.5f, 0.5f}, 0});
      Hit hit;
      mask.push_back(accel.intersect(ray, hit) &&
                     makeSurfaceInteraction(scene, ray, hit).material->name == material);
    }
  return mask;
}

void studyVeach(int k, const std::string& csvDir) {
  Scene scene = loadSceneByPathOrName("veach-mis");
  scene.settings.width = 192 / k;
  scene.settings.height = 128 / k;
  const std::vector<Selector> selectors = {
      {"uniform", "uniform", "power", 8, RisWeight::Talbot},
      {"power", "power", "power", 8, RisWeight::Talbot},
      {"bvh", "bvh", "power", 8, RisWeight::Talbot},
      {"ris M=8 (uniform)", "ris", "uniform", 8, RisWeight::Talbot},
      {"ris M=8 (power)", "ris", "power", 8, RisWeight::Talbot},
      {"ris M=8 (bvh)", "ris", "bvh", 8, RisWeight::Talbot},
  };
  auto settingsAt = [&](const Selector& s, const std::string& sampler, int spp, int64_t seed) {
    Settings settings = settingsFor(scene, s, spp, seed);
    settings.sampler = sampler;
    settings.maxDepth = 1;
    return settings;
  };
  std::vector<std::vector<uint8_t>> plates;
  for (int i = 1; i <= 4; ++i) plates.push_back(materialMask(scene, fmt::format("plate{}", i)));
  fmt::print(stderr, "veach-mis: reference…\n");
  const Rendered reference =
      renderWith(scene, settingsAt(selectors[2], "independent", 2048 / k, 9));
  constexpr int kSeeds = 4;
  std::ofstream csv(csvDir + "/veach.csv");
  csv << "sampler,selector,plate,relmse\n";
  for (const std::string sampler : {"independent", "sobol"}) {
    fmt::print(
        "\n#### veach-mis ({}×{}), direct light, `mis`, {} samples, 32 spp, relMSE per plate "
        "(mean of 4 seeds) against 2048 spp; the whole image also at equal time (2 s)\n\n| "
        "selector | plate 1 (sharpest) | plate 2 | plate 3 | plate 4 (roughest) | whole image | "
        "whole image, equal time | spp reached |\n|---|---|---|---|---|---|---|---|\n",
        scene.settings.width, scene.settings.height, sampler);
    for (const Selector& s : selectors) {
      std::vector<double> e(plates.size() + 1, 0.0);
      for (int seed = 1; seed <= kSeeds; ++seed) {
        const Rendered r = renderWith(scene, settingsAt(s, sampler, 32, seed));
        for (size_t i = 0; i < plates.size(); ++i)
          e[i] += debiasedRelMse(r.film, reference.film, &plates[i]) / kSeeds;
        e.back() += debiasedRelMse(r.film, reference.film) / kSeeds;
      }
      const Rendered t = renderWith(scene, settingsAt(s, sampler, kMaxSpp, 7), 2.0 / k);
      fmt::print("| {} | {:.4f} | {:.4f} | {:.4f} | {:.4f} | {:.4f} | {:.4f} | {} |\n", s.name,
                 e[0], e[1], e[2], e[3], e[4], debiasedRelMse(t.film, reference.film), t.stats.spp);
      for (size_t i = 0; i < plates.size(); ++i)
        csv << sampler << ',' << s.name << ',' << i + 1 << ',' << e[i] << '\n';
      std::fflush(stdout);
    }
  }
}

// Equal time, every built-in kind of scene: efficiency from measured seconds.
void studyEqualTime(int k, const std::string& dir, int seeds, const std::string& only) {
  const std::vector<Selector> selectors = {
      {"uniform", "uniform", "power", 8, RisWeight::Talbot},
      {"power", "power", "power", 8, RisWeight::Talbot, false},
      {"power (visibility)", "power", "power", 8, RisWeight::Talbot},
      {"bvh (no visibility)", "bvh", "power", 8, RisWeight::Talbot, false},
      {"bvh", "bvh", "power", 8, RisWeight::Talbot},
      {"ris M=8 (bvh)", "ris", "bvh", 8, RisWeight::Talbot},
  };
  const char* scenes[] = {"cornell-box",          "veach-mis",
                          "many-lights:1024",     "many-lights:16384",
                          "many-lights-sun:1024", "textured-room"};
  const double budget = 2.0 / k;
  std::ofstream csv(dir + "/equal-time.csv");
  csv << "scene,selector,seed,spp,seconds,relmse,efficiency\n";
  fmt::print(
      "\n#### Equal time ({} s, median of {} seeds): efficiency = 1 / (relMSE × measured "
      "seconds), and its ratio to `power` (the lecture's light array: no light_visibility)\n\n"
      "| scene | {} |\n|---|---|---|---|---|---|---|\n",
      budget, seeds,
      "uniform | power | power (visibility) | bvh (no visibility) | bvh | ris M=8 (bvh)");
  for (const char* name : scenes) {
    if (!only.empty() && only != name) continue;
    Scene scene = loadSceneByPathOrName(name);
    const int shrink = (scene.settings.width + 128 * k - 1) / (128 * k);
    scene.settings.width /= shrink;
    scene.settings.height /= shrink;
    auto settingsOf = [&](const Selector& s, int spp, int64_t seed) {
      Settings settings = settingsFor(scene, s, spp, seed);
      settings.triangleSampling = scene.settings.triangleSampling;  // the scene's own
      return settings;
    };
    std::string slug = name;
    std::replace(slug.begin(), slug.end(), ':', '-');
    const std::string refPath = fmt::format("{}/reference-{}-{}.exr", dir, slug, k);
    if (!std::filesystem::exists(refPath)) {
      fmt::print(stderr, "{}: reference…\n", name);
      writeExr(imageFromFilm(renderWith(scene, settingsOf(selectors[4], 2048 / k, 999)).film),
               refPath);
    }
    const Image reference = readExr(refPath);
    // Seeds outer, selectors inner: a change in the shared machine's speed during a sitting then
    // reaches every selector alike instead of the ones rendered after it.
    std::vector<std::vector<double>> efficiency(selectors.size());
    for (int seed = 1; seed <= seeds; ++seed) {
      for (size_t i = 0; i < selectors.size(); ++i) {
        const Selector& s = selectors[i];
        const Rendered t = renderWith(scene, settingsOf(s, kMaxSpp, seed), budget);
        const double e = debiasedError(imageFromFilm(t.film), reference).relMse;
        efficiency[i].push_back(e > 0 ? 1 / (e * t.stats.seconds) : 0);
        csv << name << ',' << s.name << ',' << seed << ',' << t.stats.spp << ',' << t.stats.seconds
            << ',' << e << ',' << efficiency[i].back() << '\n';
      }
    }
    std::vector<double> median;
    for (std::vector<double>& e : efficiency) {
      std::sort(e.begin(), e.end());
      const size_t half = e.size() / 2;
      median.push_back(e.size() % 2 ? e[half] : (e[half - 1] + e[half]) / 2);
    }
    std::string row = fmt::format("| {} ", name);
    for (double m : median) row += fmt::format("| {:.4g} ({:.2f}×) ", m, m / median[1]);
    fmt::print("{}|\n", row);
    std::fflush(stdout);
  }
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false;
  std::string only, scene, csvDir = ".";
  int seeds = 3;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--quick")
      quick = true;
    else if (arg == "--only" && i + 1 < argc)
      only = argv[++i];
    else if (arg == "--seeds" && i + 1 < argc)
      seeds = std::max(1, std::atoi(argv[++i]));
    else if (arg == "--scene" && i + 1 < argc)
      scene = argv[++i];
    else
      csvDir = arg;
  }
  const int k = quick ? 4 : 1;
  if (only == "time") {
    studyEqualTime(k, csvDir, seeds, scene);
    return 0;
  }
  if (only.empty() || only == "veach") studyVeach(k, csvDir);
  std::vector<Selector> selectors = {
      {"uniform", "uniform", "power", 8, RisWeight::Talbot},
      {"power", "power", "power", 8, RisWeight::Talbot},
      {"bvh", "bvh", "power", 8, RisWeight::Talbot},
  };
  for (int m : {1, 4, 8, 16, 32})
    selectors.push_back({fmt::format("ris M={} (power)", m), "ris", "power", m, RisWeight::Talbot});
  selectors.push_back(
      {"ris M=8 (power), slide-normalized", "ris", "power", 8, RisWeight::SlideNormalized});
  selectors.push_back({"ris M=4 (bvh)", "ris", "bvh", 4, RisWeight::Talbot});
  selectors.push_back({"ris M=8 (bvh)", "ris", "bvh", 8, RisWeight::Talbot});

  for (const int lights : {1024, 16384}) {
    if (!only.empty() && only != "many") break;
    Scene scene = loadSceneByPathOrName(fmt::format("many-lights:{}", lights));
    scene.settings.width = 128 / k;
    scene.settings.height = 96 / k;
    fmt::print(stderr, "many-lights:{}: reference…\n", lights);
    const Rendered reference = renderWith(scene, settingsFor(scene, selectors[2], 4096 / k, 999));
    fmt::print("\n#### many-lights:{} ({}×{}), `mis`, relMSE against 4096 spp (bvh)\n\n", lights,
               scene.settings.width, scene.settings.height);
    fmt::print(
        "| selector | equal spp (16, 3 seeds) relMSE | µs per sample | equal time ({} s) "
        "relMSE | spp reached |\n|---|---|---|---|---|\n",
        5.0 / k);
    for (const Selector& s : selectors) {
      double e = 0, time = 0;
      uint64_t samples = 0;
      for (int seed = 1; seed <= 3; ++seed) {
        const Rendered r = renderWith(scene, settingsFor(scene, s, 16, seed));
        e += debiasedRelMse(r.film, reference.film) / 3;
        time += r.stats.seconds;
        samples += r.stats.samples;
      }
      const Rendered t = renderWith(scene, settingsFor(scene, s, kMaxSpp, 7), 5.0 / k);
      fmt::print("| {} | {:.4g} | {:.2f} | {:.4g} | {} |\n", s.name, e, time / samples * 1e6 * 2,
                 debiasedRelMse(t.film, reference.film), t.stats.spp);
      std::fflush(stdout);
    }
  }

  if (!only.empty() && only != "bvh") return 0;
  fmt::print(
      "\n#### The light BVH: build, memory, pick cost\n\n| lights | build ms | nodes | "
      "depth | bytes per light | ns per pick |\n|---|---|---|---|---|---|\n");
  for (const int n : {1024, 4096, 16384, 65536}) {
    Scene scene = loadSceneByPathOrName(fmt::format("many-lights:{}", n / 2));  // 2 triangles each
    Settings settings = settingsFor(scene, selectors[1], 1, 0);
    const RenderScene rs(scene, settings);
    const auto start = std::chrono::steady_clock::now();
    const LightBvh bvh(rs.lights());
    const double buildMs = seconds(start) * 1e3;
    const double bytes = double(bvh.memoryBytes()) / double(rs.lights().size());
    const LightSampleContext ctx{{0.3f, 1.2f, 0.4f}, {0, 1, 0}, 0, {}};
    constexpr int kPicks = 200'000;
    const auto pickStart = std::chrono::steady_clock::now();
    uint64_t sink = 0;
    for (int i = 0; i < kPicks; ++i)
      if (const auto s = bvh.sample(ctx, counterBits(42, uint64_t(i)))) sink += s->light->index();
    const double nsPerPick = seconds(pickStart) / kPicks * 1e9;
    fmt::print("| {} | {:.1f} | {} | {} | {:.0f} | {:.0f} |\n", rs.lights().size(), buildMs,
               bvh.nodeCount(), bvh.depth(), bytes, nsPerPick + double(sink % 2) * 1e-9);
  }
  return 0;
}
