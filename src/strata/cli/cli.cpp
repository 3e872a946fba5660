#include "strata/cli/cli.h"

#include <fmt/core.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <string>

#include "strata/cli/mc_command.h"
#include "strata/cli/output_path.h"
#include "strata/cli/render_command.h"
#include "strata/cli/study_command.h"
#include "strata/cli/verify_command.h"
#include "strata/core/error.h"
#include "strata/image/compare.h"
#include "strata/image/image.h"
#include "strata/scene/builtin_scenes.h"
#include "strata/scene/printable.h"

#ifndef STRATA_VERSION
#define STRATA_VERSION "0.0.0"
#endif

namespace strata {

namespace {

int compareCommand(const std::string& testPath, const std::string& referencePath,
                   const std::string& heatmapPath) {
  if (!heatmapPath.empty()) checkOutputPath(heatmapPath, kImageExtensions);
  const Image test = readExr(testPath);
  const Image reference = readExr(referencePath);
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
  if (!heatmapPath.empty()) writeImage(relMseHeatmap(test, reference), heatmapPath);
  return kExitOk;
}

}  // namespace

int runCli(int argc, char** argv) {
  const auto start = std::chrono::steady_clock::now();
  CLI::App app{"strata — a path tracer for studying variance reduction in Monte Carlo rendering"};
  app.set_version_flag("--version", std::string("strata ") + STRATA_VERSION);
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
    fmt::print(stderr, "strata: error: command line: {}\n", e.what());
    return kExitBadInput;
  }

  try {
    if (app.got_subcommand("scenes")) {
      for (const std::string& name : builtinSceneNames()) fmt::print("{}\n", name);
      fmt::print("many-lights:N  (generated: N small lights, 1 <= N <= 65536)\n");
      fmt::print("many-lights-sun:N  (the same plus one large bright light)\n");
      return kExitOk;
    }
    if (app.got_subcommand("mc")) return mcCommand(mcArgs);
    if (app.got_subcommand("verify")) return verifyCommand(verifyArgs);
    if (app.got_subcommand("study")) return studyCommand(studyArgs);
    if (app.got_subcommand("compare"))
      return compareCommand(compareTest, compareReference, heatmapPath);
    return renderCommand(args, start);
  } catch (const InputError& e) {
    fmt::print(stderr, "strata: error: {}\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    fmt::print(stderr, "strata: internal error: {}\n", e.what());
    return kExitInternal;
  }
}

}  // namespace strata
