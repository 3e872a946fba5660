// pbrt-v4's transforms (pbrt-v4 "File format", "Transformations"; PBR 4th ed. §3.9), in double
// precision: 4 × 4 matrices applied to column vectors, m[row][col]. A directive multiplies the
// current transformation matrix on the right (CTM' = CTM · T), so the last directive before a
// shape acts on it first. Transform and ConcatTransform give their 16 numbers column by column
// (pbrt-v4 transposes them on reading), so the translation is numbers 12, 13, 14.
#pragma once

#include <array>
#include <cmath>
#include <optional>

#include "strata/core/vec.h"
#include "strata/core/vec3d.h"

namespace strata {

struct PbrtMatrix {
  std::array<std::array<double, 4>, 4> m{{{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}};

  PbrtMatrix operator*(const PbrtMatrix& o) const {
    PbrtMatrix r;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) {
        double s = 0;
        for (int k = 0; k < 4; ++k) s += m[i][k] * o.m[k][j];
        r.m[i][j] = s;
      }
    return r;
  }
  Vec3 point(const Vec3& p) const {
    double out[4];
    for (int i = 0; i < 4; ++i) out[i] = m[i][0] * p.x + m[i][1] * p.y + m[i][2] * p.z + m[i][3];
    const double w = out[3] == 0 ? 1 : out[3];  // a projective matrix: homogeneous divide
    return {float(out[0] / w), float(out[1] / w), float(out[2] / w)};
  }
  Vec3 vector(const Vec3& v) const {
    return {float(m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z),
            float(m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z),
            float(m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z)};
  }
  double cofactor3(int r, int c) const {
    const int r1 = (r + 1) % 3, r2 = (r + 2) % 3, c1 = (c + 1) % 3, c2 = (c + 2) % 3;
    return m[r1][c1] * m[r2][c2] - m[r1][c2] * m[r2][c1];
  }
  double determinant3() const {
    return m[0][0] * cofactor3(0, 0) + m[0][1] * cofactor3(0, 1) + m[0][2] * cofactor3(0, 2);
  }
  // Normals transform by the inverse transpose; the cofactor matrix is det · M⁻ᵀ, so its sign is
  // corrected by det's: the normal keeps its side of the surface under a mirroring transform.
  Vec3 normal(const Vec3& n) const {
    const double s = determinant3() < 0 ? -1 : 1;
    auto row = [&](int r) {
      return float(s * (cofactor3(r, 0) * n.x + cofactor3(r, 1) * n.y + cofactor3(r, 2) * n.z));
    };
    return {row(0), row(1), row(2)};
  }
  // Gauss–Jordan with partial pivoting; none for a singular matrix.
  std::optional<PbrtMatrix> inverse() const {
    std::array<std::array<double, 8>, 4> a{};
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) a[i][j] = m[i][j], a[i][j + 4] = i == j ? 1 : 0;
    for (int col = 0; col < 4; ++col) {
      int pivot = col;
      for (int r = col + 1; r < 4; ++r)
        if (std::fabs(a[r][col]) > std::fabs(a[pivot][col])) pivot = r;
      if (!(std::fabs(a[pivot][col]) > 1e-300)) return std::nullopt;
      std::swap(a[col], a[pivot]);
      const double d = a[col][col];
      for (double& x : a[col]) x /= d;
      for (int r = 0; r < 4; ++r)
        if (r != col) {
          const double f = a[r][col];
          for (int j = 0; j < 8; ++j) a[r][j] -= f * a[col][j];
        }
    }
    PbrtMatrix inv;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) inv.m[i][j] = a[i][j + 4];
    for (const auto& row : inv.m)
      for (double x : row)
        if (!std::isfinite(x)) return std::nullopt;
    return inv;
  }

  static PbrtMatrix translate(double x, double y, double z) {
    PbrtMatrix t;
    t.m[0][3] = x, t.m[1][3] = y, t.m[2][3] = z;
    return t;
  }
  static PbrtMatrix scale(double x, double y, double z) {
    PbrtMatrix s;
    s.m[0][0] = x, s.m[1][1] = y, s.m[2][2] = z;
    return s;
  }
  // By `degrees` about `axis` (normalised; the caller refuses a zero axis), counter-clockwise
  // looking down the axis towards the origin (PBR 4th ed. §3.9.7, Rodrigues' formula).
  static PbrtMatrix rotate(double degrees, double ax, double ay, double az) {
    const double len = std::sqrt(ax * ax + ay * ay + az * az);
    const double x = ax / len, y = ay / len, z = az / len;
    const double theta = degrees * 3.14159265358979323846 / 180;
    const double s = std::sin(theta), c = std::cos(theta);
    PbrtMatrix r;
    r.m[0] = {x * x + (1 - x * x) * c, x * y * (1 - c) - z * s, x * z * (1 - c) + y * s, 0};
    r.m[1] = {x * y * (1 - c) + z * s, y * y + (1 - y * y) * c, y * z * (1 - c) - x * s, 0};
    r.m[2] = {x * z * (1 - c) - y * s, y * z * (1 - c) + x * s, z * z + (1 - z * z) * c, 0};
    return r;
  }
  // The 16 numbers of Transform / ConcatTransform, column by column.
  static PbrtMatrix fromColumns(const double (&v)[16]) {
    PbrtMatrix t;
    for (int col = 0; col < 4; ++col)
      for (int row = 0; row < 4; ++row) t.m[row][col] = v[col * 4 + row];
    return t;
  }
};

// pbrt-v4's LookAt: camera-from-world for a camera at `eye` looking at `look` with `up`, in
// pbrt's left-handed camera space (+x right in the image, +y up, +z forward): world-from-camera
// has the columns right = normalize(up × dir), up' = dir × right, dir, eye. None when eye = look
// or up ∥ dir.
inline std::optional<PbrtMatrix> pbrtLookAt(const Vec3d& eye, const Vec3d& look, const Vec3d& up) {
  const Vec3d dir = look - eye;
  if (!(length(dir) > 0) || !(length(up) > 0) || !std::isfinite(length(dir) * length(up)))
    return std::nullopt;
  const Vec3d side = cross(normalize(up), normalize(dir));
  if (!(length(side) > 1e-9)) return std::nullopt;
  const Vec3d d = normalize(dir), right = normalize(side), newUp = cross(d, right);
  PbrtMatrix worldFromCamera;
  worldFromCamera.m[0] = {right.x, newUp.x, d.x, eye.x};
  worldFromCamera.m[1] = {right.y, newUp.y, d.y, eye.y};
  worldFromCamera.m[2] = {right.z, newUp.z, d.z, eye.z};
  return worldFromCamera.inverse();
}

}  // namespace strata
