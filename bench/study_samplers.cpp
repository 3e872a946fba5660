// The sampler study of the README: relMSE against spp (1 … 1024) for every sampler on the Cornell
// box (`mis`, full depth and max-depth 1), veach-mis, `dof` and `motion`; fitted log-log slopes;
// the 64-spp ratios at equal samples and at equal time. Writes a CSV (for
// scripts/plot-samplers.py) and prints Markdown tables. Not a test: run by hand
// (`make study-samplers`), it takes about ten minutes on 2 cores.
//
//   strata_study_samplers OUT_DIR [--quick]
//
// relMSE = mean over pixels and channels of (t − r)² / (r² + 0.01) against an `independent` `mis`
// reference. The reference's own noise adds E[(r − μ)²] to every value, which would flatten the
// curves at high spp; it is known from the reference's variance layer and subtracted (t and r are
// independent, so E[(t − r)²] = E[(t − μ)²] + E[(r − μ)²]). Low spp points average several seeds
// (256 / spp of them, at most 8; 4 at 64 spp) — the mean, as MSE is a mean.
#include <fmt/core.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "debiased_rel_mse.h"
#include "strata/image/compare.h"
#include "strata/image/image.h"
#include "strata/settings/presets.h"
#include "strata/render/render_scene.h"
#include "strata/driver/renderer.h"
#include "strata/scene/loader.h"

using namespace strata;

namespace {

struct Case {
  std::string name, scene;
  int width, height, maxDepth, referenceSpp;
};

struct Rendered {
  Film film;
  double seconds;
};

Rendered renderWith(const Scene& scene, const std::string& sampler, int spp, int64_t seed) {
  Settings settings = withPreset(scene.settings, "mis");
  settings.sampler = sampler;
  settings.spp = spp;
  settings.seed = seed;
  const RenderScene rs(scene, settings);
  Rendered r{Film(settings.width, settings.height), 0};
  RenderControl control;
  control.maxSamplesPerPass = 1024;  // one pass: the time is the samples', not the passes'
  r.seconds = render(rs, r.film, control).seconds;
  return r;
}

// Least-squares slope of log relMSE against log spp.
double slope(const std::vector<std::pair<int, double>>& points) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (const auto& [spp, e] : points) {
    if (!(e > 0)) continue;
    const double x = std::log(double(spp)), y = std::log(e);
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
    ++n;
  }
  return n > 1 ? (n * sxy - sx * sy) / (n * sxx - sx * sx) : NAN;
}

bool isSquare(int n) {
  const int r = int(std::lround(std::sqrt(double(n))));
  return r * r == n;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    fmt::print(stderr, "usage: strata_study_samplers OUT_DIR [--quick]\n");
    return 2;
  }
  const std::string out = argv[1];
  const bool quick = argc > 2 && std::string(argv[2]) == "--quick";
  std::filesystem::create_directories(out);
  const int k = quick ? 4 : 1;
  const std::vector<Case> cases = {
      {"cornell-box", "cornell-box", 128 / k, 128 / k, 16, 8192 / k},
      {"cornell-box-depth1", "cornell-box", 128 / k, 128 / k, 1, 16384 / k},
      {"veach-mis", "veach-mis", 192 / k, 128 / k, 16, 8192 / k},
      {"dof", "dof", 160 / k, 120 / k, 16, 8192 / k},
      {"motion", "motion", 160 / k, 120 / k, 16, 8192 / k},
  };
  const std::vector<std::string> samplers = {"independent", "stratified", "sobol", "zsobol"};
  const int maxSpp = quick ? 256 : 1024;
  constexpr int kRatioSpp = 64;

  std::FILE* csv = std::fopen((out + "/samplers.csv").c_str(), "w");
  if (!csv) {
    fmt::print(stderr, "cannot write {}/samplers.csv\n", out);
    return 1;
  }
  fmt::print(csv, "case,sampler,spp,relmse,seconds,seeds\n");
  fmt::print(
      "| case | sampler | slope | relMSE at {} spp | × independent (equal spp) | seconds | "
      "× independent (equal time) |\n|---|---|---|---|---|---|---|\n",
      kRatioSpp);
  for (const Case& c : cases) {
    Scene scene = loadSceneByPathOrName(c.scene);
    scene.settings.width = c.width;
    scene.settings.height = c.height;
    scene.settings.maxDepth = c.maxDepth;
    fmt::print(stderr, "{}: reference at {} spp…\n", c.name, c.referenceSpp);
    const Rendered reference = renderWith(scene, "independent", c.referenceSpp, 999);
    std::map<std::string, std::pair<double, double>> at64;  // relMSE, seconds per render
    for (const std::string& sampler : samplers) {
      std::vector<std::pair<int, double>> points;
      for (int spp = 1; spp <= maxSpp; spp *= 2) {
        if (sampler == "stratified" && !isSquare(spp)) continue;
        const int seeds = std::min(8, std::max(1, 256 / spp));
        double e = 0, seconds = 0;
        for (int s = 0; s < seeds; ++s) {
          const Rendered r = renderWith(scene, sampler, spp, 1 + s);
          e += debiasedRelMse(r.film, reference.film) / seeds;
          seconds += r.seconds / seeds;
        }
        points.emplace_back(spp, e);
        fmt::print(csv, "{},{},{},{:.6g},{:.4g},{}\n", c.name, sampler, spp, e, seconds, seeds);
        std::fflush(csv);
        if (spp == kRatioSpp) at64[sampler] = {e, seconds};
        fmt::print(stderr, "  {} {} spp: relMSE {:.4g}, {:.3f} s\n", sampler, spp, e, seconds);
      }
      const auto [e, seconds] = at64[sampler];
      const auto [e0, seconds0] = at64["independent"];
      fmt::print("| {} | `{}` | {:.2f} | {:.4g} | {:.2f} | {:.3f} | {:.2f} |\n", c.name, sampler,
                 slope(points), e, e0 / e, seconds, (e0 * seconds0) / (e * seconds));
      std::fflush(stdout);
    }
  }
  std::fclose(csv);
  return 0;
}
