// Perspective camera, a pinhole or a thin lens. Convention (docs/scene-format.md): forward =
// normalize(look_at − position), right = normalize(cross(forward, up)), image row 0 is the top,
// fov_y is vertical; a mirrored camera (CameraDesc::mirrored) flips right; a cropped one
// (CameraDesc::crop) sees its window of the whole film. The thin lens (aperture
// radius A > 0) is a disk of radius A around the position, perpendicular to forward, sampled by the
// concentric map (Shirley & Chiu 1997) from the sample's lens dimensions; every ray through film
// point x passes through the point the pinhole ray through x meets on the plane in focus (at
// focus_distance along forward), so that plane is sharp and everything else is blurred by a disk of
// confusion.
//
// Motion blur: a ray's time is open + u·(close − open) for the sample's time dimension u (the
// shutter of scene.h). A moving camera (desc.end) interpolates position, look_at and up linearly
// to that time and builds its frame there; the focus distance stays the one of time 0.
#pragma once

#include "strata/core/ray.h"
#include "strata/core/vec.h"
#include "strata/samplers/sampler.h"  // CameraSample
#include "strata/scene/scene.h"

namespace strata {

// Why a pose cannot make a camera (the loader reports it with the JSON path).
enum class CameraProblem { None, LookAtEqualsPosition, UpParallel };
CameraProblem cameraProblem(const CameraPose& pose);
// The first problem of the pose at any of `steps` + 1 evenly spaced times of a moving camera's
// interpolation (the ends included); a degenerate pose strictly between them cannot be excluded.
CameraProblem cameraMotionProblem(const CameraPose& start, const CameraPose& end, int steps = 64);
CameraPose startPose(const CameraDesc& desc);
CameraPose poseAt(const CameraPose& start, const CameraPose& end, float time);

class Camera {
 public:
  Camera(const CameraDesc& desc, int width, int height);

  // The ray through film position (x + film.x, y + film.y) in pixels — a box-filtered sample of
  // the pixel — from lens position `sample.lens`, at the sample's time.
  Ray generateRay(Point2i pixel, const CameraSample& sample) const;

 private:
  struct Frame {
    Vec3 position, forward, right, up;
  };
  static Frame frameOf(const CameraPose& pose);

  Frame start_;
  std::optional<CameraPose> startPose_, endPose_;  // set when the camera moves
  float tanHalfFovY_, aspect_, apertureRadius_, focusDistance_, shutterOpen_, shutterLength_;
  int width_, height_;  // the whole film's (CameraDesc::crop)
  int x0_, y0_;         // the image's corner on it
  bool mirrored_;
};

}  // namespace strata
