// The judgement of `strata verify` on films whose truth is known: samples drawn here, so the
// verdicts can be checked against what they should be — agreement PASSes, a 20 % bias FAILs, a
// reference carried by a handful of rare samples is INCONCLUSIVE (never FAIL) however far its mean
// is off, and there a technique of the other strategy decides by cross-check. The Student t tail
// is checked against its closed forms.
#include "strata/lab/verification.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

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

// K replicate films of kSide² pixels, each sample drawn by `draw` (one value for all channels).
template <class Draw>
Renders renders(int replicates, uint64_t seed, Draw draw) {
  std::mt19937_64 rng(seed);
  Renders r;
  for (int k = 0; k < replicates; ++k) {
    Film film(kSide, kSide);
    for (PixelStats& p : film.pixels())
      for (int s = 0; s < kSpp; ++s) {
        const double x = draw(rng);
        p.add(std::array<double, 3>{x, x, x});
      }
    r.replicates.push_back(std::move(film));
    r.spp += kSpp;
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

}  // namespace
}  // namespace strata
