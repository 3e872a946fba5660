// The one path-tracing code path. Every variance-reduction technique of the lecture is a switch in
// IntegratorSettings; the named presets (presets.cpp) only set switches. With every switch off it
// is the lecture's reference path tracer (slide 11): uniform hemisphere sampling, emission added
// whenever a path hits an emitter's front face, termination on a miss or at max_depth.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "strata/geometry/accel.h"
#include "strata/lights/light.h"
#include "strata/lights/light_sampler.h"
#include "strata/samplers/sampler.h"
#include "strata/scene/scene.h"

namespace strata {

// How a path picks its next direction at a non-specular vertex (specular lobes are always sampled
// by their BSDF — no other strategy can hit a delta distribution).
enum class DirectionSampling {
  UniformHemisphere,  // pdf 1/(2π): the reference, no importance sampling
  Bsdf,               // the BSDF's own sample(): cosine-weighted for diffuse, GGX VNDF for glossy
};

// How next event estimation and BSDF-sampled light hits are combined (slides 28–29 and MIS).
enum class MisMode {
  None,     // NEE alone counts direct light; emission found by the path counts only at the first
            // vertex and after a specular bounce (the lecture's rule)
  Balance,  // both count, weighted w_a = p_a / (p_a + p_b) (Veach 1997, balance heuristic)
  Power,    // w_a = p_a² / (p_a² + p_b²) (power heuristic with β = 2, as in PBR)
};

struct IntegratorSettings {
  int maxDepth = 16;  // bounces; 0 = emission only, 1 = direct light only
  DirectionSampling directions = DirectionSampling::UniformHemisphere;
  bool nextEventEstimation = false;  // one shadow ray per non-specular vertex
  MisMode mis = MisMode::None;       // only meaningful with next event estimation
  LightSelection lightSelection = LightSelection::Uniform;
  TriangleSampling triangleSampling = TriangleSampling::Area;
  bool russianRoulette = false;  // unbiased throughput-based termination after kRouletteDepth
  // For tests only: scales every MIS weight, so that a test can show a biased estimator fails.
  float misWeightScaleForTests = 1.0f;
};

// One vertex of a replayed path (`strata render --debug-pixel X Y --debug-sample I`).
struct TraceVertex {
  int depth;
  Vec3 position;
  std::string material;
  bool frontFace;
  Color emissionAdded;   // throughput · Le · emission weight added at this vertex
  float emissionWeight;  // the NEE rule / MIS weight applied to it (1 when not emissive)
  Color directLight;     // NEE contribution added here (throughput included)
  float directionPdf;    // pdf of the continuation direction (0 for a delta lobe)
  bool specular;
  Color throughput;  // after this vertex's scattering (and Russian roulette)
};

// Per-thread counters, summed by the renderer.
struct PathCounters {
  uint64_t rays = 0;  // every ray query, shadow rays included
  uint64_t droppedSamples = 0;
};

class PathIntegrator {
 public:
  PathIntegrator(const Scene& scene, const Accel& accel, const IntegratorSettings& settings);

  // One sample of the radiance arriving along `ray` (the estimator of the pixel integral).
  // With `trace`, every vertex is recorded (for debugging one sample; not on the hot path).
  Color radiance(Ray ray, Sampler& sampler, PathCounters& counters,
                 std::vector<TraceVertex>* trace = nullptr) const;

  const IntegratorSettings& settings() const { return settings_; }

  // Russian roulette starts after this many bounces, so short paths (which carry most of the
  // image) are never killed.
  static constexpr int kRouletteDepth = 3;

 private:
  struct Vertex;
  Color sampleDirectLight(const Vertex& v, Sampler& sampler, PathCounters& counters) const;
  float emissionWeight(const Vertex& previous, uint32_t primitive, const Vec3& p,
                       const Vec3& n) const;
  float misWeight(float pdfThis, float pdfOther) const;
  float continuationPdf(const Vertex& v, const Vec3& wiLocal) const;

  const Scene& scene_;
  const Accel& accel_;
  IntegratorSettings settings_;
  std::vector<Light> lights_;
  std::vector<int32_t> lightOfPrimitive_;  // primitive → index into lights_, −1 if not emissive
  LightSampler lightSampler_;
};

}  // namespace strata
