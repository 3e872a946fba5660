// The SD-tree's directional quadtree, trained on a known distribution, samples by its pdf (χ²);
// so does the one-sample mixture with a BSDF, whose twin — a pdf that ignores the selection
// probability α — the same test rejects. Training learns (the trained guide estimates the known
// integral with less variance than uniform sampling), and its result does not depend on the order
// records arrive in; the spatial tree splits where the records are.
#include "strata/guiding/sd_tree.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <thread>
#include <vector>

#include "strata/core/random.h"
#include "strata/guiding/guided_mixture.h"
#include "strata/materials/bsdf.h"
#include "strata/sampling/warps.h"
#include "tests/support/chi2.h"

namespace strata {
namespace {

constexpr double kAlpha = 0.01;  // each χ² test's false-alarm rate

// The known distribution: a constant plus a lobe about `axis` (unnormalised radiance).
const Vec3 kAxis = normalize(Vec3(0.3f, 0.5f, 0.8f));
double target(const Vec3& w) { return 1 + 100 * std::pow(std::max(0.0f, dot(w, kAxis)), 8.0f); }

// Müller's training on it: each iteration records `perIteration` uniform directions with value
// target / p_uniform, then the records become the sampling tree and the structure is refined.
DirectionalQuadtree trained(int iterations, int perIteration, uint64_t seed) {
  DirectionalQuadtree building, sampling;
  RandomStream rng(seed, 0, 0);
  for (int k = 0; k < iterations; ++k) {
    for (int i = 0; i < perIteration; ++i) {
      const Vec3 w = sampleUniformSphere(rng.get2D());
      building.record(w, target(w) * 4 * std::numbers::pi);
    }
    building.finishRecords();
    sampling = building;
    building = sampling.refined();
  }
  return sampling;
}

// Bins of the χ² helper aligned with the quadtree's cells (2^5 per axis of the (cos θ, φ) square),
// and 2^6 midpoints per bin and axis, so that cells down to depth 11 are integrated exactly.
test::Chi2Options alignedBins() {
  test::Chi2Options o;
  o.cosThetaBins = o.phiBins = 32;
  o.integrationResolution = 64;
  return o;
}

TEST(DirectionalQuadtree, SquareMapRoundTrips) {
  RandomStream rng(3, 0, 0);
  for (int i = 0; i < 1000; ++i) {
    const Vec3 w = sampleUniformSphere(rng.get2D());
    const Point2 s = directionToSquare(w);
    const Vec3 back = squareToDirection(s.x, s.y);
    EXPECT_NEAR(dot(w, back), 1.0f, 1e-5f);
  }
}

TEST(DirectionalQuadtree, UntrainedHasNoEnergy) {
  EXPECT_FALSE(DirectionalQuadtree().hasEnergy());
  EXPECT_EQ(GuideMixture(nullptr).guide, nullptr);
  const DirectionalQuadtree empty;
  EXPECT_EQ(GuideMixture(&empty).guide, nullptr);  // nothing to sample: the own strategy alone
}

TEST(DirectionalQuadtree, TrainedSamplesFollowItsPdf) {
  const DirectionalQuadtree guide = trained(4, 50'000, 1);
  ASSERT_GT(guide.nodeCount(), 20u);  // it did refine towards the lobe
  const auto r =
      test::chi2TestDirections([&](Point2 u) { return guide.sample(u); },
                               [&](const Vec3& w) { return guide.pdf(w); }, alignedBins());
  EXPECT_TRUE(r.passes(kAlpha)) << r.describe();
  EXPECT_NEAR(r.pdfIntegral, 1.0, 1e-3);
}

// Training learns: estimating ∫ target dω by target/p, the trained guide's second moment is below
// uniform sampling's (exactly, by quadrature over the same aligned grid: no sampling noise).
TEST(DirectionalQuadtree, TrainingLowersTheVarianceOfTheKnownIntegral) {
  const DirectionalQuadtree guide = trained(4, 50'000, 2);
  const int n = 512;
  double guided = 0, uniform = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const Vec3 w = squareToDirection((i + 0.5) / n, (j + 0.5) / n);
      const double dw = 4 * std::numbers::pi / (double(n) * n), t = target(w);
      guided += t * t / guide.pdf(w) * dw;
      uniform += t * t * 4 * std::numbers::pi * dw;
    }
  EXPECT_LT(guided, uniform);
  RecordProperty("second_moment_ratio", std::to_string(guided / uniform));
}

// One-sample MIS with a diffuse BSDF (local frame = world frame): u.x picks the strategy and,
// rescaled, is that strategy's first number.
std::optional<Vec3> mixtureSample(const GuideMixture& mix, const Bsdf& bsdf, Point2 u) {
  float ux = u.x;
  if (mix.picksGuide(ux)) return mix.guide->sample({ux, u.y});
  const std::optional<BsdfSample> s = bsdf.sample(Vec3(0, 0, 1), {ux, u.y}, 0.5f);
  if (!s) return std::nullopt;
  return s->wi;
}

// The mixture of a trained guide and a diffuse BSDF, sampled and judged against `claimedPdf`
// (the guide's pdf at w, the BSDF's pdf at w).
test::Chi2Result mixtureAgainst(
    const std::function<double(float, float, const GuideMixture&, const Vec3&)>& claimedPdf) {
  const DirectionalQuadtree guide = trained(4, 50'000, 4);
  const GuideMixture mix(&guide);
  const Bsdf bsdf(MaterialKind{DiffuseMaterial{Color(0.8f)}}, true);
  return test::chi2TestDirections(
      [&](Point2 u) { return mixtureSample(mix, bsdf, u); },
      [&](const Vec3& w) { return claimedPdf(guide.pdf(w), bsdf.pdf(Vec3(0, 0, 1), w), mix, w); },
      alignedBins());
}

TEST(GuideMixture, SamplesFollowTheMixturePdf) {
  const auto r = mixtureAgainst([](float, float pdfBsdf, const GuideMixture& mix, const Vec3& w) {
    return mix.pdf(w, pdfBsdf);
  });
  EXPECT_TRUE(r.passes(kAlpha)) << r.describe();
}

// The wrong twin: both strategies' densities at full weight, the selection probability ignored.
TEST(GuideMixture, APdfIgnoringTheSelectionProbabilityIsRejected) {
  const auto r = mixtureAgainst([](float pdfGuide, float pdfBsdf, const GuideMixture&,
                                   const Vec3&) { return pdfGuide + pdfBsdf; });
  EXPECT_FALSE(r.passes(kAlpha)) << r.describe();
}

// Integer sums commute: records delivered by two threads in another order give the same tree.
TEST(DirectionalQuadtree, TheTreeDoesNotDependOnTheRecordsOrder) {
  const DirectionalQuadtree structure = trained(2, 20'000, 5).refined();
  std::vector<std::pair<Vec3, double>> records;
  RandomStream rng(6, 0, 0);
  for (int i = 0; i < 40'000; ++i) {
    const Vec3 w = sampleUniformSphere(rng.get2D());
    records.emplace_back(w, target(w) * rng.get1D());
  }
  DirectionalQuadtree inOrder = structure, threaded = structure;
  for (const auto& [w, v] : records) inOrder.record(w, v);
  auto half = [&](size_t first) {
    for (size_t i = records.size() - 1 - first; i < records.size(); i -= 2)
      threaded.record(records[i].first, records[i].second);
  };
  std::thread a(half, 0), b(half, 1);
  a.join();
  b.join();
  inOrder.finishRecords();
  threaded.finishRecords();
  for (int i = 0; i < 1000; ++i) {
    const Vec3 w = sampleUniformSphere(rng.get2D());
    ASSERT_EQ(inOrder.pdf(w), threaded.pdf(w));
  }
  EXPECT_EQ(inOrder.refined().nodeCount(), threaded.refined().nodeCount());
}

// Records only in the half x < 1/2 of the box, more than c·sqrt(2^0): the root leaf splits, and the
// half with the records learns their direction.
TEST(SdTree, SplitsWhereTheRecordsAre) {
  SdTree tree(Vec3(0.0f), Vec3(1.0f));
  RandomStream rng(7, 0, 0);
  const int records = int(2.5 * SdTree::kSpatialSplitFactor);
  for (int i = 0; i < records; ++i) {
    const Point2 a = rng.get2D();
    tree.record(Vec3(0.5f * a.x, a.y, rng.get1D()), kAxis, 1.0);
  }
  tree.finishIteration(0);
  EXPECT_GT(tree.leafCount(), 1u);
  const SdTree::Leaf& with = tree.leafAt(Vec3(0.25f, 0.5f, 0.5f));
  EXPECT_NE(&with, &tree.leafAt(Vec3(0.75f, 0.5f, 0.5f)));
  ASSERT_TRUE(with.sampling.hasEnergy());
  EXPECT_GT(with.sampling.pdf(kAxis), with.sampling.pdf(-kAxis));
  EXPECT_GT(tree.bytes(), 0u);
}

}  // namespace
}  // namespace strata
