// The alias table (sampling/alias_table.h): draws against weight / Σ weight by the shared
// pick-frequency χ², zero weights never drawn, and a wrong twin — every threshold 2 % low, so each
// bin gives its alias a little too much — that the same test must reject.
#include "strata/sampling/alias_table.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "strata/core/random.h"
#include "tests/support/analytic_lights.h"
#include "tests/support/stats.h"

namespace strata {
namespace {

constexpr double kAlpha = 0.01;
const double kCaseAlpha = test::sidakAlpha(kAlpha, 2);  // the two tables that must pass

// 40 weights over four decades, with zeros (also first and last, where the bins are found first
// and last) and one weight as large as the rest together.
std::vector<double> manyWeights() {
  std::vector<double> w(40);
  for (int i = 0; i < 40; ++i) w[i] = i % 7 == 0 ? 0 : std::pow(10.0, (i * 13 % 17) / 4.0);
  w[39] = 0;
  double sum = 0;
  for (double x : w) sum += x;
  w[20] = sum;
  return w;
}

// The index in [0, n) that x ∈ [0, 1) draws from the n bins at `bins` (as the light BVH's far
// bins resolve it: the bin's own index, or its alias).
uint32_t sampleAliasTable(const AliasBin* bins, uint32_t n, double x) {
  const AliasDraw d = drawAliasBin(bins, n, x);
  return d.own ? d.bin : bins[d.bin].alias;
}

std::vector<double> countDraws(const std::vector<AliasBin>& bins, int draws, uint64_t seed) {
  std::vector<double> count(bins.size(), 0.0);
  RandomStream rng(seed, 0, 0);
  for (int d = 0; d < draws; ++d) {
    const double x = double(rng.getBits() >> 11) * 0x1p-53;
    ++count[sampleAliasTable(bins.data(), uint32_t(bins.size()), x)];
  }
  return count;
}

std::vector<double> pmfOf(const std::vector<double>& w) {
  double sum = 0;
  for (double x : w) sum += x;
  std::vector<double> pmf;
  for (double x : w) pmf.push_back(x / sum);
  return pmf;
}

TEST(AliasTable, DrawsInProportionToTheWeightsAndNeverAZero) {
  for (const std::vector<double>& w : {manyWeights(), std::vector<double>{0, 3, 0, 1, 1e-6}}) {
    std::vector<AliasBin> bins{{7, 7}};  // appended after what is there
    appendAliasTable(w, bins);
    bins.erase(bins.begin());
    ASSERT_EQ(bins.size(), w.size());
    // frequencyChi2PValue fails a draw of a zero weight.
    EXPECT_GE(test::frequencyChi2PValue(countDraws(bins, 1'000'000, 5), pmfOf(w), "alias"),
              kCaseAlpha);
  }
}

TEST(AliasTable, OneWeightIsAlwaysDrawn) {
  std::vector<AliasBin> bins;
  appendAliasTable(std::vector<double>{0, 0, 2.5, 0}, bins);
  for (double x : {0.0, 0.3, 0.5, 0.74, 0.99, std::nextafter(1.0, 0.0)})
    EXPECT_EQ(sampleAliasTable(bins.data(), 4, x), 2u) << x;
}

// A weight 10⁻¹² of the others' (below the thresholds' 2⁻³² fixed point) still has a bin that
// keeps it; a zero does not.
TEST(AliasTable, ATinyWeightKeepsAChanceAndAZeroNone) {
  std::vector<AliasBin> bins;
  appendAliasTable(std::vector<double>{1, 1e-12, 1, 0}, bins);
  EXPECT_GT(bins[1].threshold, 0u);
  EXPECT_EQ(bins[3].threshold, 0u);
}

TEST(AliasTable, WrongTwinWithThresholdsTwoPercentLowIsRejected) {
  std::vector<AliasBin> bins;
  appendAliasTable(manyWeights(), bins);
  for (AliasBin& bin : bins)
    if (bin.threshold != ~0u) bin.threshold = uint32_t(0.98 * bin.threshold);
  EXPECT_LT(test::frequencyChi2PValue(countDraws(bins, 1'000'000, 5), pmfOf(manyWeights()),
                                      "alias, thresholds 2 % low"),
            kAlpha);
}

}  // namespace
}  // namespace strata
