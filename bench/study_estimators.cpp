// The estimator study of the README: equal-spp and equal-time renders of the Cornell box and
// veach-mis with each preset, their relMSE against a high-spp `mis` render, per region (the four
// plates of veach-mis) and over the whole image. Writes the images to docs/images/ and prints the
// tables as Markdown. Not a test: run by hand (`make study`), it takes several minutes.
//
//   strata_study OUT_DIR [--quick]
#include <fmt/core.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "strata/image/compare.h"
#include "strata/image/image.h"
#include "strata/settings/presets.h"
#include "strata/render/render_scene.h"
#include "strata/driver/renderer.h"
#include "strata/scene/loader.h"

using namespace strata;

namespace {

struct Result {
  Image image;
  RenderStats stats;
};

Result renderWith(const Scene& scene, const char* preset, int spp, int64_t seed,
                  double timeBudget = 0) {
  Settings settings = withPreset(scene.settings, preset);
  settings.sampler = "independent";  // the estimators alone; study_samplers.cpp measures samplers
  settings.spp = spp;
  settings.seed = seed;
  const RenderScene renderScene(scene, settings);
  Film film(settings.width, settings.height);
  RenderControl control;
  control.timeBudgetSeconds = timeBudget;
  control.maxSamplesPerPass = timeBudget > 0 ? 1 : 64;  // fine-grained passes meet budgets closely
  Result r;
  r.stats = render(renderScene, film, control);
  r.image.width = film.width();
  r.image.height = film.height();
  r.image.rgb = film.meanRgb();
  r.image.variance = film.varianceOfMeanRgb();
  return r;
}

// Per-pixel label: the material name the primary ray through the pixel centre hits.
std::vector<std::string> primaryMaterials(const Scene& scene) {
  const RenderScene renderScene(scene, scene.settings);
  std::vector<std::string> labels;
  for (int y = 0; y < scene.settings.height; ++y)
    for (int x = 0; x < scene.settings.width; ++x) {
      const Ray ray = renderScene.camera().generateRay({x, y}, {{0.5f, 0.5f}, {}, 0});
      SurfaceInteraction hit;
      labels.push_back(renderScene.intersect(ray, hit) ? hit.material->name : "");
    }
  return labels;
}

double regionRelMse(const Image& t, const Image& r, const std::vector<std::string>& labels,
                    const std::string& region) {
  double sum = 0;
  size_t n = 0;
  for (size_t p = 0; p < labels.size(); ++p) {
    if (!region.empty() && labels[p] != region) continue;
    for (int c = 0; c < 3; ++c) {
      const double d = double(t.rgb[3 * p + c]) - r.rgb[3 * p + c];
      sum += d * d / (double(r.rgb[3 * p + c]) * r.rgb[3 * p + c] + kRelMseEpsilon);
    }
    ++n;
  }
  return n ? sum / (3.0 * n) : 0.0;
}

void study(const std::string& sceneName, int width, int height, int spp, int referenceSpp,
           double seconds, const std::vector<std::string>& regions, const std::string& outDir) {
  Scene scene = loadSceneByPathOrName(sceneName);
  scene.settings.width = width;
  scene.settings.height = height;
  fmt::print(stderr, "{}: reference mis at {} spp…\n", sceneName, referenceSpp);
  const Result reference = renderWith(scene, "mis", referenceSpp, 999);
  writeImage(reference.image,
             fmt::format("{}/{}-reference-mis-{}spp.png", outDir, sceneName, referenceSpp));
  writeExr(reference.image,
           fmt::format("{}/{}-reference-mis-{}spp.exr", outDir, sceneName, referenceSpp));
  const std::vector<std::string> labels = primaryMaterials(scene);

  fmt::print("\n### {} ({}×{}), relMSE against `mis` at {} spp\n\n", sceneName, width, height,
             referenceSpp);
  std::string header = fmt::format(
      "| preset | equal spp ({}) relMSE | M samples/s | equal time ({} s) relMSE | spp reached |",
      spp, seconds);
  std::string separator = "|---|---|---|---|---|";
  for (const std::string& r : regions) {
    header += " " + r + " (equal spp) |";
    separator += "---|";
  }
  fmt::print("{}\n{}\n", header, separator);
  for (const char* preset : {"reference", "bsdf", "nee", "mis"}) {
    const Result eqSpp = renderWith(scene, preset, spp, 1);
    const Result eqTime = renderWith(scene, preset, kMaxSpp, 2, seconds);
    writeImage(eqSpp.image, fmt::format("{}/{}-{}-{}spp.png", outDir, sceneName, preset, spp));
    writeImage(relMseHeatmap(eqSpp.image, reference.image),
               fmt::format("{}/{}-{}-{}spp-error.png", outDir, sceneName, preset, spp));
    std::string row =
        fmt::format("| `{}` | {:.4g} | {:.2f} | {:.4g} | {} |", preset,
                    regionRelMse(eqSpp.image, reference.image, labels, ""),
                    eqSpp.stats.samples / eqSpp.stats.seconds * 1e-6,
                    regionRelMse(eqTime.image, reference.image, labels, ""), eqTime.stats.spp);
    for (const std::string& r : regions)
      row += fmt::format(" {:.4g} |", regionRelMse(eqSpp.image, reference.image, labels, r));
    fmt::print("{}\n", row);
    std::fflush(stdout);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    fmt::print(stderr, "usage: strata_study OUT_DIR [--quick]\n");
    return 2;
  }
  const std::string out = argv[1];
  const bool quick = argc > 2 && std::string(argv[2]) == "--quick";
  std::filesystem::create_directories(out);
  const int k = quick ? 4 : 1;
  study("cornell-box", 256 / k, 256 / k, 16, 4096 / k, 10.0 / k, {}, out);
  study("veach-mis", 384 / k, 256 / k, 16, 2048 / k, 10.0 / k,
        {"plate1", "plate2", "plate3", "plate4"}, out);
  return 0;
}
