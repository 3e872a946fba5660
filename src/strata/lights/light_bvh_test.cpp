// The light BVH (lights/light_bvh.h) at 14 shading points of many-lights:200 under a sky: every
// pick's pmf is pmf()'s to the bit, picks follow pmf (χ², "no pick" an outcome of its own), the
// test tells the BVH from uniform and from a BVH that forgets the glossy lobe, and no light that
// can light a point has pmf 0.
#include "strata/lights/light_bvh.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "strata/core/random.h"
#include "strata/lights/light_array.h"
#include "strata/render/render_scene.h"
#include "strata/sampling/warps.h"
#include "strata/scene/loader.h"
#include "tests/support/analytic_lights.h"
#include "tests/support/stats.h"

namespace strata {
namespace {

using test::frequencyChi2PValue;

// many-lights:200 under a sky, with a light BVH: 200 quads (400 triangle lights) of powers over
// three decades, facing down, sideways and up, some in an open box, plus the environment.
struct BvhScene {
  BvhScene() : rs(makeScene(), makeSettings()) {}
  static Scene makeScene() {
    Scene scene = loadSceneByPathOrName("many-lights:200");
    scene.lights = {EnvironmentDesc{Color(0.2f)}};
    return scene;
  }
  static Settings makeSettings() {
    Settings s;
    s.lightSelect = "bvh";
    return s;
  }
  // Shading points across the room, with normals in every direction; every other one glossy (a
  // sharp or a rough GGX lobe about a random mirror direction), which the BVH weighs by; every
  // third one reflects only (its BSDF is 0 below its plane), so lights behind it are culled.
  static std::vector<LightSampleContext> contexts() {
    std::vector<LightSampleContext> out;
    RandomStream r(5, 0, 0);
    for (int i = 0; i < 12; ++i) {
      const Vec3 p(-2.8f + 5.6f * r.get1D(), 0.05f + 2.9f * r.get1D(), -1.9f + 4.6f * r.get1D());
      out.push_back({p, sampleUniformSphere(r.get2D()), 0});
      if (i % 2 == 1)
        out.back().lobe = {sampleUniformSphere(r.get2D()), i % 4 == 1 ? 0.005f : 0.1f};
      out.back().reflectsOnly = i % 3 == 2;
    }
    out.push_back({{1.2f, 0.05f, -0.8f}, {0, 1, 0}, 0});   // inside the open box, on its floor
    out.push_back({{0.0f, 2.995f, 0.0f}, {0, -1, 0}, 0});  // on the ceiling, among its lights
    out.push_back(kAfar);  // where every child of the root is far: picks drawn by power
    return out;
  }
  // 60 m in front of the open room, looking in: the room's bounding radius is under 5 m, below
  // kFarRatio of the distance.
  static constexpr LightSampleContext kAfar{{0.0f, 1.5f, 60.0f}, {0, 0, -1}, 0};
  RenderScene rs;
};

// A node's bound is looser than its children's, so a walk can reach a node whose children both have
// importance 0 (every light below is culled: none can contribute); that pick fails. So the pmfs sum
// to 1 − P(no pick), and the counts are tested with "no pick" as one more outcome.
TEST(LightBvh, PmfsAndNoPickSumToOneAndPicksFollowThemAtEveryShadingPoint) {
  const BvhScene scene;
  const LightSampler& bvh = scene.rs.lightSampler();
  const LightList lights = scene.rs.lights();
  const auto contexts = BvhScene::contexts();
  const double alpha = test::sidakAlpha(0.01, int(contexts.size()));
  int rejectedWrong = 0, glossy = 0, rejectedLobeless = 0;
  double noPick = 0;
  for (const LightSampleContext& ctx : contexts) {
    std::vector<double> pmf(lights.size() + 1), uniform(lights.size() + 1);
    double sum = 0;
    for (const Light* l : lights) sum += pmf[l->index()] = bvh.pmf(ctx, *l);
    EXPECT_LE(sum, 1 + 1e-5);
    pmf.back() = std::max(0.0, 1 - sum);  // "no pick"
    for (size_t i = 0; i < lights.size(); ++i) uniform[i] = sum / lights.size();
    uniform.back() = pmf.back();
    std::vector<double> count(lights.size() + 1, 0);
    for (int k = 0; k < 200'000; ++k) {
      RandomStream rs(77, k, 0);
      const std::optional<SampledLight> s = bvh.sample(ctx, rs.getBits());
      if (!s) {
        count.back() += 1;
        continue;
      }
      // The probability of the pick is the product of the branch probabilities taken, and pmf()
      // replays it to the bit.
      ASSERT_EQ(s->pmf, bvh.pmf(ctx, *s->light));
      count[s->light->index()] += 1;
    }
    EXPECT_GT(frequencyChi2PValue(count, pmf, "bvh"), alpha);
    noPick = std::max(noPick, pmf.back());
    rejectedWrong += frequencyChi2PValue(count, uniform, "bvh against uniform (wrong)") < alpha;
    if (ctx.lobe.alpha > 0) {  // wrong twin: the pmf of a BVH that forgets the lobe
      LightSampleContext lobeless = ctx;
      lobeless.lobe = {};
      std::vector<double> wrong(lights.size() + 1);
      double wrongSum = 0;
      for (const Light* l : lights) wrongSum += wrong[l->index()] = bvh.pmf(lobeless, *l);
      wrong.back() = std::max(0.0, 1 - wrongSum);
      ++glossy;
      // A no-pick the twin cannot make rejects it outright (the χ² helper fails on such a count).
      rejectedLobeless += (wrong.back() == 0 && count.back() > 0) ||
                          frequencyChi2PValue(count, wrong, "bvh without the lobe (wrong)") < alpha;
    }
  }
  EXPECT_EQ(rejectedWrong, int(contexts.size())) << "the test must tell the BVH from uniform";
  EXPECT_EQ(rejectedLobeless, glossy) << "the test must see the glossy lobe";
  RecordProperty("worst_no_pick_probability", std::to_string(noPick));
}

// Whether light l can light ctx: one of 64 points sampled on it sends radiance there from the side
// of ctx.n the receiver scatters (either side, unless it reflects only).
bool canLight(const Light& l, const LightSampleContext& ctx) {
  for (int k = 0; k < 64; ++k) {
    RandomStream r(3, k, l.index());
    const std::optional<LightLiSample> s = l.sampleLi(ctx, r.get2D());
    if (s && !isBlack(s->L) && (ctx.reflectsOnly ? dot(s->wi, ctx.n) > 0 : dot(s->wi, ctx.n) != 0))
      return true;
  }
  return false;
}

// The importance is a bound: a light that can light the shading point never gets pmf 0.
TEST(LightBvh, NoLightThatCanContributeHasProbabilityZero) {
  const BvhScene scene;
  int lit = 0, culled = 0;
  for (const LightSampleContext& ctx : BvhScene::contexts())
    for (const Light* l : scene.rs.lights()) {
      const float pmf = scene.rs.lightSampler().pmf(ctx, *l);
      if (canLight(*l, ctx)) {
        ++lit;
        EXPECT_GT(pmf, 0.0f) << "light " << l->index();
      } else {
        culled += pmf == 0;
      }
    }
  EXPECT_GT(lit, 1000);
  EXPECT_GT(culled, 0) << "the BVH culls lights that face away";
}

// A receiver that reflects only is lit from one side of its plane: the BVH culls lights behind it
// that it would weigh at a receiver that transmits (the same point without the flag), and keeps
// every light that can light it (the test above). That test can fail: the same points with the
// normal turned over — a cull of the wrong side — leave lights that light them with pmf 0.
TEST(LightBvh, AReceiverThatReflectsOnlyCullsLightsBehindItAndKeepsThoseInFront) {
  const BvhScene scene;
  const LightSampler& bvh = scene.rs.lightSampler();
  int culledBehind = 0, missedByTheWrongSide = 0;
  for (LightSampleContext ctx : BvhScene::contexts()) {
    if (!ctx.reflectsOnly) continue;
    LightSampleContext transmitting = ctx, wrongSide = ctx;
    transmitting.reflectsOnly = false;
    wrongSide.n = -ctx.n;
    for (const Light* l : scene.rs.lights()) {
      const bool lights = canLight(*l, ctx);
      culledBehind += !lights && bvh.pmf(ctx, *l) == 0 && bvh.pmf(transmitting, *l) > 0;
      missedByTheWrongSide += lights && bvh.pmf(wrongSide, *l) == 0;
    }
  }
  EXPECT_GT(culledBehind, 100);
  EXPECT_GT(missedByTheWrongSide, 100) << "the check must see a cull of the wrong side";
  RecordProperty("culled_behind", culledBehind);
}

// Parallel lights whose normals rounding left apart (normalize((0, −s², 0)) is not (0, −1, 0) for
// every s, as in the rooms' quads) keep one narrow cone and the plane cull: a point just behind
// their plane, inside their bounding sphere, gets pmf 0 from both (issue 24, seventh round: the
// cones of the rooms' ceiling clusters were the whole sphere, and nothing was culled by plane).
// A neighbour tilted by 1e-3 rad is more than kPlaneTilt off: no plane cull, and a point just
// above the flat one's plane that the tilted one lights keeps a positive pmf.
struct TwoTriangles {
  TwoTriangles(const std::array<Vec3, 3>& a, const std::array<Vec3, 3>& b)
      : rs(scene(a, b), Settings{}) {}
  static Scene scene(const std::array<Vec3, 3>& a, const std::array<Vec3, 3>& b) {
    Scene s;
    s.materials.resize(1);
    s.materials[0].emission = Color(1.0f);
    s.mesh.positions = {a[0], a[1], a[2], b[0], b[1], b[2]};
    s.mesh.triangles = {{0, 1, 2}, {3, 4, 5}};
    s.mesh.materialIds = {0, 0};
    return s;
  }
  float pmf(const Vec3& p, int light) const {
    return rs.lightSampler().pmf({p, {0, -1, 0}, 0}, *rs.lights()[size_t(light)]);
  }
  RenderScene rs;
};

TEST(LightBvh, ParallelLightsWhoseNormalsRoundingLeftApartKeepOneConeAndThePlaneCull) {
  // A facing-down triangle of side s at x = 2: the first s whose normal rounds off (0, −1, 0).
  auto down = [](float x0, float s) {
    return std::array<Vec3, 3>{Vec3(x0, 0, 0), Vec3(x0 + s, 0, 0), Vec3(x0, 0, s)};
  };
  float side = 0.02f;
  auto normalOf = [](const std::array<Vec3, 3>& t) {
    return normalize(cross(t[1] - t[0], t[2] - t[0]));
  };
  while (normalOf(down(2, side)) == Vec3(0, -1, 0) && side < 1) side += 0.0001f;
  const Vec3 ulpApart = normalOf(down(2, side));
  ASSERT_NE(ulpApart, Vec3(0, -1, 0)) << "every size rounds to (0, -1, 0): no test";
  ASSERT_EQ(normalOf(down(0, 1)), Vec3(0, -1, 0));

  LightBounds a = *TwoTriangles(down(0, 1), down(2, side)).rs.lights()[0]->bounds();
  LightBounds b = *TwoTriangles(down(0, 1), down(2, side)).rs.lights()[1]->bounds();
  const LightBounds u = unite(a, b);
  EXPECT_GT(u.cosThetaO, 0.9999f) << "one narrow cone, not the whole sphere";
  EXPECT_LE(u.normalTilt, kPlaneTilt);

  const TwoTriangles parallel(down(0, 1), down(2, side));
  const Vec3 behind(1.5f, 0.002f, 0.3f), inFront(1.5f, -0.002f, 0.3f);  // inside the sphere
  EXPECT_EQ(parallel.pmf(behind, 0), 0.0f);
  EXPECT_EQ(parallel.pmf(behind, 1), 0.0f);
  EXPECT_GT(parallel.pmf(inFront, 0), 0.0f);
  EXPECT_GT(parallel.pmf(inFront, 1), 0.0f);

  // Tilted: its corner at x = 3 is 1 mm up, its normal (1e-3, −1, 0) (unnormalised).
  const std::array<Vec3, 3> tilted = {Vec3(2, 0, 0), Vec3(3, 0.001f, 0), Vec3(2, 0, 1)};
  const TwoTriangles neighbours(down(0, 1), tilted);
  EXPECT_GT(
      unite(*neighbours.rs.lights()[0]->bounds(), *neighbours.rs.lights()[1]->bounds()).normalTilt,
      kPlaneTilt);
  const Vec3 p(3.5f, 0.0012f, 0.5f);  // above the flat plane, below the tilted one's
  LightSampleContext ctx{p, {0, -1, 0}, 0};
  const std::optional<LightLiSample> lit = neighbours.rs.lights()[1]->sampleLi(ctx, {0.9f, 0.05f});
  ASSERT_TRUE(lit && !isBlack(lit->L)) << "the tilted light does light p";
  EXPECT_GT(neighbours.pmf(p, 1), 0.0f);
}

// Seen from afar (light_bvh.h, kFarRatio), a child's lights are drawn by power (the visible power
// the BVH weighs by, render/light_visibility.h): pmf / φ is one
// value per child of the root, at most eight, where the walk to every light (one per leaf) would
// give each light a value of its own. Inside the room most groups are near, and the values many;
// a glossy receiver, whose lobe can tell a far group's lights apart, walks on to the leaves.
TEST(LightBvh, SeenFromAfarAChildsLightsAreDrawnInProportionToPower) {
  const BvhScene scene;
  auto distinctPmfPerPower = [&](const LightSampleContext& ctx) {
    std::vector<double> values;
    for (const Light* l : scene.rs.lights())
      if (const float pmf = scene.rs.lightSampler().pmf(ctx, *l); pmf > 0 && l->bounds())
        values.push_back(double(pmf) / (double(l->bounds()->phi) * l->visibility()));
    std::sort(values.begin(), values.end());
    int distinct = values.empty() ? 0 : 1;
    for (size_t i = 1; i < values.size(); ++i) distinct += values[i] > values[i - 1] * (1 + 1e-5);
    return distinct;
  };
  const int afar = distinctPmfPerPower(BvhScene::kAfar);
  EXPECT_GE(afar, 2);
  EXPECT_LE(afar, LightBvh::kWidth);
  EXPECT_GT(distinctPmfPerPower({{0.0f, 1.5f, 0.5f}, {0, 1, 0}, 0}), 4 * LightBvh::kWidth)
      << "inside the room";
  LightSampleContext glossy = BvhScene::kAfar;
  glossy.lobe = {{0, 0, 1}, 0.1f};
  EXPECT_GT(distinctPmfPerPower(glossy), 4 * LightBvh::kWidth) << "a glossy receiver walks on";
}

// Where every light shares one bound (the Cornell box: one quad light, two triangles), the BVH's
// importance is power times one common factor, so its pmf is the power's at every point it lights;
// `bvh` then draws from the light array (lights/light_samplers.cpp), whose slots give the same
// distribution to within one slot. Where the bounds differ (many-lights:200) that premise fails,
// and `bvh` is the tree.
TEST(LightBvh, WhereAllLightsShareOneBoundItsPmfIsThePowersAndBvhDrawsFromTheArray) {
  // Over 32 shading points in the box [lo, lo + size] (those where some light has pmf > 0).
  auto maxDeviationFromPower = [](const RenderScene& rs, const LightSampler& bvh, Vec3 lo,
                                  Vec3 size) {
    double total = 0, deviation = 0;
    for (const Light* l : rs.lights()) total += luminance(l->power());
    RandomStream r(24, 1, 0);
    int lit = 0;
    for (int i = 0; i < 32; ++i) {
      const Vec3 p = lo + Vec3(r.get1D(), r.get1D(), r.get1D()) * size;
      const LightSampleContext ctx{p, sampleUniformSphere(r.get2D()), 0};
      double sum = 0;
      for (const Light* l : rs.lights()) sum += bvh.pmf(ctx, *l);
      if (sum == 0) continue;  // nothing here can be lit
      ++lit;
      for (const Light* l : rs.lights())
        deviation =
            std::max(deviation, std::fabs(bvh.pmf(ctx, *l) * total / luminance(l->power()) - 1));
    }
    EXPECT_GT(lit, 8);
    return deviation;
  };
  Settings settings;
  settings.lightSelect = "bvh";
  const RenderScene box(loadSceneByPathOrName("cornell-box"), settings);
  ASSERT_EQ(box.lights().size(), 2u);
  const Vec3 boxLo(0.0f), boxSize(556, 548, 559);  // cornell-box.obj's extent
  EXPECT_LT(maxDeviationFromPower(box, LightBvh(box.lights()), boxLo, boxSize), 1e-6);  // rounding
  const auto* array = dynamic_cast<const LightArray*>(&box.lightSampler());
  ASSERT_NE(array, nullptr) << "bvh draws from the light array here";
  EXPECT_LT(maxDeviationFromPower(box, *array, boxLo, boxSize),
            2.0 / (LightArray::kSlotsPerLight * 2));

  const BvhScene many;
  EXPECT_EQ(dynamic_cast<const LightArray*>(&many.rs.lightSampler()), nullptr);
  EXPECT_GT(maxDeviationFromPower(many.rs, many.rs.lightSampler(), Vec3(-2.8f, 0.05f, -1.9f),
                                  Vec3(5.6f, 2.9f, 4.6f)),
            0.5)
      << "distinct bounds: the BVH is not the power";
}

}  // namespace
}  // namespace strata
