#include "strata/lights/compact_light_bounds.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace strata {

namespace {

constexpr double kUnit = 16384;  // 1 / kUnitQuantum
constexpr double kTiny = 1e-12;  // outward past double's rounding of acos and cos

double largestMagnitude(Vec3 v) {
  return std::max(std::fabs(double(v.x)), std::max(std::fabs(double(v.y)), std::fabs(double(v.z))));
}

// The smallest q ≤ 65535 whose decoded q · scale (one float multiply, as the walk does it) is at
// least `needed`.
uint16_t roundedUp(double needed, float scale) {
  auto q = long(std::max(0.0, std::ceil(needed / double(scale))));
  while (q <= 65535 && double(float(q) * scale) < needed) ++q;
  if (q > 65535) throw std::logic_error("compact light bounds: a lane outside its node's frame");
  return uint16_t(q);
}

int16_t cosineRoundedDown(double c) {
  return int16_t(std::clamp(std::floor(c * kUnit), -kUnit, kUnit));
}

struct QuantisedAxis {
  int16_t q[3];
  double angle;   // between w and q
  double defect;  // 1 − |q| / 2^14 ≥ 0
};

// The grid vector within two steps of w · 2^14, no longer than 2^14, that costs the bound least:
// the widening of the cone plus the drop of cos θe it forces.
QuantisedAxis quantiseAxis(Vec3 w) {
  const double len = std::sqrt(double(w.x) * w.x + double(w.y) * w.y + double(w.z) * w.z);
  const double u[3] = {w.x / len, w.y / len, w.z / len};
  // Ranked by tan(angle), which is the angle to within 1e−12 rad for these; the chosen one's
  // angle is computed exactly.
  auto angleTo = [&](const long* q, bool exact) {
    const double cr[3] = {u[1] * q[2] - u[2] * q[1], u[2] * q[0] - u[0] * q[2],
                          u[0] * q[1] - u[1] * q[0]};
    const double sine = std::sqrt(cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2]);
    const double cosine = u[0] * q[0] + u[1] * q[1] + u[2] * q[2];
    return exact ? std::atan2(sine, cosine) : cosine > 0 ? sine / cosine : 4.0;
  };
  long base[3], best[3] = {0, 0, long(kUnit)};
  for (int i = 0; i < 3; ++i) base[i] = std::lround(u[i] * kUnit);
  double bestCost = std::numeric_limits<double>::infinity(), bestDefect = 1;
  for (long dx = -2; dx <= 2; ++dx)
    for (long dy = -2; dy <= 2; ++dy)
      for (long dz = -2; dz <= 2; ++dz) {
        const long q[3] = {base[0] + dx, base[1] + dy, base[2] + dz};
        const long norm2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2];
        if (norm2 == 0 || norm2 > long(kUnit * kUnit)) continue;
        const double defect = 1 - std::sqrt(double(norm2)) / kUnit;
        const double cost = angleTo(q, false) + 4 * defect;
        if (cost < bestCost) {
          bestCost = cost;
          bestDefect = defect;
          std::copy(q, q + 3, best);
        }
      }
  return {{int16_t(best[0]), int16_t(best[1]), int16_t(best[2])}, angleTo(best, true), bestDefect};
}

}  // namespace

void setNodeFrame(CompactLightNode& node, const LightBounds* children, int count) {
  Vec3 lo(std::numeric_limits<float>::infinity()), hi(-std::numeric_limits<float>::infinity());
  for (int k = 0; k < count; ++k) {
    lo = min(lo, children[k].lo);
    hi = max(hi, children[k].hi);
  }
  if (!(lo.x <= hi.x)) lo = hi = Vec3(0.0f);
  const Vec3 extent = hi - lo;
  // 65535 steps over the longest side; never finer than 2^−20 of the coordinates, so that the
  // radius' allowance for float rounding (a few ulps of them) stays far inside 16 bits.
  const double step =
      std::max({double(std::max(extent.x, std::max(extent.y, extent.z))) / 65535,
                std::max(largestMagnitude(lo), largestMagnitude(hi)) * 0x1p-20, 0x1p-100});
  node.origin[0] = lo.x;
  node.origin[1] = lo.y;
  node.origin[2] = lo.z;
  node.scale = std::nextafter(float(step), std::numeric_limits<float>::infinity());
}

void quantiseLane(CompactLightNode& node, int k, const LightBounds& b) {
  const uint8_t bit = uint8_t(1u << k);
  node.twoSided &= uint8_t(~bit);
  node.planeCull &= uint8_t(~bit);
  if (!(b.phi > 0) || !(b.lo.x <= b.hi.x)) {
    node.phi[k] = 0;
    node.centreXY[k][0] = node.centreXY[k][1] = node.centreZRadius[k][0] = 0;
    node.centreZRadius[k][1] = node.cosThetaEReach[k][0] = node.cosThetaEReach[k][1] = 0;
    node.axisXY[k][0] = node.axisXY[k][1] = 0;
    node.axisZCosThetaO[k][0] = node.axisZCosThetaO[k][1] = int16_t(kUnit);
    return;
  }
  node.phi[k] = b.phi;
  const double centre[3] = {0.5 * (double(b.lo.x) + b.hi.x), 0.5 * (double(b.lo.y) + b.hi.y),
                            0.5 * (double(b.lo.z) + b.hi.z)};
  const double half[3] = {0.5 * (double(b.hi.x) - b.lo.x), 0.5 * (double(b.hi.y) - b.lo.y),
                          0.5 * (double(b.hi.z) - b.lo.z)};
  uint16_t* const q[3] = {&node.centreXY[k][0], &node.centreXY[k][1], &node.centreZRadius[k][0]};
  for (int a = 0; a < 3; ++a)
    *q[a] =
        uint16_t(std::clamp(std::lround((centre[a] - node.origin[a]) / node.scale), 0L, 65535L));
  const DecodedLane at = decodeLane(node, k);
  const double offset[3] = {at.centre.x - centre[0], at.centre.y - centre[1],
                            at.centre.z - centre[2]};
  // The farthest corner from the decoded centre, plus a few ulps of the coordinates for a walk
  // whose compiler contracts the decode's multiply and add.
  double far2 = 0;
  for (int a = 0; a < 3; ++a)
    far2 += (std::fabs(offset[a]) + half[a]) * (std::fabs(offset[a]) + half[a]);
  const double ulps = std::max(largestMagnitude(b.lo), largestMagnitude(b.hi)) * 0x1p-21;
  node.centreZRadius[k][1] = roundedUp(std::sqrt(far2) + ulps, node.scale);

  const QuantisedAxis axis = quantiseAxis(b.w);
  node.axisXY[k][0] = axis.q[0];
  node.axisXY[k][1] = axis.q[1];
  node.axisZCosThetaO[k][0] = axis.q[2];
  const double thetaO = std::acos(std::clamp(double(b.cosThetaO), -1.0, 1.0));
  node.axisZCosThetaO[k][1] =
      cosineRoundedDown(std::cos(std::min(M_PI, thetaO + axis.angle + kTiny)));
  node.cosThetaEReach[k][0] = uint16_t(
      cosineRoundedDown(double(b.cosThetaE) - (axis.defect > 0 ? 4 * axis.defect + kTiny : 0)));
  if (b.twoSided) node.twoSided |= bit;
  if (b.oneNormal && !b.twoSided) {
    // max over the box's corners x of (decoded centre − x) · q / 2^14
    const double wq[3] = {axis.q[0] / kUnit, axis.q[1] / kUnit, axis.q[2] / kUnit};
    double reach = ulps;
    for (int a = 0; a < 3; ++a) reach += offset[a] * wq[a] + std::fabs(wq[a]) * half[a];
    node.cosThetaEReach[k][1] = roundedUp(reach, node.scale);
    const double e[3] = {b.w.x - wq[0], b.w.y - wq[1], b.w.z - wq[2]};
    const double error = std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    if (error > 0)
      node.normalError = std::max(
          node.normalError, std::nextafter(float(error), std::numeric_limits<float>::infinity()));
    node.planeCull |= bit;
  } else {
    node.cosThetaEReach[k][1] = 0;
  }
}

DecodedLane decodeLane(const CompactLightNode& node, int k) {
  DecodedLane d;
  d.centre = Vec3(float(node.centreXY[k][0]) * node.scale + node.origin[0],
                  float(node.centreXY[k][1]) * node.scale + node.origin[1],
                  float(node.centreZRadius[k][0]) * node.scale + node.origin[2]);
  d.radius = float(node.centreZRadius[k][1]) * node.scale;
  d.w = Vec3(float(node.axisXY[k][0]) * kUnitQuantum, float(node.axisXY[k][1]) * kUnitQuantum,
             float(node.axisZCosThetaO[k][0]) * kUnitQuantum);
  d.cosThetaO = float(node.axisZCosThetaO[k][1]) * kUnitQuantum;
  d.cosThetaE = float(int16_t(node.cosThetaEReach[k][0])) * kUnitQuantum;
  d.reach = float(node.cosThetaEReach[k][1]) * node.scale;
  d.phi = node.phi[k];
  d.twoSided = node.twoSided >> k & 1;
  d.planeCull = node.planeCull >> k & 1;
  return d;
}

}  // namespace strata
