// The one path-tracing code path. Every variance-reduction technique of the lecture is a switch
// in Settings (settings/settings.h); the named presets (presets.cpp) only set switches. With every
// switch off it is the lecture's reference path tracer (slide 11): uniform hemisphere sampling,
// emission added whenever a path hits an emitter's front face or escapes to the environment,
// termination on a miss or at max_depth.
//
// Every random number comes from the pixel sample's sampler at the dimension the table in
// samplers/sampler.h assigns it. The integrator is instantiated for every sampler type
// (samplers/registry.h) and picks the instance once per pixel, not per random number.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "strata/guiding/sd_tree.h"
#include "strata/render/render_scene.h"
#include "strata/samplers/registry.h"

namespace strata {

// One vertex of a replayed path (`strata render --debug-pixel X Y --debug-sample I`).
struct TraceVertex {
  int depth;
  Vec3 position;         // the hit point; for a path that escaped, its direction
  std::string material;  // "(environment)" for a path that escaped
  bool frontFace;
  Color emissionAdded;   // throughput · Le · emission weight added at this vertex
  float emissionWeight;  // the NEE rule / MIS weight applied to it (1 when not emissive)
  Color directLight;     // NEE contribution added here (throughput included)
  float directionPdf;    // pdf of the continuation direction (0 for a delta lobe)
  bool specular;
  float survival;    // Russian roulette's survival probability here (1: no roulette)
  Color throughput;  // after this vertex's scattering (and Russian roulette)
};

// Per-thread counters, summed by the renderer.
struct PathCounters {
  uint64_t rays = 0;        // every ray query, shadow rays included
  uint64_t shadowRays = 0;  // of those, NEE's occlusion queries
};

class PathIntegrator {
 public:
  explicit PathIntegrator(const RenderScene& scene) : scene_(scene), settings_(scene.settings()) {}

  // Path guiding (guiding/sd_tree.h; settings.guiding): the tree whose sampling quadtrees the
  // continuation directions mix with (null: none), and whether the radiance each path finds is
  // recorded into its building quadtrees (a training iteration; each record goes to the leaf its
  // vertex sampled from). Set between passes, never during one.
  void setGuide(SdTree* tree, bool record) {
    guide_ = tree;
    recording_ = record;
  }

  // Samples [first, last) of `pixel`, in index order, each handed to sink(index, radiance).
  void samplePixel(const AnySampler& sampler, Point2i pixel, uint64_t first, uint64_t last,
                   PathCounters& counters,
                   const std::function<void(uint64_t, const Color&)>& sink) const;

  // Sample `index` of `pixel` again, recording every vertex of its path.
  Color replaySample(const AnySampler& sampler, Point2i pixel, uint64_t index,
                     std::vector<TraceVertex>& trace) const;

  // Russian roulette starts after this many bounces, so short paths (which carry most of the
  // image) are never killed.
  static constexpr int kRouletteDepth = 3;

 private:
  struct Vertex;
  template <PixelSampler S>
  Color radiance(const S& sampler, Point2i pixel, PathCounters& counters,
                 std::vector<TraceVertex>* trace) const;
  struct LightSample {
    LightLiSample li;
    float pdf;    // the light sampler's density of it (what MIS weighs by)
    float scale;  // what its contribution is multiplied by: 1/pdf, or RIS's W
  };
  std::optional<LightSample> sampleLight(const Vertex& v, uint64_t uPick, Point2 uLight) const;
  Color sampleDirectLight(const Vertex& v, uint64_t uPick, Point2 uLight,
                          PathCounters& counters) const;
  float emissionWeight(const Vertex& previous, const Light& light, const Vec3& wi,
                       const Vec3& pLight) const;
  float misWeight(float pdfThis, float pdfOther) const;
  float continuationPdf(const Vertex& v, const Vec3& wiLocal) const;
  float ownDirectionPdf(const Vertex& v, const Vec3& wiLocal) const;

  const RenderScene& scene_;
  const Settings& settings_;
  SdTree* guide_ = nullptr;
  bool recording_ = false;
};

}  // namespace strata
