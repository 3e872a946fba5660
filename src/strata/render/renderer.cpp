#include "strata/render/renderer.h"

#include <tbb/blocked_range2d.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>

namespace strata {

int samplesInPass(int passIndex, int done, int target, int maxPerPass) {
  const int doubling = passIndex < 30 ? (1 << passIndex) : maxPerPass;
  return std::min({doubling, maxPerPass, target - done});
}

RenderStats render(const Camera& camera, const PathIntegrator& integrator, Film& film,
                   const RenderOptions& options, RenderProgress* progress) {
  const auto start = std::chrono::steady_clock::now();
  const int threads = options.threads > 0 ? options.threads : tbb::info::default_concurrency();
  // Allow more threads than cores when asked (determinism tests use 3 on 2 cores).
  tbb::global_control allow(tbb::global_control::max_allowed_parallelism, threads);
  tbb::task_arena arena(threads);
  std::atomic<uint64_t> rays{0};
  const int width = film.width(), height = film.height();
  constexpr int kTile = 16;

  RenderStats stats;
  stats.threads = threads;
  for (int pass = 0; stats.spp < options.spp; ++pass) {
    const int first = stats.spp;
    const int count = samplesInPass(pass, first, options.spp, options.maxSamplesPerPass);
    arena.execute([&] {
      tbb::parallel_for(
          tbb::blocked_range2d<int>(0, height, kTile, 0, width, kTile),
          [&](const tbb::blocked_range2d<int>& tile) {
            PathCounters counters;
            for (int y = tile.rows().begin(); y < tile.rows().end(); ++y)
              for (int x = tile.cols().begin(); x < tile.cols().end(); ++x) {
                const uint64_t pixelIndex = uint64_t(y) * width + x;
                PixelStats& pixel = film.at(x, y);
                for (int i = first; i < first + count; ++i) {
                  Sampler sampler(options.seed, pixelIndex, uint64_t(i));
                  const Ray ray = camera.generateRay(x, y, sampler.get2D());
                  pixel.add(integrator.radiance(ray, sampler, counters));
                }
              }
            rays += counters.rays;
            if (progress)
              progress->samplesDone += uint64_t(tile.rows().size()) * tile.cols().size() * count;
          },
          tbb::simple_partitioner());
    });
    stats.spp += count;
  }
  stats.samples = uint64_t(width) * height * stats.spp;
  stats.rays = rays;
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return stats;
}

}  // namespace strata
