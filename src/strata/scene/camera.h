// Pinhole perspective camera. Convention (docs/scene-format.md): forward = normalize(look_at −
// position), right = normalize(cross(forward, up)), image row 0 is the top, fov_y is vertical.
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
  // the pixel — at the sample's time. A pinhole: the lens position is not used (yet).
  Ray generateRay(Point2i pixel, const CameraSample& sample) const;

 private:
  Vec3 position_, forward_, right_, up_;
  float tanHalfFovY_, aspect_;
  int width_, height_;
};

}  // namespace strata
