// The lab's commands as users run them: `strata verify` passes every honest technique on the
// Cornell box at its default settings and rejects an injected 1 % bias; `strata mc` prints its
// table and writes its CSV and plot; bad input exits 2 naming the place.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "tests/support/render.h"

namespace strata {
namespace {

using test::CliResult;
CliResult run(std::vector<std::string> args) { return test::runStrata(std::move(args)); }

int count(const std::string& text, const std::string& word) {
  int n = 0;
  for (size_t at = text.find(word); at != std::string::npos; at = text.find(word, at + 1)) ++n;
  return n;
}

// Both halves in one test, at the command's defaults: a verifier that passes everything or fails
// everything cannot pass it. The biased half leaves out the `reference` technique: at 512 spp its
// own noise hides a 1 % bias about half the time (expected image z ≈ 4.7 against the threshold
// 4.36); the others are expected at z ≈ 8–9.
TEST(Verify, PassesEveryHonestPresetAndRejectsAnInjectedOnePercentBias) {
  const CliResult honest = run({"verify", "cornell-box", "--threads", "2"});
  EXPECT_EQ(honest.code, 0) << honest.out << honest.err;
  EXPECT_EQ(count(honest.out, "PASS"), 4) << honest.out;
  const CliResult biased = run({"verify", "cornell-box", "--threads", "2", "--vary",
                                "integrator=bsdf,nee,mis", "--inject-bias", "0.01"});
  EXPECT_EQ(biased.code, 1) << biased.out << biased.err;
  EXPECT_EQ(count(biased.out, "FAIL"), 3) << biased.out;
}

TEST(Verify, VaryAxesMakeTheirCartesianProduct) {
  const CliResult r = run({"verify", "cornell-box", "--size", "16", "--block", "8", "--spp", "16",
                           "--reference-spp", "64", "--vary", "integrator=nee,mis", "--vary",
                           "sampler=independent,sobol"});
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_EQ(count(r.out, "PASS"), 4) << r.out;
  EXPECT_EQ(count(r.out, "--integrator mis --sampler sobol"), 1) << r.out;
}

TEST(Verify, BadAxesExitTwoNamingTheAxis) {
  for (const std::vector<std::string>& vary : {std::vector<std::string>{"--vary", "integrator"},
                                               {"--vary", "integrator=nee,"},
                                               {"--vary", "integrator=sideways"},
                                               {"--vary", "colour=red"}}) {
    std::vector<std::string> args = {"verify", "cornell-box", "--size", "8"};
    args.insert(args.end(), vary.begin(), vary.end());
    const CliResult r = run(args);
    EXPECT_EQ(r.code, 2) << vary[1];
    EXPECT_NE(r.err.find("--vary"), std::string::npos) << r.err;
    EXPECT_EQ(count(r.err, "\n"), 1) << r.err;
  }
}

TEST(Mc, PrintsTheTableAndWritesItsCsvAndPlot) {
  const std::string dir = test::makeTempDir();
  const CliResult r = run(
      {"mc", "dice", "--samples", "20000", "--csv", dir + "/dice.csv", "-o", dir + "/dice.png"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("one die, P(T = 1) = 0.8"), std::string::npos) << r.out;
  std::ifstream csv(dir + "/dice.csv");
  std::stringstream text;
  text << csv.rdbuf();
  EXPECT_EQ(count(text.str(), "\n"), 4) << text.str();  // the header and three estimators
  EXPECT_GT(std::filesystem::file_size(dir + "/dice.png"), 10'000u);
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(entry.path().string().find(".tmp"), std::string::npos) << entry.path();
}

TEST(Mc, BadInputExitsTwo) {
  EXPECT_EQ(run({"mc", "poker"}).code, 2);
  EXPECT_EQ(run({"mc", "dice", "--samples", "1"}).code, 2);
  const CliResult r = run({"mc", "dice", "-o", "/no/such/dir/x.png"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("/no/such/dir/x.png"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace strata
