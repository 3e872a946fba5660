// The hostile-input corpus (tests/corpus/README.md): every folder of tests/corpus/ is a bad input
// that must exit with code 2 and ONE stderr line naming the file and the place, leaving no image
// and no temporary file; every folder of tests/corpus-valid/ is an odd but valid scene that must
// render. The folders are found at run time, so a new case is a new folder, nothing else.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include "strata/cli/cli.h"
#include "strata/image/image.h"
#include "tests/support/render.h"

namespace strata {
namespace {

namespace fs = std::filesystem;

using test::CliResult;

// A hang is a finding like a crash: rather than wait for CTest's timeout, name the case and stop.
class Watchdog {
 public:
  Watchdog(std::string what, std::chrono::seconds limit) : what_(std::move(what)) {
    thread_ = std::thread([this, limit] {
      std::unique_lock lock(mutex_);
      if (!done_cv_.wait_for(lock, limit, [this] { return done_; })) {
        std::fprintf(stderr, "corpus_test: %s did not finish within %lld s (a hang)\n",
                     what_.c_str(), static_cast<long long>(limit.count()));
        std::_Exit(3);
      }
    });
  }
  ~Watchdog() {
    {
      std::lock_guard lock(mutex_);
      done_ = true;
    }
    done_cv_.notify_all();
    thread_.join();
  }

 private:
  std::string what_;
  std::mutex mutex_;
  std::condition_variable done_cv_;
  bool done_ = false;
  std::thread thread_;
};

// strata in-process, as cli_test.cpp runs it.
CliResult run(std::vector<std::string> args) {
  std::string what;
  for (const std::string& a : args) what += (what.empty() ? "" : " ") + a;
  const Watchdog watchdog("strata " + what, std::chrono::seconds(120));
  return test::runStrata(std::move(args));
}

std::vector<std::string> caseDirs(const std::string& corpus) {
  std::vector<std::string> dirs;
  const fs::path root = fs::path(STRATA_SOURCE_DIR) / "tests" / corpus;
  for (const fs::directory_entry& entry : fs::directory_iterator(root))
    if (entry.is_directory()) dirs.push_back(entry.path().generic_string());
  std::sort(dirs.begin(), dirs.end());
  return dirs;
}

// The test name is the folder name with everything outside [A-Za-z0-9_] turned into '_'.
std::string testName(const testing::TestParamInfo<std::string>& info) {
  std::string name = fs::path(info.param).filename().string();
  for (char& c : name)
    if (!((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9'))) c = '_';
  return name;
}

// The first line of a case's expect file, or "" when it has none.
std::string expectation(const std::string& dir) {
  std::ifstream in(dir + "/expect", std::ios::binary);
  std::string line;
  std::getline(in, line);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  return line;
}

std::vector<std::string> entries(const std::string& dir) {
  std::vector<std::string> names;
  for (const fs::directory_entry& entry : fs::recursive_directory_iterator(dir))
    names.push_back(entry.path().generic_string());
  std::sort(names.begin(), names.end());
  return names;
}

// What every bad input must do: exit 2, one line "strata: error: FILE: PLACE: MESSAGE" that
// contains `expected` (which starts with the offending file's full path), and write nothing.
void expectRejected(const std::string& scenePath, const std::string& expected) {
  const std::string tmp = test::makeTempDir();
  const CliResult r = run({"render", scenePath, "-o", tmp + "/out.exr", "--quiet"});
  EXPECT_EQ(r.code, kExitBadInput) << "stderr: " << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "stderr: " << r.err;
  EXPECT_TRUE(!r.err.empty() && r.err.back() == '\n') << "stderr: " << r.err;
  EXPECT_EQ(r.err.rfind("strata: error: ", 0), 0u) << "stderr: " << r.err;
  EXPECT_NE(r.err.find(expected), std::string::npos)
      << "expected: " << expected << "\nstderr:   " << r.err;
  EXPECT_FALSE(fs::exists(tmp + "/out.exr"));
  for (const fs::directory_entry& entry : fs::directory_iterator(tmp))
    ADD_FAILURE() << "left behind: " << entry.path();
  fs::remove_all(tmp);
}

// The file a case runs: its scene.pbrt when it has one (a pbrt-v4 case), else scene.json.
std::string caseScene(const std::string& dir) {
  return fs::exists(dir + "/scene.pbrt") ? dir + "/scene.pbrt" : dir + "/scene.json";
}

class Corpus : public testing::TestWithParam<std::string> {};

TEST_P(Corpus, ExitsWithCode2AndOneLineNamingTheFileAndThePlace) {
  const std::string dir = GetParam();
  const std::string expected = expectation(dir);
  ASSERT_FALSE(expected.empty()) << dir << "/expect is missing or empty";
  // The expect line begins with the offending file relative to the case folder; strata names
  // it by its path, which here is the folder's path followed by that.
  const std::vector<std::string> before = entries(dir);
  expectRejected(caseScene(dir), dir + "/" + expected);
  EXPECT_EQ(entries(dir), before) << "the case folder changed";
}

INSTANTIATE_TEST_SUITE_P(Cases, Corpus, testing::ValuesIn(caseDirs("corpus")), testName);

class CorpusValid : public testing::TestWithParam<std::string> {};

TEST_P(CorpusValid, RendersWithExitCode0) {
  const std::string dir = GetParam();
  const std::string expected = expectation(dir);  // a warning it must print, if any
  const std::string tmp = test::makeTempDir();
  // Not --quiet: the skipped-triangle warning is only printed without it.
  const CliResult r = run({"render", caseScene(dir), "-o", tmp + "/out.exr"});
  EXPECT_EQ(r.code, kExitOk) << "stderr: " << r.err;
  if (expected.empty())
    EXPECT_EQ(r.err.find("strata:"), std::string::npos) << "stderr: " << r.err;
  else
    // A warning about one of the case's files names it by its path: FOLDER/ then the expect.
    EXPECT_TRUE(r.err.find("strata: warning: " + expected) != std::string::npos ||
                r.err.find("strata: warning: " + dir + "/" + expected) != std::string::npos)
        << "expected: " << expected << "\nstderr:   " << r.err;
  ASSERT_TRUE(fs::exists(tmp + "/out.exr"));
  const Image image = readExr(tmp + "/out.exr");
  EXPECT_EQ(image.rgb.size(), static_cast<size_t>(image.width) * image.height * 3);
  EXPECT_TRUE(
      std::all_of(image.rgb.begin(), image.rgb.end(), [](float v) { return std::isfinite(v); }));
  for (const fs::directory_entry& entry : fs::directory_iterator(tmp))
    EXPECT_EQ(entry.path().filename().string(), "out.exr") << "left behind: " << entry.path();
  fs::remove_all(tmp);
}

INSTANTIATE_TEST_SUITE_P(Cases, CorpusValid, testing::ValuesIn(caseDirs("corpus-valid")), testName);

// Hostile files that git cannot hold, made at run time.
const char* kScene =
    R"({"camera": {"type": "perspective", "position": [0, 0, 5], "look_at": [0, 0, 0], "up": [0, 1, 0], "fov_y": 40},
 "film": {"width": 4, "height": 4}, "render": {"spp": 1, "max_depth": 1},
 "materials": {"a": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}},
 "shapes": [{"type": "obj", "file": "mesh.obj", "material": "a"}]}
)";

TEST(CorpusGenerated, SceneFileIsAFifoNobodyWritesTo) {
  const std::string dir = test::makeTempDir();
  ASSERT_EQ(mkfifo((dir + "/scene.json").c_str(), 0600), 0);
  expectRejected(dir + "/scene.json", dir + "/scene.json: is not a regular file");
  fs::remove_all(dir);
}

TEST(CorpusGenerated, MeshIsAFifoNobodyWritesTo) {
  const std::string dir = test::makeTempDir();
  test::writeFile(dir + "/scene.json", kScene);
  ASSERT_EQ(mkfifo((dir + "/mesh.obj").c_str(), 0600), 0);
  expectRejected(dir + "/scene.json", dir + "/scene.json: shapes[0].file: cannot read the mesh: " +
                                          dir + "/mesh.obj: is not a regular file");
  fs::remove_all(dir);
}

TEST(CorpusGenerated, MeshIsASparseFileOf2GiB) {
  const std::string dir = test::makeTempDir();
  test::writeFile(dir + "/scene.json", kScene);
  test::writeFile(dir + "/mesh.obj", "v 0 0 0\n");
  fs::resize_file(dir + "/mesh.obj", 2ULL << 30);  // sparse: no disk used, but 2 GiB to read
  expectRejected(dir + "/scene.json",
                 dir + "/scene.json: shapes[0].file: cannot read the mesh: " + dir +
                     "/mesh.obj: is 2147483648 bytes, more than the limit");
  fs::remove_all(dir);
}

TEST(CorpusGenerated, MeshIsASymlinkLoop) {
  const std::string dir = test::makeTempDir();
  test::writeFile(dir + "/scene.json", kScene);
  fs::create_symlink("mesh.obj", dir + "/mesh.obj");
  expectRejected(dir + "/scene.json",
                 dir + "/scene.json: shapes[0].file: cannot read the mesh: " + dir + "/mesh.obj: ");
  fs::remove_all(dir);
}

TEST(CorpusGenerated, SceneNameWithANewline) {
  const std::string dir = test::makeTempDir();
  expectRejected(dir + "/line\none.json", dir + "/line\\none.json: no such file");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace strata
