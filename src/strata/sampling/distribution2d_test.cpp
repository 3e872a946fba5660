// Distribution1D / Distribution2D (sampling/distribution2d.h): samples against pdf by the shared
// χ² test, the pdf's integral, the sample's own pdf, and zero cells that must never be drawn.
//
// The χ² helper bins directions; the unit square is mapped onto the sphere area-preservingly,
// (u, v) ↦ (φ = 2πu, cos θ = 2v − 1) with dω = 4π du dv, so a density p on the square is
// p / (4π) on the sphere and the helper's bins are an axis-aligned grid of the square. Each
// distribution's cells are a whole number of bins wide and high (and each bin is integrated
// exactly by the midpoint rule), so the expected counts are exact and the bins also see whether
// samples are uniform inside a cell.
#include "strata/sampling/distribution2d.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "strata/core/random.h"
#include "tests/support/chi2.h"
#include "tests/support/stats.h"

namespace strata {
namespace {

constexpr double kAlpha = 0.01;
// Šidák over the χ² cases that must pass: the 1-D and the 2-D distribution.
const double kCaseAlpha = test::sidakAlpha(kAlpha, 2);

Vec3 onSphere(Point2 uv) {
  const double phi = 2 * M_PI * uv.x, z = 2.0 * uv.y - 1;
  const double r = std::sqrt(std::max(0.0, 1 - z * z));
  return {float(r * std::cos(phi)), float(r * std::sin(phi)), float(z)};
}

Point2 onSquare(const Vec3& w) {
  double phi = std::atan2(double(w.y), double(w.x));
  if (phi < 0) phi += 2 * M_PI;
  return {float(phi / (2 * M_PI)), float((double(w.z) + 1) / 2)};
}

// 10 × 5 cells (the helper's default 40 × 20 bins: 4 × 4 bins per cell), with a black row, a black
// cell and one cell 500 times brighter than the dimmest.
constexpr int kWidth = 10, kHeight = 5;
std::vector<float> weights2d() {
  std::vector<float> w(kWidth * kHeight);
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) w[y * kWidth + x] = 0.1f + 0.3f * x + 0.7f * ((x + y) % 3);
  for (int x = 0; x < kWidth; ++x) w[2 * kWidth + x] = 0;
  w[4 * kWidth + 7] = 0;
  w[1 * kWidth + 3] = 50;
  return w;
}

// 40 cells, one per bin column of the helper (which also sees the other axis: uniform).
std::vector<float> weights1d() {
  std::vector<float> w(40);
  for (int i = 0; i < 40; ++i) w[i] = float((i * 7) % 11);  // zeros at 0, 11, 22, 33
  w[5] = 60;
  return w;
}

TEST(Distribution2DChi2, SamplesFollowPdf) {
  const std::vector<float> w = weights2d();
  const Distribution2D d(w, kWidth, kHeight);
  const test::Chi2Result r = test::chi2TestDirections(
      [&](Point2 u) -> std::optional<Vec3> { return onSphere(d.sample(u).uv); },
      [&](const Vec3& dir) { return d.pdf(onSquare(dir)) / (4 * M_PI); });
  std::printf("[chi2] %-24s %s\n", "distribution 2d", r.describe().c_str());
  EXPECT_TRUE(r.passes(kCaseAlpha)) << r.describe();
  EXPECT_NEAR(r.pdfIntegral, 1.0, 1e-6);
}

// The same test must reject a pdf that forgets the marginal (p(u | v) alone).
TEST(Distribution2DChi2, AConditionalOnlyPdfIsRejected) {
  const std::vector<float> w = weights2d();
  const Distribution2D d(w, kWidth, kHeight);
  std::vector<double> rowMean(kHeight, 0.0);
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) rowMean[y] += w[y * kWidth + x] / kWidth;
  const test::Chi2Result r = test::chi2TestDirections(
      [&](Point2 u) -> std::optional<Vec3> { return onSphere(d.sample(u).uv); },
      [&](const Vec3& dir) {
        const Point2 uv = onSquare(dir);
        const int y = cellIndex(uv.y, kHeight);
        const double conditional =
            rowMean[y] > 0 ? w[y * kWidth + cellIndex(uv.x, kWidth)] / rowMean[y] : 0.0;
        return conditional / kHeight / (4 * M_PI);
      });
  EXPECT_FALSE(r.passes(kAlpha)) << r.describe();
}

TEST(Distribution1DChi2, SamplesFollowPdf) {
  const std::vector<float> w = weights1d();
  const Distribution1D d(w);
  const test::Chi2Result r = test::chi2TestDirections(
      [&](Point2 u) -> std::optional<Vec3> {
        return onSphere({d.sample(u.x).x, u.y});
      },
      [&](const Vec3& dir) { return d.pdf(onSquare(dir).x) / (4 * M_PI); });
  std::printf("[chi2] %-24s %s\n", "distribution 1d", r.describe().c_str());
  EXPECT_TRUE(r.passes(kCaseAlpha)) << r.describe();
  EXPECT_NEAR(r.pdfIntegral, 1.0, 1e-6);
}

TEST(Distribution2D, PdfIntegratesToOneAndSamplesCarryIt) {
  const std::vector<float> w = weights2d();
  const Distribution2D d(w, kWidth, kHeight);
  double integral = 0;  // exact: the pdf is constant on each cell
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x)
      integral += d.pdf({(x + 0.5f) / kWidth, (y + 0.5f) / kHeight}) / (kWidth * kHeight);
  EXPECT_NEAR(integral, 1.0, 1e-6);
  EXPECT_EQ(d.pdf({-0.1f, 0.5f}), 0.0f);
  EXPECT_EQ(d.pdf({0.5f, 1.1f}), 0.0f);
  for (int k = 0; k < 200'000; ++k) {
    RandomStream rs(5, 0, k);
    const Distribution2D::Sample s = d.sample(rs.get2D());
    ASSERT_GT(s.pdf, 0.0f) << "a zero cell was sampled";
    ASSERT_EQ(s.pdf, d.pdf(s.uv));
    ASSERT_TRUE(s.uv.x >= 0 && s.uv.x < 1 && s.uv.y >= 0 && s.uv.y < 1);
  }
  // The ends of the unit square stay in their cells.
  for (float u : {0.0f, std::nextafter(1.0f, 0.0f)})
    for (float v : {0.0f, std::nextafter(1.0f, 0.0f)})
      EXPECT_GT(d.sample({u, v}).pdf, 0.0f) << u << " " << v;
}

TEST(Distribution1D, ZeroCellsAreNeverSampledAndAllZeroHasNoDensity) {
  const std::vector<float> w = {0, 0, 2, 0, 1, 0, 0};
  const Distribution1D d(w);
  EXPECT_DOUBLE_EQ(d.integral(), 3.0 / 7);
  for (float u : {0.0f, 0.1f, 0.5f, 0.66f, 0.67f, 0.99f, std::nextafter(1.0f, 0.0f)}) {
    const Distribution1D::Sample s = d.sample(u);
    EXPECT_TRUE(s.index == 2 || s.index == 4) << u;
    EXPECT_EQ(s.pdf, d.pdf(s.x));
    EXPECT_EQ(cellIndex(s.x, 7), s.index);
  }
  EXPECT_FLOAT_EQ(d.pdf(2.5f / 7), 2 / (3.0f / 7));
  const std::vector<float> zeros = {0, 0, 0};
  const Distribution1D none(zeros);
  EXPECT_EQ(none.sample(0.5f).pdf, 0.0f);
  EXPECT_EQ(none.pdf(0.5f), 0.0f);
  const std::vector<float> zeroRows = {0, 0, 0, 0};
  const Distribution2D noneIn2d(zeroRows, 2, 2);
  EXPECT_EQ(noneIn2d.sample({0.3f, 0.3f}).pdf, 0.0f);
}

TEST(Distribution1D, SampledPointsStayInTheirCellDespiteRounding) {
  // A weight pattern whose cell edges are not representable floats (1/3, 2/3, …).
  const std::vector<float> w = {1, 1e-6f, 1, 1e-6f, 1, 1e-6f};
  const Distribution1D d(w);
  for (int k = 0; k < 100'000; ++k) {
    RandomStream rs(9, 0, k);
    const Distribution1D::Sample s = d.sample(rs.get1D());
    ASSERT_EQ(cellIndex(s.x, 6), s.index);
    ASSERT_EQ(s.pdf, d.pdf(s.x));
  }
}

}  // namespace
}  // namespace strata
