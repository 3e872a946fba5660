// Ray queries against the scene. The only place Embree is used: accel.cpp holds every rtc* call.
#pragma once

#include <cstdint>
#include <memory>
#include <span>

#include "strata/core/ray.h"
#include "strata/scene/scene.h"

namespace strata {

// Which primitive a ray hit: the shape and its index in Scene::mesh.triangles or Scene::spheres.
enum class Shape : uint8_t { Triangle, Sphere };
struct Hit {
  float t;
  Shape shape;
  uint32_t index;
  float u, v;  // barycentrics of vertices 1 and 2 (triangles)
};

class Accel {
 public:
  // Embree reads the scene's vertices and triangles where they lie, so the accel keeps the scene
  // alive (render scenes of one study share it).
  explicit Accel(std::shared_ptr<const Scene> scene);
  // The same on a copy of `scene`, for callers whose scene may not outlive the accel.
  explicit Accel(const Scene& scene);
  ~Accel();
  Accel(const Accel&) = delete;
  Accel& operator=(const Accel&) = delete;

  // Closest hit in (0, ray.tMax); false on a miss.
  bool intersect(const Ray& ray, Hit& hit) const;
  // Whether anything lies in (0, ray.tMax): the shadow-ray query.
  bool occluded(const Ray& ray) const;
  // occluded() of up to kPacket rays as one Embree packet: bit i is ray i's answer. Cheaper per ray
  // where the rays start close together (a light's visibility rays, render/light_visibility.h).
  static constexpr size_t kPacket = 16;
  uint32_t occludedMask(std::span<const Ray> rays) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace strata
