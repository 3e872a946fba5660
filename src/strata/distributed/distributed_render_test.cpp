// `mpirun -n K strata render …` (distributed/): the image is bit-identical to a one-process render
// for every sampler and K = 2 and 3 (PFM and EXR pixel bytes, the variance layer included); a
// checkpoint written by K = 2 resumes under K = 3 to the uninterrupted image; Ctrl-C to mpirun
// leaves an image whose every claimed sample is real (its checkpoint resumes bit-identically); a
// time budget ends the render with an image. Built without MPI, these tests are skipped.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <ostream>
#include <thread>

#include "strata/image/image.h"
#include "strata/samplers/registry.h"
#include "tests/support/render.h"

extern char** environ;

namespace strata {

// The test names' parameter: the sampler's name.
void PrintTo(const SamplerInfo& info, std::ostream* out) { *out << info.name; }

namespace {

namespace fs = std::filesystem;

#ifdef STRATA_MPIEXEC
// mpirun as CI runs it: as root, K processes on 2 cores, shared memory only (no network: a
// sandbox has none), started on this host without ssh.
pid_t spawnMpirun(int ranks, const std::vector<std::string>& args) {
  std::vector<std::string> all = {STRATA_MPIEXEC, "--oversubscribe",     "--allow-run-as-root",
                                  "-n",           std::to_string(ranks), STRATA_BINARY};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> env = {
      "OMPI_MCA_btl=self,vader", "OMPI_MCA_btl_vader_single_copy_mechanism=none",
      "OMPI_MCA_plm=isolated", "OMPI_MCA_pml=ob1", "OMPI_MCA_rmaps_base_oversubscribe=1"};
  for (char** e = environ; *e; ++e)
    if (std::string(*e).rfind("OMPI_", 0) != 0) env.push_back(*e);
  std::vector<char*> envp;
  for (std::string& e : env) envp.push_back(e.data());
  envp.push_back(nullptr);
  pid_t pid = 0;
  EXPECT_EQ(posix_spawn(&pid, STRATA_MPIEXEC, nullptr, nullptr, argv.data(), envp.data()), 0);
  return pid;
}
int mpirun(int ranks, const std::vector<std::string>& args) {
  return test::waitExitCode(spawnMpirun(ranks, args));
}

std::string bytesOf(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The film's pixels as EXR layers: means and variances, bit for bit.
void expectSamePixels(const std::string& a, const std::string& b) {
  const Image x = readExr(a), y = readExr(b);
  EXPECT_TRUE(x.rgb == y.rgb) << a << " vs " << b;
  EXPECT_TRUE(x.variance == y.variance) << a << " vs " << b;
}
#endif

class MpiRender : public testing::TestWithParam<SamplerInfo> {};

// 48×40: 12 tiles, some cut by the film's edge; 16 spp: passes of 1, 2, 4, 8 and 1.
TEST_P(MpiRender, ImageIsBitIdenticalToOneProcess) {
#ifndef STRATA_MPIEXEC
  GTEST_SKIP() << "built without MPI";
#else
  const std::string sampler(GetParam().name);
  const int ranks = 2 + int(&GetParam() - samplerInfos().data()) % 2;  // 2 and 3 in turn
  const std::string dir = test::makeTempDir();
  const std::vector<std::string> render = {
      "render", "cornell-box", "--width", "48", "--height",  "40", "--spp",
      "16",     "--sampler",   sampler,   "-q", "--threads", "1"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = render;
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  };
  ASSERT_EQ(test::runStrata(with({"-o", dir + "/one.pfm", "-o", dir + "/one.exr"})).code, 0);
  ASSERT_EQ(mpirun(ranks, with({"-o", dir + "/many.pfm", "-o", dir + "/many.exr"})), 0);
  EXPECT_EQ(bytesOf(dir + "/one.pfm"), bytesOf(dir + "/many.pfm")) << ranks << " ranks";
  expectSamePixels(dir + "/one.exr", dir + "/many.exr");
  EXPECT_FALSE(bytesOf(dir + "/one.pfm").empty());
#endif
}

INSTANTIATE_TEST_SUITE_P(EverySampler, MpiRender, testing::ValuesIn(samplerInfos()),
                         [](const testing::TestParamInfo<SamplerInfo>& info) {
                           std::string name(info.param.name);
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

#ifdef STRATA_MPIEXEC
const std::vector<std::string> kScene = {"render", "cornell-box", "--size", "48", "-q"};
std::vector<std::string> sceneWith(std::vector<std::string> extra) {
  std::vector<std::string> args = kScene;
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}
#endif

TEST(MpiRenderResume, ACheckpointOfTwoRanksResumesUnderThree) {
#ifndef STRATA_MPIEXEC
  GTEST_SKIP() << "built without MPI";
#else
  const std::string dir = test::makeTempDir();
  ASSERT_EQ(
      mpirun(2, sceneWith({"--spp", "6", "--checkpoint", dir + "/c.ckpt", "-o", dir + "/six.exr"})),
      0);
  ASSERT_EQ(mpirun(3, sceneWith({"--spp", "20", "--resume", dir + "/c.ckpt", "-o",
                                 dir + "/resumed.exr"})),
            0);
  ASSERT_EQ(test::runStrata(sceneWith({"--spp", "20", "-o", dir + "/one.exr"})).code, 0);
  expectSamePixels(dir + "/one.exr", dir + "/resumed.exr");
#endif
}

// mpirun answers Ctrl-C by sending every rank SIGTERM (and SIGKILL a second later): each rank
// ends its batch between tiles, rank 0 gathers what came back and writes the image and the
// checkpoint of exactly those samples — resuming that checkpoint in one process gives the
// uninterrupted image. (mpirun itself then exits 1, Open MPI's code for a job it aborted.)
TEST(MpiRenderSignals, CtrlCToMpirunKeepsEverySampleTheImageClaims) {
#ifndef STRATA_MPIEXEC
  GTEST_SKIP() << "built without MPI";
#else
  const std::string dir = test::makeTempDir();
  const pid_t pid = spawnMpirun(2, sceneWith({"--spp", "1000000", "--checkpoint", dir + "/c.ckpt",
                                              "--checkpoint-every", "0", "-o", dir + "/i.exr"}));
  int status = 0;
  const auto giveUp = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!fs::exists(dir + "/c.ckpt") && waitpid(pid, &status, WNOHANG) == 0 &&
         std::chrono::steady_clock::now() < giveUp)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_TRUE(fs::exists(dir + "/c.ckpt")) << "no first checkpoint";
  kill(pid, SIGINT);
  EXPECT_NE(test::waitExitCode(pid), 0);
  ASSERT_TRUE(fs::exists(dir + "/i.exr"));
  const Image interrupted = readExr(dir + "/i.exr");
  EXPECT_EQ(std::get<std::string>(interrupted.metadata.at("interrupted")), "true");
  const int sppMax = std::get<int>(interrupted.metadata.at("spp_max"));
  ASSERT_LT(sppMax, 1000000);
  // The checkpoint holds the image's samples: resumed to more than any pixel had, it is the
  // uninterrupted render.
  const std::string spp = std::to_string(sppMax + 1);
  ASSERT_EQ(test::runStrata(
                sceneWith({"--spp", spp, "--resume", dir + "/c.ckpt", "-o", dir + "/resumed.exr"}))
                .code,
            0);
  ASSERT_EQ(test::runStrata(sceneWith({"--spp", spp, "-o", dir + "/one.exr"})).code, 0);
  expectSamePixels(dir + "/one.exr", dir + "/resumed.exr");
#endif
}

TEST(MpiRenderBudget, ATimeBudgetEndsTheRenderWithAnImage) {
#ifndef STRATA_MPIEXEC
  GTEST_SKIP() << "built without MPI";
#else
  const std::string dir = test::makeTempDir();
  ASSERT_EQ(mpirun(2, sceneWith({"--time-budget", "2", "--stats", dir + "/s.json", "-o",
                                 dir + "/b.exr"})),
            0);
  const Image image = readExr(dir + "/b.exr");
  EXPECT_GE(std::get<int>(image.metadata.at("spp")), 1);
  EXPECT_NE(bytesOf(dir + "/s.json").find("\"time_budget_exhausted\": true"), std::string::npos);
#endif
}

#ifdef STRATA_MPIEXEC
// results.csv without its provenance comments and with the timing columns (seconds, efficiency)
// blanked: what must be the same whatever the number of processes.
std::string rowsWithoutTimings(const std::string& path) {
  std::ifstream in(path);
  std::string out;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("#", 0) == 0) continue;
    std::vector<std::string> fields;
    size_t begin = 0;
    for (size_t comma; (comma = line.find(',', begin)) != std::string::npos; begin = comma + 1)
      fields.push_back(line.substr(begin, comma - begin));
    fields.push_back(line.substr(begin));
    for (size_t column :
         {6, 10})  // technique,slug,seed,budget_kind,budget,spp,SECONDS,…,EFFICIENCY
      if (column < fields.size()) fields[column] = "";
    for (const std::string& f : fields) out += f + ",";
    out += "\n";
  }
  return out;
}

#endif

TEST(MpiStudy, RowsAreTheOneProcessStudysApartFromTimings) {
#ifndef STRATA_MPIEXEC
  GTEST_SKIP() << "built without MPI";
#else
  const std::string dir = test::makeTempDir();
  auto study = [&](const std::string& out) {
    return std::vector<std::string>{"study",
                                    "cornell-box",
                                    "--size",
                                    "16",
                                    "--spp",
                                    "1,4",
                                    "--seeds",
                                    "3",
                                    "--reference-spp",
                                    "16",
                                    "--no-report",
                                    "--vary",
                                    "integrator=nee,mis",
                                    "-o",
                                    dir + "/" + out};
  };
  ASSERT_EQ(test::runStrata(study("one")).code, 0);
  ASSERT_EQ(mpirun(3, study("many")), 0);
  const std::string one = rowsWithoutTimings(dir + "/one/results.csv");
  EXPECT_EQ(std::count(one.begin(), one.end(), '\n'), 1 + 2 * 2 * 3);  // header + rows
  EXPECT_EQ(one, rowsWithoutTimings(dir + "/many/results.csv"));
  EXPECT_EQ(bytesOf(dir + "/one/images/ground-truth.png"),
            bytesOf(dir + "/many/images/ground-truth.png"));
  EXPECT_EQ(bytesOf(dir + "/one/images/integrator-mis.png"),
            bytesOf(dir + "/many/images/integrator-mis.png"));
#endif
}

}  // namespace
}  // namespace strata
