#include "strata/cli/study_command.h"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "strata/cli/cli.h"
#include "strata/cli/python_script.h"
#include "strata/cli/signals.h"
#include "strata/cli/technique_options.h"
#include "strata/core/atomic_file.h"
#include "strata/core/error.h"
#include "strata/distributed/distributed_render.h"
#include "strata/distributed/mpi.h"
#include "strata/driver/checkpoint.h"
#include "strata/driver/renderer.h"
#include "strata/image/compare.h"
#include "strata/image/image.h"
#include "strata/render/render_scene.h"
#include "strata/samplers/registry.h"
#include "strata/scene/loader.h"
#include "strata_commit.h"  // STRATA_GIT_COMMIT, generated (cmake/GitCommit.cmake)

namespace strata {

namespace fs = std::filesystem;

namespace {

struct Technique {
  std::string label, slug;
  Settings settings;
};

struct Budget {
  bool time;     // seconds, else spp
  double value;  // spp or seconds
  std::string text() const {
    return time ? fmt::format("{:g}", value) : fmt::format("{}", int(value));
  }
};

// "--integrator nee --sampler sobol" → "integrator-nee_sampler-sobol": a file name.
std::string slugOf(const std::vector<std::string>& flags) {
  std::string slug;
  for (const std::string& f : flags) {
    std::string part = f.rfind("--", 0) == 0 ? f.substr(2) : f;
    for (char& c : part)
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.') c = '-';
    slug += (slug.empty() ? "" : (f.rfind("--", 0) == 0 ? "_" : "-")) + part;
  }
  return slug.empty() ? "defaults" : slug;
}

std::string settingText(const SettingValue& v) {
  if (const bool* b = std::get_if<bool>(&v.value)) return *b ? "on" : "off";
  if (const int64_t* i = std::get_if<int64_t>(&v.value)) return std::to_string(*i);
  return std::get<std::string>(v.value);
}

// Every setting is a column, except spp and seed: the row's own columns hold them.
bool isSettingColumn(const SettingValue& v) { return v.name != "spp" && v.name != "seed"; }

// The rows already in results.csv (whole lines: a line torn by a kill during its append is left
// out), and their keys: technique, budget and seed.
struct FinishedRows {
  std::set<std::string> keys;
  std::string lines;
};
FinishedRows finishedRows(const std::string& csvPath) {
  FinishedRows rows;
  std::ifstream in(csvPath);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    if (line.size() < 3 || line.front() != '"') continue;
    const size_t close = line.find('"', 1);
    if (close == std::string::npos) continue;
    std::vector<std::string> fields;
    std::stringstream rest(line.substr(close + 2));
    for (std::string f; std::getline(rest, f, ',');) fields.push_back(f);
    if (fields.size() < 10 || in.eof()) continue;  // slug, seed, kind, budget, spp, …, efficiency
    rows.keys.insert(line.substr(1, close - 1) + "|" + fields[2] + "|" + fields[3] + "|" +
                     fields[1]);
    rows.lines += line + "\n";
  }
  return rows;
}

std::string rowKey(const Technique& t, const Budget& b, int seed) {
  return t.label + "|" + (b.time ? "seconds" : "spp") + "|" + b.text() + "|" + std::to_string(seed);
}

std::string progressBar(size_t done, size_t total) {
  const size_t width = 24, filled = total ? done * width / total : width;
  return "[" + std::string(filled, '#') + std::string(width - filled, '.') + "]";
}

std::string duration(double seconds) {
  const auto s = static_cast<long>(std::lround(seconds));
  return fmt::format("{}:{:02}", s / 60, s % 60);
}

// The study's identity: the arguments that shape its rows, and every technique's settings as
// they resolve (a default that changed between versions must not mix into one study).
nlohmann::json identity(const StudyArgs& args, const Scene& scene,
                        const std::vector<Technique>& techniques) {
  nlohmann::json settings = nlohmann::json::array();
  for (const Technique& t : techniques) {
    std::string text;
    for (const SettingValue& v : describeSettings(t.settings))
      text += std::string(v.name) + "=" + settingText(v) + " ";
    settings.push_back(text);
  }
  return {{"scene", args.lab.scene},
          {"settings", settings},
          {"scene_hash", fmt::format("{:016x}", scene.contentHash)},
          {"vary", args.lab.vary},
          {"spp", args.spp},
          {"time", args.times},
          {"seeds", args.seeds},
          {"size", args.lab.size},
          {"reference", args.referencePath.empty() ? nlohmann::json{{"spp", args.referenceSpp}}
                                                   : nlohmann::json{{"file", args.referencePath}}}};
}

Image referenceImage(const StudyArgs& args, const RenderScene& base, int width, int height,
                     int maxDepth) {
  const Scene& scene = base.scene();
  if (!args.referencePath.empty()) {
    if (mpi::rank() != 0) return {};  // rank 0's is broadcast (studyCommand)
    Image ref = readExr(args.referencePath);
    if (ref.width != width || ref.height != height)
      throw InputError(args.referencePath, "",
                       fmt::format("is {}x{}, the study renders {}x{} (--size {})", ref.width,
                                   ref.height, width, height, args.lab.size));
    // Its variance layer is subtracted from every error (compare.h), so it must be honest: s²/n
    // of independent samples, or the spread of replicates. Any other is dropped (the reference is
    // then taken as exact, which overstates small errors rather than hiding them).
    if (!ref.variance.empty() && !varianceIsErrorBar(ref)) {
      fmt::print(stderr,
                 "strata: warning: {}: its variance layer is not from independent samples or "
                 "replicates; the reference is taken as exact\n",
                 args.referencePath);
      ref.variance.clear();
    }
    return ref;
  }
  TechniqueArgs t;
  t.integrator = "mis";
  t.sampler = "independent";
  t.maxDepth = maxDepth;
  Settings s = withTechnique(scene, t);
  s.width = width, s.height = height, s.spp = args.referenceSpp, s.seed = 1'000'003;
  const std::string path = args.outDir + fmt::format("/ground-truth-{:016x}-{}spp.exr",
                                                     renderFingerprint(scene, s), s.spp);
  // Under mpirun rank 0 alone reads and writes files; every rank renders the ground truth.
  const bool acrossRanks = mpi::size() > 1, leader = mpi::rank() == 0;
  std::vector<char> cached(1, leader && fs::exists(path));
  if (acrossRanks) mpi::broadcast(cached, 0);
  if (cached[0]) return leader ? readExr(path) : Image{};
  if (leader)
    fmt::print(stderr,
               "study: the ground truth (the reference technique mis, independent, {} spp)…\n",
               s.spp);
  const RenderScene rs(base, s);
  RenderControl control;
  control.threads = args.lab.threads.value_or(0);
  control.stop = &gStopRequested;
  if (!leader) {
    if (serveRenderAcrossRanks(rs, {0, uint64_t(s.spp)}, control))
      throw std::runtime_error("interrupted");
    return {};
  }
  Film film(width, height);
  const RenderStats stats = acrossRanks ? renderAcrossRanks(rs, film, {0, uint64_t(s.spp)}, control)
                                        : render(rs, film, control);
  if (stats.interrupted) throw std::runtime_error("interrupted");
  const Image image = imageFromFilm(film);
  writeImage(image, path);
  return image;
}

// Rank 0's image on every rank (the ground truth every row is judged against).
void broadcastImage(Image& image) {
  std::vector<char> bytes;
  if (mpi::rank() == 0) {
    const uint64_t header[3] = {uint64_t(image.width), uint64_t(image.height),
                                uint64_t(image.variance.size())};
    bytes.resize(sizeof header + (image.rgb.size() + image.variance.size()) * sizeof(float));
    std::memcpy(bytes.data(), header, sizeof header);
    std::memcpy(bytes.data() + sizeof header, image.rgb.data(), image.rgb.size() * sizeof(float));
    std::memcpy(bytes.data() + sizeof header + image.rgb.size() * sizeof(float),
                image.variance.data(), image.variance.size() * sizeof(float));
  }
  mpi::broadcast(bytes, 0);
  if (mpi::rank() == 0) return;
  uint64_t header[3];
  std::memcpy(header, bytes.data(), sizeof header);
  image = Image{};
  image.width = int(header[0]), image.height = int(header[1]);
  image.rgb.resize(size_t(header[0] * header[1] * 3));
  image.variance.resize(size_t(header[2]));
  std::memcpy(image.rgb.data(), bytes.data() + sizeof header, image.rgb.size() * sizeof(float));
  std::memcpy(image.variance.data(),
              bytes.data() + sizeof header + image.rgb.size() * sizeof(float),
              image.variance.size() * sizeof(float));
}

}  // namespace

CLI::App* addStudyCommand(CLI::App& app, StudyArgs& args) {
  CLI::App* study = app.add_subcommand(
      "study",
      "error against samples and time: render every technique of the --vary axes at every budget "
      "for several seeds against a ground truth; results.csv, report.md and index.html in DIR");
  addLabOptions(study, args.lab);
  study->add_option("-o,--output", args.outDir, "the study's directory (created if missing)")
      ->required();
  CLI::Option* spp = study->add_option("--spp", args.spp, "budgets in samples per pixel: 1,4,16,64")
                         ->delimiter(',')
                         ->check(CLI::Range(1, 1 << 20));
  study->add_option("--time", args.times, "budgets in seconds of rendering: 0.5,1,2,4")
      ->delimiter(',')
      ->check(CLI::Range(1e-3, 1e5))
      ->excludes(spp);
  study
      ->add_option("--seeds", args.seeds,
                   "renders per technique and budget, with seeds 1..K: the confidence intervals "
                   "(default 4)")
      ->check(CLI::Range(1, 1000));
  study->add_option("--reference", args.referencePath,
                    "the ground truth image (.exr, the study's size); default: rendered by the "
                    "reference technique mis with independent samples at --reference-spp, cached "
                    "in DIR");
  study
      ->add_option("--reference-spp", args.referenceSpp,
                   "samples per pixel of the default ground truth (default 1024)")
      ->check(CLI::Range(1, 1 << 20));
  study->add_flag("--no-report", args.noReport,
                  "only the renders and results.csv (no report.md, index.html, plots)");
  return study;
}

namespace {

// Step 1: the output directory (its parent must exist) with images/ in it.
void makeStudyDirectory(const StudyArgs& args) {
  const fs::path parent = fs::path(args.outDir).parent_path();
  std::error_code ec;
  if (!parent.empty() && !fs::is_directory(parent, ec))
    throw InputError(args.outDir, "", "its parent directory does not exist");
  fs::create_directories(fs::path(args.outDir) / "images", ec);
  if (ec) throw InputError(args.outDir, "", "cannot create the directory: " + ec.message());
}

// Step 2: the budgets, ascending, and the techniques, each checked against every budget.
std::vector<Budget> studyBudgets(const StudyArgs& args) {
  std::vector<Budget> budgets;
  for (int s : args.spp) budgets.push_back({false, double(s)});
  for (double t : args.times) budgets.push_back({true, t});
  std::sort(budgets.begin(), budgets.end(),
            [](const Budget& a, const Budget& b) { return a.value < b.value; });
  return budgets;
}

std::vector<Technique> studyTechniques(const Scene& scene, const StudyArgs& args,
                                       const std::vector<Budget>& budgets) {
  std::vector<Technique> techniques;
  for (const VariedTechnique& v : variedTechniques(scene, args.lab)) {
    for (const Budget& b : budgets) {
      const int spp = b.time ? kMaxSpp : int(b.value);
      if (const auto problem = samplerConfigProblem(
              v.settings.sampler, {0, spp, {v.settings.width, v.settings.height}}))
        throw InputError(
            "--vary " + v.label, "",
            fmt::format("the {} sampler {}{}", v.settings.sampler, *problem,
                        b.time ? " (time budgets need a sampler without a fixed spp)" : ""));
    }
    techniques.push_back({v.label, slugOf(v.flags), v.settings});
  }
  const int maxDepth = techniques.front().settings.maxDepth;
  for (const Technique& t : techniques)
    if (t.settings.maxDepth != maxDepth)
      throw InputError("--vary", "",
                       "every technique of a study must share max-depth (one ground truth)");
  return techniques;
}

// Step 3: study.json — written for a new study, and the same arguments to continue one.
void checkIdentity(const StudyArgs& args, const Scene& scene,
                   const std::vector<Technique>& techniques) {
  const std::string identityPath = args.outDir + "/study.json";
  const nlohmann::json id = identity(args, scene, techniques);
  if (!fs::exists(identityPath)) {
    writeFileAtomically(identityPath, id.dump(2) + "\n");
    return;
  }
  std::ifstream in(identityPath);
  const nlohmann::json old = nlohmann::json::parse(in, nullptr, false);
  if (old != id)
    throw InputError(identityPath, "",
                     "holds a study with other arguments; use another -o DIR, or the same "
                     "arguments to continue it");
}

// Where the rows came from, as results.csv's first lines ("# key: value"): readers skip them.
std::string provenance(const StudyArgs& args) {
  std::string cpu = "unknown";
  std::ifstream cpuinfo("/proc/cpuinfo");
  for (std::string line; std::getline(cpuinfo, line);)
    if (line.rfind("model name", 0) == 0 && line.find(':') != std::string::npos) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  const std::time_t now = std::time(nullptr);
  char date[32];
  std::strftime(date, sizeof date, "%Y-%m-%d %H:%M:%S UTC", std::gmtime(&now));
  const unsigned cores = std::thread::hardware_concurrency();
  return fmt::format(
      "# version: strata {} ({})\n# date: {}\n# machine: {}, {} cores; threads: {}\n"
      "# command: {}\n",
      STRATA_VERSION, STRATA_GIT_COMMIT, date, cpu, cores,
      args.lab.threads ? std::to_string(*args.lab.threads) : fmt::format("all ({})", cores),
      args.commandLine.empty() ? "(not recorded)" : args.commandLine);
}

// Step 4: results.csv's provenance and header over the rows already finished.
std::string csvHeader(const Technique& first) {
  std::string header =
      "technique,slug,seed,budget_kind,budget,spp,seconds,samples,mse,relmse,efficiency";
  for (const SettingValue& c : describeSettings(first.settings))
    if (isSettingColumn(c)) header += "," + std::string(c.name);
  return header;
}

// Step 5: one render of the study, its row.
struct StudyRender {
  bool interrupted;
  std::string row;
  double relMse, seconds;
  Image image;
};
void writeRowImages(const StudyArgs& args, const Technique& t, const Image& image,
                    const Image& groundTruth) {
  writeImage(image, args.outDir + "/images/" + t.slug + ".png");
  writeImage(relMseHeatmap(image, groundTruth), args.outDir + "/images/" + t.slug + "-error.png");
}
StudyRender renderRow(const StudyArgs& args, const RenderScene& base, const Technique& t,
                      const Budget& b, int seed, const Image& groundTruth) {
  Settings s = t.settings;
  s.seed = seed;
  s.spp = b.time ? kMaxSpp : int(b.value);
  RenderControl control;
  control.threads = args.lab.threads.value_or(0);
  control.stop = &gStopRequested;
  if (b.time) {
    control.timeBudgetSeconds = b.value;
    control.maxSamplesPerPass = 1;
  }
  const RenderScene rs(base, s);
  Film film(s.width, s.height);
  const RenderStats stats = render(rs, film, control);
  if (stats.interrupted) return {true, "", 0, 0, {}};
  const Image image = imageFromFilm(film);
  const DebiasedError e = debiasedError(image, groundTruth);
  const double efficiency = e.relMse > 0 && stats.seconds > 0 ? 1 / (e.relMse * stats.seconds) : 0;
  std::string row = fmt::format("\"{}\",{},{},{},{},{},{:.6g},{},{:.9g},{:.9g},{:.9g}", t.label,
                                t.slug, seed, b.time ? "seconds" : "spp", b.text(), stats.spp,
                                stats.seconds, stats.samples, e.mse, e.relMse, efficiency);
  for (const SettingValue& c : describeSettings(s))
    if (isSettingColumn(c)) row += "," + settingText(c);
  return {false, row, e.relMse, stats.seconds, image};
}

void appendRow(const std::string& csvPath, const std::string& row) {
  std::ofstream out(csvPath, std::ios::app);
  out << row << '\n';
  out.flush();
  if (!out) throw std::runtime_error("cannot append to " + csvPath);
}

// Step 6: report.md, index.html and plots/ by scripts/study-report.py. Ctrl-C reaches the script
// (the shell runs it in our process group) and it exits 130; the rows stay.
int runReport(const StudyArgs& args, size_t total) {
  try {
    runPythonScript(scriptPath("study-report.py"), {args.outDir}, args.outDir);
  } catch (const ScriptInterrupted&) {
    fmt::print(stderr,
               "study: interrupted while making the report; every row is in {}/results.csv — "
               "rerun the same command to make it\n",
               args.outDir);
    return kExitInterrupted;
  }
  fmt::print("study: {} renders; {}/report.md, {}/index.html\n", total, args.outDir, args.outDir);
  return kExitOk;
}

// One render of the study, in the order of the loops (budget, seed, technique).
struct Job {
  const Technique* technique;
  const Budget* budget;
  int seed;
  bool writesImages;  // the largest budget's first seed shows its images
};

// Rank 0's bookkeeping of finished rows: appended to results.csv in the jobs' order (a row the
// order has not reached yet waits), with the progress line.
struct RowLog {
  const StudyArgs& args;
  const std::vector<Job>& jobs;
  const Image& groundTruth;
  std::string csvPath;
  size_t total, finished;
  size_t next = 0, renderedNow = 0;
  double renderSeconds = 0;
  std::map<size_t, StudyRender> waiting;

  void add(size_t job, StudyRender r) {
    if (jobs[job].writesImages) writeRowImages(args, *jobs[job].technique, r.image, groundTruth);
    waiting.emplace(job, std::move(r));
    for (auto it = waiting.find(next); it != waiting.end(); it = waiting.find(++next)) {
      appendRow(csvPath, it->second.row);
      report(jobs[next], it->second);
      waiting.erase(it);
    }
  }
  // An interrupted study keeps every finished row, in order but with gaps.
  void flush() {
    for (auto& [job, r] : waiting) {
      appendRow(csvPath, r.row);
      report(jobs[job], r);
    }
    waiting.clear();
  }
  void report(const Job& j, const StudyRender& r) {
    ++finished, ++renderedNow;
    renderSeconds += r.seconds;
    const double eta = renderSeconds / double(renderedNow) * double(total - finished);
    fmt::print(stderr, "study {} {}/{}  {}  {} {}  seed {}: relMSE {:.4g} ({:.2f} s)  ETA {}\n",
               progressBar(finished, total), finished, total, j.technique->label, j.budget->text(),
               j.budget->time ? "s" : "spp", j.seed, r.relMse, r.seconds, duration(eta));
  }
};

// A row rendered by another rank, for rank 0: job, interrupted, relMSE, seconds, the row and
// (for the rows that show them) the image.
constexpr int kRowTag = 11, kRankFinishedTag = 12;
std::vector<char> encodeRow(size_t job, const StudyRender& r, bool withImage) {
  std::vector<char> bytes;
  auto put = [&](const void* p, size_t n) {
    const size_t at = bytes.size();
    bytes.resize(at + n);
    if (n > 0) std::memcpy(bytes.data() + at, p, n);
  };
  const uint64_t header[4] = {job, r.interrupted, r.row.size(), withImage ? r.image.rgb.size() : 0};
  put(header, sizeof header);
  put(&r.relMse, sizeof r.relMse);
  put(&r.seconds, sizeof r.seconds);
  put(r.row.data(), r.row.size());
  if (withImage) put(r.image.rgb.data(), r.image.rgb.size() * sizeof(float));
  return bytes;
}
std::pair<size_t, StudyRender> decodeRow(const std::vector<char>& bytes, int width, int height) {
  uint64_t header[4];
  size_t at = 0;
  auto get = [&](void* p, size_t n) {
    if (at + n > bytes.size()) throw std::runtime_error("a truncated row between ranks");
    std::memcpy(p, bytes.data() + at, n);
    at += n;
  };
  get(header, sizeof header);
  StudyRender r{header[1] != 0, std::string(header[2], '\0'), 0, 0, {}};
  get(&r.relMse, sizeof r.relMse);
  get(&r.seconds, sizeof r.seconds);
  get(r.row.data(), r.row.size());
  if (header[3] > 0) {
    r.image.width = width, r.image.height = height;
    r.image.rgb.resize(header[3]);
    get(r.image.rgb.data(), header[3] * sizeof(float));
  }
  return {size_t(header[0]), std::move(r)};
}

}  // namespace

int studyCommand(const StudyArgs& args) {
  if (args.spp.empty() && args.times.empty())
    throw InputError("--spp/--time", "", "give the budgets: --spp 1,4,16 or --time 0.5,1,2");
  // Under mpirun (distributed/) every rank loads the scene and renders; rank 0 alone reads and
  // writes the study's directory and prints.
  const bool acrossRanks = mpi::size() > 1, leader = mpi::rank() == 0;
  const Scene scene = loadSceneByPathOrName(args.lab.scene);
  if (leader) makeStudyDirectory(args);
  const std::vector<Budget> budgets = studyBudgets(args);
  const std::vector<Technique> techniques = studyTechniques(scene, args, budgets);
  if (leader) checkIdentity(args, scene, techniques);
  const Settings& front = techniques.front().settings;
  if (leader && args.referencePath.empty() && !args.spp.empty() &&
      args.referenceSpp <= *std::max_element(args.spp.begin(), args.spp.end()))
    fmt::print(stderr,
               "strata: warning: --reference-spp {}: the ground truth has no more samples than the "
               "largest budget; its own variance, subtracted from every error, may leave a "
               "debiased relMSE at or below 0 there\n",
               args.referenceSpp);

  // The scene's ray-query structure, built once and shared by every render of the study.
  const RenderScene base(scene, front);
  const SignalGuard signals;
  Image groundTruth;
  try {
    groundTruth = referenceImage(args, base, front.width, front.height, front.maxDepth);
  } catch (const std::runtime_error& e) {
    if (!gStopRequested) throw;
    if (leader)
      fmt::print(stderr,
                 "study: interrupted while rendering the ground truth; nothing else was done\n");
    return kExitInterrupted;
  }
  if (acrossRanks) broadcastImage(groundTruth);
  if (leader) writeImage(groundTruth, args.outDir + "/images/ground-truth.png");

  const std::string csvPath = args.outDir + "/results.csv";
  std::vector<Job> jobs;
  // The techniques of one budget and seed run back to back (A B A B …), so that a change in the
  // machine's load during the study falls on all of them alike: equal-time comparisons stay fair.
  for (const Budget& b : budgets)
    for (int seed = 1; seed <= args.seeds; ++seed)
      for (const Technique& t : techniques)
        jobs.push_back({&t, &b, seed, &b == &budgets.back() && seed == 1});
  // The jobs not yet in results.csv, by rank 0's reading of it.
  std::vector<char> todo(jobs.size(), 1);
  size_t finished = 0;
  if (leader) {
    const FinishedRows previous = finishedRows(csvPath);
    writeFileAtomically(csvPath,
                        provenance(args) + csvHeader(techniques.front()) + "\n" + previous.lines);
    for (size_t j = 0; j < jobs.size(); ++j)
      if (previous.keys.count(rowKey(*jobs[j].technique, *jobs[j].budget, jobs[j].seed)))
        todo[j] = 0, ++finished;
    if (finished > 0)
      fmt::print(stderr, "study: {} of {} renders already done, continuing\n", finished,
                 jobs.size());
  }
  if (acrossRanks) mpi::broadcast(todo, 0);
  std::vector<size_t> open;
  for (size_t j = 0; j < jobs.size(); ++j)
    if (todo[j]) open.push_back(j);

  // Rank r renders the open jobs r, r + K, r + 2K, …; the others send their rows to rank 0.
  const int ranks = mpi::size(), rank = mpi::rank();
  std::vector<Job> openJobs;
  for (size_t j : open) openJobs.push_back(jobs[j]);
  RowLog rows{args, openJobs, groundTruth, csvPath, jobs.size(), finished, 0, 0, 0, {}};
  bool interrupted = false;
  int ranksFinished = 1;
  auto receive = [&](const mpi::Message& m) {
    if (m.tag == kRankFinishedTag) {
      ++ranksFinished;
      return;
    }
    auto [job, r] = decodeRow(m.bytes, front.width, front.height);
    if (r.interrupted) return;
    rows.add(job, std::move(r));
  };
  // Each rank takes whole groups of a budget and seed (every technique of it, back to back), so
  // that an equal-time comparison never sets one host's renders against another's.
  const size_t group = techniques.size();
  for (size_t k = 0; k < openJobs.size() && !interrupted; ++k) {
    if ((open[k] / group) % size_t(ranks) != size_t(rank)) continue;
    const Job& j = openJobs[k];
    StudyRender r = renderRow(args, base, *j.technique, *j.budget, j.seed, groundTruth);
    interrupted = r.interrupted;
    if (!leader) {
      mpi::send(0, kRowTag, encodeRow(k, r, j.writesImages));
      continue;
    }
    if (!interrupted) rows.add(k, std::move(r));
    while (std::optional<mpi::Message> m = acrossRanks ? mpi::poll() : std::nullopt) receive(*m);
  }
  if (!leader) {
    mpi::send(0, kRankFinishedTag, {});
    return interrupted ? kExitInterrupted : kExitOk;
  }
  while (ranksFinished < ranks) receive(mpi::receive(mpi::kAnyRank));
  interrupted = interrupted || gStopRequested;
  rows.flush();
  if (interrupted) {
    fmt::print(stderr,
               "\nstudy: interrupted; {} of {} renders are in {} — rerun the same command to "
               "continue\n",
               rows.finished, jobs.size(), csvPath);
    return kExitInterrupted;
  }
  return args.noReport ? kExitOk : runReport(args, jobs.size());
}

}  // namespace strata
