#include "tests/support/render.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "strata/cli/cli.h"
#include "strata/geometry/accel.h"
#include "strata/scene/camera.h"

namespace strata::test {

Rendered renderScene(const Scene& scene, const IntegratorSettings& settings, int spp, int threads,
                     uint64_t seed) {
  const Accel accel(scene);
  const Camera camera(scene.camera, scene.settings.width, scene.settings.height);
  const PathIntegrator integrator(scene, accel, settings);
  Rendered r{Film(scene.settings.width, scene.settings.height), {}};
  RenderOptions options;
  options.spp = spp;
  options.seed = seed;
  options.threads = threads;
  r.stats = render(camera, integrator, r.film, options);
  return r;
}

Estimate imageMean(const Film& film, int c) {
  double sum = 0, var = 0;
  const double n = double(film.width()) * film.height();
  for (int y = 0; y < film.height(); ++y)
    for (int x = 0; x < film.width(); ++x) {
      sum += film.at(x, y).mean[c];
      var += film.at(x, y).varianceOfMean(c);
    }
  return {sum / n, var / (n * n)};
}

CliResult runStrata(std::vector<std::string> args) {
  args.insert(args.begin(), "strata");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  testing::internal::CaptureStderr();
  testing::internal::CaptureStdout();
  const int code = runCli(static_cast<int>(argv.size()), argv.data());
  std::string out = testing::internal::GetCapturedStdout();
  return {code, testing::internal::GetCapturedStderr(), std::move(out)};
}

std::string makeTempDir() {
  std::string pattern = (std::filesystem::temp_directory_path() / "strata-test-XXXXXX").string();
  if (!mkdtemp(pattern.data())) throw std::runtime_error("mkdtemp failed");
  return pattern;
}

void writeFile(const std::string& path, const std::string& content) {
  std::ofstream(path, std::ios::binary) << content;
}

}  // namespace strata::test
