#include "strata/integrators/path_integrator.h"

#include <algorithm>

#include "strata/geometry/interaction.h"
#include "strata/sampling/warps.h"

namespace strata {

PathIntegrator::PathIntegrator(const Scene& scene, const Accel& accel,
                               const IntegratorSettings& settings)
    : scene_(scene), accel_(accel), settings_(settings) {}

// The lecture's iterative form: throughput T and estimate E. At each vertex: add emission seen
// (front faces only), then continue with a direction from the hemisphere, T *= f·cosθ / pdf.
Color PathIntegrator::radiance(Ray ray, Sampler& sampler, PathCounters& counters) const {
  Color throughput(1.0f), estimate(0.0f);
  for (int depth = 0;; ++depth) {
    Hit hit;
    ++counters.rays;
    if (!accel_.intersect(ray, hit)) break;
    const SurfaceHit surface = makeSurfaceHit(scene_, ray, hit);
    const Material& material = scene_.materials[surface.materialId];
    if (surface.frontFace) estimate += throughput * material.emission;
    if (depth == settings_.maxDepth) break;

    // Uniform hemisphere sampling around the shading normal: pdf = 1/(2π); Lambertian BRDF ρ/π.
    const Vec3 local = sampleUniformHemisphere(sampler.get2D());
    const float pdf = pdfUniformHemisphere(local);
    const Vec3 wi = Frame(surface.n).toWorld(local);
    throughput *= material.albedo * (kInvPi * local.z / pdf);

    // Russian roulette: survive with probability q, divide by q, so E[T] is unchanged.
    const float u = sampler.get1D();
    if (settings_.russianRoulette && depth + 1 >= kRouletteDepth) {
      const float q = std::min(1.0f, maxComponent(throughput));
      if (u >= q) break;
      throughput = throughput / q;
    }
    if (isBlack(throughput)) break;
    ray = Ray{surface.spawnOrigin(wi), wi};
  }
  return estimate;
}

}  // namespace strata
