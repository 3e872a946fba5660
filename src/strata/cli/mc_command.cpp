#include "strata/cli/mc_command.h"

#include <fmt/core.h>

#include <cmath>
#include <filesystem>

#include "strata/cli/cli.h"
#include "strata/cli/output_path.h"
#include "strata/cli/python_script.h"
#include "strata/core/atomic_file.h"
#include "strata/core/error.h"
#include "strata/lab/mc.h"

namespace strata {

namespace {

std::string csvOf(const McExperiment& e) {
  std::string out =
      "experiment,estimator,cost,samples,mean,standard_error,variance,"
      "variance_error,theory_mean,theory_variance,truth\n";
  for (const McEstimatorResult& r : e.estimators)
    out += fmt::format("{},\"{}\",{},{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n",
                       e.name, r.name, r.cost, r.samples, r.mean, r.standardError(), r.variance,
                       r.varianceError, r.theoryMean, r.theoryVariance, e.truth);
  return out;
}

void printTable(const McExperiment& e) {
  fmt::print("{} — {} (truth {:.6g}), {} samples per estimator\n\n", e.name, e.question, e.truth,
             e.estimators.empty() ? 0 : e.estimators.front().samples);
  fmt::print(
      "| estimator | cost | mean ± 95 % CI | theory mean | z vs truth | variance per sample | "
      "theory | variance × cost |\n|---|---|---|---|---|---|---|---|\n");
  for (const McEstimatorResult& r : e.estimators) {
    const double se = r.standardError();
    const std::string z = se > 0 ? fmt::format("{:+.2f}", (r.mean - e.truth) / se) : "exact";
    fmt::print("| {} | {} | {:.5g} ± {:.2g} | {:.6g} | {} | {:.5g} ± {:.2g} | {:.5g} | {:.4g} |\n",
               r.name, r.cost, r.mean, 1.96 * se, r.theoryMean, z, r.variance,
               1.96 * r.varianceError, r.theoryVariance, r.variance * r.cost);
  }
  fmt::print(
      "\n(theory: exact expectations and variances, not estimated from the samples; an estimator "
      "is unbiased where its theory mean is the truth; |z| > 4 marks a measured bias)\n");
}

// The plot: scripts/plot-mc.py reads the CSV and writes the PNG, both through temporary files.
void plot(const McExperiment& e, const std::string& path) {
  const std::string script = scriptPath("plot-mc.py");
  const std::string csv = path + ".csv.tmp";
  writeFileAtomically(csv, csvOf(e));
  try {
    writeAtomically(path, [&](const std::string& temp) {
      runPythonScript(script, {csv, temp}, path);
    });
  } catch (...) {
    std::filesystem::remove(csv);
    throw;
  }
  std::filesystem::remove(csv);
}

}  // namespace

CLI::App* addMcCommand(CLI::App& app, McArgs& args) {
  CLI::App* mc = app.add_subcommand(
      "mc",
      "the lecture's Monte Carlo examples with known answers: dice (slides 31-33), integral "
      "(35-38), hemisphere (39-45), ris (62-63); prints measured mean and variance beside theory");
  std::vector<std::string> names(std::begin(kMcExperiments), std::end(kMcExperiments));
  mc->add_option("experiment", args.experiment, "dice | integral | hemisphere | ris")
      ->required()
      ->check(CLI::IsMember(names));
  mc->add_option("--samples", args.samples, "samples per estimator (default 1000000)")
      ->check(CLI::Range(uint64_t(2), uint64_t(1'000'000'000)));
  mc->add_option("--seed", args.seed, "seed of every random number (default 1)");
  mc->add_option(
      "-o,--output", args.plotPath,
      "write a plot (.png): each estimator's mean with its 95 % CI against the truth, and "
      "its variance per sample against theory");
  mc->add_option("--csv", args.csvPath, "write the table as CSV");
  return mc;
}

int mcCommand(const McArgs& args) {
  if (!args.plotPath.empty()) checkOutputPath(args.plotPath, {".png"});
  if (!args.csvPath.empty()) checkOutputPath(args.csvPath, {".csv"});
  const McExperiment e = runMcExperiment(args.experiment, args.samples, args.seed);
  printTable(e);
  if (!args.csvPath.empty()) writeFileAtomically(args.csvPath, csvOf(e));
  if (!args.plotPath.empty()) plot(e, args.plotPath);
  return kExitOk;
}

}  // namespace strata
