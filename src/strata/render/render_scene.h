// The render-time scene: everything rendering needs, built once from a loaded scene and the
// settings of one render — the camera, the ray-query structure (Embree), the lights (one per
// emissive triangle and sphere, plus the environment), the light sampler, the materials. It
// answers the integrator's ray queries with complete surface interactions (material and area
// light included), so no one else maps primitives to lights.
//
// The CLI, the tests and the benchmarks all go from a scene to an image the same way:
//   RenderScene scene(loadSceneByPathOrName(path), settings);
//   render(scene, film, control);                           (driver/renderer.h)
#pragma once

#include <functional>
#include <memory>
#include <span>
#include <vector>

#include "strata/geometry/accel.h"
#include "strata/geometry/interaction.h"
#include "strata/lights/light.h"
#include "strata/lights/light_sampler.h"
#include "strata/render/light_visibility.h"
#include "strata/scene/camera.h"
#include "strata/scene/scene.h"
#include "strata/settings/settings.h"

namespace strata {

class RenderScene {
 public:
  // `settings` are the render's own (the scene's defaults with any overrides applied); their
  // light_select and sampler must name registered kinds. `lightSampler`, when given, makes the
  // light sampler instead of the registered one named by light_select (an experiment's own, or a
  // test's deliberately wrong one).
  using LightSamplerFactory = std::function<std::unique_ptr<LightSampler>(LightList)>;
  RenderScene(Scene scene, const Settings& settings, const LightSamplerFactory& lightSampler = {});
  // The same scene and ray-query structure under other settings (another technique of a study,
  // another seed or spp): the lights and the light sampler follow `settings`; the scene and the
  // Embree scene are shared, not copied or rebuilt (they depend on no setting).
  RenderScene(const RenderScene& base, const Settings& settings);
  // The same under another camera (the live viewer's orbit): the camera depends on no geometry.
  RenderScene(const RenderScene& base, const Settings& settings, const CameraDesc& camera);
  RenderScene(const RenderScene&) = delete;
  RenderScene& operator=(const RenderScene&) = delete;

  const Scene& scene() const { return *scene_; }
  const Settings& settings() const { return settings_; }
  const Camera& camera() const { return camera_; }

  // Closest hit in (0, ray.tMax), as a full interaction; false on a miss.
  bool intersect(const Ray& ray, SurfaceInteraction& hit) const;
  // Whether anything lies in (0, ray.tMax): the shadow-ray query.
  bool occluded(const Ray& ray) const { return accel_->occluded(ray); }

  LightList lights() const { return lightList_; }
  LightList infiniteLights() const { return infiniteLights_; }
  const LightSampler& lightSampler() const { return *lightSampler_; }
  // What measuring the lights' visibility took (render/light_visibility.h; 0 with
  // light_visibility off). Scenes made from a base share its measure, yet each render counts
  // these seconds as its own, as a render of the scene alone would have spent them.
  double lightVisibilitySeconds() const {
    return settings_.lightVisibility && visibility_ ? visibility_->seconds : 0;
  }

 private:
  RenderScene(std::shared_ptr<const Scene> scene, const Settings& settings,
              std::shared_ptr<const Accel> accel, std::shared_ptr<const LightVisibility> visibility,
              const LightSamplerFactory& lightSampler, const CameraDesc* camera = nullptr);

  std::shared_ptr<const Scene> scene_;  // shared with the accel, which reads its buffers
  Settings settings_;
  Camera camera_;
  std::shared_ptr<const Accel> accel_;
  std::shared_ptr<const LightVisibility> visibility_;  // measured once, when first asked for
  std::vector<std::unique_ptr<Light>> lights_;
  std::vector<const Light*> lightList_, infiniteLights_;
  std::vector<const Light*> triangleLights_, sphereLights_;  // per primitive; null: not emissive
  std::unique_ptr<LightSampler> lightSampler_;
};

}  // namespace strata
