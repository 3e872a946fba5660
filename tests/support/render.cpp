#include "tests/support/render.h"

#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "strata/cli/cli.h"
#include "strata/settings/presets.h"

namespace strata::test {

Settings presetSettings(const Scene& scene, const std::string& preset) {
  Settings settings = withPreset(scene.settings, preset);
  settings.sampler = "independent";
  return settings;
}

Rendered renderScene(const Scene& scene, Settings settings, int spp, int threads, int64_t seed,
                     const RenderScene::LightSamplerFactory& lightSampler) {
  settings.spp = spp;
  settings.seed = seed;
  const RenderScene renderScene(scene, settings, lightSampler);
  Rendered r{Film(settings.width, settings.height), {}};
  RenderControl control;
  control.threads = threads;
  r.stats = render(renderScene, r.film, control);
  return r;
}

BlockZTest misBlockZTest(const Scene& scene, const Film& reference, int spp, int block,
                         int64_t seed) {
  return blockZTest(renderScene(scene, presetSettings(scene, "mis"), spp, 0, seed).film, reference,
                    block);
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

int spawnStrata(const std::vector<std::string>& args, pid_t* pid) {
  std::vector<std::string> all = {STRATA_BINARY};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  return posix_spawn(pid, STRATA_BINARY, nullptr, nullptr, argv.data(), environ);
}

int waitExitCode(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace strata::test
