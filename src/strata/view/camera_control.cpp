#include "strata/view/camera_control.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace strata {

namespace {

// v turned by `angle` about the unit axis k (Rodrigues' formula).
Vec3 rotated(const Vec3& v, const Vec3& k, float angle) {
  const float c = std::cos(angle), s = std::sin(angle);
  return v * c + cross(k, v) * s + k * (dot(k, v) * (1 - c));
}

void orbitPose(Vec3& position, const Vec3& lookAt, const Vec3& upGiven, float yaw, float pitch) {
  const Vec3 up = normalize(upGiven);
  Vec3 offset = rotated(position - lookAt, up, yaw);
  const Vec3 right = normalize(cross(-offset, up));
  const Vec3 pitched = rotated(offset, right, pitch);
  const float cosToUp = dot(normalize(pitched), up);
  if (std::abs(cosToUp) < std::cos(5.0f * std::numbers::pi_v<float> / 180)) offset = pitched;
  position = lookAt + offset;
}

void panPose(Vec3& position, Vec3& lookAt, const Vec3& up, float dx, float dy, float perPixel) {
  const Vec3 forward = normalize(lookAt - position);
  const Vec3 right = normalize(cross(forward, up));
  const Vec3 screenUp = cross(right, forward);
  const Vec3 move = (right * -dx + screenUp * dy) * perPixel;
  position = position + move;
  lookAt = lookAt + move;
}

// Applies `move(position, lookAt, up)` to the start pose and to the end pose of a moving camera.
template <class Move>
void moveBothPoses(CameraDesc& camera, const Move& move) {
  move(camera.position, camera.lookAt, camera.up);
  if (camera.end) move(camera.end->position, camera.end->lookAt, camera.end->up);
}

}  // namespace

void orbitCamera(CameraDesc& camera, float yaw, float pitch) {
  moveBothPoses(camera, [&](Vec3& p, Vec3& l, Vec3& u) { orbitPose(p, l, u, yaw, pitch); });
}

void panCamera(CameraDesc& camera, float dx, float dy, int height) {
  const float halfHeight = std::tan(camera.fovYDegrees * std::numbers::pi_v<float> / 360);
  const float perPixel = 2 * length(camera.lookAt - camera.position) * halfHeight / float(height);
  moveBothPoses(camera, [&](Vec3& p, Vec3& l, Vec3& u) { panPose(p, l, u, dx, dy, perPixel); });
}

void dollyCamera(CameraDesc& camera, float factor) {
  moveBothPoses(camera, [&](Vec3& p, Vec3& l, Vec3&) { p = l + (p - l) * factor; });
}

std::string cameraJson(const CameraDesc& c) {
  auto v = [](const Vec3& a) { return fmt::format("[{:.6g}, {:.6g}, {:.6g}]", a.x, a.y, a.z); };
  std::string out = fmt::format(
      "\"camera\": {{\"type\": \"perspective\", \"position\": {}, \"look_at\": {}, \"up\": {}, "
      "\"fov_y\": {:.6g}",
      v(c.position), v(c.lookAt), v(c.up), c.fovYDegrees);
  if (c.apertureRadius > 0) out += fmt::format(", \"aperture_radius\": {:.6g}", c.apertureRadius);
  if (c.focusDistance > 0) out += fmt::format(", \"focus_distance\": {:.6g}", c.focusDistance);
  if (c.shutterOpen != 0 || c.shutterClose != 1)
    out += fmt::format(", \"shutter\": [{:.6g}, {:.6g}]", c.shutterOpen, c.shutterClose);
  if (c.end)
    out += fmt::format(", \"end\": {{\"position\": {}, \"look_at\": {}, \"up\": {}}}",
                       v(c.end->position), v(c.end->lookAt), v(c.end->up));
  return out + "}";
}

}  // namespace strata
