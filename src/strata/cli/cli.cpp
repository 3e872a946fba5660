#include "strata/cli/cli.h"

#include <fmt/core.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <ctime>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "strata/cli/command_docs.h"
#include "strata/cli/command_line.h"
#include "strata/cli/output_path.h"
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
  const Image test = readExr(testPath), reference = readExr(referencePath);
  warnIfOtherScenes(test, testPath, reference, referencePath);
  // A variance layer that is not an error bar gives no z: the error of that image is unknown.
  for (const auto& [image, path] : {std::pair{&test, testPath}, {&reference, referencePath}})
    if (varianceMisleads(*image)) {
      fmt::print(stderr,
                 "strata: warning: {}: its variance layer is s^2/n of a correlated sampler (see "
                 "strata:variance), not an error bar; no z-scores (render it with --replicates)\n",
                 path);
      break;
    }
  const ImageComparison c = compareWithHonestZ(test, reference, testPath);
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

  CommandArgs args;
  addCommands(app, args);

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
      if (args.docsKind == "man")
        fmt::print("{}", manPage(app, std::string("strata ") + STRATA_VERSION));
      if (args.docsKind == "bash") fmt::print("{}", bashCompletion(app, builtinSceneNames()));
      if (args.docsKind == "zsh") fmt::print("{}", zshCompletion(app, builtinSceneNames()));
      return kExitOk;
    }
    if (app.got_subcommand("mc")) return mcCommand(args.mc);
    if (app.got_subcommand("verify")) return verifyCommand(args.verify);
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
      for (int i = 0; i < argc; ++i)
        args.study.commandLine += (i ? " " : "") + std::string(argv[i]);
      return acrossRanks([&] { return studyCommand(args.study); });
    }
    if (app.got_subcommand("merge")) return mergeCommand(args.merge);
    if (app.got_subcommand("view")) return viewCommand(args.view, argv, view);
    if (app.got_subcommand("compare"))
      return compareCommand(args.compareTest, args.compareReference, args.heatmapPath);
    return acrossRanks([&] { return renderCommand(args.render, start); });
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
