// The one path-tracing code path. Every variance-reduction technique is a switch in
// IntegratorSettings; named presets (presets.h) only set switches. With every switch off it is the
// lecture's reference path tracer (slide 11): uniform hemisphere sampling, emission added whenever
// a path hits an emitter's front face, termination on a miss or at max_depth.
#pragma once

#include <cstdint>

#include "strata/geometry/accel.h"
#include "strata/samplers/sampler.h"
#include "strata/scene/scene.h"

namespace strata {

struct IntegratorSettings {
  int maxDepth = 16;            // bounces; 0 = emission only, 1 = direct light only
  bool russianRoulette = false;  // unbiased throughput-based termination after kRouletteDepth
};

// Per-thread counters, summed by the renderer.
struct PathCounters {
  uint64_t rays = 0;  // every ray query, shadow rays included
};

class PathIntegrator {
 public:
  PathIntegrator(const Scene& scene, const Accel& accel, const IntegratorSettings& settings);

  // One sample of the radiance arriving along `ray` (the estimator of the pixel integral).
  Color radiance(Ray ray, Sampler& sampler, PathCounters& counters) const;

  const IntegratorSettings& settings() const { return settings_; }

  // Russian roulette starts after this many bounces, so short paths (which carry most of the
  // image) are never killed.
  static constexpr int kRouletteDepth = 3;

 private:
  const Scene& scene_;
  const Accel& accel_;
  IntegratorSettings settings_;
};

}  // namespace strata
