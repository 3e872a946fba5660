// The lecture's Monte Carlo examples against their theory: every measured mean within a
// Šidák-corrected z of its exact expectation, every measured variance within a z of its exact
// variance (the variance's own standard error from the fourth moment), every unbiased estimator's
// expectation equal to the truth — and the slide's RIS formula measured biased by the factor its
// enumeration predicts. The lecture's orderings (which estimator has lower variance) are asserted
// on the exact variances, so they cannot pass by luck.
#include "strata/lab/mc.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/support/stats.h"

namespace strata {
namespace {

constexpr uint64_t kSamples = 200'000;
constexpr int kRows = 19;  // every estimator of every experiment, for the Šidák correction

const McEstimatorResult& row(const McExperiment& e, const std::string& name) {
  for (const McEstimatorResult& r : e.estimators)
    if (r.name == name) return r;
  throw std::runtime_error("no estimator " + name);
}

TEST(MonteCarloLab, EveryExperimentMatchesItsTheory) {
  const double z = test::zThreshold(0.01, 2 * kRows);
  int rows = 0;
  for (const char* name : kMcExperiments) {
    const McExperiment e = runMcExperiment(name, kSamples, 7);
    for (const McEstimatorResult& r : e.estimators) {
      ++rows;
      SCOPED_TRACE(std::string(name) + ": " + r.name);
      if (r.theoryVariance == 0) {  // a zero-variance estimator: every sample is the truth
        EXPECT_NEAR(r.mean, r.theoryMean, 1e-12 * std::fabs(r.theoryMean));
        EXPECT_LT(r.variance, 1e-20);
        continue;
      }
      EXPECT_LT(std::fabs(r.mean - r.theoryMean), z * r.standardError());
      EXPECT_LT(std::fabs(r.variance - r.theoryVariance), z * r.varianceError);
      const bool biasedByDesign = r.name.rfind("slide,", 0) == 0;
      if (!biasedByDesign) {
        EXPECT_NEAR(r.theoryMean, e.truth, 1e-9 * e.truth);
      }
    }
  }
  EXPECT_EQ(rows, kRows);
}

TEST(MonteCarloLab, DiceOneDieIsUnbiasedAndBetterWhereThePickFollowsTheTerms) {
  const McExperiment e = runMcExperiment("dice", 1000, 1);
  EXPECT_DOUBLE_EQ(row(e, "two dice: 6·D1 + D2").theoryVariance, 37.0 * 35 / 12);
  // p = 0.8 lies nearer the optimum 6/7 than p = 0.5.
  EXPECT_LT(row(e, "one die, P(T = 1) = 0.8").theoryVariance,
            row(e, "one die, P(T = 1) = 0.5").theoryVariance);
}

TEST(MonteCarloLab, IntegralStrataAndImportanceBeatUniform) {
  const McExperiment e = runMcExperiment("integral", 1000, 1);
  EXPECT_NEAR(row(e, "uniform").theoryVariance, (M_PI * M_PI / 2 - 4) / 8, 1e-10);
  EXPECT_LT(row(e, "8 strata").theoryVariance, row(e, "uniform").theoryVariance / 10);
  EXPECT_LT(row(e, "tent pdf (rough)").theoryVariance, row(e, "uniform").theoryVariance);
  EXPECT_EQ(row(e, "pdf ∝ sin x").theoryVariance, 0.0);
}

TEST(MonteCarloLab, HemisphereCosineWeightingHasTheClosedFormVariances) {
  const McExperiment e = runMcExperiment("hemisphere", 1000, 1);
  EXPECT_NEAR(row(e, "uniform hemisphere").theoryVariance, 139 * M_PI * M_PI / 405, 1e-9);
  EXPECT_NEAR(row(e, "cosine-weighted").theoryVariance, 2 * M_PI * M_PI / 81, 1e-9);
}

// The slide's I_coarse · I_resampled as a pmf: biased, and the test sees it in the samples.
TEST(MonteCarloLab, RisSlideFormulaIsBiasedAndTalbotVarianceFallsWithM) {
  const McExperiment e = runMcExperiment("ris", kSamples, 3);
  for (const int m : {2, 4, 8}) {
    const McEstimatorResult& slide = row(e, "slide, M = " + std::to_string(m));
    EXPECT_GT(slide.theoryMean, 1.5 * e.truth);
    EXPECT_GT(std::fabs(slide.mean - e.truth), 10 * slide.standardError());
  }
  EXPECT_LT(row(e, "talbot, M = 8").theoryVariance, row(e, "talbot, M = 2").theoryVariance);
  EXPECT_LT(row(e, "talbot, M = 2").theoryVariance, row(e, "talbot, M = 1").theoryVariance);
}

TEST(MonteCarloLab, IsDeterministicInTheSeed) {
  const McExperiment a = runMcExperiment("ris", 2000, 5), b = runMcExperiment("ris", 2000, 5);
  const McExperiment c = runMcExperiment("ris", 2000, 6);
  EXPECT_EQ(a.estimators[3].mean, b.estimators[3].mean);
  EXPECT_NE(a.estimators[3].mean, c.estimators[3].mean);
  EXPECT_THROW(runMcExperiment("poker", 10, 1), std::invalid_argument);
}

}  // namespace
}  // namespace strata
