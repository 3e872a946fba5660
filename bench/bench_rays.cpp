// Micro-benchmarks, single-threaded (Google Benchmark; built by `make`, run by `make bench`).
// Raw Embree ray casting on the Cornell box — primary, diffuse-bounce and shadow rays, from
// pre-generated ray lists so only the ray query is timed — and one reference-integrator pass, so
// the integrator's rate can be read as a fraction of the raw diffuse-ray rate.
#include <benchmark/benchmark.h>

#include <vector>

#include "strata/core/random.h"
#include "strata/geometry/accel.h"
#include "strata/geometry/interaction.h"
#include "strata/image/film.h"
#include "strata/integrators/path_integrator.h"
#include "strata/render/renderer.h"
#include "strata/sampling/warps.h"
#include "strata/scene/camera.h"
#include "strata/scene/loader.h"

namespace strata {
namespace {

constexpr int kSize = 256;

struct RaySets {
  Scene scene = loadSceneByPathOrName("cornell-box");
  Accel accel{scene};
  std::vector<Ray> primary, bounce, shadow;

  RaySets() {
    const Camera camera(scene.camera, kSize, kSize);
    // A point on the light quad (x ∈ [213, 343], z ∈ [227, 332], y = 548.7) for shadow rays.
    for (int k = 0; k < kSize * kSize; ++k) {
      RandomStream sampler(1, k, 0);
      const Ray ray = camera.generateRay(k % kSize, k / kSize, sampler.get2D());
      primary.push_back(ray);
      Hit hit;
      if (!accel.intersect(ray, hit)) continue;
      const SurfaceHit s = makeSurfaceHit(scene, ray, hit);
      const Vec3 w = Frame(s.n).toWorld(sampleCosineHemisphere(sampler.get2D()));
      bounce.push_back(Ray{s.spawnOrigin(w), w});
      const Point2 u = sampler.get2D();
      const Vec3 onLight(213 + 130 * u.x, 548.7f, 227 + 105 * u.y);
      const Vec3 origin = s.spawnOrigin(onLight - s.p);
      const Vec3 d = onLight - origin;
      shadow.push_back(Ray{origin, normalize(d), length(d) * (1 - 1e-4f)});
    }
  }
};

RaySets& raySets() {
  static RaySets sets;
  return sets;
}

void runIntersect(benchmark::State& state, const std::vector<Ray>& rays) {
  const Accel& accel = raySets().accel;
  size_t hits = 0;
  for (auto _ : state) {
    Hit hit;
    for (const Ray& ray : rays) hits += accel.intersect(ray, hit);
  }
  benchmark::DoNotOptimize(hits);
  state.counters["rays/s"] =
      benchmark::Counter(double(rays.size()) * state.iterations(), benchmark::Counter::kIsRate);
}

void BM_EmbreePrimaryRays(benchmark::State& state) { runIntersect(state, raySets().primary); }
void BM_EmbreeDiffuseBounceRays(benchmark::State& state) { runIntersect(state, raySets().bounce); }

void BM_EmbreeShadowRays(benchmark::State& state) {
  const RaySets& sets = raySets();
  size_t blocked = 0;
  for (auto _ : state)
    for (const Ray& ray : sets.shadow) blocked += sets.accel.occluded(ray);
  benchmark::DoNotOptimize(blocked);
  state.counters["rays/s"] = benchmark::Counter(double(sets.shadow.size()) * state.iterations(),
                                                benchmark::Counter::kIsRate);
}

// One 1-spp pass of the reference integrator over a 256² film, one thread.
void BM_ReferencePass(benchmark::State& state) {
  const RaySets& sets = raySets();
  const Camera camera(sets.scene.camera, kSize, kSize);
  IntegratorSettings settings;
  settings.maxDepth = sets.scene.settings.maxDepth;
  const PathIntegrator integrator(sets.scene, sets.accel, settings);
  RenderOptions options;
  options.spp = 1;
  options.threads = 1;
  uint64_t rays = 0, samples = 0;
  for (auto _ : state) {
    Film film(kSize, kSize);
    const RenderStats stats = render(camera, integrator, film, options);
    rays += stats.rays;
    samples += stats.samples;
    options.seed++;
  }
  state.counters["rays/s"] = benchmark::Counter(double(rays), benchmark::Counter::kIsRate);
  state.counters["samples/s"] = benchmark::Counter(double(samples), benchmark::Counter::kIsRate);
}

BENCHMARK(BM_EmbreePrimaryRays)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_EmbreeDiffuseBounceRays)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_EmbreeShadowRays)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReferencePass)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace strata

BENCHMARK_MAIN();
