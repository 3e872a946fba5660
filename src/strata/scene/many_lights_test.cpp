// The generated many-lights rooms (scene/many_lights.h): no two of their emitter quads overlap in
// one plane. Where two did, NEE added both lights' emission, while a ray there hits only one of
// them: `strata verify many-lights:1024` failed every NEE technique by ~10 % (image z ≈ +11).
#include "strata/scene/many_lights.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

namespace strata {
namespace {

// An axis-aligned quad: the axis it faces along, its plane's coordinate there, and its extent in
// the other two axes.
struct FlatQuad {
  int axis;
  float plane;
  float lo[2], hi[2];
};

std::vector<FlatQuad> emitterQuads(const Scene& scene) {
  std::vector<FlatQuad> quads;
  const TriangleMesh& mesh = scene.mesh;
  for (size_t t = 0; t + 1 < mesh.size(); t += 2) {  // addQuad's two triangles, corners b … b + 3
    if (!scene.materials[mesh.materialIds[t]].isEmissive()) continue;
    const uint32_t b = mesh.triangles[t][0];
    Vec3 lo = mesh.positions[b], hi = lo;
    for (uint32_t c = 1; c < 4; ++c)
      lo = min(lo, mesh.positions[b + c]), hi = max(hi, mesh.positions[b + c]);
    FlatQuad q{};
    q.axis = lo.x == hi.x ? 0 : lo.y == hi.y ? 1 : 2;
    EXPECT_EQ(lo[q.axis], hi[q.axis]) << "quad " << t / 2 << " is axis-aligned";
    q.plane = lo[q.axis];
    for (int k = 0, a = 0; a < 3; ++a)
      if (a != q.axis) q.lo[k] = lo[a], q.hi[k++] = hi[a];
    quads.push_back(q);
  }
  return quads;
}

int coplanarOverlaps(const std::vector<FlatQuad>& quads) {
  int overlaps = 0;
  for (size_t i = 0; i < quads.size(); ++i)
    for (size_t j = i + 1; j < quads.size(); ++j) {
      const FlatQuad &a = quads[i], &b = quads[j];
      overlaps += a.axis == b.axis && a.plane == b.plane && a.lo[0] < b.hi[0] &&
                  b.lo[0] < a.hi[0] && a.lo[1] < b.hi[1] && b.lo[1] < a.hi[1];
    }
  return overlaps;
}

TEST(ManyLights, NoTwoEmittersOverlapInOnePlane) {
  for (const std::string name : {"many-lights:1024", "many-lights-sun:1024", "many-lights:16384"}) {
    const std::vector<FlatQuad> quads = emitterQuads(*generatedScene(name));
    ASSERT_GT(quads.size(), 1000u) << name;
    EXPECT_EQ(coplanarOverlaps(quads), 0) << name;
  }
  // The check can fail: the same quads pressed into the planes they had before (y = 2.99 under
  // the ceiling, y = 0.01 in the box, z = −1.99 at the back wall) overlap by the hundreds.
  std::vector<FlatQuad> flattened = emitterQuads(*generatedScene("many-lights:1024"));
  for (FlatQuad& q : flattened) q.plane = q.axis == 1 ? (q.plane > 1 ? 2.99f : 0.01f) : -1.99f;
  EXPECT_GT(coplanarOverlaps(flattened), 100);
}

}  // namespace
}  // namespace strata
