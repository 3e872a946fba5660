// The lights' visibility (render/light_visibility.h): open lights measure 1, covered ones the
// floor 1/17, half-covered ones half (within the binomial bound of their rays), and a two-sided
// light covered on one side half exactly; and the selectors that weigh by it stay unbiased on a
// light the rays found covered yet visible through a 1 mm slit — where the measure's wrong twin,
// the escaped share without its +1, must be rejected.
#include "strata/render/light_visibility.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <string>

#include "strata/scene/many_lights.h"
#include "strata/settings/presets.h"
#include "tests/support/render.h"
#include "tests/support/stats.h"

namespace strata {
namespace {

// Unit quad lights in the plane y = 0, facing up (+y), at x = x0 … x0 + 1; an occluder 1 mm
// above covers x0 − 0.2 … x0 + cover (and 0.2 beyond the light in z).
const Vec3 kAlongX(1, 0, 0), kAlongZ(0, 0, 1);
void addLight(Scene& scene, float x0, uint32_t light) {
  addQuad(scene, {x0, 0, 0}, kAlongZ, kAlongX, light);
}
void addCover(Scene& scene, float x0, float cover, uint32_t occluder) {
  addQuad(scene, {x0 - 0.2f, 0.001f, -0.2f}, {0, 0, 1.4f}, {cover + 0.2f, 0, 0}, occluder);
}

// How many of a light's rays escaped: (escaped + 1) / (kRays + 1) is its visibility.
int escapedRays(float visibility) {
  return int(std::lround(visibility * (LightVisibility::kRays + 1))) - 1;
}

constexpr float kOpen = 1, kCovered = 1.0f / (LightVisibility::kRays + 1);
constexpr int kHalfCovered = 16;

TEST(LightVisibility, OpenLightsOneCoveredOnesTheFloorHalfCoveredHalf) {
  Scene scene;
  const uint32_t occluder = addDiffuseMaterial(scene, "occluder", Color(0.5f), Color(0.0f));
  const uint32_t light = addDiffuseMaterial(scene, "light", Color(0.0f), Color(1.0f));
  const uint32_t twoSided = addDiffuseMaterial(scene, "twoSided", Color(0.0f), Color(1.0f), true);
  addLight(scene, 0, light);  // triangles 0, 1: open
  addLight(scene, 4, light);  // 2, 3: covered (by 4, 5)
  addCover(scene, 4, 1.2f, occluder);
  for (int i = 0; i < kHalfCovered; ++i) {  // 6 + 4i, 7 + 4i: half-covered (by 8 + 4i, 9 + 4i)
    addLight(scene, 8 + 3.0f * float(i), light);
    addCover(scene, 8 + 3.0f * float(i), 0.5f, occluder);
  }
  const size_t twoSidedFirst = scene.mesh.size();
  addLight(scene, 80, twoSided);  // open above, covered below
  addQuad(scene, {79.8f, -0.001f, -0.2f}, {1.4f, 0, 0}, {0, 0, 1.4f}, occluder);

  const LightVisibility v = measureLightVisibility(scene, Accel(scene));
  ASSERT_EQ(v.ofTriangle.size(), scene.mesh.size());
  for (size_t t : {0, 1}) EXPECT_EQ(v.ofTriangle[t], kOpen) << t;
  for (size_t t : {2, 3}) EXPECT_EQ(v.ofTriangle[t], kCovered) << t;
  // Each half-covered light's rays escape as Bernoulli draws of mean ½ (to the share of
  // directions that leave under the cover's edge, ~1e-5): stratified draws vary less than
  // independent ones, so the binomial bound holds for their sum.
  int escaped = 0, rays = 0;
  for (int i = 0; i < kHalfCovered; ++i)
    for (size_t t = 6 + 4 * size_t(i); t < 8 + 4 * size_t(i); ++t) {
      escaped += escapedRays(v.ofTriangle[t]);
      rays += LightVisibility::kRays;
      EXPECT_EQ(v.ofTriangle[t + 2], 1.0f) << "an occluder is no light";
    }
  const double bound = test::zThreshold(1e-4) * std::sqrt(0.25 * rays);
  EXPECT_LT(std::fabs(escaped - 0.5 * rays), bound) << escaped << " of " << rays << " escaped";
  // Half the rays of a two-sided light leave from each side: one side open, the other covered.
  for (size_t t = twoSidedFirst; t < twoSidedFirst + 2; ++t)
    EXPECT_EQ(v.ofTriangle[t], float(LightVisibility::kRays / 2 + 1) / (LightVisibility::kRays + 1))
        << t;
}

// The measure without its +1: a light none of whose rays escaped gets probability 0.
class WithoutTheFloor : public LightSampler {
 public:
  explicit WithoutTheFloor(LightList lights) : lights_(lights.begin(), lights.end()) {
    for (const Light* l : lights_)
      weight_.push_back(double(luminance(l->power())) * escapedRays(l->visibility()));
    total_ = std::accumulate(weight_.begin(), weight_.end(), 0.0);
  }
  std::optional<SampledLight> sample(const LightSampleContext&, uint64_t u) const override {
    double x = double(u >> 11) * 0x1p-53 * total_;
    for (size_t i = 0; i < lights_.size(); ++i) {
      if (x < weight_[i]) return SampledLight{lights_[i], float(weight_[i] / total_)};
      x -= weight_[i];
    }
    return std::nullopt;
  }
  float pmf(const LightSampleContext&, const Light& light) const override {
    return float(weight_[light.index()] / total_);
  }

 private:
  std::vector<const Light*> lights_;
  std::vector<double> weight_;
  double total_ = 0;
};

// A floor lit by an open light and by a bright one that a cover hides but for a 1 mm slit, which
// the measure's rays miss: under NEE (the only way its light reaches the floor here) the
// weighted selectors must still match the unweighted reference, and the twin must not.
class ThroughASlit : public testing::Test {
 protected:
  ThroughASlit() {
    const uint32_t floor = addDiffuseMaterial(scene_, "floor", Color(0.5f), Color(0.0f));
    const uint32_t occluder = addDiffuseMaterial(scene_, "occluder", Color(0.0f), Color(0.0f));
    const uint32_t open = addDiffuseMaterial(scene_, "open", Color(0.0f), Color(1.0f));
    const uint32_t bright = addDiffuseMaterial(scene_, "bright", Color(0.0f), Color(1000.0f));
    addQuad(scene_, {-2, 0, -2}, {0, 0, 4}, {4, 0, 0}, floor);
    addQuad(scene_, {-0.25f, 1, -0.25f}, {0.5f, 0, 0}, {0, 0, 0.5f}, bright);  // facing down
    addQuad(scene_, {-0.45f, 0.999f, -0.45f}, {0.699f, 0, 0}, {0, 0, 0.9f}, occluder);
    addQuad(scene_, {0.6f, 1, -0.25f}, {0.5f, 0, 0}, {0, 0, 0.5f}, open);
    scene_.camera = {{0, 0.6f, 2.2f}, {0, 0, 0}, {0, 1, 0}, 60};
    scene_.settings.width = scene_.settings.height = 12;
    scene_.settings.maxDepth = 1;
  }
  Settings nee(bool visibility) const {
    Settings s = test::presetSettings(scene_, "nee");
    s.lightSelect = "power";
    s.lightVisibility = visibility;
    return s;
  }
  Scene scene_;
};

TEST_F(ThroughASlit, WeighedByVisibilityTheSelectorsStayUnbiasedAndTheTwinWithoutItsFloorIsNot) {
  const RenderScene measured(scene_, nee(true));
  ASSERT_EQ(measured.lights()[0]->visibility(), kCovered) << "the rays found the slit: no test";
  ASSERT_EQ(measured.lights()[1]->visibility(), kCovered) << "the rays found the slit: no test";
  constexpr int kBlock = 6, kComparisons = 3 * 4 * 3;  // 3 renders, 2 × 2 blocks, 3 channels
  const double z = test::zThreshold(0.01, kComparisons);
  const auto reference = test::renderScene(scene_, nee(false), 65536, 0, 1000);
  for (const char* select : {"power", "bvh"}) {
    Settings s = nee(true);
    s.lightSelect = select;
    const auto img = test::renderScene(scene_, s, 4096, 0, 1);
    const BlockZTest r = blockZTest(img.film, reference.film, kBlock);
    EXPECT_LT(std::fabs(r.worstZ), z) << select << ": " << r.testMean << " vs " << r.referenceMean;
    RecordProperty(std::string(select) + "_max_abs_z", std::to_string(std::fabs(r.worstZ)));
  }
  const auto twin = test::renderScene(scene_, nee(true), 4096, 0, 1, [](LightList lights) {
    return std::make_unique<WithoutTheFloor>(lights);
  });
  const BlockZTest r = blockZTest(twin.film, reference.film, kBlock);
  EXPECT_GT(std::fabs(r.worstZ), z)
      << "the twin went unnoticed: " << r.testMean << " vs " << r.referenceMean;
  RecordProperty("twin_max_abs_z", std::to_string(std::fabs(r.worstZ)));
}

}  // namespace
}  // namespace strata
