#include "strata/scene/camera.h"

#include <cmath>

#include "strata/sampling/warps.h"

namespace strata {

// Float is enough: positions are limited to kMaxCoordinate = 1e17 (scene.h), so squared distances
// stay below 1e35, far from float's overflow at 3e38.
CameraProblem cameraProblem(const CameraPose& pose) {
  const Vec3 forward = pose.lookAt - pose.position;
  if (!(length(forward) > 0)) return CameraProblem::LookAtEqualsPosition;
  if (!(length(pose.up) > 0) || !(length(cross(normalize(forward), normalize(pose.up))) > 1e-6f))
    return CameraProblem::UpParallel;
  return CameraProblem::None;
}

CameraProblem cameraMotionProblem(const CameraPose& start, const CameraPose& end, int steps) {
  for (int i = 0; i <= steps; ++i)
    if (const CameraProblem p = cameraProblem(poseAt(start, end, float(i) / float(steps)));
        p != CameraProblem::None)
      return p;
  return CameraProblem::None;
}

CameraPose startPose(const CameraDesc& desc) { return {desc.position, desc.lookAt, desc.up}; }

CameraPose poseAt(const CameraPose& start, const CameraPose& end, float time) {
  auto lerp = [time](const Vec3& a, const Vec3& b) { return a * (1 - time) + b * time; };
  return {lerp(start.position, end.position), lerp(start.lookAt, end.lookAt),
          lerp(start.up, end.up)};
}

Camera::Frame Camera::frameOf(const CameraPose& pose) {
  const Vec3 forward = normalize(pose.lookAt - pose.position);
  const Vec3 right = normalize(cross(forward, pose.up));
  return {pose.position, forward, right, cross(right, forward)};
}

Camera::Camera(const CameraDesc& desc, int width, int height)
    : start_(frameOf(startPose(desc))),
      startPose_(desc.end ? std::optional(startPose(desc)) : std::nullopt),
      endPose_(desc.end),
      tanHalfFovY_(std::tan(0.5f * desc.fovYDegrees * kPi / 180.0f)),
      aspect_(desc.crop ? float(desc.crop->fullWidth) / float(desc.crop->fullHeight)
                        : float(width) / float(height)),
      apertureRadius_(desc.apertureRadius),
      focusDistance_(desc.focusDistance > 0 ? desc.focusDistance
                                            : length(desc.lookAt - desc.position)),
      shutterOpen_(desc.shutterOpen),
      shutterLength_(desc.shutterClose - desc.shutterOpen),
      width_(desc.crop ? desc.crop->fullWidth : width),
      height_(desc.crop ? desc.crop->fullHeight : height),
      x0_(desc.crop ? desc.crop->x0 : 0),
      y0_(desc.crop ? desc.crop->y0 : 0),
      mirrored_(desc.mirrored) {}

Ray Camera::generateRay(Point2i pixel, const CameraSample& sample) const {
  const float time = shutterOpen_ + sample.time * shutterLength_;
  const Frame f = endPose_ ? frameOf(poseAt(*startPose_, *endPose_, time)) : start_;
  const Point2 u = sample.film;
  const float sx =
      (2.0f * (static_cast<float>(pixel.x + x0_) + u.x) / static_cast<float>(width_) - 1.0f) *
      tanHalfFovY_ * aspect_ * (mirrored_ ? -1.0f : 1.0f);
  const float sy =
      (1.0f - 2.0f * (static_cast<float>(pixel.y + y0_) + u.y) / static_cast<float>(height_)) *
      tanHalfFovY_;
  Ray ray{f.position, normalize(f.forward + f.right * sx + f.up * sy)};
  if (apertureRadius_ > 0) {
    const Point2 lens = sampleConcentricDisk(sample.lens);
    const Vec3 focus =
        f.position + ray.direction * (focusDistance_ / dot(ray.direction, f.forward));
    ray.origin = f.position + (f.right * lens.x + f.up * lens.y) * apertureRadius_;
    ray.direction = normalize(focus - ray.origin);
  }
  ray.time = time;
  return ray;
}

}  // namespace strata
