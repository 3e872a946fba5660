// Nothing lost: stop anywhere (even in the middle of a pass), checkpoint, resume — and the image
// is bit-identical to an uninterrupted render. Also the real process under SIGINT, and the time
// budget.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <thread>

#include "strata/cli/cli.h"
#include "strata/core/error.h"
#include "strata/driver/checkpoint.h"
#include "strata/driver/renderer.h"
#include "strata/image/image.h"
#include "strata/scene/loader.h"
#include "strata/settings/presets.h"
#include "tests/support/render.h"

extern char** environ;

namespace strata {
namespace {

bool identical(const Film& a, const Film& b) {
  return a.pixels().size() == b.pixels().size() &&
         std::memcmp(a.pixels().data(), b.pixels().data(),
                     a.pixels().size() * sizeof(PixelStats)) == 0;
}

// Stops a render of `finalSpp` in the middle of a pass (the top rows at `aheadSpp` samples, the
// rest at `spp`), resumes it through a checkpoint file, and checks it against an uninterrupted one.
void expectMidPassResumeBitIdentical(bool guiding, int spp, int aheadSpp, int finalSpp) {
  Scene scene = loadSceneByPathOrName("cornell-spheres");
  scene.settings.width = 20;
  scene.settings.height = 18;
  Settings settings = test::presetSettings(scene, "mis");
  settings.seed = 5;
  settings.guiding = guiding;
  auto renderTo = [&](Film& film, int target) {
    settings.spp = target;
    return render(RenderScene(scene, settings), film, RenderControl());
  };
  Film straight(20, 18);
  renderTo(straight, finalSpp);

  Film partial(20, 18), ahead(20, 18);
  renderTo(partial, spp);
  renderTo(ahead, aheadSpp);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 20; ++x) partial.at(x, y) = ahead.at(x, y);

  // Through a checkpoint file and back.
  const std::string dir = test::makeTempDir();
  const RenderIdentity identity = renderIdentity(scene, settings);
  saveCheckpoint(dir + "/ck", partial, identity);
  Film resumed(20, 18);
  loadCheckpoint(dir + "/ck", resumed, identity);
  EXPECT_TRUE(identical(resumed, partial));
  const RenderStats stats = renderTo(resumed, finalSpp);
  // Only the missing samples are added (a guided resume's replayed training samples are not).
  EXPECT_EQ(stats.samples, uint64_t(20 * 8 * (finalSpp - aheadSpp) + 20 * 10 * (finalSpp - spp)));
  EXPECT_TRUE(identical(resumed, straight));
  // The test can fail: an unresumed film differs.
  EXPECT_FALSE(identical(ahead, straight));
}

TEST(Resume, MidPassStopAndResumeIsBitIdentical) {
  expectMidPassResumeBitIdentical(false, 3, 7, 11);
}

// Path guiding (driver/guiding_training.h): stopped inside training iteration 2, resumed past the
// training's end. The checkpoint holds no tree: the resume replays the training samples the film
// holds, which rebuilds the trees exactly.
TEST(Resume, GuidedMidTrainingStopAndResumeIsBitIdentical) {
  expectMidPassResumeBitIdentical(true, 3, 7, 40);
}

// A refusal names the first setting that differs with both values, or else the scene.
TEST(Resume, ADifferentRenderIsRefusedNamingWhatDiffers) {
  Scene scene = loadSceneByPathOrName("furnace");
  Settings settings = test::presetSettings(scene, "nee");
  const std::string dir = test::makeTempDir();
  Film film(32, 32);
  settings.width = settings.height = 32;
  saveCheckpoint(dir + "/ck", film, renderIdentity(scene, settings));
  EXPECT_NO_THROW(loadCheckpoint(dir + "/ck", film, renderIdentity(scene, settings)));
  auto refusal = [&] {
    try {
      loadCheckpoint(dir + "/ck", film, renderIdentity(scene, settings));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  settings.seed = 1;
  EXPECT_NE(refusal().find("seed differs: the checkpoint's is 0, this render's is 1"),
            std::string::npos)
      << refusal();
  settings.seed = 0;
  settings.mis = MisMode::Power;
  EXPECT_NE(refusal().find("mis differs: the checkpoint's is none, this render's is power"),
            std::string::npos)
      << refusal();
  settings.mis = MisMode::None;
  scene.contentHash ^= 1;  // another scene file
  EXPECT_NE(refusal().find("the scene differs"), std::string::npos) << refusal();
  test::writeFile(dir + "/garbage", "not a checkpoint at all");
  EXPECT_THROW(loadCheckpoint(dir + "/garbage", film, {}), InputError);
  // A checkpoint of format 1 (a hash of the settings only) is refused as such.
  test::writeFile(dir + "/old", std::string("STRATAC1") + std::string(24 + 32 * 32 * 80, '\0'));
  try {
    loadCheckpoint(dir + "/old", film, renderIdentity(scene, settings));
    ADD_FAILURE() << "format 1 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("older strata (format 1"), std::string::npos) << e.what();
  }
  // Truncated in its settings or its pixels.
  std::ifstream saved(dir + "/ck", std::ios::binary);
  const std::string whole((std::istreambuf_iterator<char>(saved)),
                          std::istreambuf_iterator<char>());
  for (size_t keep : {size_t(20), size_t(45), whole.size() - 1}) {
    test::writeFile(dir + "/cut", whole.substr(0, keep));
    EXPECT_THROW(loadCheckpoint(dir + "/cut", film, renderIdentity(scene, settings)), InputError)
        << keep;
  }
}

// The identity covers every setting describeSettings() writes out, except the target spp. The
// list of changes below must name every setting: a setting added later fails this test until it
// is listed (and then it is covered by the identity without further work).
TEST(Resume, IdentityCoversEverySettingButSpp) {
  const Scene scene = loadSceneByPathOrName("furnace");
  const Settings base = test::presetSettings(scene, "nee");
  const std::vector<std::pair<std::string, std::function<void(Settings&)>>> changes = {
      {"width", [](Settings& s) { s.width += 1; }},
      {"height", [](Settings& s) { s.height += 1; }},
      {"seed", [](Settings& s) { s.seed += 1; }},
      {"sampler", [](Settings& s) { s.sampler += "x"; }},
      {"integrator", [](Settings& s) { s.integrator = "mis"; }},
      {"max_depth", [](Settings& s) { s.maxDepth += 1; }},
      {"directions", [](Settings& s) { s.directions = DirectionSampling::Uniform; }},
      {"nee", [](Settings& s) { s.nee = !s.nee; }},
      {"mis", [](Settings& s) { s.mis = MisMode::Power; }},
      {"light_select", [](Settings& s) { s.lightSelect = "uniform"; }},
      {"light_visibility", [](Settings& s) { s.lightVisibility = !s.lightVisibility; }},
      {"ris_source", [](Settings& s) { s.risSource = "uniform"; }},
      {"ris_candidates", [](Settings& s) { s.risCandidates += 1; }},
      {"ris_weight", [](Settings& s) { s.risWeight = RisWeight::Slide; }},
      {"triangle_sampling", [](Settings& s) { s.triangleSampling = TriangleSampling::Spherical; }},
      {"env_sampling", [](Settings& s) { s.envSampling = EnvironmentSampling::Uniform; }},
      {"rr", [](Settings& s) { s.russianRoulette = !s.russianRoulette; }},
      {"guiding", [](Settings& s) { s.guiding = !s.guiding; }},
      {"guide_selection", [](Settings& s) { s.guideSelection = GuideSelection::Half; }},
  };
  std::vector<std::string> listed, described;
  for (const auto& [name, change] : changes) {
    listed.push_back(name);
    Settings changed = base;
    change(changed);
    EXPECT_NE(renderIdentity(scene, changed), renderIdentity(scene, base)) << name;
  }
  for (const SettingValue& v : describeSettings(base))
    if (v.name != "spp") described.emplace_back(v.name);
  EXPECT_EQ(listed, described);
  Settings moreSpp = base;
  moreSpp.spp *= 2;
  EXPECT_EQ(renderIdentity(scene, moreSpp), renderIdentity(scene, base));
  // …unless the sampler lays its strata out for the spp: then a resume with another is refused.
  Settings stratified = base, moreStrata = base;
  stratified.sampler = moreStrata.sampler = "stratified";
  stratified.spp = 16;
  moreStrata.spp = 64;
  EXPECT_NE(renderIdentity(scene, moreStrata), renderIdentity(scene, stratified));
}

// Through the command line: checkpoint a short render, resume it to more spp.
TEST(Resume, CommandLineCheckpointAndResume) {
  const std::string dir = test::makeTempDir();
  auto run = [](std::vector<std::string> args) { return test::runStrata(std::move(args)).code; };
  const std::vector<std::string> common = {
      "render", "cornell-box", "--width", "24", "--height", "16", "--integrator", "nee", "--quiet"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = common;
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  ASSERT_EQ(run(with({"--spp", "9", "-o", dir + "/straight.exr"})), kExitOk);
  ASSERT_EQ(run(with({"--spp", "4", "--checkpoint", dir + "/ck", "-o", dir + "/first.exr"})),
            kExitOk);
  ASSERT_EQ(run(with({"--spp", "9", "--resume", dir + "/ck", "-o", dir + "/resumed.exr"})),
            kExitOk);
  const Image a = readExr(dir + "/straight.exr"), b = readExr(dir + "/resumed.exr");
  EXPECT_EQ(a.rgb, b.rgb);
  EXPECT_EQ(a.variance, b.variance);
  EXPECT_EQ(std::get<int>(b.metadata.at("spp")), 9);
  // A different seed is refused with exit code 2, naming the seed and both values.
  const test::CliResult refused = test::runStrata(
      with({"--spp", "9", "--seed", "4", "--resume", dir + "/ck", "-o", dir + "/x.exr"}));
  EXPECT_EQ(refused.code, kExitBadInput);
  EXPECT_NE(refused.err.find("seed differs: the checkpoint's is 0, this render's is 4"),
            std::string::npos)
      << refused.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/x.exr"));
}

// The real process: SIGINT during a long render writes a valid EXR of the passes so far and
// exits with 130.
TEST(Signals, InterruptWritesAValidImageAndExits130) {
  const std::string dir = test::makeTempDir();
  pid_t pid;
  ASSERT_EQ(
      test::spawnStrata({"render", "cornell-box", "--width", "64", "--height", "64", "--spp",
                         "1000000", "--quiet", "-o", dir + "/i.exr", "--stats", dir + "/i.json"},
                        &pid),
      0);
  // Wait until it has rendered something (the first passes are short), then interrupt.
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  kill(pid, SIGINT);
  EXPECT_EQ(test::waitExitCode(pid), kExitInterrupted);
  const Image image = readExr(dir + "/i.exr");
  const int spp = std::get<int>(image.metadata.at("spp"));
  EXPECT_GT(spp, 0);
  EXPECT_LT(spp, 1000000);
  EXPECT_EQ(std::get<std::string>(image.metadata.at("interrupted")), "true");
  const auto stats = nlohmann::json::parse(std::ifstream(dir + "/i.json"));
  EXPECT_EQ(stats["spp"].get<int>(), spp);
  EXPECT_TRUE(stats["interrupted"].get<bool>());
}

// A second SIGINT exits at once; whatever is on disk then is never a half-written image.
TEST(Signals, SecondInterruptExitsAtOnceWithoutACorruptFile) {
  const std::string dir = test::makeTempDir();
  pid_t pid;
  ASSERT_EQ(test::spawnStrata({"render", "cornell-box", "--width", "64", "--height", "64", "--spp",
                               "1000000", "--quiet", "-o", dir + "/j.exr"},
                              &pid),
            0);
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  kill(pid, SIGINT);
  kill(pid, SIGINT);
  EXPECT_EQ(test::waitExitCode(pid), kExitInterrupted);
  if (std::filesystem::exists(dir + "/j.exr")) {
    EXPECT_NO_THROW(readExr(dir + "/j.exr"));
  }
}

// No pass starts after the budget is spent (a logical property, not a timing threshold).
TEST(TimeBudget, NoPassStartsAfterTheBudget) {
  const std::string dir = test::makeTempDir();
  pid_t pid;
  ASSERT_EQ(test::spawnStrata(
                {"render", "cornell-box", "--width", "32", "--height", "32", "--time-budget", "1",
                 "--quiet", "-o", dir + "/t.exr", "--stats", dir + "/t.json"},
                &pid),
            0);
  EXPECT_EQ(test::waitExitCode(pid), kExitOk);
  const auto stats = nlohmann::json::parse(std::ifstream(dir + "/t.json"));
  EXPECT_TRUE(stats["time_budget_exhausted"].get<bool>());
  EXPECT_LT(stats["last_pass_start_seconds"].get<double>(), 1.0);
  EXPECT_GE(stats["total_seconds"].get<double>(), 1.0);  // the budget is the run's
  EXPECT_GT(stats["spp"].get<int>(), 0);
}

}  // namespace
}  // namespace strata
