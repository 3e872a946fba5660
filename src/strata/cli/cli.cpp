#include "strata/cli/cli.h"

#include <fmt/core.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <ctime>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "strata/cli/command_docs.h"
#include "strata/cli/mc_command.h"
#include "strata/cli/merge_command.h"
#include "strata/cli/output_path.h"
#include "strata/cli/render_command.h"
#include "strata/cli/study_command.h"
#include "strata/cli/verify_command.h"
#include "strata/cli/view_command.h"
#include "strata/core/error.h"
#include "strata/distributed/mpi.h"
#include "strata/image/compare.h"
#include "strata/image/image.h"
#include "strata/scene/builtin_scenes.h"
#include "strata/scene/printable.h"
#include "strata_commit.h"  // STRATA_GIT_COMMIT, generated (cmake/GitCommit.cmake)

#ifndef STRATA_VERSION
#define STRATA_VERSION "0.0.0"
#endif
#ifndef STRATA_BUILD_INFO
#define STRATA_BUILD_INFO "unknown build"
#endif

namespace strata {

namespace {

// Two renders of different scenes compare nothing: their strata:scene metadata says so.
void warnIfOtherScenes(const Image& a, const std::string& aPath, const Image& b,
                       const std::string& bPath) {
  const auto sa = a.metadata.find("scene"), sb = b.metadata.find("scene");
  if (sa == a.metadata.end() || sb == b.metadata.end() || sa->second == sb->second) return;
  const auto text = [](const MetadataValue& v) {
    return std::holds_alternative<std::string>(v) ? std::get<std::string>(v) : std::string("?");
  };
  fmt::print(stderr, "strata: warning: {} renders scene {}, {} renders scene {}\n", aPath,
             text(sa->second), bPath, text(sb->second));
}

int compareCommand(const std::string& testPath, const std::string& referencePath,
                   const std::string& heatmapPath) {
  if (!heatmapPath.empty()) checkOutputPath(heatmapPath, {".png"});
  Image test = readExr(testPath), reference = readExr(referencePath);
  warnIfOtherScenes(test, testPath, reference, referencePath);
  // A variance layer that is not an error bar gives no z: the error of that image is unknown.
  for (const auto& [image, path] : {std::pair{&test, testPath}, {&reference, referencePath}})
    if (!image->variance.empty() && !varianceIsErrorBar(*image)) {
      fmt::print(stderr,
                 "strata: warning: {}: its variance layer is s^2/n of a correlated sampler (see "
                 "strata:variance), not an error bar; no z-scores (render it with --replicates)\n",
                 path);
      test.variance.clear();
      reference.variance.clear();
    }
  const ImageComparison c = compareImages(test, reference, testPath);
  fmt::print("MSE     {:.6g}\n", c.mse);
  fmt::print("relMSE  {:.6g}   (mean of (t-r)^2 / (r^2 + {}))\n", c.relMse, kRelMseEpsilon);
  fmt::print("bias    R {:+.6g}  G {:+.6g}  B {:+.6g}   (mean of t-r)\n", c.bias[0], c.bias[1],
             c.bias[2]);
  if (c.hasZ)
    fmt::print(
        "z       R {:+.3f}  G {:+.3f}  B {:+.3f}   (bias / its standard error from the variance "
        "layers)\n",
        c.z[0], c.z[1], c.z[2]);
  if (!heatmapPath.empty()) {
    writeImage(relMseHeatmap(test, reference), heatmapPath);
    fmt::print(
        "heatmap {}: per-pixel relMSE, log colour scale: 1e-4 black, 1e-3 blue, 1e-2 "
        "magenta, 1e-1 orange, 1 yellow, 10 and above white\n",
        heatmapPath);
  }
  return kExitOk;
}

// CLI11's messages in strata's words, each naming the flag, the value and what is allowed
// (issue 23: "The following arguments were not expected: 1 --max-depth", "abc not in range",
// "Check maybe value in {none->0,…} OR {0,1,2} FAILED").
std::string parseErrorText(const CLI::ParseError& e, const std::string& command) {
  const std::string what = e.what();
  std::smatch m;
  static const std::regex range(R"((\S+): Value (.*) not in range (\S+) to (\S+))");
  static const std::regex members(R"((\S+): (.*) not in \{(.*)\})");
  static const std::regex mapped(R"((\S+): Check (.*) value in \{(.*)\} OR \{.*\} FAILED)");
  static const std::regex missing(R"((\S+): \d+ required \S+ (?:in \[(.*)\] )?missing)");
  static const std::regex extras(R"(The following arguments? (?:was|were) not expected: (.*))");
  if (std::regex_match(what, m, range))
    return fmt::format("{}: must be a number from {} to {}, got '{}'", m[1].str(), m[3].str(),
                       m[4].str(), printable(m[2].str()));
  if (std::regex_match(what, m, members) || std::regex_match(what, m, mapped)) {
    std::string allowed;  // "none->0,balance->1" or "mis,nee": the names
    std::stringstream list(m[3].str());
    for (std::string item; std::getline(list, item, ',');)
      allowed += (allowed.empty() ? "" : ", ") + item.substr(0, item.find("->"));
    return fmt::format("{}: unknown value '{}' (allowed: {})", m[1].str(), printable(m[2].str()),
                       allowed);
  }
  if (std::regex_match(what, m, missing))
    return fmt::format(
        "{}: needs a value{}", m[1].str(),
        m[2].matched ? " (from " + std::regex_replace(m[2].str(), std::regex(" - "), " to ") + ")"
                     : "");
  if (std::regex_match(what, m, extras)) {
    // CLI11 lists them last first.
    std::vector<std::string> words;
    std::stringstream list(m[1].str());
    for (std::string w; list >> w;) words.insert(words.begin(), w);
    std::string text;
    for (const std::string& w : words) text += (text.empty() ? "'" : " '") + printable(w) + "'";
    return fmt::format("unexpected argument{} {} (see 'strata {}--help')",
                       words.size() > 1 ? "s" : "", text, command.empty() ? "" : command + " ");
  }
  return printable(what);
}

}  // namespace

std::chrono::steady_clock::time_point processStartTime() {
  const auto now = std::chrono::steady_clock::now();
  std::ifstream in("/proc/self/stat");
  const std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // Field 22 is the start time since boot; fields count from after the command name, which is in
  // parentheses and may hold spaces.
  const size_t paren = stat.rfind(')');
  if (paren == std::string::npos) return now;
  std::istringstream fields(stat.substr(paren + 1));
  std::string field;
  for (int i = 3; i <= 22; ++i)
    if (!(fields >> field)) return now;
  timespec boot;
  if (clock_gettime(CLOCK_BOOTTIME, &boot) != 0) return now;
  const double age =
      double(boot.tv_sec) + 1e-9 * double(boot.tv_nsec) - std::stod(field) / sysconf(_SC_CLK_TCK);
  if (!(age >= 0)) return now;
  return now - std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                   std::chrono::duration<double>(age));
}

int runCli(int argc, char** argv, std::chrono::steady_clock::time_point start, ViewRunner view) {
  CLI::App app{"strata — a path tracer for studying variance reduction in Monte Carlo rendering"};
  app.set_version_flag("-V,--version", fmt::format("strata {} (commit {}, {})", STRATA_VERSION,
                                                   STRATA_GIT_COMMIT, STRATA_BUILD_INFO));
  app.require_subcommand(1);

  RenderArgs args;
  addRenderCommand(app, args);

  app.add_subcommand("scenes", "list the built-in scenes");
  McArgs mcArgs;
  addMcCommand(app, mcArgs);
  VerifyArgs verifyArgs;
  addVerifyCommand(app, verifyArgs);
  StudyArgs studyArgs;
  addStudyCommand(app, studyArgs);
  MergeArgs mergeArgs;
  addMergeCommand(app, mergeArgs);
  ViewArgs viewArgs;
  addViewCommand(app, viewArgs);

  std::string docsKind;
  app.add_subcommand("docs",
                     "print the man page (man) or a shell completion script (bash, zsh), "
                     "generated from these command definitions; make install installs them")
      ->add_option("kind", docsKind, "man | bash | zsh")
      ->required()
      ->check(CLI::IsMember({"man", "bash", "zsh"}));

  std::string compareTest, compareReference, heatmapPath;
  CLI::App* compare = app.add_subcommand(
      "compare",
      "compare an EXR with a reference EXR: MSE, relMSE = mean (t-r)^2/(r^2+0.01), per-channel "
      "mean bias and its z-score (when the test image carries a variance layer)");
  compare->add_option("test", compareTest, "the image under test (.exr)")->required();
  compare->add_option("reference", compareReference, "the reference image (.exr)")->required();
  compare->add_option("--heatmap", heatmapPath,
                      "write the per-pixel relMSE as a false-colour PNG (log scale 1e-4..10)");

  // CLI11 would answer a mistyped command with "A subcommand is required".
  std::string commands;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
    commands += (commands.empty() ? "" : ", ") + sub->get_name();
  if (argc < 2) {
    fmt::print(stderr, "strata: error: command line: no command given (commands: {}; see --help)\n",
               commands);
    return kExitBadInput;
  }
  const std::string first = argv[1];
  if (first.empty() || first[0] != '-') {
    bool known = false;
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
      known = known || sub->get_name() == first;
    if (!known) {
      fmt::print(stderr, "strata: error: command line: unknown command '{}' (commands: {})\n",
                 printable(first), commands);
      return kExitBadInput;
    }
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string command;
    for (const CLI::App* sub : app.get_subcommands()) command = sub->get_name();
    fmt::print(stderr, "strata: error: command line: {}\n", parseErrorText(e, command));
    return kExitBadInput;
  }

  try {
    if (app.got_subcommand("scenes")) {
      for (const std::string& name : builtinSceneNames()) fmt::print("{}\n", name);
      fmt::print("many-lights:N  (generated: N small lights, 1 <= N <= 65536)\n");
      fmt::print("many-lights-sun:N  (the same plus one large bright light)\n");
      return kExitOk;
    }
    if (app.got_subcommand("docs")) {
      if (docsKind == "man")
        fmt::print("{}", manPage(app, std::string("strata ") + STRATA_VERSION));
      if (docsKind == "bash") fmt::print("{}", bashCompletion(app, builtinSceneNames()));
      if (docsKind == "zsh") fmt::print("{}", zshCompletion(app, builtinSceneNames()));
      return kExitOk;
    }
    if (app.got_subcommand("mc")) return mcCommand(mcArgs);
    if (app.got_subcommand("verify")) return verifyCommand(verifyArgs);
    // Render and study run across the processes of an mpirun job (distributed/): MPI is
    // finalised after a command every rank finished; an error leaves without it, and mpirun ends
    // the job with that exit code.
    auto acrossRanks = [](const auto& command) {
      if (mpi::launchedAsOneOfMany()) mpi::init();
      const int code = command();
      if (code == kExitOk || code == kExitInterrupted) mpi::finalize();
      return code;
    };
    if (app.got_subcommand("study")) {
      for (int i = 0; i < argc; ++i) studyArgs.commandLine += (i ? " " : "") + std::string(argv[i]);
      return acrossRanks([&] { return studyCommand(studyArgs); });
    }
    if (app.got_subcommand("merge")) return mergeCommand(mergeArgs);
    if (app.got_subcommand("view")) return viewCommand(viewArgs, argv, view);
    if (app.got_subcommand("compare"))
      return compareCommand(compareTest, compareReference, heatmapPath);
    return acrossRanks([&] { return renderCommand(args, start); });
  } catch (const InputError& e) {
    // Every rank of an mpirun job meets the same bad input: rank 0 says it.
    if (mpi::rank() == 0) fmt::print(stderr, "strata: error: {}\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    fmt::print(stderr, "strata: internal error: {}\n", e.what());
    return kExitInternal;
  }
}

}  // namespace strata
