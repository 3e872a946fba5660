#include "strata/integrators/path_integrator.h"

#include <algorithm>

#include "strata/geometry/interaction.h"
#include "strata/materials/bsdf.h"
#include "strata/sampling/warps.h"

namespace strata {

namespace {
// pbrt's shadow-ray convention: stop a relative 1e-4 short of the light so the light itself never
// occludes its own sample (relative, so it holds at every scene scale).
constexpr float kShadowEpsilon = 1e-4f;
}  // namespace

// What the integrator remembers of a path vertex: where, which BSDF, and how the ray that leaves
// it was sampled (needed to weight the emission that ray finds).
struct PathIntegrator::Vertex {
  SurfaceHit surface;
  Frame frame;
  Bsdf bsdf;
  Vec3 wo;                     // local, towards the previous vertex
  bool specularBounce = true;  // the camera counts as specular: nothing could sample x1's light
  float directionPdf = 0;      // solid-angle pdf of the continuation direction
};

PathIntegrator::PathIntegrator(const Scene& scene, const Accel& accel,
                               const IntegratorSettings& settings)
    : scene_(scene),
      accel_(accel),
      settings_(settings),
      lights_(collectLights(scene)),
      lightOfPrimitive_(scene.primitiveCount(), -1),
      lightSampler_(lights_, settings.lightSelection) {
  for (size_t i = 0; i < lights_.size(); ++i) {
    const Light& l = lights_[i];
    const size_t primitive =
        l.shape == Light::Shape::Sphere ? scene.mesh.size() + l.primitive : l.primitive;
    lightOfPrimitive_[primitive] = static_cast<int32_t>(i);
  }
}

float PathIntegrator::misWeight(float pdfThis, float pdfOther) const {
  float w;
  if (settings_.mis == MisMode::Power) {
    const float a = pdfThis * pdfThis, b = pdfOther * pdfOther;
    w = a / (a + b);
  } else {
    w = pdfThis / (pdfThis + pdfOther);
  }
  return w * settings_.misWeightScaleForTests;
}

// The density with which the path itself would have chosen local direction wi at v.
float PathIntegrator::continuationPdf(const Vertex& v, const Vec3& wi) const {
  if (settings_.directions == DirectionSampling::UniformHemisphere)
    return wi.z > 0 ? pdfUniformHemisphere(wi) : 0.0f;
  return v.bsdf.pdf(v.wo, wi);
}

// THE NEE RULE (lecture slides 28–29), in one place: how much of the emission that a path finds
// by itself, at point p of `primitive` reached from `previous`, is counted.
float PathIntegrator::emissionWeight(const Vertex& previous, uint32_t primitive, const Vec3& p,
                                     const Vec3& n) const {
  // Without NEE the path is the only way to find light: count it all.
  if (!settings_.nextEventEstimation) return 1.0f;
  // At the first vertex after the camera, and after a specular bounce, NEE could not have
  // sampled this light, so the path's own hit is the only estimate: count it.
  if (previous.specularBounce) return 1.0f;
  // Otherwise NEE at `previous` already counted this light…
  if (settings_.mis == MisMode::None) return 0.0f;
  // …unless MIS shares it between both strategies by their pdfs for this same direction.
  const uint32_t light = static_cast<uint32_t>(lightOfPrimitive_[primitive]);
  const float pdfLight = lightSampler_.pmf(light) *
                         lights_[light].pdf(previous.surface.p, p, n, settings_.triangleSampling);
  return misWeight(previous.directionPdf, pdfLight);
}

// Next event estimation: one shadow ray to a point on one light chosen by the light selector.
Color PathIntegrator::sampleDirectLight(const Vertex& v, Sampler& sampler,
                                        PathCounters& counters) const {
  const float uPick = sampler.get1D();
  const Point2 uLight = sampler.get2D();
  if (lightSampler_.empty()) return Color(0.0f);
  const uint32_t index = lightSampler_.pick(uPick);
  const float pmf = lightSampler_.pmf(index);
  const std::optional<LightSample> ls =
      lights_[index].sample(v.surface.p, uLight, settings_.triangleSampling);
  if (!ls || !(ls->pdf > 0) || isBlack(ls->radiance)) return Color(0.0f);

  const Vec3 wi = v.frame.toLocal(ls->wi);
  const Color f = v.bsdf.eval(v.wo, wi);
  if (isBlack(f)) return Color(0.0f);
  const Vec3 origin = v.surface.spawnOrigin(ls->wi);
  ++counters.rays;
  if (accel_.occluded(Ray{origin, ls->wi, length(ls->p - origin) * (1 - kShadowEpsilon)}))
    return Color(0.0f);

  const float pdfLight = pmf * ls->pdf;
  const float weight =
      settings_.mis == MisMode::None ? 1.0f : misWeight(pdfLight, continuationPdf(v, wi));
  return f * ls->radiance * (std::fabs(wi.z) * weight / pdfLight);
}

// The lecture's iterative form: throughput T and estimate E, one vertex per iteration.
Color PathIntegrator::radiance(Ray ray, Sampler& sampler, PathCounters& counters,
                               std::vector<TraceVertex>* trace) const {
  Color throughput(1.0f), estimate(0.0f);
  // Two vertex slots used in turn (no copy per bounce); `previous` is null at the camera.
  std::optional<Vertex> slots[2];
  const Vertex* previous = nullptr;
  for (int depth = 0;; ++depth) {
    Hit hit;
    ++counters.rays;
    if (!accel_.intersect(ray, hit)) break;
    const SurfaceHit surface = makeSurfaceHit(scene_, ray, hit);
    const Material& material = scene_.materials[surface.materialId];

    TraceVertex* record = nullptr;
    if (trace) {
      trace->push_back(TraceVertex{depth, surface.p, material.name, surface.frontFace, Color(0.0f),
                                   1.0f, Color(0.0f), 0.0f, false, throughput});
      record = &trace->back();
    }

    // Emission found by the path itself (front faces only: emitters are one-sided).
    if (material.isEmissive() && surface.frontFace) {
      const float w =
          previous ? emissionWeight(*previous, surface.primitive, surface.p, surface.ng) : 1.0f;
      estimate += throughput * material.emission * w;
      if (record) {
        record->emissionAdded = throughput * material.emission * w;
        record->emissionWeight = w;
      }
    }
    if (depth == settings_.maxDepth) break;

    Vertex& v = slots[depth & 1].emplace(
        Vertex{surface, Frame(surface.n), Bsdf(material, surface.frontFace), {}, false, 0.0f});
    v.wo = v.frame.toLocal(-ray.direction);

    // Next event estimation at every non-specular vertex.
    if (settings_.nextEventEstimation && !v.bsdf.isSpecular()) {
      const Color direct = throughput * sampleDirectLight(v, sampler, counters);
      estimate += direct;
      if (record) record->directLight = direct;
    }

    // Continue the path.
    const Point2 uDirection = sampler.get2D();
    const float uLobe = sampler.get1D();
    Vec3 wi;
    if (v.bsdf.isSpecular() || settings_.directions == DirectionSampling::Bsdf) {
      const std::optional<BsdfSample> bs = v.bsdf.sample(v.wo, uDirection, uLobe);
      if (!bs) break;
      wi = bs->wi;
      throughput *= bs->weight;
      v.specularBounce = bs->specular;
      v.directionPdf = bs->pdf;
    } else {
      wi = sampleUniformHemisphere(uDirection);
      v.directionPdf = pdfUniformHemisphere(wi);
      throughput *= v.bsdf.eval(v.wo, wi) * (wi.z / v.directionPdf);
    }

    if (record) {
      record->directionPdf = v.directionPdf;
      record->specular = v.specularBounce;
    }

    // Russian roulette: survive with probability q, divide by q, so E[T] is unchanged.
    const float uRoulette = sampler.get1D();
    if (settings_.russianRoulette && depth + 1 >= kRouletteDepth) {
      const float q = std::min(1.0f, maxComponent(throughput));
      if (uRoulette >= q) break;
      throughput = throughput / q;
    }
    if (record) record->throughput = throughput;
    if (isBlack(throughput)) break;
    const Vec3 wiWorld = v.frame.toWorld(wi);
    ray = Ray{surface.spawnOrigin(wiWorld), wiWorld};
    previous = &v;
  }
  return estimate;
}

}  // namespace strata
