// The light BVH's quantised node (lights/compact_light_bounds.h): over 4000 random child bounds
// (boxes large and small, far from the origin, flat and degenerate; cone axes random and
// axis-aligned; cones from a single normal to every direction; one- and two-sided), every lane
// as the walk decodes it holds its bounds — the sphere holds the box, the cone holds the cone,
// the spread and the plane cull's reach are no tighter than the exact ones. And the check is
// sharp: one quantum tighter (what rounding to the nearest gives half the time) is rejected.
#include "strata/lights/compact_light_bounds.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "strata/core/random.h"
#include "strata/sampling/warps.h"

namespace strata {
namespace {

// The amount by which each decoded bound holds the exact one (≥ 0: it holds), in the units of
// its quantum — radius and reach in the node's scale, the cosines in 2^−14.
struct Margins {
  double radius, cone, spread, reach;
};

double dot3(const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

Margins margins(const CompactLightNode& node, int k, const LightBounds& b) {
  const DecodedLane d = decodeLane(node, k);
  const double c[3] = {d.centre.x, d.centre.y, d.centre.z};
  const double wq[3] = {d.w.x, d.w.y, d.w.z};
  const double lenW =
      std::sqrt(double(b.w.x) * b.w.x + double(b.w.y) * b.w.y + double(b.w.z) * b.w.z);
  const double w[3] = {b.w.x / lenW, b.w.y / lenW, b.w.z / lenW};
  double far = 0, reach = 0;
  for (int corner = 0; corner < 8; ++corner) {
    const double x[3] = {corner & 1 ? b.hi.x : b.lo.x, corner & 2 ? b.hi.y : b.lo.y,
                         corner & 4 ? b.hi.z : b.lo.z};
    const double e[3] = {x[0] - c[0], x[1] - c[1], x[2] - c[2]};
    far = std::max(far, std::sqrt(dot3(e, e)));
    reach = std::max(reach, -dot3(e, wq));
  }
  const double lenQ = std::sqrt(dot3(wq, wq));
  const double cr[3] = {w[1] * wq[2] - w[2] * wq[1], w[2] * wq[0] - w[0] * wq[2],
                        w[0] * wq[1] - w[1] * wq[0]};
  const double axisAngle = std::atan2(std::sqrt(dot3(cr, cr)), dot3(w, wq));
  const double thetaO = std::acos(std::clamp(double(b.cosThetaO), -1.0, 1.0));
  // The cone holds the exact one where its angle reaches θo plus the axis' error (or π).
  const double coneNeeded = std::cos(std::min(M_PI, thetaO + axisAngle));
  const double spreadNeeded = double(b.cosThetaE) - 4 * (1 - lenQ);
  Margins m;
  m.radius = (double(d.radius) - far) / node.scale;
  m.cone = (coneNeeded - double(d.cosThetaO)) * 16384;
  m.spread = (spreadNeeded - double(d.cosThetaE)) * 16384;
  m.reach = 1;
  if (d.planeCull) {
    const double err[3] = {b.w.x - wq[0], b.w.y - wq[1], b.w.z - wq[2]};
    const double axisError = std::sqrt(dot3(err, err));
    m.reach = std::min((double(d.reach) - reach) / node.scale,
                       double(node.normalError) >= axisError ? 1.0 : -1.0);
  }
  EXPECT_LE(lenQ, 1.0);
  EXPECT_EQ(d.phi, b.phi);
  EXPECT_EQ(d.twoSided, b.twoSided);
  EXPECT_EQ(d.planeCull, b.oneNormal && !b.twoSided);
  return m;
}

LightBounds randomBounds(RandomStream& r, Vec3 nodeCentre, float nodeSize) {
  LightBounds b;
  const Vec3 centre =
      nodeCentre + Vec3(r.get1D() - 0.5f, r.get1D() - 0.5f, r.get1D() - 0.5f) * nodeSize;
  const float size = nodeSize * (r.get1D() < 0.2f ? 0 : std::pow(10.0f, -4 * r.get1D()));
  Vec3 half = Vec3(r.get1D(), r.get1D(), r.get1D()) * (0.5f * size);
  if (r.get1D() < 0.3f) half.y = 0;  // flat, as a quad light
  b.lo = centre - half;
  b.hi = centre + half;
  const int axis = int(3 * r.get1D());
  if (r.get1D() < 0.4f) {
    const float sign = r.get1D() < 0.5f ? -1 : 1;
    b.w = Vec3(axis == 0 ? sign : 0, axis == 1 ? sign : 0, axis == 2 ? sign : 0);
  } else {
    b.w = sampleUniformSphere(r.get2D());
  }
  const float kind = r.get1D();
  b.cosThetaO = kind < 0.4f ? 1 : kind < 0.6f ? -1 : std::cos(3.1f * r.get1D());
  b.cosThetaE = r.get1D() < 0.7f ? 0 : std::cos(1.5f * r.get1D());
  b.phi = std::pow(10.0f, 6 * r.get1D() - 3);
  b.twoSided = r.get1D() < 0.2f;
  b.oneNormal = b.cosThetaO == 1 && r.get1D() < 0.9f;
  return b;
}

TEST(CompactLightBounds, EveryDecodedLaneHoldsItsBoundsAndOneQuantumLessDoesNot) {
  RandomStream r(24, 4, 0);
  int lanes = 0, tighterRadius = 0, tighterCone = 0, tighterSpread = 0, tighterReach = 0, culls = 0,
      cones = 0;
  for (int n = 0; n < 500; ++n) {
    const float nodeSize = std::pow(10.0f, 4 * r.get1D() - 2);
    const Vec3 nodeCentre =
        n % 3 == 0 ? Vec3(0.0f) : Vec3(r.get1D() - 0.5f, r.get1D(), r.get1D()) * 2000.0f;
    LightBounds children[CompactLightNode::kWidth];
    for (LightBounds& b : children) b = randomBounds(r, nodeCentre, nodeSize);
    CompactLightNode node;
    setNodeFrame(node, children, CompactLightNode::kWidth);
    for (int k = 0; k < CompactLightNode::kWidth; ++k) quantiseLane(node, k, children[k]);
    for (int k = 0; k < CompactLightNode::kWidth; ++k) {
      const Margins m = margins(node, k, children[k]);
      ++lanes;
      ASSERT_GE(m.radius, 0) << "node " << n << " lane " << k << ": the sphere misses the box";
      ASSERT_GE(m.cone, 0) << "node " << n << " lane " << k << ": the cone is too narrow";
      ASSERT_GE(m.spread, 0) << "node " << n << " lane " << k << ": the spread is too narrow";
      ASSERT_GE(m.reach, 0) << "node " << n << " lane " << k << ": the plane cull is too close";
      tighterRadius += m.radius < 1;
      if (children[k].cosThetaO > -1) {
        ++cones;
        tighterCone += m.cone < 1;
      }
      tighterSpread += m.spread < 1;
      if (children[k].oneNormal && !children[k].twoSided) {
        ++culls;
        tighterReach += m.reach < 1;
      }
    }
  }
  // Sharp: rounded outward by less than one quantum in most lanes, so one quantum tighter (and
  // rounding to the nearest, half the time) fails.
  EXPECT_GT(tighterRadius, lanes / 2);
  EXPECT_GT(tighterCone, cones / 2);
  EXPECT_GT(tighterSpread, lanes / 2);
  EXPECT_GT(culls, 100);
  EXPECT_GT(tighterReach, culls / 2);
}

// An unused lane (power 0) has importance 0 whatever it decodes to; an axis-aligned normal is
// exact (no cone widening, no allowance in the plane cull).
TEST(CompactLightBounds, UnusedLanesHaveNoPowerAndAxisAlignedNormalsAreExact) {
  LightBounds quad;
  quad.lo = Vec3(-0.1f, 2.99f, -0.1f);
  quad.hi = Vec3(0.1f, 2.99f, 0.1f);
  quad.w = Vec3(0, -1, 0);
  quad.phi = 3;
  quad.oneNormal = true;
  CompactLightNode node;
  setNodeFrame(node, &quad, 1);
  quantiseLane(node, 0, quad);
  quantiseLane(node, 1, LightBounds{});
  const DecodedLane d = decodeLane(node, 0);
  EXPECT_EQ(d.w, quad.w);
  EXPECT_EQ(d.cosThetaO, 1.0f);
  EXPECT_EQ(d.cosThetaE, 0.0f);
  EXPECT_EQ(node.normalError, 0.0f);
  EXPECT_TRUE(d.planeCull);
  EXPECT_EQ(decodeLane(node, 1).phi, 0.0f);
}

}  // namespace
}  // namespace strata
