// RIS on its own (integrators/ris.h), fast enough for the sanitizer run: three sphere lights of
// different sizes and brightness above a shading point, the integrand g = luminance(Le) · cos θ and
// the target p̂ = g. The RIS estimate g(y) · W must agree with plain sampling from the source
// (g(x) / p_source(x)), both being unbiased estimates of ∫ g; the `slide` variant must be M times
// too bright, as ris.h derives; and RIS with a perfect target must have lower variance.
#include "strata/integrators/ris.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "strata/core/random.h"
#include "strata/lights/light_array.h"
#include "strata/lights/sphere_light.h"
#include "tests/support/stats.h"

namespace strata {
namespace {

struct Estimate {
  double mean = 0, variance = 0;  // of one estimate
  double varianceError = 0;       // standard error of `variance`, from 20 batches' variances
};

template <class F>
Estimate estimate(int n, F&& draw) {
  constexpr int kBatches = 20;
  double sum = 0, sumSq = 0, batchSum = 0, batchSumSq = 0;
  for (int b = 0; b < kBatches; ++b) {
    double s = 0, s2 = 0;
    const int per = n / kBatches;
    for (int i = 0; i < per; ++i) {
      const double x = draw(uint64_t(b * per + i));
      s += x;
      s2 += x * x;
    }
    sum += s;
    sumSq += s2;
    const double v = (s2 - s * s / per) / (per - 1);
    batchSum += v;
    batchSumSq += v * v;
  }
  const double m = sum / n, vb = batchSum / kBatches;
  return {m, (sumSq / n - m * m) * n / (n - 1),
          std::sqrt((batchSumSq / kBatches - vb * vb) / (kBatches - 1))};
}

class Ris : public testing::Test {
 protected:
  Ris() {
    const float emission[] = {1, 20, 300};
    for (int i = 0; i < 3; ++i) {
      Material m;
      m.name = "light" + std::to_string(i);
      m.kind = DiffuseMaterial{Color(0.0f)};
      m.emission = Color(emission[i]);
      materials_.push_back(m);
    }
    lights_.push_back(std::make_unique<SphereLight>(Vec3(0, 0, 2), 1.0f, materials_[0], 0));
    lights_.push_back(std::make_unique<SphereLight>(Vec3(3, 0, 1), 0.3f, materials_[1], 1));
    lights_.push_back(std::make_unique<SphereLight>(Vec3(-2, 1, 4), 0.1f, materials_[2], 2));
    for (const auto& l : lights_) list_.push_back(l.get());
    source_ = std::make_unique<LightArray>(list_);
  }

  static float g(const LightLiSample& s) { return luminance(s.L) * std::max(s.wi.z, 0.0f); }

  Estimate plain(int n) const {
    return estimate(n, [&](uint64_t i) {
      RandomStream r(i, 1, 0);
      const auto light = source_->sample(ctx_, r.getBits());
      const auto ls = light->light->sampleLi(ctx_, r.get2D());
      return ls ? double(g(*ls)) / (double(light->pmf) * ls->pdf) : 0.0;
    });
  }
  Estimate resampled(int n, int m, RisWeight weight) const {
    return estimate(n, [&](uint64_t i) {
      RandomStream r(i, 2, 0);
      const uint64_t bits = r.getBits();
      const auto c = resampleLight(*source_, ctx_, bits, r.get2D(), m, weight,
                                   [](const Light&, const LightLiSample& s) { return g(s); });
      return c ? double(g(c->sample)) * c->contributionWeight : 0.0;
    });
  }

  std::vector<Material> materials_;
  std::vector<std::unique_ptr<Light>> lights_;
  std::vector<const Light*> list_;
  std::unique_ptr<LightArray> source_;
  LightSampleContext ctx_{{0, 0, 0}, {0, 0, 1}, 0};
};

TEST_F(Ris, UnbiasedWeightsAgreeWithPlainSamplingAndSlideIsMTimesTooBright) {
  constexpr int kN = 100'000;
  const double z = test::zThreshold(0.01, 8);
  const Estimate reference = plain(kN);
  for (int m : {1, 4, 16}) {
    for (RisWeight w : {RisWeight::Talbot, RisWeight::SlideNormalized}) {
      const Estimate e = resampled(kN, m, w);
      EXPECT_NEAR(e.mean, reference.mean, z * std::sqrt((e.variance + reference.variance) / kN))
          << "M = " << m << ", " << nameOf(kRisWeightNames, w);
    }
  }
  const Estimate slide = resampled(kN, 4, RisWeight::Slide);
  const double sigma = std::sqrt((slide.variance + 16 * reference.variance) / kN);
  EXPECT_NEAR(slide.mean, 4 * reference.mean, z * sigma) << "the predicted factor M";
  EXPECT_GT(std::fabs(slide.mean - reference.mean), z * sigma);
}

// With p̂ equal to the integrand, more candidates approach the zero-variance choice: the variance
// drop is tested against the spread of batch variances (no normality assumed).
TEST_F(Ris, APerfectTargetLowersTheVariance) {
  constexpr int kN = 100'000;
  const Estimate one = resampled(kN, 1, RisWeight::Talbot);
  const Estimate many = resampled(kN, 16, RisWeight::Talbot);
  RecordProperty("variance_ratio", std::to_string(one.variance / many.variance));
  EXPECT_GT(one.variance - many.variance,
            test::zThreshold(0.01) * std::hypot(one.varianceError, many.varianceError));
}

}  // namespace
}  // namespace strata
