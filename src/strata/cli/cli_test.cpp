// The command line as users meet it: every bad input exits with code 2 and ONE line on stderr that
// names the file and the place, and leaves no output file behind.
#include "strata/cli/cli.h"

#include <gtest/gtest.h>
#include <stb/stb_image.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "strata/cli/progress.h"
#include "strata/core/error.h"
#include "strata/image/image.h"
#include "strata/scene/loader.h"
#include "strata/settings/presets.h"
#include "tests/support/render.h"

namespace strata {
namespace {

using test::CliResult;
CliResult run(std::vector<std::string> args) { return test::runStrata(std::move(args)); }

// A valid scene, so that each case's flags are what is wrong. Bad scene files are the corpus's
// (tests/corpus/): one folder per case.
const char* kScene = R"({"camera": {"type": "perspective", "position": [0,0,5], "look_at": [0,0,0],
  "up": [0,1,0], "fov_y": 40}, "film": {"width": 8, "height": 8},
  "render": {"spp": 1, "max_depth": 1},
  "materials": {"a": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}},
  "shapes": [{"type": "obj", "file": "tri.obj", "material": "a"}]})";

struct BadInput {
  const char* name;
  bool writeScene;  // false: s.json does not exist
  std::vector<std::string> extraArgs;
  std::string expected;  // substring of the one error line
};

void PrintTo(const BadInput& c, std::ostream* os) { *os << c.name; }

class CliBadInput : public testing::TestWithParam<BadInput> {};

TEST_P(CliBadInput, ExitsWithCode2AndOneLineNamingThePlace) {
  const BadInput& c = GetParam();
  const std::string dir = test::makeTempDir();
  if (c.writeScene) test::writeFile(dir + "/s.json", kScene);
  test::writeFile(dir + "/tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  std::vector<std::string> args = {"render", dir + "/s.json", "-o", dir + "/out.exr", "--quiet"};
  args.insert(args.end(), c.extraArgs.begin(), c.extraArgs.end());
  const CliResult r = run(args);
  EXPECT_EQ(r.code, kExitBadInput) << r.err;
  EXPECT_NE(r.err.find(c.expected), std::string::npos) << "stderr: " << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "stderr: " << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/out.exr"));
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(entry.path().filename().string().find(".strata-tmp"), std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, CliBadInput,
    testing::Values(
        BadInput{"missing_file", false, {}, "s.json: no such file"},
        BadInput{"bad_output_extension",
                 true,
                 {"-o", "/tmp/x.jpg"},
                 "x.jpg: unknown output format '.jpg'"},
        BadInput{"spp_flag_out_of_range", true, {"--spp", "0"}, "command line: --spp"},
        BadInput{"width_flag_not_a_number", true, {"--width", "big"}, "command line: --width"},
        BadInput{
            "unknown_integrator", true, {"--integrator", "magic"}, "command line: --integrator"},
        BadInput{"zsobol_without_spp_under_a_budget",
                 true,
                 {"--sampler", "zsobol", "--time-budget", "1", "--width", "256", "--height", "256"},
                 "--time-budget: the zsobol sampler fixes its spp in advance (needs spp x pixels "
                 "<= 2^32"},
        BadInput{"zero_replicates", true, {"--replicates", "0"}, "command line: --replicates"},
        BadInput{"replicates_with_a_budget",
                 true,
                 {"--replicates", "2", "--time-budget", "1"},
                 "command line: --time-budget excludes --replicates"}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(Cli, ThreadCountDoesNotChangeTheExrPixels) {
  const std::string dir = test::makeTempDir();
  const std::vector<std::string> common = {"render",  "cornell-box", "--spp",    "4",
                                           "--width", "40",          "--height", "32",
                                           "--quiet", "--max-depth", "6"};
  auto withThreads = [&](const std::string& n) {
    std::vector<std::string> a = common;
    a.insert(a.end(), {"--threads", n, "-o", dir + "/t" + n + ".exr"});
    return a;
  };
  ASSERT_EQ(run(withThreads("1")).code, kExitOk);
  ASSERT_EQ(run(withThreads("2")).code, kExitOk);
  const Image a = readExr(dir + "/t1.exr"), b = readExr(dir + "/t2.exr");
  ASSERT_EQ(a.rgb.size(), 40u * 32u * 3u);
  EXPECT_EQ(a.rgb, b.rgb);
  EXPECT_EQ(a.variance, b.variance);
  EXPECT_EQ(std::get<int>(a.metadata.at("spp")), 4);
  EXPECT_EQ(std::get<std::string>(a.metadata.at("integrator")), "mis");  // the default
  EXPECT_EQ(std::get<int>(a.metadata.at("seed")), 0);
  EXPECT_GE(std::get<float>(a.metadata.at("seconds")), 0.0f);
}

// The sampler: the preset's default (sobol for the estimators with tricks, independent for the
// reference), unless the scene file names one, unless --sampler does.
TEST(Cli, SamplerDefaultsComeFromThePresetThenTheSceneThenTheFlag) {
  const std::string dir = test::makeTempDir();
  test::writeFile(dir + "/scene.json", R"({"camera": {"type": "perspective", "position": [0, 0, 5],
    "look_at": [0, 0, 0], "up": [0, 1, 0], "fov_y": 40}, "film": {"width": 4, "height": 4},
    "render": {"spp": 4, "max_depth": 1, "sampler": "stratified"}})");
  auto samplerOf = [&](std::vector<std::string> args) {
    args.insert(args.begin(), "render");
    args.insert(args.end(), {"--quiet", "--spp", "4", "-o", dir + "/s.exr"});
    EXPECT_EQ(run(args).code, kExitOk);
    return std::get<std::string>(readExr(dir + "/s.exr").metadata.at("sampler"));
  };
  EXPECT_EQ(samplerOf({"cornell-box", "--width", "4", "--height", "4"}), "sobol");
  EXPECT_EQ(samplerOf({"cornell-box", "--width", "4", "--height", "4", "--integrator", "nee"}),
            "sobol");
  EXPECT_EQ(
      samplerOf({"cornell-box", "--width", "4", "--height", "4", "--integrator", "reference"}),
      "independent");
  EXPECT_EQ(samplerOf({dir + "/scene.json"}), "stratified");
  EXPECT_EQ(samplerOf({dir + "/scene.json", "--integrator", "reference"}), "stratified");
  EXPECT_EQ(samplerOf({dir + "/scene.json", "--sampler", "zsobol"}), "zsobol");
  // The scene carries the file's sampler as an optional, no flag beside a default.
  EXPECT_EQ(loadSceneByPathOrName(dir + "/scene.json").sampler, "stratified");
  EXPECT_EQ(loadSceneByPathOrName("cornell-box").sampler, std::nullopt);
}

// --replicates K: the EXR says what its variance layer holds, and the stats JSON counts every
// replicate's samples.
TEST(Cli, ReplicatesAreRecorded) {
  const std::string dir = test::makeTempDir();
  ASSERT_EQ(run({"render", "cornell-box", "--spp", "4", "--width", "8", "--height", "8", "--quiet",
                 "--sampler", "sobol", "--replicates", "3", "-o", dir + "/r.exr", "--stats",
                 dir + "/r.json"})
                .code,
            kExitOk);
  const Image r = readExr(dir + "/r.exr");
  EXPECT_EQ(std::get<int>(r.metadata.at("replicates")), 3);
  EXPECT_EQ(std::get<std::string>(r.metadata.at("variance")).rfind("replicates", 0), 0u);
  std::ifstream in(dir + "/r.json");
  const nlohmann::json stats = nlohmann::json::parse(in);
  EXPECT_EQ(stats["samples"], 3 * 4 * 8 * 8);
  EXPECT_EQ(stats["replicates"], 3);
}

// Every switch the render used reaches the EXR as a typed attribute and the stats JSON as a typed
// value — the effective ones, not only the preset's name.
TEST(Cli, MetadataRoundTripsEverySetting) {
  const std::string dir = test::makeTempDir();
  const CliResult r = run({"render",
                           "cornell-box",
                           "--spp",
                           "3",
                           "--width",
                           "8",
                           "--height",
                           "6",
                           "--quiet",
                           "--integrator",
                           "nee",
                           "--mis",
                           "power",
                           "--light-select",
                           "uniform",
                           "--triangle-sampling",
                           "spherical",
                           "--no-rr",
                           "--directions",
                           "uniform",
                           "--max-depth",
                           "5",
                           "--seed",
                           "7",
                           "--sampler",
                           "independent",
                           "--env-sampling",
                           "uniform",
                           "-o",
                           dir + "/m.exr",
                           "--stats",
                           dir + "/m.json"});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  Settings expected = withPreset(loadSceneByPathOrName("cornell-box").settings, "nee");
  expected.sampler = "independent";  // not the preset's sobol: the flag must win
  expected.width = 8;
  expected.height = 6;
  expected.spp = 3;
  expected.mis = MisMode::Power;
  expected.lightSelect = "uniform";
  expected.triangleSampling = TriangleSampling::Spherical;
  expected.envSampling = EnvironmentSampling::Uniform;
  expected.russianRoulette = false;
  expected.directions = DirectionSampling::Uniform;
  expected.maxDepth = 5;
  expected.seed = 7;
  const Image image = readExr(dir + "/m.exr");
  std::ifstream in(dir + "/m.json");
  const nlohmann::json stats = nlohmann::json::parse(in);
  for (const SettingValue& v : describeSettings(expected)) {
    const std::string name(v.name);
    ASSERT_TRUE(image.metadata.count(name)) << name;
    const MetadataValue& m = image.metadata.at(name);
    if (const bool* b = std::get_if<bool>(&v.value)) {
      EXPECT_EQ(std::get<std::string>(m), *b ? "true" : "false") << name;
      EXPECT_EQ(stats.at(name).get<bool>(), *b) << name;
    } else if (const int64_t* i = std::get_if<int64_t>(&v.value)) {
      EXPECT_EQ(std::get<int>(m), *i) << name;               // int-typed, not a string
      EXPECT_EQ(stats.at(name).get<int64_t>(), *i) << name;  // spp: requested = reached here
    } else {
      const std::string& text = std::get<std::string>(v.value);
      EXPECT_EQ(std::get<std::string>(m), text) << name;
      EXPECT_EQ(stats.at(name).get<std::string>(), text) << name;
    }
  }
  EXPECT_EQ(stats.at("spp_requested").get<int>(), 3);
}

// The messages a new user meets, as the review tried them.
TEST(Cli, MessagesANewUserMeets) {
  const std::string dir = test::makeTempDir();
  const CliResult negativeSeed = run({"render", "furnace", "--seed", "-1"});
  EXPECT_EQ(negativeSeed.code, kExitBadInput);
  EXPECT_NE(negativeSeed.err.find("--seed"), std::string::npos) << negativeSeed.err;

  const CliResult zeroBudget = run({"render", "furnace", "--time-budget", "0"});
  EXPECT_EQ(zeroBudget.code, kExitBadInput);
  EXPECT_NE(zeroBudget.err.find("must be a number of seconds > 0, got 0"), std::string::npos)
      << zeroBudget.err;
  EXPECT_EQ(zeroBudget.err.find("1797693"), std::string::npos) << zeroBudget.err;

  const CliResult dirCheckpoint = run(
      {"render", "furnace", "--spp", "1", "--quiet", "--checkpoint", dir, "-o", dir + "/f.exr"});
  EXPECT_EQ(dirCheckpoint.code, kExitBadInput);
  EXPECT_NE(dirCheckpoint.err.find("is a directory"), std::string::npos) << dirCheckpoint.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/f.exr")) << "checked before rendering";

  const CliResult every = run({"render", "furnace", "--checkpoint-every", "-1"});
  EXPECT_EQ(every.code, kExitBadInput);
  EXPECT_NE(every.err.find("must be a number of seconds >= 0, got -1"), std::string::npos)
      << every.err;
  EXPECT_EQ(run({"render", "furnace", "--checkpoint-every", "nan"}).code, kExitBadInput);
  const CliResult sample =
      run({"render", "furnace", "--debug-pixel", "1", "1", "--debug-sample", "-1"});
  EXPECT_EQ(sample.code, kExitBadInput);
  EXPECT_NE(sample.err.find("--debug-sample"), std::string::npos) << sample.err;
  const CliResult guided = run({"render", "furnace", "--guiding", "--debug-pixel", "1", "1"});
  EXPECT_EQ(guided.code, kExitBadInput);
  EXPECT_NE(guided.err.find("cannot replay a guided sample"), std::string::npos) << guided.err;
  const CliResult resume = run({"render", "furnace", "--quiet", "--resume", dir + "/none.ckpt"});
  EXPECT_EQ(resume.code, kExitBadInput);
  EXPECT_NE(resume.err.find("none.ckpt: no such checkpoint file"), std::string::npos) << resume.err;

  const CliResult unknown = run({"nosuch"});
  EXPECT_EQ(unknown.code, kExitBadInput);
  EXPECT_NE(unknown.err.find("unknown command 'nosuch' (commands: render, scenes, mc, verify, "
                             "study, merge, view, docs, compare)"),
            std::string::npos)
      << unknown.err;
}

// A switch that changes nothing for the chosen estimator says so; an effective one does not.
TEST(Cli, IneffectiveSwitchesWarn) {
  const std::string dir = test::makeTempDir();
  const CliResult noNee = run({"render", "furnace", "--spp", "1", "--quiet", "--integrator", "bsdf",
                               "--mis", "power", "-o", dir + "/a.exr"});
  EXPECT_EQ(noNee.code, kExitOk);
  EXPECT_NE(noNee.err.find("warning: --mis has no effect without next event estimation"),
            std::string::npos)
      << noNee.err;
  const CliResult shortPaths = run({"render", "furnace", "--spp", "1", "--quiet", "--rr",
                                    "--max-depth", "2", "-o", dir + "/c.exr"});
  EXPECT_NE(shortPaths.err.find("warning: --rr has no effect at max_depth 2 or less"),
            std::string::npos)
      << shortPaths.err;
  const CliResult withNee = run({"render", "furnace", "--spp", "1", "--quiet", "--integrator",
                                 "nee", "--mis", "power", "--rr", "-o", dir + "/b.exr"});
  EXPECT_EQ(withNee.code, kExitOk);
  EXPECT_EQ(withNee.err.find("warning"), std::string::npos) << withNee.err;
}

// With a time budget and no --spp, progress is the budget's: half of a 4 s budget is 50 %, with
// the spp reached so far, not 0.0 % and an ETA of a day.
TEST(Cli, ProgressOfATimeBudgetIsTime) {
  RenderProgress progress;
  progress.samplesTotal = uint64_t(256) * 256 * kMaxSpp;
  progress.samplesDone = uint64_t(256) * 256 * 40;
  progress.sppDone = 40;
  progress.timeBudgetSeconds = 4;
  double fraction = 0;
  const std::string text = progressText(progress, 2.0, &fraction);
  EXPECT_DOUBLE_EQ(fraction, 0.5);
  EXPECT_NE(text.find(" 50.0%  2.0s of 4.0s budget  40 spp  ETA 2.0s"), std::string::npos) << text;
  progress.timeBudgetSeconds = 0;  // without a budget: samples
  progress.samplesTotal = uint64_t(256) * 256 * 80;
  progressText(progress, 2.0, &fraction);
  EXPECT_DOUBLE_EQ(fraction, 0.5);
}

// The live bar fits the terminal: at 60 columns and narrower it must not wrap (a wrapped line
// is a new line at every redraw).
TEST(Cli, TheProgressBarFitsTheTerminal) {
  const std::string text = " 42.0%  1.7s of 4.0s budget  12 spp  ETA 2.3s  1.97 M samples/s";
  for (int columns : {10, 40, 60, 80, 100, 200}) {
    const std::string line = progressBarLine(text, 0.42, columns);
    EXPECT_LE(int(line.size()), columns - 1) << columns;
  }
  EXPECT_EQ(progressBarLine(text, 0.5, 200).substr(0, 32),
            "[" + std::string(15, '#') + std::string(15, '.') + "]");
  EXPECT_NE(progressBarLine(text, 0.5, 80).find(text), std::string::npos);
}

TEST(Cli, WritesAllImageFormatsAndStats) {
  const std::string dir = test::makeTempDir();
  const CliResult r = run({"render", "furnace", "--spp", "2", "--quiet", "-o", dir + "/f.exr", "-o",
                           dir + "/f.png", "-o", dir + "/f.pfm", "--stats", dir + "/f.json"});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  for (const char* f : {"/f.exr", "/f.png", "/f.pfm", "/f.json"})
    EXPECT_GT(std::filesystem::file_size(dir + f), 0u) << f;
  // PFM: header + 32×32 float RGB.
  EXPECT_EQ(std::filesystem::file_size(dir + "/f.pfm"),
            std::string("PF\n32 32\n-1\n").size() + 32 * 32 * 12);
}

// The stats say where the start-up went and what the process holds (issue 21): the triangle count
// is exactly the loaded scene's, the load and build times are measured (positive, finite; no
// threshold: the machine's speed is not the test's), the peak resident set is the process's.
TEST(Cli, StatsCarryLoadTimeTrianglesAndMemory) {
  const std::string dir = test::makeTempDir();
  const CliResult r = run({"render", "cornell-box", "--spp", "1", "--size", "8", "--quiet", "-o",
                           dir + "/c.pfm", "--stats", dir + "/c.json"});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  std::ifstream in(dir + "/c.json");
  const nlohmann::json stats = nlohmann::json::parse(in);
  EXPECT_EQ(stats.at("triangles").get<size_t>(), loadSceneByPathOrName("cornell-box").mesh.size());
  for (const char* key : {"load_seconds", "build_seconds"}) {
    const double seconds = stats.at(key).get<double>();
    EXPECT_TRUE(std::isfinite(seconds) && seconds > 0) << key << " = " << seconds;
    EXPECT_LE(seconds, stats.at("total_seconds").get<double>()) << key;
  }
  EXPECT_GT(stats.at("peak_resident_bytes").get<uint64_t>(), 0u);
}

// An output that cannot be written is refused before the render, not after it (issue 23:
// `-o /proc/x.exr` rendered for 31 s and then failed): a render of a million spp exits 2 at once,
// naming the user's path and the OS's reason, for the image, the stats and the checkpoint alike.
TEST(Cli, AnUnwritableOutputIsRefusedBeforeTheRender) {
  const std::string dir = test::makeTempDir();
  const std::vector<std::vector<std::string>> cases = {
      {"-o", "/proc/x.exr"}, {"--stats", "/proc/x.json"}, {"--checkpoint", "/proc/x.ckpt"}};
  for (const std::vector<std::string>& flag : cases) {
    std::vector<std::string> args = {"render",  "cornell-box", "--spp",        "1000000",
                                     "--quiet", "-o",          dir + "/ok.exr"};
    args.insert(args.end(), flag.begin(), flag.end());
    const CliResult r = run(args);
    EXPECT_EQ(r.code, kExitBadInput) << r.err;
    EXPECT_NE(r.err.find("strata: error: " + flag[1] +
                         ": cannot create a file in the output directory (No such file or "
                         "directory)"),
              std::string::npos)
        << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir));
}

// A write that still fails at the end says why (strerror) under the user's name, never the
// temporary one.
TEST(Cli, AFailedImageWriteNamesTheOutputAndTheReason) {
  Image image;
  image.width = image.height = 2;
  image.rgb.assign(12, 0.5f);
  for (const std::string path : {"/proc/x.exr", "/proc/x.png", "/proc/x.pfm"}) {
    try {
      writeImage(image, path);
      ADD_FAILURE() << path << " written";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind(path + ": cannot write", 0), 0u) << what;
      EXPECT_NE(what.find("No such file or directory"), std::string::npos) << what;
      EXPECT_EQ(what.find(".strata-tmp"), std::string::npos) << what;
    }
  }
}

// --size N is the film's longer side, and --width or --height alone keeps the scene's aspect
// (issue 23: --width 192 on veach-mis, 768×512, gave 192×512).
TEST(Cli, SizeAndASingleSideKeepTheAspect) {
  const std::string dir = test::makeTempDir();
  auto filmOf = [&](std::vector<std::string> flags) {
    std::vector<std::string> args = {"render",      "veach-mis", "--spp", "1",           "--quiet",
                                     "--max-depth", "1",         "-o",    dir + "/v.exr"};
    args.insert(args.end(), flags.begin(), flags.end());
    EXPECT_EQ(run(args).code, kExitOk);
    const Image image = readExr(dir + "/v.exr");
    return std::pair(image.width, image.height);
  };
  EXPECT_EQ(filmOf({"--size", "48"}), std::pair(48, 32));
  EXPECT_EQ(filmOf({"--width", "48"}), std::pair(48, 32));
  EXPECT_EQ(filmOf({"--height", "16"}), std::pair(24, 16));
  EXPECT_EQ(filmOf({"--width", "10", "--height", "20"}), std::pair(10, 20));
  const CliResult both = run({"render", "veach-mis", "--size", "48", "--width", "10"});
  EXPECT_EQ(both.code, kExitBadInput);
  EXPECT_NE(both.err.find("--size"), std::string::npos) << both.err;
}

// --exposure and --tone-map shape the PNG only (issue 23: the furnace PNG was all white): the EXR
// keeps the same linear pixels.
TEST(Cli, ExposureAndToneMapShapeThePngNotTheExr) {
  const std::string dir = test::makeTempDir();
  auto render = [&](const std::string& name, std::vector<std::string> flags) {
    std::vector<std::string> args = {"render",
                                     "furnace",
                                     "--spp",
                                     "2",
                                     "--quiet",
                                     "-o",
                                     dir + "/" + name + ".exr",
                                     "-o",
                                     dir + "/" + name + ".png"};
    args.insert(args.end(), flags.begin(), flags.end());
    EXPECT_EQ(run(args).code, kExitOk);
    int w = 0, h = 0, n = 0;
    unsigned char* png = stbi_load((dir + "/" + name + ".png").c_str(), &w, &h, &n, 3);
    double mean = 0;
    for (int i = 0; i < w * h * 3; ++i) mean += png[i] / double(w * h * 3);
    stbi_image_free(png);
    return std::pair(readExr(dir + "/" + name + ".exr").rgb, mean);
  };
  const auto [plainExr, plainPng] = render("plain", {});
  const auto [darkExr, darkPng] = render("dark", {"--exposure", "-2"});
  const auto [acesExr, acesPng] = render("aces", {"--tone-map", "aces"});
  EXPECT_EQ(plainExr, darkExr);
  EXPECT_EQ(plainExr, acesExr);
  EXPECT_GT(plainPng, 250) << "the furnace is lit to about 1: white when clamped";
  EXPECT_LT(darkPng, 200);
  EXPECT_LT(acesPng, 250);
  const CliResult bad = run({"render", "furnace", "--tone-map", "reinhard"});
  EXPECT_EQ(bad.code, kExitBadInput);
  EXPECT_NE(bad.err.find("--tone-map"), std::string::npos) << bad.err;
}

// Issue 23's smaller ones: .PNG is a PNG; --heatmap writes PNG only; no empty out/ after an
// error; --checkpoint-every without a checkpoint warns; a budget without --spp requests no spp
// (not the internal ceiling 16777216); a smaller --spp on resume says it renders nothing.
TEST(Cli, TheSmallerOnesFromTheTrial) {
  const std::string dir = test::makeTempDir();
  EXPECT_EQ(run({"render", "furnace", "--spp", "1", "--quiet", "-o", dir + "/f.PNG", "-o",
                 dir + "/f.exr"})
                .code,
            kExitOk);
  EXPECT_GT(std::filesystem::file_size(dir + "/f.PNG"), 0u);
  const CliResult heatmap =
      run({"compare", dir + "/f.exr", dir + "/f.exr", "--heatmap", dir + "/h.exr"});
  EXPECT_EQ(heatmap.code, kExitBadInput);
  EXPECT_NE(heatmap.err.find("h.exr: unknown output format '.exr' (use .png)"), std::string::npos)
      << heatmap.err;

  const std::filesystem::path cwd = std::filesystem::current_path();
  std::filesystem::current_path(dir);
  const CliResult failed = run({"render", "furnace", "--quiet", "--resume", "none.ckpt"});
  std::filesystem::current_path(cwd);
  EXPECT_EQ(failed.code, kExitBadInput);
  EXPECT_FALSE(std::filesystem::exists(dir + "/out")) << "an empty out/ left after an error";

  const CliResult every = run({"render", "furnace", "--spp", "1", "--quiet", "--checkpoint-every",
                               "5", "-o", dir + "/e.exr"});
  EXPECT_NE(every.err.find("warning: --checkpoint-every does nothing without --checkpoint"),
            std::string::npos)
      << every.err;

  ASSERT_EQ(
      run({"render", "furnace", "--width", "8", "--height", "8", "--time-budget", "0.2", "--quiet",
           "-o", dir + "/b.exr", "--stats", dir + "/b.json", "--checkpoint", dir + "/b.ckpt"})
          .code,
      kExitOk);
  EXPECT_EQ(readExr(dir + "/b.exr").metadata.count("spp_requested"), 0u);
  std::ifstream in(dir + "/b.json");
  const nlohmann::json stats = nlohmann::json::parse(in);
  EXPECT_TRUE(stats.at("spp_requested").is_null());
  const CliResult smaller = run({"render", "furnace", "--width", "8", "--height", "8", "--spp", "1",
                                 "--quiet", "--resume", dir + "/b.ckpt", "-o", dir + "/r.exr"});
  EXPECT_EQ(smaller.code, kExitOk) << smaller.err;
  EXPECT_NE(smaller.err.find("--spp 1 asks for no more: nothing is rendered"), std::string::npos)
      << smaller.err;
}

// CLI11's raw messages, as issue 23 met them, in strata's words: each names the flag, the value
// and what is allowed; -V prints the version with the commit, build type and library versions.
TEST(Cli, CommandLineErrorsNameTheFlagTheValueAndWhatIsAllowed) {
  const std::pair<std::vector<std::string>, std::string> cases[] = {
      {{"render", "furnace", "1", "--max-depth"}, "--max-depth: needs a value (from 0 to 1024)"},
      {{"render", "furnace", "--spp", "abc"}, "--spp: must be a number from 1 to"},
      {{"render", "furnace", "--mis", "maybe"},
       "--mis: unknown value 'maybe' (allowed: none, balance, power)"},
      {{"render", "furnace", "--integrator", "magic"},
       "--integrator: unknown value 'magic' (allowed: mis, nee, bsdf, reference)"},
      {{"render", "furnace", "extra1", "extra2"},
       "unexpected arguments 'extra1' 'extra2' (see 'strata render --help')"},
  };
  for (const auto& [args, expected] : cases) {
    const CliResult r = run(args);
    EXPECT_EQ(r.code, kExitBadInput);
    EXPECT_NE(r.err.find("strata: error: command line: " + expected), std::string::npos) << r.err;
  }
  const CliResult version = run({"-V"});
  EXPECT_EQ(version.code, kExitOk) << version.err;
  for (const char* part : {"strata ", "commit ", " build", "Embree ", "oneTBB ", "OpenEXR "})
    EXPECT_NE(version.out.find(part), std::string::npos) << version.out;
}

// Taken while the test binary's static objects are built, after its exec and dynamic loading.
const auto kStaticInitialisation = std::chrono::steady_clock::now();

// A --time-budget counts from the process's exec (main passes processStartTime()), so the
// dynamic loader's and static initialisers' time is inside it: the start lies before this
// binary's static initialisation, and no later than now.
TEST(Cli, TheProcessStartPrecedesStaticInitialisation) {
  const auto start = processStartTime();
  EXPECT_LT(start, kStaticInitialisation);
  EXPECT_LE(start, std::chrono::steady_clock::now());
}

// EXRs are run-length encoded, not ZIP-compressed: writing ZIP took a quarter of a second at 512²,
// past a --time-budget. The header's "compression" attribute (OpenEXR file layout: name, type,
// size 1, value; RLE = 1, ZIP = 3) is read from the bytes, OpenEXR being behind image/exr.cpp.
TEST(Cli, ExrIsRunLengthEncoded) {
  const std::string dir = test::makeTempDir();
  ASSERT_EQ(
      run({"render", "cornell-box", "--size", "8", "--spp", "1", "--quiet", "-o", dir + "/c.exr"})
          .code,
      kExitOk);
  std::ifstream in(dir + "/c.exr", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string attribute("compression\0compression\0\x01\0\0\0", 28);
  const size_t at = bytes.find(attribute);
  ASSERT_NE(at, std::string::npos);
  EXPECT_EQ(int(bytes[at + attribute.size()]), 1);
}

// Each option's help names one default, the one the settings have: --ris-source's list of light
// samplers once called bvh "the default" beside its own "(default power)".
TEST(Cli, EachOptionsHelpNamesOneDefault) {
  const std::string help = run({"render", "--help"}).out;
  auto optionHelp = [&](const std::string& flag) {
    const size_t begin = help.find("  " + flag + " ");
    EXPECT_NE(begin, std::string::npos) << flag;
    const size_t end = help.find("\n  -", begin + 1);
    return help.substr(begin, end - begin);
  };
  auto count = [](const std::string& text, const std::string& word) {
    int n = 0;
    for (size_t at = text.find(word); at != std::string::npos; at = text.find(word, at + 1)) ++n;
    return n;
  };
  const Settings defaults;
  for (const auto& [flag, value] :
       {std::pair<std::string, std::string>{"--ris-source", defaults.risSource},
        {"--light-select", defaults.lightSelect}}) {
    const std::string text = optionHelp(flag);
    EXPECT_EQ(count(text, "default"), 1) << text;
    EXPECT_NE(text.find("(default " + value + ")"), std::string::npos) << text;
  }
}

TEST(Cli, HelpAndVersionSucceed) {
  EXPECT_EQ(run({"--version"}).code, kExitOk);
  EXPECT_EQ(run({"render", "--help"}).code, kExitOk);
  EXPECT_EQ(run({"scenes"}).code, kExitOk);
  EXPECT_EQ(run({}).code, kExitBadInput);
}

}  // namespace
}  // namespace strata
