// The SD-tree's directional quadtree, trained on a known distribution, samples by its pdf (χ²);
// so does the one-sample mixture with a BSDF, whose twin — a pdf that ignores the selection
// probability α — the same test rejects. Training learns (the trained guide estimates the known
// integral with less variance than uniform sampling), and its result does not depend on the order
// records arrive in; the spatial tree splits where the records are, and keeps surfaces facing apart
// in different leaves. The learned selection probability estimates each candidate's second moment
// (z-tested) and picks the best; its twin ignoring the records' density is rejected.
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
  EXPECT_EQ(GuideMixture(nullptr, 0.5f).guide, nullptr);
  const DirectionalQuadtree empty;
  EXPECT_EQ(GuideMixture(&empty, 0.5f).guide,
            nullptr);  // nothing to sample: the own strategy alone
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

// The density sample() reports is the leaf's it drew from, which pdf() finds again from the
// direction — except where rounding the point to a float direction moves it across a leaf's edge,
// a band of a few ulps (2⁻²³ of the square) along the edges (none in these 10⁵ samples): a
// mismatch in more than one sample in 10⁴ would be a leaf misnamed, not rounding.
TEST(DirectionalQuadtree, TheSampledLeafsDensityIsThePdf) {
  const DirectionalQuadtree guide = trained(4, 50'000, 1);
  RandomStream rng(11, 0, 0);
  int mismatches = 0;
  const int n = 100'000;
  for (int i = 0; i < n; ++i) {
    float pdf = -1;
    const Vec3 w = guide.sample(rng.get2D(), pdf);
    if (pdf != guide.pdf(w)) ++mismatches;
  }
  EXPECT_LE(mismatches, n / 10'000);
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

// The mixture of a trained guide and a diffuse BSDF with selection probability α, sampled and
// judged against `claimedPdf` (the guide's pdf at w, the BSDF's pdf at w).
test::Chi2Result mixtureAgainst(
    const std::function<double(float, float, const GuideMixture&, const Vec3&)>& claimedPdf,
    float alpha = SelectionProbability::kInitialSelectionProbability) {
  const DirectionalQuadtree guide = trained(4, 50'000, 4);
  const GuideMixture mix(&guide, alpha);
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

// Every learned candidate α samples by the mixture's pdf at that α…
TEST(GuideMixture, SamplesFollowTheMixturePdfAtEveryCandidateAlpha) {
  for (const float alpha : SelectionProbability::kCandidates) {
    const auto r = mixtureAgainst([](float, float pdfBsdf, const GuideMixture& mix,
                                     const Vec3& w) { return mix.pdf(w, pdfBsdf); },
                                  alpha);
    EXPECT_TRUE(r.passes(kAlpha)) << "alpha " << alpha << ": " << r.describe();
  }
}

// …and the twin that keeps Müller's fixed 0.5 in the pdf while the leaf samples with its learned
// α = 1/4 is rejected.
TEST(GuideMixture, APdfAtTheFixedAlphaInsteadOfTheLearnedOneIsRejected) {
  const auto r = mixtureAgainst([](float pdfGuide, float pdfBsdf, const GuideMixture&,
                                   const Vec3&) { return 0.5 * pdfGuide + 0.5 * pdfBsdf; },
                                0.25f);
  EXPECT_FALSE(r.passes(kAlpha)) << r.describe();
}

TEST(GuideMixture, AlphaZeroIsTheOwnStrategyAlone) {
  const DirectionalQuadtree guide = trained(2, 10'000, 4);
  EXPECT_EQ(GuideMixture(&guide, 0.0f).guide, nullptr);
  EXPECT_EQ(GuideMixture(&guide, 0.0f).pdf(kAxis, 0.25f), 0.25f);
}

// The learned selection probability (guiding/selection_probability.h). Integrand g = target on
// the sphere, own strategy uniform, guide trained on target; the records are drawn from the
// α = 1/2 mixture (what a training iteration samples with). Each candidate's recorded second
// moment is z-tested against ∫ g² / p_α dω by quadrature over the quadtree-aligned grid (exact
// for the guide's cells; target is smooth), the standard error from the terms' own sample
// variance; |z| < 4 (two-sided 6·10⁻⁵ per candidate under the CLT: the terms are bounded, since
// q ≥ p_uniform / 2 and p_α ≥ p_uniform / 4). learn() then picks the candidate the quadrature
// says is best, a guided one's moment weighed by the guided vertex's cost. The twin — records that
// give the own strategy's density as q, ignoring that the mixture drew them — is rejected by the
// same z-test.
struct MomentCheck {
  double worstZ = 0;
  float learned = -1, best = -1;
};
MomentCheck checkSecondMoments(bool forgetTheMixtureDensity) {
  const DirectionalQuadtree guide = trained(4, 50'000, 8);
  const GuideMixture drawing(&guide, 0.5f);
  const double pUniform = 1 / (4 * std::numbers::pi), scale = 100;
  constexpr size_t kCandidates = SelectionProbability::kCandidates.size();
  SelectionProbability selection;
  std::vector<double> sum(kCandidates), sumSq(kCandidates);
  RandomStream rng(9, 0, 0);
  const int n = 200'000;
  for (int i = 0; i < n; ++i) {
    float u = rng.get1D();
    const Point2 uw = rng.get2D();
    const Vec3 w = drawing.picksGuide(u) ? guide.sample(uw) : sampleUniformSphere(uw);
    const double q = drawing.pdf(w, float(pUniform)), g = target(w);
    selection.record(0, g, pUniform, guide.pdf(w), forgetTheMixtureDensity ? pUniform : q, scale);
    for (size_t c = 0; c < kCandidates; ++c) {
      const double a = SelectionProbability::kCandidates[c];
      const double t = g * g / ((a * guide.pdf(w) + (1 - a) * pUniform) * q * scale * scale);
      sum[c] += t;
      sumSq[c] += t * t;
    }
  }
  MomentCheck out;
  double bestMoment = HUGE_VAL;
  const int m = 512;
  for (size_t c = 0; c < kCandidates; ++c) {
    const double a = SelectionProbability::kCandidates[c];
    double exact = 0;
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < m; ++j) {
        const Vec3 w = squareToDirection((i + 0.5) / m, (j + 0.5) / m);
        const double t = target(w), dw = 4 * std::numbers::pi / (double(m) * m);
        exact += t * t / ((a * guide.pdf(w) + (1 - a) * pUniform) * scale * scale) * dw;
      }
    const double mean = sum[c] / n, variance = (sumSq[c] / n - mean * mean) / (n - 1);
    out.worstZ =
        std::max(out.worstZ, std::fabs(selection.secondMoment(0, c) - exact) / std::sqrt(variance));
    const double weighed = exact * (a > 0 ? SelectionProbability::kGuidedVertexCost : 1.0);
    if (weighed < bestMoment) bestMoment = weighed, out.best = float(a);
  }
  selection.learn();
  out.learned = selection.alpha(0);
  return out;
}

TEST(SelectionProbability, RecordsEstimateEachCandidatesSecondMomentAndLearnTheBest) {
  const MomentCheck r = checkSecondMoments(false);
  EXPECT_LT(r.worstZ, 4);
  EXPECT_EQ(r.learned, r.best);
  EXPECT_GT(r.learned, 0.0f);  // the guide, trained on this very integrand, helps
  EXPECT_EQ(SelectionProbability().alpha(1), SelectionProbability::kInitialSelectionProbability);
}

TEST(SelectionProbability, RecordsIgnoringTheMixtureDensityAreRejected) {
  EXPECT_GT(checkSecondMoments(true).worstZ, 4);
}

// A guide that knows nothing of the integrand (uniform, against a BSDF-like own strategy that
// samples g exactly) is learned away: α = 0, the own strategy alone.
TEST(SelectionProbability, AGuideThatDoesNotHelpIsLearnedAway) {
  SelectionProbability selection;
  RandomStream rng(10, 0, 0);
  for (int i = 0; i < 10'000; ++i) {
    const Vec3 w = sampleCosineHemisphere(rng.get2D());
    const double own = pdfCosineHemisphere(w);
    selection.record(0, own, own, 1 / (4 * std::numbers::pi), own, 1.0);
  }
  selection.learn();
  EXPECT_EQ(selection.alpha(0), 0.0f);
}

// A guide must pay for its cost: records whose best guided candidate (α = ¾, a guide density x
// times the own strategy's) lowers the second moment by a factor r between 1 and the guided
// vertex's cost keep α = 0 — a rule that ignores the cost picks ¾ there, and fails this test —
// and a factor r above the cost picks ¾. Exact: every record is the same, M(α) = 1 / (αx + 1 − α).
TEST(SelectionProbability, AGuideWhoseGainDoesNotPayItsCostIsLearnedAway) {
  auto learned = [](double r) {
    const double x = (r - 0.25) / 0.75;  // M(0) / M(¾) = ¾ x + ¼ = r
    SelectionProbability selection;
    for (int i = 0; i < 1000; ++i) selection.record(0, 1.0, 1.0, x, 1.0, 1.0);
    EXPECT_NEAR(selection.secondMoment(0, 0) / selection.secondMoment(0, 3), r, 1e-5);
    selection.learn();
    return selection.alpha(0);
  };
  EXPECT_EQ(learned((1 + SelectionProbability::kGuidedVertexCost) / 2), 0.0f);
  EXPECT_EQ(learned(2 * SelectionProbability::kGuidedVertexCost), 0.75f);
}

// A record far above the others counts in full — one path through slit-room's slit was once
// clipped at 2^20 times the leaf's scale², which made the BSDF look better than it was — and a sum
// beyond 2^64 units saturates, in any order: M(0) above M(¾) by the ratio the records give, then
// both at the ceiling.
TEST(SelectionProbability, ARareHugeRecordCountsInFullAndSumsSaturateInAnyOrder) {
  SelectionProbability selection;
  for (int i = 0; i < 999; ++i) selection.record(0, 1.0, 1.0, 1.0, 1.0, 1.0);
  selection.record(0, 1e5, 1.0, 100.0, 1.0, 1.0);  // g² / (p q) = 1e10 under α = 0
  const double m0 = (999 + 1e10) / 1000, m3 = (999 + 1e10 / 75.25) / 1000;
  EXPECT_NEAR(selection.secondMoment(0, 0) / m0, 1.0, 1e-9);
  EXPECT_NEAR(selection.secondMoment(0, 3) / m3, 1.0, 1e-9);
  selection.learn();
  EXPECT_EQ(selection.alpha(0), 0.75f);
  uint64_t big[SelectionProbability::kSlots] = {}, small[SelectionProbability::kSlots] = {};
  // g² = 1e18, times 2^20 units: every candidate's term at the ceiling.
  SelectionProbability::addRecord(big, 0, 1e9, 1.0, 1.0, 1.0, 1.0);
  SelectionProbability::addRecord(small, 0, 1.0, 1.0, 1.0, 1.0, 1.0);
  SelectionProbability a, b;  // four terms at the ceiling 2^62 pass 2^64
  for (int i = 0; i < 4; ++i) a.addSums(big);
  a.addSums(small);
  b.addSums(small);
  for (int i = 0; i < 4; ++i) b.addSums(big);
  for (size_t c = 0; c < SelectionProbability::kCandidates.size(); ++c) {
    EXPECT_EQ(a.secondMoment(0, c), b.secondMoment(0, c));
    EXPECT_EQ(a.secondMoment(0, c),
              double(UINT64_MAX) / SelectionProbability::kFixedPointScale / 5);
  }
}

// Integer sums commute: records delivered by two threads, each into its own sums and in another
// order — and each thread recording for a second tree in turn, as two renders in one process
// would — give the same tree as one thread in order: the same spatial leaves, quadtree densities
// and learned selection probabilities, over two iterations.
TEST(SdTree, TheTreeDoesNotDependOnWhichThreadRecordedWhat) {
  std::vector<SdTree::Record> records;
  RandomStream rng(6, 0, 0);
  for (int i = 0; i < 40'000; ++i) {
    const Vec3 p(rng.get1D(), rng.get1D(), rng.get1D()), w = sampleUniformSphere(rng.get2D());
    const double pdf = 1 / (4 * std::numbers::pi);
    records.push_back(
        {p, i % 3 ? kAxis : -kAxis, w, target(w) * rng.get1D(), pdf, pdf, 1.0, i % 2});
  }
  SdTree inOrder(Vec3(0.0f), Vec3(1.0f)), threaded(Vec3(0.0f), Vec3(1.0f)),
      other(Vec3(0.0f), Vec3(1.0f));
  for (int iteration = 0; iteration < 2; ++iteration) {
    for (const SdTree::Record& r : records) inOrder.record(r);
    auto half = [&](size_t first) {
      for (size_t i = records.size() - 1 - first; i < records.size(); i -= 2) {
        threaded.record(records[i]);
        other.record(records[i]);
      }
    };
    std::thread a(half, 0), b(half, 1);
    a.join();
    b.join();
    inOrder.finishIteration(iteration);
    threaded.finishIteration(iteration);
    other.finishIteration(iteration);
  }
  ASSERT_GT(inOrder.leafCount(), size_t(SdTree::kNormalClasses));  // it split: several leaves
  EXPECT_EQ(threaded.leafCount(), inOrder.leafCount());
  for (int i = 0; i < 1000; ++i) {
    const Vec3 p(rng.get1D(), rng.get1D(), rng.get1D()), w = sampleUniformSphere(rng.get2D());
    for (const Vec3& n : {kAxis, -kAxis}) {
      const SdTree::Leaf& expected = inOrder.leafAt(p, n);
      for (const SdTree* tree : {&threaded, &other}) {
        const SdTree::Leaf& leaf = tree->leafAt(p, n);
        ASSERT_EQ(leaf.sampling.pdf(w), expected.sampling.pdf(w));
        for (int c = 0; c < SelectionProbability::kClasses; ++c)
          ASSERT_EQ(leaf.selection.alpha(c), expected.selection.alpha(c));
      }
    }
  }
}

const Vec3 kUp(0, 0, 1);

// Records only in the half x < 1/2 of the box, more than c·sqrt(2^0): the root leaf splits, and the
// half with the records learns their direction.
TEST(SdTree, SplitsWhereTheRecordsAre) {
  SdTree tree(Vec3(0.0f), Vec3(1.0f));
  RandomStream rng(7, 0, 0);
  const int records = int(2.5 * SdTree::kSpatialSplitFactor);
  for (int i = 0; i < records; ++i) {
    const Point2 a = rng.get2D();
    tree.record({Vec3(0.5f * a.x, a.y, rng.get1D()), kUp, kAxis, 1.0, 1.0, 1.0, 1.0, 0});
  }
  tree.finishIteration(0);
  EXPECT_GT(tree.leafCount(), size_t(SdTree::kNormalClasses));
  const SdTree::Leaf& with = tree.leafAt(Vec3(0.25f, 0.5f, 0.5f), kUp);
  EXPECT_NE(&with, &tree.leafAt(Vec3(0.75f, 0.5f, 0.5f), kUp));
  ASSERT_TRUE(with.sampling.hasEnergy());
  EXPECT_GT(with.sampling.pdf(kAxis), with.sampling.pdf(-kAxis));
  EXPECT_GT(tree.bytes(), 0u);
}

}  // namespace
}  // namespace strata

namespace strata {
namespace {

// A floor and a ceiling at the same place (normals +z and −z) learn apart: the floor's light from
// above, the ceiling's from below; a tilted normal keeps its dominant axis's class.
TEST(SdTree, SurfacesFacingApartLearnApart) {
  SdTree tree(Vec3(0.0f), Vec3(1.0f));
  const Vec3 p(0.5f), up(0, 0, 1), down(0, 0, -1);
  RandomStream rng(11, 0, 0);
  for (int i = 0; i < 1000; ++i) {
    const Vec3 above = sampleCosineHemisphere(rng.get2D());
    tree.record({p, up, above, 1.0, 1.0, 1.0, 1.0, 0});
    tree.record({p, down, -above, 40.0, 1.0, 1.0, 1.0, 0});
  }
  tree.finishIteration(0);
  const SdTree::Leaf& floor = tree.leafAt(p, up);
  const SdTree::Leaf& ceiling = tree.leafAt(p, down);
  ASSERT_NE(&floor, &ceiling);
  EXPECT_EQ(&floor, &tree.leafAt(p, normalize(Vec3(0.3f, -0.4f, 0.8f))));
  EXPECT_GT(floor.sampling.pdf(up), 0.0f);
  EXPECT_EQ(floor.sampling.pdf(down), 0.0f);
  EXPECT_EQ(ceiling.sampling.pdf(up), 0.0f);
}

}  // namespace
}  // namespace strata

namespace strata {
namespace {

// What --stats reports of the learned selection probabilities: per class, the share of the records
// in leaves that chose each α, weighted by records (not leaves). A floor whose guide points where
// its light comes from learns α = ¾ from 3000 records; a ceiling whose guide has no energy where
// its light comes from learns α = 0 from 1000: ¾ of the diffuse class's records chose ¾, ¼ chose 0.
TEST(SdTree, SelectionSharesWeighTheLeavesByTheirRecords) {
  SdTree tree(Vec3(0.0f), Vec3(1.0f));
  const Vec3 p(0.5f), up(0, 0, 1), down(0, 0, -1);
  const double uniform = 1 / (2 * std::numbers::pi);
  for (int i = 0; i < 1000; ++i) {
    tree.record({p, up, up, 1.0, uniform, uniform, 1.0, 0});
    tree.record({p, down, down, 1.0, uniform, uniform, 1.0, 0});
  }
  tree.finishIteration(0);
  for (int i = 0; i < 3000; ++i) tree.record({p, up, up, 1.0, uniform, uniform, 1.0, 0});
  for (int i = 0; i < 1000; ++i) tree.record({p, down, up, 1.0, uniform, uniform, 1.0, 0});
  tree.finishIteration(1);
  EXPECT_EQ(tree.leafAt(p, up).selection.alpha(0), 0.75f);
  EXPECT_EQ(tree.leafAt(p, down).selection.alpha(0), 0.0f);
  const SdTree::SelectionShares shares = tree.selectionShares();
  EXPECT_DOUBLE_EQ(shares[0][0], 0.25);
  EXPECT_DOUBLE_EQ(shares[0][1], 0.0);
  EXPECT_DOUBLE_EQ(shares[0][2], 0.0);
  EXPECT_DOUBLE_EQ(shares[0][3], 0.75);
  for (double s : shares[1]) EXPECT_EQ(s, 0.0);  // no glossy records: nothing learned
}

}  // namespace
}  // namespace strata
