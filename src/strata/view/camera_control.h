// The viewer's camera moves, on a camera description: orbit about look_at, pan across the view,
// dolly towards look_at. A moving camera's end pose gets the same move as its start pose.
#pragma once

#include <string>

#include "strata/scene/scene.h"

namespace strata {

// Turns the eye about look_at by `yaw` radians about up and `pitch` radians about the view's
// right axis, keeping it at least 5° away from up and down.
void orbitCamera(CameraDesc& camera, float yaw, float pitch);
// Moves eye and look_at together by (dx, dy) pixels of a film `height` pixels high, as measured at
// look_at's distance: the point under the pointer stays under it.
void panCamera(CameraDesc& camera, float dx, float dy, int height);
// Scales the eye's distance to look_at by `factor`.
void dollyCamera(CameraDesc& camera, float factor);

// The camera as a scene file's "camera" section (docs/scene-format.md).
std::string cameraJson(const CameraDesc& camera);

}  // namespace strata
