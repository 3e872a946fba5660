// The judgement of `strata verify` on films whose truth is known: samples drawn here, so the
// verdicts can be checked against what they should be — agreement PASSes, a 20 % bias FAILs, a
// reference carried by a handful of rare samples is INCONCLUSIVE (never FAIL) however far its mean
// is off, and there a technique of the other strategy decides by cross-check. The Student t tail
// is checked against its closed forms.
#include "strata/lab/verification.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "strata/lab/statistics.h"

namespace strata {
namespace {

// ν = 1 (Cauchy) and ν = 2 have closed forms; ν = ∞ is the normal; equivalentZ maps a t onto the
// z of the same tail, so a large ν changes little and a small one shrinks it.
TEST(Statistics, StudentTailMatchesItsClosedForms) {
  for (double t : {0.1, 1.0, 3.0, 30.0}) {
    EXPECT_NEAR(studentUpperTail(t, 1), 0.5 - std::atan(t) / M_PI, 1e-12) << t;
    EXPECT_NEAR(studentUpperTail(t, 2), 0.5 - t / (2 * std::sqrt(2 + t * t)), 1e-12) << t;
    EXPECT_NEAR(studentUpperTail(t, INFINITY), 0.5 * std::erfc(t / std::sqrt(2.0)), 1e-15);
  }
  EXPECT_NEAR(equivalentZ(4.0, 1e7), 4.0, 1e-4);
  EXPECT_LT(equivalentZ(4.0, 7), 3.0);
  EXPECT_NEAR(equivalentZ(-4.0, 7), -equivalentZ(4.0, 7), 1e-12);
  EXPECT_NEAR(welchDegreesOfFreedom(1, 7, 1, 7), 14, 1e-12);
  EXPECT_EQ(welchDegreesOfFreedom(1, INFINITY, 1, INFINITY), INFINITY);
}

constexpr int kSide = 16, kBlock = 8, kSpp = 64;

// K replicate films of side² pixels, each sample drawn by `draw` (one value for all channels).
template <class Draw>
Renders renders(int replicates, uint64_t seed, Draw draw, int side = kSide, int spp = kSpp) {
  std::mt19937_64 rng(seed);
  Renders r;
  for (int k = 0; k < replicates; ++k) {
    Film film(side, side);
    for (PixelStats& p : film.pixels())
      for (int s = 0; s < spp; ++s) {
        const double x = draw(rng);
        p.add(std::array<double, 3>{x, x, x});
      }
    r.replicates.push_back(std::move(film));
    r.spp += spp;
  }
  return r;
}

// Light-tailed: uniform on [0, 2·mean].
auto smooth(double mean) {
  return [mean](std::mt19937_64& rng) {
    return std::uniform_real_distribution<double>(0, 2 * mean)(rng);
  };
}

// Heavy-tailed, as the brute-force reference sees a small light: value mean/p with probability p.
auto rare(double mean, double p) {
  return [mean, p](std::mt19937_64& rng) {
    return std::uniform_real_distribution<double>(0, 1)(rng) < p ? mean / p : 0.0;
  };
}

const VerifyOptions kOptions{kBlock, 0.01};

TEST(Verification, AgreementPassesAndABiasFails) {
  const Renders reference = renders(16, 1, smooth(1.0));
  const Renders technique = renders(4, 2, smooth(1.0));
  const VerifyResult honest =
      judgeVerification({{"t", &technique, &reference, true, 1.0}}, kOptions);
  EXPECT_EQ(honest.techniques[0].verdict, Verdict::Pass) << honest.techniques[0].worst.z;
  EXPECT_EQ(honest.techniques[0].conclusiveBlocks, honest.blocks);
  const VerifyResult biased =
      judgeVerification({{"t", &technique, &reference, true, 1.2}}, kOptions);
  EXPECT_EQ(biased.techniques[0].verdict, Verdict::Fail);
}

// The reference's mean is a third of the truth (its rare samples carry the rest, and it saw
// almost none of them): z would be enormous, but no block is conclusive, so nothing fails.
TEST(Verification, AReferenceOfRareSamplesIsInconclusiveNotAFailure) {
  const Renders reference = renders(16, 3, rare(1.0 / 3, 2e-4));
  const Renders technique = renders(4, 4, smooth(1.0));
  const VerifyResult r = judgeVerification({{"t", &technique, &reference, true, 1.0}}, kOptions);
  EXPECT_EQ(r.techniques[0].verdict, Verdict::Inconclusive) << r.techniques[0].worst.z;
  EXPECT_EQ(r.techniques[0].inconclusiveBlocks, r.blocks);
  EXPECT_GT(r.techniques[0].referenceSppNeeded, reference.spp);
}

// Where the reference resolves nothing, a technique of the other strategy (no NEE against NEE)
// decides: the two agree → PASS by cross-check; one biased → both FAIL.
TEST(Verification, CrossChecksDecideWhereTheReferenceCannot) {
  const Renders reference = renders(16, 5, rare(1.0, 1e-4));
  const Renders lights = renders(4, 6, smooth(1.0)), bsdf = renders(4, 7, smooth(1.0));
  const VerifyResult agree = judgeVerification(
      {{"nee", &lights, &reference, true, 1.0}, {"bsdf", &bsdf, &reference, false, 1.0}}, kOptions);
  for (const TechniqueVerdict& v : agree.techniques) {
    EXPECT_EQ(v.verdict, Verdict::Pass) << v.label << " " << v.worst.z;
    EXPECT_EQ(v.crossCheckedBlocks, agree.blocks) << v.label;
  }
  const VerifyResult disagree = judgeVerification(
      {{"nee", &lights, &reference, true, 1.2}, {"bsdf", &bsdf, &reference, false, 1.0}}, kOptions);
  for (const TechniqueVerdict& v : disagree.techniques)
    EXPECT_EQ(v.verdict, Verdict::Fail) << v.label;
  // Two techniques of the same strategy do not cross-check each other.
  const VerifyResult same = judgeVerification(
      {{"nee", &lights, &reference, true, 1.0}, {"mis", &bsdf, &reference, true, 1.0}}, kOptions);
  for (const TechniqueVerdict& v : same.techniques)
    EXPECT_EQ(v.verdict, Verdict::Inconclusive) << v.label;
}

// Skewed, as path-traced pixels are: exponential of the given mean.
auto skewed(double mean) {
  return
      [mean](std::mt19937_64& rng) { return std::exponential_distribution<double>(1 / mean)(rng); };
}

// A bias too small for any block is large over the image: 64 blocks of 8 × 8 pixels × 16 spp ×
// 16 replicates per side, exponential samples (relative σ 1 per sample), so σ_b/μ = √(2/16384) =
// 1.1 % per block; a bias of 0.8 % moves each block by 0.72 σ_b — the block threshold (≈ 4.2) is
// out of reach — and the pool of the 64 by 0.72·√64 = 5.8 σ, against a pooled threshold near 3.1.
// The honest films pass both.
TEST(Verification, ThePooledTestSeesABiasThatNoBlockDoes) {
  constexpr int side = 64, spp = 16;
  const Renders reference = renders(16, 11, skewed(1.0), side, spp);
  const Renders technique = renders(16, 12, skewed(1.0), side, spp);
  const VerifyResult honest =
      judgeVerification({{"t", &technique, &reference, true, 1.0}}, kOptions);
  EXPECT_EQ(honest.techniques[0].verdict, Verdict::Pass) << honest.techniques[0].imageZ[0];
  EXPECT_EQ(honest.blocks, 64);
  const VerifyResult biased =
      judgeVerification({{"t", &technique, &reference, true, 1.008}}, kOptions);
  const TechniqueVerdict& v = biased.techniques[0];
  EXPECT_LT(std::fabs(v.worst.z), biased.threshold) << "a block saw it: make the bias smaller";
  EXPECT_GT(v.imageZ[0], biased.pooledThreshold);
  EXPECT_EQ(v.verdict, Verdict::Fail);
}

// The pooled test's null distribution: over many honest runs (skewed samples, 4 replicates of the
// technique, so Student t with few degrees of freedom matters) the pooled z must exceed 1.96 in
// about 5 % of them. 400 runs give a rate of 0.05 ± 0.011; the band is the binomial's at 1e-4 per
// side (±3.7 σ), so a well-calibrated test fails here about once in 5 000 runs of the suite, and
// a z without its Student-t tails, or a variance without the replicates' spread, is far outside.
// Each technique is compared with a combination: the ground truth with a partner of the other
// strategy (verify's own, not judged), and where the ground truth resolves nothing, a pool of
// cross-checks against the combination of two partners of different noise.
TEST(Verification, ThePooledTestsFalseAlarmAtTheirNominalRate) {
  constexpr int runs = 400, side = 16, spp = 8;
  int imageOver = 0, crossOver = 0;
  const Renders unresolved = renders(16, 7, rare(1.0, 1e-5), side, spp);
  for (int run = 0; run < runs; ++run) {
    const uint64_t seed = 1000 + 4 * uint64_t(run);
    const Renders reference = renders(16, seed, skewed(1.0), side, spp);
    const Renders lights = renders(4, seed + 1, skewed(1.0), side, spp);
    const Renders bsdf = renders(4, seed + 2, skewed(1.0), side, spp);
    const Renders partner = renders(8, seed + 3, skewed(1.0), side, 2 * spp);
    const VerifyResult truth =
        judgeVerification({{"nee", &lights, &reference, true, 1.0},
                           {"partner", &partner, &reference, false, 1.0, false}},
                          {4, 0.01});
    ASSERT_EQ(truth.techniques.size(), 1u);
    imageOver += std::fabs(truth.techniques[0].imageZ[0]) > 1.96;
    const VerifyResult cross =
        judgeVerification({{"nee", &lights, &unresolved, true, 1.0},
                           {"bsdf", &bsdf, &unresolved, false, 1.0},
                           {"partner", &partner, &unresolved, false, 1.0, false}},
                          {4, 0.01});
    ASSERT_EQ(cross.techniques[0].pooledBlocks, cross.blocks);
    ASSERT_EQ(cross.techniques[0].worst.other, "bsdf + partner");
    crossOver += std::fabs(cross.techniques[0].imageZ[0]) > 1.96;
  }
  const double p = 0.05, band = 3.7 * std::sqrt(p * (1 - p) / runs);
  EXPECT_NEAR(double(imageOver) / runs, p, band) << imageOver << " of " << runs;
  EXPECT_NEAR(double(crossOver) / runs, p, band) << crossOver << " of " << runs;
}

// The combination is what makes the cross-check sharp: 4 blocks of 64 pixels; the technique of
// 64 replicates × 256 spp (relative error per block 0.098 %), each partner 1 × 64 spp (1.56 %).
// A 1 % bias moves the image z by 1/√(0.098² + 1.56²)·√4 = 1.28 against one partner (over the
// pooled threshold 3.14 with probability 3 %) and by 1/√(0.098² + 1.56²/32)·√4 = 6.8 against the
// combination of 32 (under it with probability 1e-4). A partner is compared with, never judged.
TEST(Verification, TheCombinationOfPartnersSeesWhatEachAloneCannot) {
  constexpr int side = 16;
  const Renders unresolved = renders(16, 21, rare(1.0, 1e-6), side, 64);
  const Renders technique = renders(64, 22, skewed(1.0), side, 256);
  std::vector<Renders> partners;
  for (uint64_t k = 0; k < 32; ++k) partners.push_back(renders(1, 23 + k, skewed(1.0), side, 64));
  const auto judged = [&](size_t partnerCount, double scale) {
    std::vector<VerifyCandidate> candidates{{"t", &technique, &unresolved, true, scale}};
    for (size_t k = 0; k < partnerCount; ++k)
      candidates.push_back({"p", &partners[k], &unresolved, false, 1.0, false});
    const VerifyResult r = judgeVerification(candidates, kOptions);
    EXPECT_EQ(r.techniques.size(), 1u);
    EXPECT_NEAR(r.pooledThreshold, 3.14, 0.01);
    return r.techniques.at(0);
  };
  EXPECT_EQ(judged(32, 1.0).verdict, Verdict::Pass) << judged(32, 1.0).imageZ[0];
  EXPECT_EQ(judged(1, 1.01).verdict, Verdict::Pass) << judged(1, 1.01).imageZ[0];
  EXPECT_EQ(judged(32, 1.01).verdict, Verdict::Fail) << judged(32, 1.01).imageZ[0];
}

}  // namespace
}  // namespace strata
