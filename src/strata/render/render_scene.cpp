#include "strata/render/render_scene.h"

#include <limits>
#include <stdexcept>

#include "strata/lights/light_kinds.h"
#include "strata/lights/light_samplers.h"
#include "strata/lights/moving_light.h"
#include "strata/lights/sphere_light.h"
#include "strata/lights/triangle_light.h"

namespace strata {

namespace {
// Radius of a sphere around everything in the scene at any time (for an infinite light's power).
float boundingRadius(const Scene& scene) {
  Vec3 lo(std::numeric_limits<float>::infinity()), hi(-std::numeric_limits<float>::infinity());
  for (float time : {0.0f, 1.0f}) {
    for (size_t i = 0; i < scene.mesh.size(); ++i)
      for (int corner = 0; corner < 3; ++corner) {
        lo = min(lo, scene.mesh.vertexAt(i, corner, time));
        hi = max(hi, scene.mesh.vertexAt(i, corner, time));
      }
    for (const Sphere& s : scene.spheres) {
      lo = min(lo, s.centerAt(time) - Vec3(s.radius));
      hi = max(hi, s.centerAt(time) + Vec3(s.radius));
    }
  }
  const float r = 0.5f * length(hi - lo);
  return std::isfinite(r) && r > 0 ? r : 1.0f;
}
}  // namespace

RenderScene::RenderScene(Scene scene, const Settings& settings,
                         const LightSamplerFactory& lightSampler)
    : RenderScene(std::make_shared<const Scene>(std::move(scene)), settings, nullptr, nullptr,
                  lightSampler) {}

RenderScene::RenderScene(const RenderScene& base, const Settings& settings)
    : RenderScene(base.scene_, settings, base.accel_, base.visibility_, {}) {}

RenderScene::RenderScene(const RenderScene& base, const Settings& settings,
                         const CameraDesc& camera)
    : RenderScene(base.scene_, settings, base.accel_, base.visibility_, {}, &camera) {}

RenderScene::RenderScene(std::shared_ptr<const Scene> shared, const Settings& settings,
                         std::shared_ptr<const Accel> accel,
                         std::shared_ptr<const LightVisibility> visibility,
                         const LightSamplerFactory& lightSampler, const CameraDesc* camera)
    : scene_(std::move(shared)),
      settings_(settings),
      camera_(camera ? *camera : scene_->camera, settings.width, settings.height),
      accel_(accel ? std::move(accel) : std::make_shared<const Accel>(scene_)),
      visibility_(std::move(visibility)),
      triangleLights_(scene_->mesh.size(), nullptr),
      sphereLights_(scene_->spheres.size(), nullptr) {
  const Scene& scene = *scene_;
  if (settings_.lightVisibility && !visibility_)
    visibility_ = std::make_shared<const LightVisibility>(measureLightVisibility(scene, *accel_));
  auto add = [&](std::unique_ptr<Light> light, const Vec3& motion = Vec3(0.0f)) -> const Light* {
    if (motion != Vec3(0.0f)) light = std::make_unique<MovingLight>(std::move(light), motion);
    lights_.push_back(std::move(light));
    lightList_.push_back(lights_.back().get());
    return lights_.back().get();
  };
  const TriangleMesh& mesh = scene.mesh;
  for (size_t i = 0; i < mesh.size(); ++i) {
    const Material& m = scene.materials[mesh.materialIds[i]];
    if (!m.isEmissive()) continue;
    const TriangleLight::Uvs uvs = mesh.cornerTexCoords(i);
    triangleLights_[i] = add(std::make_unique<TriangleLight>(
                                 mesh.vertex(i, 0), mesh.vertex(i, 1), mesh.vertex(i, 2), m,
                                 settings_.triangleSampling, lights_.size(), scene.textures, uvs),
                             mesh.motion(i));
    if (settings_.lightVisibility) lights_.back()->setVisibility(visibility_->ofTriangle[i]);
  }
  for (size_t i = 0; i < scene.spheres.size(); ++i) {
    const Sphere& s = scene.spheres[i];
    const Material& m = scene.materials[s.materialId];
    if (!m.isEmissive()) continue;
    sphereLights_[i] =
        add(std::make_unique<SphereLight>(s.center, s.radius, m, lights_.size()), s.motion);
  }
  if (!scene.lights.empty()) {
    const float radius = boundingRadius(scene);
    for (const LightDesc& desc : scene.lights)
      if (std::unique_ptr<Light> light =
              makeLight(desc, LightContext{radius, settings_, uint32_t(lights_.size())}))
        add(std::move(light));
  }
  for (const Light* light : lightList_)
    if (light->type() == Light::Type::Infinite) infiniteLights_.push_back(light);

  if (lightSampler) {
    lightSampler_ = lightSampler(lightList_);
    return;
  }
  // RIS resamples candidates of its source: the source is the scene's light sampler, whose pmf
  // is then also what MIS weighs light hits by (integrators/ris.h).
  const std::string& name =
      settings_.lightSelect == kRisLightSelect ? settings_.risSource : settings_.lightSelect;
  const LightSamplerInfo* selector = findLightSampler(name);
  if (!selector) throw std::invalid_argument("unknown light sampler " + name);
  lightSampler_ = selector->make(lightList_);
}

bool RenderScene::intersect(const Ray& ray, SurfaceInteraction& hit) const {
  Hit h;
  if (!accel_->intersect(ray, h)) return false;
  hit = makeSurfaceInteraction(*scene_, ray, h);
  hit.areaLight = h.shape == Shape::Sphere ? sphereLights_[h.index] : triangleLights_[h.index];
  return true;
}

}  // namespace strata
