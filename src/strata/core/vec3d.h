// A double-precision 3-vector for geometry that subtracts nearly equal quantities (spherical
// triangles, cones of small or distant spheres). Float in, float out: only the intermediate steps
// are in double.
#pragma once

#include <algorithm>
#include <cmath>

#include "strata/core/vec.h"

namespace strata {

struct Vec3d {
  double x = 0, y = 0, z = 0;
  constexpr Vec3d() = default;
  constexpr Vec3d(double x_, double y_, double z_) : x(x_), y(y_), z(z_) {}
  constexpr explicit Vec3d(const Vec3& v) : x(v.x), y(v.y), z(v.z) {}
  Vec3 toFloat() const { return {float(x), float(y), float(z)}; }
};

constexpr Vec3d operator+(const Vec3d& a, const Vec3d& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
constexpr Vec3d operator-(const Vec3d& a, const Vec3d& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
constexpr Vec3d operator-(const Vec3d& a) { return {-a.x, -a.y, -a.z}; }
constexpr Vec3d operator*(double s, const Vec3d& a) { return {s * a.x, s * a.y, s * a.z}; }
constexpr double dot(const Vec3d& a, const Vec3d& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
constexpr Vec3d cross(const Vec3d& a, const Vec3d& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double length(const Vec3d& a) { return std::sqrt(dot(a, a)); }
inline Vec3d normalize(const Vec3d& a) { return (1.0 / length(a)) * a; }
inline double safeSqrt(double x) { return std::sqrt(std::max(0.0, x)); }

// Duff et al.'s orthonormal basis around unit n (as Frame in core/vec.h), in double.
inline void orthonormalBasis(const Vec3d& n, Vec3d& s, Vec3d& t) {
  const double sign = std::copysign(1.0, n.z);
  const double a = -1.0 / (sign + n.z);
  const double b = n.x * n.y * a;
  s = {1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x};
  t = {b, sign + n.y * n.y * a, -n.y};
}

}  // namespace strata
