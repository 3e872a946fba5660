// The many-lights study of the README: on many-lights:1024 and many-lights:16384, every light
// selector — uniform, power (the light array), the light BVH, RIS over power candidates (M = 1,
// 4, 8, 16, 32, Talbot's weight; M = 8 with slide-normalized) and RIS over BVH candidates — at
// equal samples (16 spp, mean relMSE over 3 seeds) and at equal time (5 s), against a 4096-spp
// reference; plus the BVH's build time, memory and pick cost for N = 1k … 64k lights. Prints
// Markdown. Not a test: run by hand (`make study-lights`), about 15 minutes on 2 cores.
//
//   strata_study_lights [--quick]
//
// Every render: the `mis` preset, `independent` samples (the selectors alone), spherical
// triangle sampling (the lights are small quads, often close to the surfaces they light: area
// sampling's 1/d² would turn every selector's relMSE into a firefly lottery).
#include <fmt/core.h>

#include <chrono>
#include <string>
#include <vector>

#include "debiased_rel_mse.h"
#include "strata/image/compare.h"
#include "strata/integrators/presets.h"
#include "strata/lights/light_bvh.h"
#include "strata/render/render_scene.h"
#include "strata/render/renderer.h"
#include "strata/scene/loader.h"

using namespace strata;

namespace {

struct Selector {
  std::string name, lightSelect, risSource;
  int candidates;
  RisWeight weight;
};

Settings settingsFor(const Scene& scene, const Selector& s, int spp, int64_t seed) {
  Settings settings = withPreset(scene.settings, "mis");
  settings.sampler = "independent";
  settings.triangleSampling = TriangleSampling::Spherical;
  settings.lightSelect = s.lightSelect;
  settings.risSource = s.risSource;
  settings.risCandidates = s.candidates;
  settings.risWeight = s.weight;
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

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::string(argv[1]) == "--quick";
  const int k = quick ? 4 : 1;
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
    const double bytes = double(bvh.nodeCount() * (sizeof(LightBounds) + 8) +
                                rs.lights().size() * (8 + sizeof(LightBounds) + 8 + 1)) /
                         double(rs.lights().size());
    const LightSampleContext ctx{{0.3f, 1.2f, 0.4f}, {0, 1, 0}, 0};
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
