#include "strata/geometry/accel.h"

#include <embree3/rtcore.h>

#include <stdexcept>
#include <string>

namespace strata {

struct Accel::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
};

namespace {

void throwOnEmbreeError(RTCDevice device, const char* what) {
  const RTCError error = rtcGetDeviceError(device);
  if (error != RTC_ERROR_NONE)
    throw std::runtime_error(std::string("Embree error ") + std::to_string(error) + " in " + what);
}

constexpr unsigned kTriangleGeometry = 0, kSphereGeometry = 1;

RTCRayHit toRtcRayHit(const Ray& ray) {
  RTCRayHit rh{};
  rh.ray.org_x = ray.origin.x;
  rh.ray.org_y = ray.origin.y;
  rh.ray.org_z = ray.origin.z;
  rh.ray.dir_x = ray.direction.x;
  rh.ray.dir_y = ray.direction.y;
  rh.ray.dir_z = ray.direction.z;
  rh.ray.tnear = 0.0f;  // origins are offset by their error bound (ray.h), so no epsilon here
  rh.ray.tfar = ray.tMax;
  rh.ray.mask = 0xffffffffu;
  rh.ray.flags = 0;
  rh.ray.time = ray.time;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  return rh;
}

}  // namespace

Accel::Accel(const Scene& scene) : impl_(std::make_unique<Impl>()) {
  impl_->device = rtcNewDevice(nullptr);
  if (!impl_->device) throw std::runtime_error("cannot create the Embree device");
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);

  // Moving geometry gets two time steps (its positions at time 0 and 1), which Embree
  // interpolates linearly at each ray's time; static geometry keeps the faster one-step BVH.
  const TriangleMesh& mesh = scene.mesh;
  if (mesh.size() > 0) {
    RTCGeometry geometry = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    const unsigned steps = mesh.moves() ? 2 : 1;
    rtcSetGeometryTimeStepCount(geometry, steps);
    for (unsigned step = 0; step < steps; ++step) {
      auto* vertices = static_cast<float*>(
          rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, step, RTC_FORMAT_FLOAT3,
                                  3 * sizeof(float), mesh.positions.size()));
      for (size_t i = 0; i < mesh.positions.size(); ++i) {
        const Vec3 p = step == 0 ? mesh.positions[i] : mesh.positions[i] + mesh.motions[i];
        vertices[3 * i + 0] = p.x;
        vertices[3 * i + 1] = p.y;
        vertices[3 * i + 2] = p.z;
      }
    }
    auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), mesh.size()));
    for (size_t i = 0; i < mesh.size(); ++i)
      for (int k = 0; k < 3; ++k) indices[3 * i + k] = mesh.triangles[i][k];
    rtcCommitGeometry(geometry);
    rtcAttachGeometryByID(impl_->scene, geometry, kTriangleGeometry);
    rtcReleaseGeometry(geometry);
  }
  if (!scene.spheres.empty()) {
    // Embree's sphere primitive (a point with a radius) reports both the entry and the exit hit,
    // so rays inside a glass sphere find its far side.
    RTCGeometry geometry = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_SPHERE_POINT);
    bool moves = false;
    for (const Sphere& sphere : scene.spheres) moves |= sphere.motion != Vec3(0.0f);
    const unsigned steps = moves ? 2 : 1;
    rtcSetGeometryTimeStepCount(geometry, steps);
    for (unsigned step = 0; step < steps; ++step) {
      auto* spheres = static_cast<float*>(
          rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, step, RTC_FORMAT_FLOAT4,
                                  4 * sizeof(float), scene.spheres.size()));
      for (size_t i = 0; i < scene.spheres.size(); ++i) {
        const Sphere& sphere = scene.spheres[i];
        const Vec3 c = sphere.centerAt(float(step));
        spheres[4 * i + 0] = c.x;
        spheres[4 * i + 1] = c.y;
        spheres[4 * i + 2] = c.z;
        spheres[4 * i + 3] = sphere.radius;
      }
    }
    rtcCommitGeometry(geometry);
    rtcAttachGeometryByID(impl_->scene, geometry, kSphereGeometry);
    rtcReleaseGeometry(geometry);
  }
  rtcCommitScene(impl_->scene);
  throwOnEmbreeError(impl_->device, "scene build");
}

Accel::~Accel() {
  if (impl_->scene) rtcReleaseScene(impl_->scene);
  if (impl_->device) rtcReleaseDevice(impl_->device);
}

bool Accel::intersect(const Ray& ray, Hit& hit) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh = toRtcRayHit(ray);
  rtcIntersect1(impl_->scene, &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
  const Shape shape = rh.hit.geomID == kSphereGeometry ? Shape::Sphere : Shape::Triangle;
  hit = Hit{rh.ray.tfar, shape, rh.hit.primID, rh.hit.u, rh.hit.v};
  return true;
}

bool Accel::occluded(const Ray& ray) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay r = toRtcRayHit(ray).ray;
  rtcOccluded1(impl_->scene, &context, &r);
  // Embree marks an occluded ray by setting tfar to -inf.
  return r.tfar < 0.0f;
}

}  // namespace strata
