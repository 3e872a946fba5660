#include "strata/scene/camera.h"

#include <cmath>

#include "strata/sampling/warps.h"

namespace strata {

// Float is enough: positions are limited to kMaxCoordinate = 1e17 (scene.h), so squared distances
// stay below 1e35, far from float's overflow at 3e38.
CameraProblem cameraProblem(const CameraDesc& desc) {
  const Vec3 forward = desc.lookAt - desc.position;
  if (!(length(forward) > 0)) return CameraProblem::LookAtEqualsPosition;
  if (!(length(desc.up) > 0) || !(length(cross(normalize(forward), normalize(desc.up))) > 1e-6f))
    return CameraProblem::UpParallel;
  return CameraProblem::None;
}

Camera::Camera(const CameraDesc& desc, int width, int height)
    : position_(desc.position),
      forward_(normalize(desc.lookAt - desc.position)),
      right_(normalize(cross(forward_, desc.up))),
      up_(cross(right_, forward_)),
      tanHalfFovY_(std::tan(0.5f * desc.fovYDegrees * kPi / 180.0f)),
      aspect_(static_cast<float>(width) / static_cast<float>(height)),
      apertureRadius_(desc.apertureRadius),
      focusDistance_(desc.focusDistance > 0 ? desc.focusDistance
                                            : length(desc.lookAt - desc.position)),
      width_(width),
      height_(height) {}

Ray Camera::generateRay(Point2i pixel, const CameraSample& sample) const {
  const Point2 u = sample.film;
  const float sx =
      (2.0f * (static_cast<float>(pixel.x) + u.x) / static_cast<float>(width_) - 1.0f) *
      tanHalfFovY_ * aspect_;
  const float sy =
      (1.0f - 2.0f * (static_cast<float>(pixel.y) + u.y) / static_cast<float>(height_)) *
      tanHalfFovY_;
  Ray ray{position_, normalize(forward_ + right_ * sx + up_ * sy)};
  if (apertureRadius_ > 0) {
    const Point2 lens = sampleConcentricDisk(sample.lens);
    const Vec3 focus = position_ + ray.direction * (focusDistance_ / dot(ray.direction, forward_));
    ray.origin = position_ + (right_ * lens.x + up_ * lens.y) * apertureRadius_;
    ray.direction = normalize(focus - ray.origin);
  }
  ray.time = sample.time;
  return ray;
}

}  // namespace strata
