#include "strata/geometry/accel.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <array>
#include <stdexcept>
#include <string>

#include "strata/materials/textured.h"

namespace strata {

struct Accel::Impl {
  std::shared_ptr<const Scene> source;  // whose buffers Embree reads, and the alpha test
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

// From this many triangles on, the BVH's leaves index the (shared) vertices, Embree's
// bvh8.triangle4i, instead of holding copies of them (bvh8.triangle4, its default): 20 instead of
// 44 bytes a triangle, and a faster build, for rays about 20 % slower on the 1M-triangle grid (35 %
// on the Cornell box; README, "Loading a large mesh"). Below it the copies cost 11 MB at most.
constexpr size_t kIndexedLeavesFrom = size_t(1) << 18;

// Embree's default device, or for a large mesh the one with indexed leaves (BVH8 needs AVX; a
// CPU without it keeps the default).
RTCDevice newDevice(const Scene& scene) {
  const bool indexed = scene.mesh.size() >= kIndexedLeavesFrom && __builtin_cpu_supports("avx");
  return rtcNewDevice(indexed ? "tri_accel=bvh8.triangle4i" : nullptr);
}

// The vertex buffers of `steps` time steps (1: static; 2: positions at time 0 and 1, which Embree
// interpolates at each ray's time), element i of step s being element(s, i), N floats.
template <int N, class Element>
void setTimeSteps(RTCGeometry geometry, unsigned steps, RTCFormat format, size_t count,
                  const Element& element) {
  rtcSetGeometryTimeStepCount(geometry, steps);
  for (unsigned step = 0; step < steps; ++step) {
    auto* out = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, step,
                                                            format, N * sizeof(float), count));
    for (size_t i = 0; i < count; ++i) {
      const std::array<float, N> e = element(step, i);
      std::copy(e.begin(), e.end(), out + N * i);
    }
  }
}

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

// Whether the alpha mask of triangle `tri`'s material keeps the point at barycentrics (b1, b2),
// read at the uv SurfaceInteraction gives that point (its defaults too, without mesh uvs).
bool alphaTestKeeps(const Scene& scene, uint32_t tri, float b1, float b2) {
  const Material& m = scene.materials[scene.mesh.materialIds[tri]];
  if (m.textures.alphaCutoff < 0) return true;
  return alphaKeeps(m, scene.textures,
                    interpolateTexCoords(scene.mesh.cornerTexCoords(tri), b1, b2));
}

// Embree's filter callback for both queries: a candidate hit where the alpha mask cuts the surface
// out is rejected, and the ray goes on to the next one (glTF alpha mode MASK).
void alphaTestFilter(const RTCFilterFunctionNArguments* args) {
  const auto* scene = static_cast<const Scene*>(args->geometryUserPtr);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] == 0) continue;
    const uint32_t tri = RTCHitN_primID(args->hit, args->N, i);
    if (!alphaTestKeeps(*scene, tri, RTCHitN_u(args->hit, args->N, i),
                        RTCHitN_v(args->hit, args->N, i)))
      args->valid[i] = 0;
  }
}

bool anyAlphaMask(const Scene& scene) {
  for (const Material& m : scene.materials)
    if (m.textures.alphaCutoff >= 0) return true;
  return false;
}

}  // namespace

Accel::Accel(const Scene& scene) : Accel(std::make_shared<const Scene>(scene)) {}

Accel::Accel(std::shared_ptr<const Scene> source) : impl_(std::make_unique<Impl>()) {
  impl_->source = std::move(source);
  const Scene& scene = *impl_->source;
  impl_->device = newDevice(scene);
  if (!impl_->device) throw std::runtime_error("cannot create the Embree device");
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);

  const TriangleMesh& mesh = scene.mesh;
  if (mesh.size() > 0) {
    RTCGeometry geometry = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    // Embree reads the positions and triangles where they lie (copies took 12 bytes a vertex and
    // 12 a triangle). The positions end in the padding Embree needs (PaddedAllocator, scene.h).
    static_assert(sizeof(Vec3) == 3 * sizeof(float) && sizeof(TriangleMesh::Corners) == 12);
    if (mesh.moves()) {
      // Two time steps (positions at time 0 and 1, which Embree interpolates at each ray's
      // time); only moving geometry gets them: static scenes keep the faster one-step BVH.
      setTimeSteps<3>(
          geometry, 2, RTC_FORMAT_FLOAT3, mesh.positions.size(), [&](unsigned step, size_t i) {
            const Vec3 p = step == 0 ? mesh.positions[i] : mesh.positions[i] + mesh.motions[i];
            return std::array<float, 3>{p.x, p.y, p.z};
          });
    } else {
      rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                 mesh.positions.data(), 0, sizeof(Vec3), mesh.positions.size());
    }
    rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                               mesh.triangles.data(), 0, sizeof(TriangleMesh::Corners),
                               mesh.size());
    if (anyAlphaMask(scene)) {
      rtcSetGeometryUserData(geometry, const_cast<Scene*>(&scene));  // only read, by the filter
      rtcSetGeometryIntersectFilterFunction(geometry, alphaTestFilter);
      rtcSetGeometryOccludedFilterFunction(geometry, alphaTestFilter);
    }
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
    setTimeSteps<4>(geometry, moves ? 2 : 1, RTC_FORMAT_FLOAT4, scene.spheres.size(),
                    [&](unsigned step, size_t i) {
                      const Sphere& sphere = scene.spheres[i];
                      const Vec3 c = sphere.centerAt(float(step));
                      return std::array<float, 4>{c.x, c.y, c.z, sphere.radius};
                    });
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

uint32_t Accel::occludedMask(std::span<const Ray> rays) const {
  if (rays.size() > kPacket) throw std::invalid_argument("occludedMask: more rays than a packet");
  alignas(64) int valid[kPacket];
  alignas(64) RTCRay16 packet;
  for (size_t i = 0; i < kPacket; ++i) {
    valid[i] = i < rays.size() ? -1 : 0;
    const RTCRayHit rh = toRtcRayHit(i < rays.size() ? rays[i] : Ray{});
    packet.org_x[i] = rh.ray.org_x;
    packet.org_y[i] = rh.ray.org_y;
    packet.org_z[i] = rh.ray.org_z;
    packet.tnear[i] = rh.ray.tnear;
    packet.dir_x[i] = rh.ray.dir_x;
    packet.dir_y[i] = rh.ray.dir_y;
    packet.dir_z[i] = rh.ray.dir_z;
    packet.time[i] = rh.ray.time;
    packet.tfar[i] = rh.ray.tfar;
    packet.mask[i] = rh.ray.mask;
    packet.id[i] = unsigned(i);
    packet.flags[i] = rh.ray.flags;
  }
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  rtcOccluded16(valid, impl_->scene, &context, &packet);
  uint32_t mask = 0;
  for (size_t i = 0; i < rays.size(); ++i) mask |= uint32_t(packet.tfar[i] < 0.0f) << i;
  return mask;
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
