// `strata study SCENE --vary KEY=V1,V2… (--spp 1,4,16 | --time 0.5,1,2) [--seeds K] -o DIR` —
// error against samples AND time, as a command. Renders the cartesian product of the --vary axes
// (any render switch, as `verify` takes them) at every budget for K seeds, and compares each
// render with a ground truth: the one given (--reference REF.exr), or one rendered by the reference
// technique `mis` with independent samples at --reference-spp, once, cached in DIR by a
// fingerprint of the scene and its settings. Writes, in DIR:
//   study.json       the study's arguments (a rerun with others is refused; the same continues)
//   results.csv      its provenance ("# version / date / machine / command: …" lines), then one
//                    row per render: every setting, seed, budget, spp, seconds, samples, MSE,
//                    relMSE (the ground truth's own variance subtracted), efficiency 1/(relMSE · s)
//   images/          per technique at the largest budget (seed 1): the image and its false-colour
//                    relMSE map; the ground truth
//   report.md, index.html, plots/   made by scripts/study-report.py (matplotlib): mean ± 95 % CI
//                    over seeds, fitted slopes, efficiency ratios, convergence plots, crops, and in
//                    the page an image comparison (flip, zoom); self-contained, no network.
// The scene is loaded and its ray-query structure built once for the whole study (RenderScene's
// sharing constructor). A progress line per render (done / total, ETA) on stderr. Ctrl-C keeps
// every finished row (each is appended whole and flushed); rerunning the same command does only the
// missing ones. Ctrl-C during the report exits 130 too, the rows kept.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

#include "strata/cli/technique_options.h"

namespace strata {

struct StudyArgs {
  LabArgs lab;  // SCENE, --vary, --size, --threads
  std::string outDir, referencePath;
  std::vector<int> spp;
  std::vector<double> times;
  int seeds = 4, referenceSpp = 1024;
  bool noReport = false;
  std::string commandLine;  // as typed, for the report's provenance
};

CLI::App* addStudyCommand(CLI::App& app, StudyArgs& args);
int studyCommand(const StudyArgs& args);

}  // namespace strata
