// Perspective camera, a pinhole or a thin lens. Convention (docs/scene-format.md): forward =
// normalize(look_at − position), right = normalize(cross(forward, up)), image row 0 is the top,
// fov_y is vertical. The thin lens (aperture radius A > 0) is a disk of radius A around the
// position, perpendicular to forward, sampled by the concentric map (Shirley & Chiu 1997) from
// the sample's lens dimensions; every ray through film point x passes through the point the
// pinhole ray through x meets on the plane in focus (at focus_distance along forward), so that
// plane is sharp and everything else is blurred by a disk of confusion.
#pragma once

#include "strata/core/vec.h"
#include "strata/geometry/ray.h"
#include "strata/samplers/sampler.h"  // CameraSample
#include "strata/scene/scene.h"

namespace strata {

// Why `desc` cannot make a camera (the loader reports it with the JSON path).
enum class CameraProblem { None, LookAtEqualsPosition, UpParallel };
CameraProblem cameraProblem(const CameraDesc& desc);

class Camera {
 public:
  Camera(const CameraDesc& desc, int width, int height);

  // The ray through film position (x + film.x, y + film.y) in pixels — a box-filtered sample of
  // the pixel — from lens position `sample.lens`, at the sample's time.
  Ray generateRay(Point2i pixel, const CameraSample& sample) const;

 private:
  Vec3 position_, forward_, right_, up_;
  float tanHalfFovY_, aspect_, apertureRadius_, focusDistance_;
  int width_, height_;
};

}  // namespace strata
