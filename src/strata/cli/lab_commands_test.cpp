// The lab's commands as users run them: `strata verify` passes every honest technique on the
// Cornell box at its default settings and rejects an injected 1 % bias (its engine in-process,
// the films rendered once), prints its verdicts and exits 0, 1 or 3; `strata study` writes the
// rows it should, a report and a page that a real browser (headless Chromium) renders with every
// image decoded, and continues after Ctrl-C with only the missing rows; `strata mc` prints its
// table and writes its CSV and plot; bad input exits 2 naming the place.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <stb/stb_image.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include "strata/cli/verify_command.h"
#include "strata/experiments/verification_renders.h"
#include "strata/lab/verification.h"
#include "strata/scene/loader.h"
#include "tests/support/render.h"

namespace strata {
namespace {

using test::CliResult;
CliResult run(std::vector<std::string> args) { return test::runStrata(std::move(args)); }

std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// A CSV's lines without its provenance ("# key: value", rewritten by every run): header and rows.
std::vector<std::string> csvLines(const std::string& path) {
  std::vector<std::string> all = lines(readText(path));
  all.erase(std::remove_if(all.begin(), all.end(),
                           [](const std::string& l) { return l.rfind("#", 0) == 0; }),
            all.end());
  return all;
}

// The CSV's rows as maps from the header's names (the technique is the one quoted field).
std::vector<std::map<std::string, std::string>> csvRows(const std::string& path) {
  const std::vector<std::string> all = csvLines(path);
  std::vector<std::string> names;
  std::stringstream header(all.at(0));
  for (std::string f; std::getline(header, f, ',');) names.push_back(f);
  std::vector<std::map<std::string, std::string>> rows;
  for (size_t i = 1; i < all.size(); ++i) {
    const size_t close = all[i].find('"', 1);
    std::map<std::string, std::string> row = {{"technique", all[i].substr(1, close - 1)}};
    std::stringstream rest(all[i].substr(close + 2));
    size_t k = 1;
    for (std::string f; std::getline(rest, f, ',') && k < names.size(); ++k) row[names[k]] = f;
    rows.push_back(row);
  }
  return rows;
}

// Runs a program with an argument vector (no shell: the temporary directory's name is just text)
// and returns what it wrote on stdout; its stderr goes to /dev/null.
std::string runProgram(const std::vector<std::string>& args) {
  int out[2];
  if (pipe(out) != 0) return "";
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, out[1], STDOUT_FILENO);
  posix_spawn_file_actions_addclose(&actions, out[0]);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(out[1]);
  std::string text;
  char buffer[4096];
  for (ssize_t n; (n = read(out[0], buffer, sizeof buffer)) > 0;) text.append(buffer, size_t(n));
  close(out[0]);
  if (spawned == 0) waitpid(pid, nullptr, 0);
  return text;
}

const char* kChromium = "/usr/bin/chromium";
const char* const kChromiumFlags[] = {"--headless", "--no-sandbox", "--disable-gpu",
                                      "--hide-scrollbars", "--virtual-time-budget=5000"};

int count(const std::string& text, const std::string& word) {
  int n = 0;
  for (size_t at = text.find(word); at != std::string::npos; at = text.find(word, at + 1)) ++n;
  return n;
}

// Both halves in one test, at the command's defaults, on films rendered once: a verifier that
// passes everything or fails everything cannot pass it. The biased half is the same films with
// every sample of one technique at a time × (1 + B) (a bug is in one technique), judged against the
// same estimates. The image z (its blocks pooled) expects z ≈ 7.5 for `bsdf` and ≈ 16 for `nee` and
// `mis` at B = 1 %, against an image threshold of 3.53: each is missed with probability below 1e-3
// (measured 2026-12-24 at the least channel: 7.5, 15.6, 15.8). `reference`, whose own 8 × 64
// independent spp are the noise, expects only ≈ 5 at 1 % (measured 4.9: missed in about 5 % of
// seeds), so it is asserted at 2 % (measured 7.3).
TEST(Verify, PassesEveryHonestPresetAndRejectsAnInjectedBias) {
  VerifyArgs args;
  args.lab.scene = "cornell-box";
  args.lab.threads = 2;
  const Scene scene = loadSceneByPathOrName(args.lab.scene);
  const VerifyPlan plan = verifyPlan(scene, args);
  ASSERT_EQ(plan.techniques.size(), 4u);
  const VerifyRenders renders = renderVerification(scene, plan);
  const VerifyOptions options{args.block, args.alpha};
  const VerifyResult honest = judgeVerification(verifyCandidates(plan, renders), options);
  // No honest technique fails; and the reference resolves most of the box, so the biased half
  // below is judged on most of it (the rest: cross-checked, or INCONCLUSIVE where a heavy tail
  // of its own or the reference's leaves too few effective samples per replicate).
  for (const TechniqueVerdict& v : honest.techniques) {
    EXPECT_NE(v.verdict, Verdict::Fail) << v.label << ": worst z " << v.worst.z << " at "
                                        << v.worst.blockX << ", " << v.worst.blockY;
    EXPECT_GT(v.conclusiveBlocks, honest.blocks / 2) << v.label;
  }
  for (size_t i = 0; i < plan.techniques.size(); ++i) {
    std::vector<VerifyCandidate> biased = verifyCandidates(plan, renders);
    biased[i].scale = plan.techniques[i].label == "--integrator reference" ? 1.02 : 1.01;
    const TechniqueVerdict v = judgeVerification(biased, options).techniques[i];
    EXPECT_EQ(v.verdict, Verdict::Fail)
        << v.label << ": worst z " << v.worst.z << ", image z " << v.imageZ[0];
  }
}

// veach-mis, small (32 × 21 px, 12 blocks of 8 px: about 2 s of CPU), where the brute-force
// ground truth resolves one or two blocks and the rest rests on the cross-checks: the honest
// techniques do not FAIL, and a 12 % bias in `nee` (the least the 32-px image sees reliably: its
// image z grows by about 0.7 per 1 %, measured over seeds 1–3, so 12 % expects 8 against a pooled
// threshold of 3.34; measured 7.0) FAILs against the combination of the ground truth, the run's
// `bsdf` and verify's own `bsdf` partner, which the plan renders because the run has a technique
// with NEE.
TEST(Verify, OnVeachMisTheCrossChecksCarryTheVerdict) {
  VerifyArgs args;
  args.lab.scene = "veach-mis";
  args.lab.threads = 2;
  args.lab.size = 32;
  args.block = 8;
  args.lab.vary = {"integrator=bsdf,nee"};
  const Scene scene = loadSceneByPathOrName(args.lab.scene);
  const VerifyPlan plan = verifyPlan(scene, args);
  ASSERT_EQ(plan.techniques.size(), 2u);
  ASSERT_EQ(plan.partners.size(), 1u);
  EXPECT_EQ(plan.partners[0].settings.integrator, "bsdf");
  EXPECT_EQ(plan.partners[0].settings.spp * plan.partners[0].replicates, 4 * args.spp);
  const VerifyRenders renders = renderVerification(scene, plan);
  const VerifyOptions options{args.block, args.alpha};
  const VerifyResult honest = judgeVerification(verifyCandidates(plan, renders), options);
  ASSERT_EQ(honest.techniques.size(), 2u);
  for (const TechniqueVerdict& v : honest.techniques)
    EXPECT_NE(v.verdict, Verdict::Fail)
        << v.label << ": worst z " << v.worst.z << ", image z " << v.imageZ[0];
  const TechniqueVerdict& nee = honest.techniques[1];
  EXPECT_GT(nee.crossCheckedBlocks, 2 * nee.conclusiveBlocks);
  std::vector<VerifyCandidate> biased = verifyCandidates(plan, renders);
  biased[1].scale = 1.12;
  const TechniqueVerdict v = judgeVerification(biased, options).techniques[1];
  EXPECT_EQ(v.verdict, Verdict::Fail) << "image z " << v.imageZ[0];
}

// The command's output: the ground truth on its own line, a verdict per technique of the product.
TEST(Verify, VaryAxesMakeTheirCartesianProduct) {
  const CliResult r = run({"verify", "cornell-box", "--size", "16", "--block", "8", "--spp", "16",
                           "--reference-spp", "64", "--reference-replicates", "4", "--vary",
                           "integrator=nee,mis", "--vary", "sampler=independent,sobol"});
  EXPECT_NE(r.code, 1) << r.out << r.err;
  EXPECT_EQ(count(r.out, "PASS  ") + count(r.out, "INCONCLUSIVE  "), 4) << r.out;
  EXPECT_EQ(count(r.out, "--integrator mis --sampler sobol"), 1) << r.out;
  EXPECT_EQ(count(r.out, "\nground truth  --integrator reference  (4 × 16 spp"), 1) << r.out;
}

// The ground truth follows --spp (4 ×, over its replicates) unless --reference-spp says otherwise,
// and its render time is a line of its own, printed before any technique's.
TEST(Verify, TheGroundTruthIsFourTimesSppOnItsOwnLine) {
  const Scene scene = loadSceneByPathOrName("cornell-box");
  VerifyArgs args;
  for (int spp : {64, 512, 2048}) {
    args.spp = spp;
    const VerifyPlan plan = verifyPlan(scene, args);
    const VerifyReference& truth = plan.references.at(0);
    EXPECT_EQ(truth.settings.spp * truth.replicates, 4 * spp);
    EXPECT_EQ(truth.replicates, 64);
  }
  args.referenceSpp = 640;
  const VerifyReference truth = verifyPlan(scene, args).references.at(0);
  EXPECT_EQ(truth.settings.spp * truth.replicates, 640);
  const CliResult r = run({"verify", "cornell-box", "--size", "8", "--spp", "16",
                           "--reference-replicates", "4", "--vary", "integrator=nee"});
  EXPECT_NE(r.code, 2) << r.err;
  const std::vector<std::string> out = lines(r.out);
  const auto truthLine = std::find_if(out.begin(), out.end(), [](const std::string& l) {
    return l.rfind("ground truth  --integrator reference  (4 × 16 spp, independent)  (", 0) == 0;
  });
  ASSERT_NE(truthLine, out.end()) << r.out;
  const auto techniqueLine = std::find_if(out.begin(), out.end(), [](const std::string& l) {
    return l.find("  --integrator nee  (") != std::string::npos;
  });
  EXPECT_LT(truthLine, techniqueLine) << r.out;
}

// A reference that cannot resolve the scene: veach-mis at 4 spp per replicate sees the small
// lights through the glossy plates too rarely. Nothing fails; the verdict says what to run.
TEST(Verify, AnUnresolvedReferenceIsInconclusiveWithExitThree) {
  const CliResult r = run({"verify", "veach-mis", "--size", "32", "--block", "8", "--spp", "16",
                           "--vary", "integrator=nee"});
  EXPECT_EQ(r.code, 3) << r.out << r.err;
  EXPECT_EQ(count(r.out, "INCONCLUSIVE  --integrator nee"), 1) << r.out;
  EXPECT_NE(r.out.find("verdict: INCONCLUSIVE"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--reference-spp "), std::string::npos) << r.out;
  // Each suggestion is a count the run can take: whole replicates (64 of the ground truth, 8 of
  // the technique), since a count is split evenly over them rounding down — a suggested 515 spp
  // would have run 8 × 64 = 512 again.
  auto suggested = [&](const std::string& flag) {
    std::vector<long> counts;
    for (size_t at = r.out.find(flag); at != std::string::npos; at = r.out.find(flag, at + 1))
      counts.push_back(std::stol(r.out.substr(at + flag.size())));
    return counts;
  };
  for (const auto& [flag, replicates] :
       {std::pair<std::string, long>{"--reference-spp ", 64}, {" --spp ", 8}}) {
    const std::vector<long> counts = suggested(flag);
    EXPECT_FALSE(counts.empty()) << flag << r.out;
    for (long n : counts) EXPECT_EQ(n % replicates, 0) << flag << n;
  }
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
  // 100 spp over 8 replicates is 12 per replicate: not a square, which `stratified` needs.
  const CliResult split =
      run({"verify", "cornell-box", "--size", "8", "--vary", "sampler=stratified", "--spp", "100"});
  EXPECT_EQ(split.code, 2);
  EXPECT_NE(split.err.find("12 spp per replicate"), std::string::npos) << split.err;
}

std::vector<std::string> smallStudy(const std::string& dir, const std::string& seeds) {
  return {"study",
          "cornell-box",
          "--size",
          "16",
          "--spp",
          "1,4,16",
          "--seeds",
          seeds,
          "--reference-spp",
          "64",
          "--vary",
          "integrator=bsdf,mis",
          "-o",
          dir};
}

TEST(Study, WritesItsRowsAReportAndAPageABrowserRenders) {
  const std::string dir = test::makeTempDir() + "/study";
  const CliResult r = run(smallStudy(dir, "2"));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = csvRows(dir + "/results.csv");
  ASSERT_EQ(rows.size(), 2u * 3 * 2);  // techniques × budgets × seeds
  // Provenance in all three: the version, the machine, the command line.
  for (const char* file : {"results.csv", "report.md", "index.html"}) {
    const std::string text = readText(dir + "/" + file);
    for (const char* what : {"strata 0.", "cores", "study cornell-box --size 16"})
      EXPECT_NE(text.find(what), std::string::npos) << file << " lacks " << what;
  }
  std::map<std::string, int> lastSpp;
  for (const auto& row : rows) {
    EXPECT_TRUE(std::isfinite(std::stod(row.at("relmse")))) << row.at("technique");
    EXPECT_GT(std::stod(row.at("seconds")), 0);
    EXPECT_EQ(row.at("integrator"), row.at("technique").substr(row.at("technique").rfind(' ') + 1));
    const int spp = std::stoi(row.at("spp"));
    EXPECT_EQ(spp, std::stoi(row.at("budget")));
    if (row.at("seed") == "1") {  // budgets ascend within a technique
      EXPECT_GT(spp, lastSpp[row.at("technique")]);
      lastSpp[row.at("technique")] = spp;
    }
  }
  for (const char* file :
       {"report.md", "index.html", "plots/error-vs-spp.png", "plots/error-vs-seconds.png",
        "images/ground-truth.png", "images/integrator-mis.png", "images/integrator-mis-error.png"})
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + file)) << file;

  // A real browser: every image decodes (2 plots, the comparison viewer, the colour bar, and image,
  // crop and error map per technique), no script error; and the screenshot is not blank.
  ASSERT_TRUE(std::filesystem::exists(kChromium)) << "chromium is missing: make deps";
  std::vector<std::string> chromium = {kChromium};
  chromium.insert(chromium.end(), std::begin(kChromiumFlags), std::end(kChromiumFlags));
  auto withArgs = [&](std::initializer_list<std::string> more) {
    std::vector<std::string> args = chromium;
    args.insert(args.end(), more);
    return args;
  };
  const std::string page = "file://" + dir + "/index.html";
  const std::string dom = runProgram(withArgs({"--dump-dom", page}));
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      dom, m,
      std::regex(R"re(data-images-ok="(\d+)" data-images-failed="(\d+)" data-errors="(\d+)")re")))
      << dom.substr(0, 400);
  EXPECT_EQ(std::stoi(m[1]), 2 + 1 + 1 + 3 * 2);  // and the colour bar of the relMSE maps
  EXPECT_EQ(std::stoi(m[2]), 0);
  EXPECT_EQ(std::stoi(m[3]), 0);
  const std::string shot = dir + "/screenshot.png";
  runProgram(withArgs({"--window-size=1200,1600", "--screenshot=" + shot, page}));
  int w = 0, h = 0, channels = 0;
  unsigned char* pixels = stbi_load(shot.c_str(), &w, &h, &channels, 3);
  ASSERT_NE(pixels, nullptr) << "no screenshot";
  size_t dark = 0;
  for (int i = 0; i < w * h; ++i)
    dark += pixels[3 * i] + pixels[3 * i + 1] + pixels[3 * i + 2] < 300;
  stbi_image_free(pixels);
  EXPECT_EQ(w, 1200);
  EXPECT_GT(dark, size_t(w) * h / 100) << "the page rendered nearly blank";
}

// Ctrl-C on the real process keeps the rows finished so far; the same command continues and adds
// only the missing ones (a line torn by a kill is dropped and redone); other arguments are refused.
TEST(Study, ContinuesAfterAnInterruptWithOnlyTheMissingRows) {
  const std::string dir = test::makeTempDir() + "/study";
  pid_t pid;
  std::vector<std::string> args = smallStudy(dir, "100");
  ASSERT_EQ(test::spawnStrata(args, &pid), 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (
      std::chrono::steady_clock::now() < deadline &&
      (!std::filesystem::exists(dir + "/results.csv") || csvLines(dir + "/results.csv").size() < 6))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  kill(pid, SIGINT);
  EXPECT_EQ(test::waitExitCode(pid), 130);
  const std::vector<std::string> before = csvLines(dir + "/results.csv");
  ASSERT_GE(before.size(), 6u);
  ASSERT_LT(before.size(), 1u + 2 * 3 * 100) << "the study finished before the interrupt";
  {
    std::ofstream torn(dir + "/results.csv", std::ios::app);
    torn << "\"--integrator bsdf\",integrator-bsdf,3";  // no newline: a kill mid-append
  }
  const CliResult resumed = run(args);
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_NE(resumed.err.find(std::to_string(before.size() - 1) + " of 600 renders already done"),
            std::string::npos)
      << resumed.err;
  const std::vector<std::string> after = csvLines(dir + "/results.csv");
  ASSERT_EQ(after.size(), 1u + 2 * 3 * 100);
  for (size_t i = 0; i < before.size(); ++i) EXPECT_EQ(after[i], before[i]) << "row " << i;
  std::set<std::string> keys;
  for (const auto& row : csvRows(dir + "/results.csv"))
    keys.insert(row.at("technique") + row.at("budget") + "/" + row.at("seed"));
  EXPECT_EQ(keys.size(), 2u * 3 * 100) << "a row rendered twice";

  args[args.size() - 3] = "integrator=nee";  // another study in the same directory
  const CliResult other = run(args);
  EXPECT_EQ(other.code, 2);
  EXPECT_NE(other.err.find("study.json"), std::string::npos) << other.err;
}

// Ctrl-C as a terminal sends it, to the whole process group, while study-report.py runs (it has
// made plots/, so it is inside its main): strata exits 130 and says the rows are kept, every row
// is in results.csv, and no Python traceback reaches the user.
TEST(Study, CtrlCDuringTheReportExits130AndKeepsTheRows) {
  const std::string dir = test::makeTempDir() + "/study";
  const std::string errPath = dir + ".err";
  std::vector<std::string> all = {STRATA_BINARY};
  for (const std::string& a : smallStudy(dir, "1")) all.push_back(a);
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETPGROUP);  // its own group, as a shell job
  posix_spawnattr_setpgroup(&attributes, 0);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, errPath.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, STRATA_BINARY, &actions, &attributes, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attributes);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (std::chrono::steady_clock::now() < deadline && !std::filesystem::exists(dir + "/plots"))
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  kill(-pid, SIGINT);
  EXPECT_EQ(test::waitExitCode(pid), 130);
  EXPECT_FALSE(std::filesystem::exists(dir + "/index.html")) << "the report finished first";
  EXPECT_EQ(csvRows(dir + "/results.csv").size(), 2u * 3 * 1);  // techniques × budgets × seeds
  const std::string err = readText(errPath);
  EXPECT_NE(err.find("interrupted while making the report"), std::string::npos) << err;
  EXPECT_EQ(err.find("Traceback"), std::string::npos) << err;
}

// compare prints z only from variance layers that are error bars (metadata strata:sampler,
// strata:replicates), and warns when the two files render different scenes.
TEST(Compare, NoZFromACorrelatedSamplersVarianceAndAWarningForTwoScenes) {
  const std::string dir = test::makeTempDir();
  const auto render = [&](const std::string& scene, const std::string& sampler,
                          const std::string& seed) {
    const std::string path = dir + "/" + scene + "-" + sampler + seed + ".exr";
    const CliResult r = run({"render", scene, "--spp", "4", "--width", "8", "--height", "8",
                             "--sampler", sampler, "--seed", seed, "--quiet", "-o", path});
    EXPECT_EQ(r.code, 0) << r.err;
    return path;
  };
  const std::string a = render("cornell-box", "independent", "1"),
                    b = render("cornell-box", "independent", "2"),
                    qmc = render("cornell-box", "sobol", "1"),
                    other = render("furnace", "independent", "1");
  const CliResult honest = run({"compare", a, b});
  EXPECT_EQ(honest.code, 0) << honest.err;
  EXPECT_NE(honest.out.find("\nz "), std::string::npos) << honest.out;
  EXPECT_EQ(honest.err, "");
  const CliResult correlated = run({"compare", qmc, b});
  EXPECT_EQ(correlated.code, 0) << correlated.err;
  EXPECT_EQ(correlated.out.find("\nz "), std::string::npos) << correlated.out;
  EXPECT_NE(correlated.err.find("not an error bar"), std::string::npos) << correlated.err;
  const CliResult scenes = run({"compare", a, other});
  EXPECT_NE(scenes.err.find("renders scene cornell-box"), std::string::npos) << scenes.err;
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
