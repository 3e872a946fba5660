// Micro-benchmarks (Google Benchmark; built by `make`, run by `make bench`), single-threaded
// except the thread scaling. Raw Embree ray casting on the Cornell box — primary, diffuse-bounce
// and shadow rays, from pre-generated ray lists so only the ray query is timed — and one pass of
// each preset, so the integrator's rate can be read as a fraction of the raw ray rates (the table
// of throughput_table.h), beside a bare loop that shows the floor; the mis pass and a trivially
// parallel ray loop on 1 and 2 threads, in rounds, for the thread scaling; the cost of a random
// number drawn directly and through a virtual call; and the cost of one light pick among N = 1k …
// 64k triangle lights (many-lights), per selector, at shading points spread through the room.
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "strata/core/random.h"
#include "strata/driver/renderer.h"
#include "strata/geometry/accel.h"
#include "strata/geometry/interaction.h"
#include "strata/image/film.h"
#include "strata/materials/diffuse.h"
#include "strata/render/render_scene.h"
#include "strata/samplers/independent_sampler.h"
#include "strata/sampling/warps.h"
#include "strata/scene/camera.h"
#include "strata/scene/loader.h"
#include "strata/settings/presets.h"
#include "throughput_table.h"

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
      const Ray ray = camera.generateRay({k % kSize, k / kSize}, {sampler.get2D(), {}, 0});
      primary.push_back(ray);
      Hit hit;
      if (!accel.intersect(ray, hit)) continue;
      const SurfaceInteraction s = makeSurfaceInteraction(scene, ray, hit);
      const Vec3 w =
          Frame(s.frontFace ? s.ng : -s.ng).toWorld(sampleCosineHemisphere(sampler.get2D()));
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
  state.counters["rays"] = double(rays.size());
}

void BM_EmbreePrimaryRays(benchmark::State& state) { runIntersect(state, raySets().primary); }
void BM_EmbreeDiffuseBounceRays(benchmark::State& state) { runIntersect(state, raySets().bounce); }

void BM_EmbreeShadowRays(benchmark::State& state) {
  const RaySets& sets = raySets();
  size_t blocked = 0;
  for (auto _ : state)
    for (const Ray& ray : sets.shadow) blocked += sets.accel.occluded(ray);
  benchmark::DoNotOptimize(blocked);
  state.counters["rays"] = double(sets.shadow.size());
}

// BM_PresetPass/<preset>: one 1-spp pass of a preset over a 256² film on 1 thread, through the
// same RenderScene and render() as the CLI. The counters are per pass: ray queries by kind (one
// primary per sample; NEE's shadow rays; the rest are bounces) and samples.
void BM_PresetPass(benchmark::State& state, const char* preset) {
  const RaySets& sets = raySets();
  Settings settings = withPreset(sets.scene.settings, preset);
  settings.width = settings.height = kSize;
  settings.spp = 1;
  RenderControl control;
  control.threads = 1;
  uint64_t rays = 0, shadowRays = 0, samples = 0;
  for (auto _ : state) {
    state.PauseTiming();
    const RenderScene scene(sets.scene, settings);
    Film film(kSize, kSize);
    state.ResumeTiming();
    const RenderStats stats = render(scene, film, control);
    rays += stats.rays;
    shadowRays += stats.shadowRays;
    samples += stats.samples;
    settings.seed++;
  }
  const auto perPass = benchmark::Counter::kAvgIterations;
  state.counters["rays"] = benchmark::Counter(double(rays), perPass);
  state.counters["primary"] = benchmark::Counter(double(samples), perPass);
  state.counters["shadow"] = benchmark::Counter(double(shadowRays), perPass);
  state.counters["samples"] = benchmark::Counter(double(samples), perPass);
}

// The floor a serial, scalar path loop can reach on this machine: the reference estimator (uniform
// hemisphere directions, emission on hit, no Russian roulette, the same depth limit) written
// with nothing but the arithmetic it needs — the hit point and geometric normal from the corners,
// a Lambertian albedo, one hash per 2-D sample, the same robust spawn offset and sincosf; back
// faces scatter from the side the path arrived on, as in strata — and none of strata's layers
// (no SurfaceInteraction, BSDF, sampler or film). Its ratio to the raw ray rate shows how much of
// the reference pass's gap is strata's and how much is the per-vertex work any such loop does
// between two dependent queries.
void BM_BareReferenceLoop(benchmark::State& state) {
  const RaySets& sets = raySets();
  const Scene& scene = sets.scene;
  const Camera camera(scene.camera, kSize, kSize);
  const int maxDepth = scene.settings.maxDepth;
  uint64_t rays = 0, samples = 0, seed = 0;
  double sum = 0;
  for (auto _ : state) {
    ++seed;
    for (int k = 0; k < kSize * kSize; ++k) {
      uint64_t dimension = 0;
      auto next2D = [&] {
        const uint64_t bits = counterBits(hashCombine(seed, uint64_t(k)), dimension++);
        return Point2{toUnitFloat(bits), toUnitFloat(bits << 24)};
      };
      Ray ray = camera.generateRay({k % kSize, k / kSize}, {next2D(), next2D(), 0});
      Color throughput(1.0f), estimate(0.0f);
      for (int depth = 0;; ++depth) {
        Hit hit;
        ++rays;
        if (!sets.accel.intersect(ray, hit) || hit.shape != Shape::Triangle) break;
        const auto& c = scene.mesh.triangles[hit.index];
        const Vec3 &p0 = scene.mesh.positions[c[0]], &p1 = scene.mesh.positions[c[1]],
                   &p2 = scene.mesh.positions[c[2]];
        const float b0 = 1 - hit.u - hit.v;
        const Vec3 p = p0 * b0 + p1 * hit.u + p2 * hit.v;
        // interaction.cpp's error bound, 4γ(7) Σ|bᵢ pᵢ|, for the same spawn offset.
        const Vec3 pError = (abs(p0 * b0) + abs(p1 * hit.u) + abs(p2 * hit.v)) * 1.67e-6f;
        const Vec3 n = normalize(cross(p1 - p0, p2 - p0));
        const Material& m = scene.materials[scene.mesh.materialIds[hit.index]];
        const bool front = dot(n, ray.direction) < 0;
        if (front) estimate += throughput * m.emission;
        if (depth == maxDepth) break;
        const auto* diffuse = m.as<DiffuseMaterial>();
        if (!diffuse) break;
        const Vec3 w = Frame(front ? n : -n).toWorld(sampleUniformHemisphere(next2D()));
        throughput *= diffuse->albedo * (2 * std::fabs(dot(w, n)));  // f·cos/pdf = ρ/π·cos·2π
        ray = Ray{offsetRayOrigin(p, pError, n, w), w};
      }
      sum += estimate.x + estimate.y + estimate.z;
      ++samples;
    }
  }
  benchmark::DoNotOptimize(sum);
  const auto perPass = benchmark::Counter::kAvgIterations;
  state.counters["rays"] = benchmark::Counter(double(rays), perPass);
  state.counters["samples"] = benchmark::Counter(double(samples), perPass);
}

// The thread scaling: a 4-spp mis render (0.3 s on one thread; shorter runs scatter more) against
// a trivially parallel loop — as many diffuse-bounce ray queries as the render makes, in
// independent chunks, with no shared state, film or sampling, so its speed-up is what the machine
// itself gives. This machine's speed drifts by tens of percent within seconds, more than the 5 %
// being judged, so each iteration is one round that times all four runs back to back and keeps
// that round's ratio of the two speed-ups, (pass₁ · loop₂) / (pass₂ · loop₁). The runs go pass₁,
// pass₂, loop₁, loop₂ (reversed in every other round): the ratio's numerator runs first and last,
// its denominator in between, so a linear drift cancels within each round. The counters are the
// medians over the rounds.
void BM_ThreadScaling(benchmark::State& state) {
  const RaySets& sets = raySets();
  Settings settings = withPreset(sets.scene.settings, "mis");
  settings.width = settings.height = kSize;
  settings.spp = 4;
  const RenderScene scene(sets.scene, settings);
  // A fresh film per render, made before its clock starts.
  std::optional<Film> film;
  auto pass = [&](int threads) {
    RenderControl control;
    control.threads = threads;
    return render(scene, *film, control).rays;
  };
  constexpr size_t kChunk = 1024;
  film.emplace(kSize, kSize);
  const size_t chunks = (pass(1) + kChunk - 1) / kChunk;
  auto loop = [&](int threads) {
    tbb::global_control allow(tbb::global_control::max_allowed_parallelism, threads);
    tbb::task_arena arena(threads);
    std::atomic<size_t> hits{0};
    arena.execute([&] {
      tbb::parallel_for(size_t(0), chunks, [&](size_t chunk) {
        size_t found = 0;
        Hit hit;
        for (size_t k = chunk * kChunk; k < (chunk + 1) * kChunk; ++k)
          found += sets.accel.intersect(sets.bounce[k % sets.bounce.size()], hit);
        hits += found;
      });
    });
    benchmark::DoNotOptimize(hits.load());
  };
  constexpr struct {
    bool isPass;
    int threads;
  } kRuns[4] = {{true, 1}, {true, 2}, {false, 1}, {false, 2}};
  std::vector<double> pass1, pass2, loop1, loop2, ratio;
  for (auto _ : state) {
    const bool reversed = pass1.size() % 2 == 1;
    double t[4];
    for (int k = 0; k < 4; ++k) {
      const int which = reversed ? 3 - k : k;
      if (kRuns[which].isPass) film.emplace(kSize, kSize);
      const auto start = std::chrono::steady_clock::now();
      if (kRuns[which].isPass)
        pass(kRuns[which].threads);
      else
        loop(kRuns[which].threads);
      t[which] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    pass1.push_back(t[0]);
    pass2.push_back(t[1]);
    loop1.push_back(t[2]);
    loop2.push_back(t[3]);
    ratio.push_back((t[0] / t[1]) / (t[2] / t[3]));
  }
  state.counters["pass1_ms"] = medianOf(pass1) * 1e3;
  state.counters["pass2_ms"] = medianOf(pass2) * 1e3;
  state.counters["loop1_ms"] = medianOf(loop1) * 1e3;
  state.counters["loop2_ms"] = medianOf(loop2) * 1e3;
  state.counters["ratio"] = medianOf(ratio);
  state.counters["ratio_min"] = *std::min_element(ratio.begin(), ratio.end());
  state.counters["ratio_max"] = *std::max_element(ratio.begin(), ratio.end());
}

// What the sampler seam saves: a random number straight from the sampler type (as the integrator,
// instantiated per sampler type, draws them) against one through a virtual call per number (what
// a run-time-polymorphic sampler would cost on the hot path).
struct VirtualSampler {
  virtual ~VirtualSampler() = default;
  virtual float get1D(uint32_t dimension) const = 0;
};
struct VirtualIndependent final : VirtualSampler {
  IndependentSampler s{SamplerConfig{}};
  float get1D(uint32_t dimension) const override { return s.get1D(dimension); }
};

template <class S>
void drawNumbers(benchmark::State& state, const S& sampler) {
  float sum = 0;
  for (auto _ : state)
    for (uint32_t d = 0; d < 1024; ++d) sum += sampler.get1D(d);
  benchmark::DoNotOptimize(sum);
  state.counters["numbers/s"] =
      benchmark::Counter(1024.0 * double(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_SamplerDirect(benchmark::State& state) {
  IndependentSampler s{SamplerConfig{}};
  s.startPixelSample({3, 4}, 5);
  drawNumbers(state, s);
}

void BM_SamplerVirtual(benchmark::State& state) {
  const std::unique_ptr<VirtualSampler> v = std::make_unique<VirtualIndependent>();
  benchmark::DoNotOptimize(v.get());
  drawNumbers(state, *v);
}

// Args: {triangle lights, selector (0 power, 1 bvh)}.
void BM_LightPick(benchmark::State& state) {
  const int triangles = int(state.range(0));
  Scene scene = loadSceneByPathOrName("many-lights:" + std::to_string(triangles / 2));
  Settings settings = scene.settings;
  settings.lightSelect = state.range(1) == 0 ? "power" : "bvh";
  const RenderScene rs(scene, settings);
  std::vector<LightSampleContext> points;
  for (uint64_t i = 0; i < 4096; ++i) {  // the room is [−3, 3] × [0, 3] × [−2, 3]
    const Vec3 p(-3 + 6 * toUnitFloat(counterBits(1, 3 * i)),
                 3 * toUnitFloat(counterBits(1, 3 * i + 1)),
                 -2 + 5 * toUnitFloat(counterBits(1, 3 * i + 2)));
    points.push_back(
        {p, sampleUniformSphere({toUnitFloat(counterBits(2, i)), toUnitFloat(counterBits(3, i))}),
         0});
  }
  uint64_t picks = 0, sink = 0;
  for (auto _ : state)
    for (const LightSampleContext& ctx : points)
      if (const auto s = rs.lightSampler().sample(ctx, counterBits(4, picks++)))
        sink += s->light->index();
  benchmark::DoNotOptimize(sink);
  state.counters["ns/pick"] = benchmark::Counter(
      double(picks) * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// The pmf replay of the lights BM_LightPick picks, at the same points: the same levels and the
// same importances, but the next node is known before this level's importances are (the trail),
// so the gap to BM_LightPick is what a pick's chain from the importances to the next node costs.
void BM_LightPmf(benchmark::State& state) {
  const int triangles = int(state.range(0));
  Scene scene = loadSceneByPathOrName("many-lights:" + std::to_string(triangles / 2));
  Settings settings = scene.settings;
  settings.lightSelect = "bvh";
  const RenderScene rs(scene, settings);
  std::vector<std::pair<LightSampleContext, const Light*>> picked;
  for (uint64_t i = 0; i < 4096; ++i) {
    const Vec3 p(-3 + 6 * toUnitFloat(counterBits(1, 3 * i)),
                 3 * toUnitFloat(counterBits(1, 3 * i + 1)),
                 -2 + 5 * toUnitFloat(counterBits(1, 3 * i + 2)));
    const LightSampleContext ctx{
        p, sampleUniformSphere({toUnitFloat(counterBits(2, i)), toUnitFloat(counterBits(3, i))}),
        0};
    if (const auto s = rs.lightSampler().sample(ctx, counterBits(4, i)))
      picked.emplace_back(ctx, s->light);
  }
  uint64_t replays = 0;
  double sink = 0;
  for (auto _ : state)
    for (const auto& [ctx, light] : picked) {
      sink += rs.lightSampler().pmf(ctx, *light);
      ++replays;
    }
  benchmark::DoNotOptimize(sink);
  state.counters["ns/pmf"] = benchmark::Counter(
      double(replays) * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// Wall-clock time throughout: the throughput table divides counts by it, and multi-threaded cases
// have no meaningful CPU time.
BENCHMARK(BM_EmbreePrimaryRays)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_EmbreeDiffuseBounceRays)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_EmbreeShadowRays)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_PresetPass, reference, "reference")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_PresetPass, bsdf, "bsdf")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_PresetPass, nee, "nee")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BareReferenceLoop)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_PresetPass, mis, "mis")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ThreadScaling)->Iterations(21)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SamplerDirect);
BENCHMARK(BM_SamplerVirtual);
BENCHMARK(BM_LightPick)->ArgsProduct({{1024, 4096, 16384, 65536}, {0, 1}});
BENCHMARK(BM_LightPmf)->Arg(1024)->Arg(16384)->Arg(65536);

}  // namespace
}  // namespace strata

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  strata::ThroughputTable table;
  benchmark::RunSpecifiedBenchmarks(&table);
  table.print(std::cout);
  benchmark::Shutdown();
}
