#include "strata/scene/camera.h"

#include <cmath>

namespace strata {

namespace {

// The basis is built in double: scene coordinates go up to 1e30 (loader.cpp), and in float
// |look_at - position|^2 already overflows to inf at distances of about 1e19, which turned the
// basis into zeros and NaNs. A double holds the square of any float.
struct D3 {
  double x, y, z;
};
D3 toD3(const Vec3& v) { return {v.x, v.y, v.z}; }
D3 sub(const D3& a, const D3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
D3 crossD(const D3& a, const D3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
double lengthD(const D3& a) { return std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z); }
D3 normalizeD(const D3& a) {
  const double l = lengthD(a);
  return {a.x / l, a.y / l, a.z / l};
}
Vec3 toVec3(const D3& a) {
  return {static_cast<float>(a.x), static_cast<float>(a.y), static_cast<float>(a.z)};
}

}  // namespace

CameraProblem cameraProblem(const CameraDesc& desc) {
  const D3 forward = sub(toD3(desc.lookAt), toD3(desc.position));
  if (!(lengthD(forward) > 0)) return CameraProblem::LookAtEqualsPosition;
  const D3 up = toD3(desc.up);
  if (!(lengthD(up) > 0) || !(lengthD(crossD(normalizeD(forward), normalizeD(up))) > 1e-6))
    return CameraProblem::UpParallel;
  return CameraProblem::None;
}

Camera::Camera(const CameraDesc& desc, int width, int height)
    : position_(desc.position),
      tanHalfFovY_(std::tan(0.5f * desc.fovYDegrees * kPi / 180.0f)),
      aspect_(static_cast<float>(width) / static_cast<float>(height)),
      width_(width),
      height_(height) {
  const D3 forward = normalizeD(sub(toD3(desc.lookAt), toD3(desc.position)));
  const D3 right = normalizeD(crossD(forward, toD3(desc.up)));
  forward_ = toVec3(forward);
  right_ = toVec3(right);
  up_ = toVec3(crossD(right, forward));
}

Ray Camera::generateRay(int x, int y, Point2 u) const {
  const float sx = (2.0f * (static_cast<float>(x) + u.x) / static_cast<float>(width_) - 1.0f) *
                   tanHalfFovY_ * aspect_;
  const float sy = (1.0f - 2.0f * (static_cast<float>(y) + u.y) / static_cast<float>(height_)) *
                   tanHalfFovY_;
  return Ray{position_, normalize(forward_ + right_ * sx + up_ * sy)};
}

}  // namespace strata
