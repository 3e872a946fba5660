#include "strata/driver/renderer.h"

#include <tbb/blocked_range2d.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "strata/core/hash.h"
#include "strata/driver/guiding_training.h"
#include "strata/integrators/path_integrator.h"

namespace strata {

int samplesInPass(int passIndex, int done, int target, int maxPerPass) {
  const int doubling = passIndex < 30 ? (1 << passIndex) : maxPerPass;
  return std::min({doubling, maxPerPass, target - done});
}

int plannedSamplesInPass(int passIndex, int done, int target, int maxPerPass, double secondsLeft,
                         double secondsPerSpp) {
  const int wanted = samplesInPass(passIndex, done, target, maxPerPass);
  if (secondsLeft <= 0) return 0;
  if (secondsPerSpp <= 0) return wanted;
  const double fit = std::max(1.0, std::floor(secondsLeft / secondsPerSpp));
  return fit < wanted ? int(fit) : wanted;
}

int samplesInPass(int passIndex, int done, int target, const RenderControl& control,
                  double elapsedSeconds, double secondsPerSpp) {
  return control.timeBudgetSeconds > 0
             ? plannedSamplesInPass(passIndex, done, target, control.maxSamplesPerPass,
                                    control.timeBudgetSeconds - elapsedSeconds, secondsPerSpp)
             : samplesInPass(passIndex, done, target, control.maxSamplesPerPass);
}

namespace {

// The dropped sample with the smallest (sample index, pixel) — deterministic whatever the threads.
struct FirstDropped {
  std::atomic<uint64_t> key{UINT64_MAX};
  uint64_t pixels = 0;
  void record(uint64_t pixel, uint64_t sample) {
    const uint64_t k = sample * pixels + pixel;
    uint64_t current = key.load();
    while (k < current && !key.compare_exchange_weak(current, k)) {
    }
  }
};

struct PassCounters {
  std::atomic<uint64_t> rays{0}, shadowRays{0}, samples{0}, dropped{0};
  FirstDropped firstDropped;
};

// Brings every pixel of the tile up to `target` samples, each from its own next sample index;
// the film's sample n is the sequence's sample `first` + n (a sample range, renderSampleRange).
void renderTile(const tbb::blocked_range2d<int>& tile, int width, uint64_t first, uint64_t target,
                const PathIntegrator& integrator, const AnySampler& sampler, Film& film,
                PassCounters& pass, RenderProgress* progress) {
  PathCounters counters;
  uint64_t samples = 0, dropped = 0;
  // One sink for the whole tile (a std::function per pixel cost a heap allocation per pixel).
  PixelStats* pixel = nullptr;
  uint64_t pixelIndex = 0;
  const std::function<void(uint64_t, const Color&)> sink = [&](uint64_t index, const Color& L) {
    ++samples;
    // A NaN or negative sample would poison the pixel for good: drop and count it.
    if (!isFinite(L) || minComponent(L) < 0) {
      ++pixel->dropped;
      ++dropped;
      pass.firstDropped.record(pixelIndex, index);
      return;
    }
    pixel->add(L);
  };
  for (int y = tile.rows().begin(); y < tile.rows().end(); ++y)
    for (int x = tile.cols().begin(); x < tile.cols().end(); ++x) {
      pixelIndex = uint64_t(y) * width + x;
      pixel = &film.at(x, y);
      integrator.samplePixel(sampler, {x, y}, first + pixel->nextSample(), first + target, counters,
                             sink);
    }
  pass.rays += counters.rays;
  pass.shadowRays += counters.shadowRays;
  pass.samples += samples;
  pass.dropped += dropped;
  if (progress) progress->samplesDone += samples;
}

}  // namespace

AnySampler makeSampler(const Settings& s, uint32_t replicate) {
  const uint64_t seed =
      replicate == 0 ? uint64_t(s.seed) : hashCombine(uint64_t(s.seed), replicate);
  return makeSampler(s.sampler, {seed, s.spp, {s.width, s.height}});
}

void runPasses(Film& film, int spp, const RenderControl& control, RenderProgress* progress,
               const std::function<double()>& elapsed, const std::function<bool()>& stopRequested,
               std::atomic<bool>& budgetSpent, const std::function<void(uint64_t)>& renderPass,
               RenderStats& stats, const std::function<int(int, int)>& planPass) {
  int done = static_cast<int>(film.minSamples());
  double secondsPerSpp = 0;  // the last full pass's, for sizing the next one to the budget
  for (int pass = 0; done < spp && !stopRequested() && !budgetSpent; ++pass) {
    const double now = elapsed();
    int samples = samplesInPass(pass, done, spp, control, now, secondsPerSpp);
    if (samples == 0) {
      budgetSpent = true;
      break;
    }
    if (planPass) samples = planPass(done, samples);
    stats.lastPassStartSeconds = now;
    renderPass(uint64_t(done) + uint64_t(samples));
    secondsPerSpp = (elapsed() - now) / samples;
    done = static_cast<int>(film.minSamples());
    if (progress) progress->sppDone = done;
    if (control.afterPass) control.afterPass(film);
  }
  stats.interrupted = stopRequested() && done < spp;
  stats.budgetExhausted = budgetSpent && done < spp;
  stats.spp = done;
  stats.sppMax = static_cast<int>(film.maxSamples());
}

RenderStats render(const RenderScene& scene, Film& film, const RenderControl& options,
                   RenderProgress* progress, uint32_t replicate) {
  return renderSampleRange(scene, film, {0, uint64_t(scene.settings().spp)}, options, progress,
                           replicate);
}

RenderStats renderSampleRange(const RenderScene& scene, Film& film, SampleRange range,
                              const RenderControl& options, RenderProgress* progress,
                              uint32_t replicate) {
  const Settings& settings = scene.settings();
  const int spp = int(range.end - range.begin);
  PathIntegrator integrator(scene);
  const AnySampler sampler = makeSampler(settings, replicate);
  const auto start = std::chrono::steady_clock::now();
  // The lights' visibility was measured for this render (render/light_visibility.h): its seconds
  // count as the render's own, in strata:seconds and against the time budget.
  const double measured = scene.lightVisibilitySeconds();
  auto elapsed = [&] {
    return measured +
           std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  const int threads = options.threads > 0 ? options.threads : tbb::info::default_concurrency();
  // Allow more threads than cores when asked (determinism tests use 3 on 2 cores).
  tbb::global_control allow(tbb::global_control::max_allowed_parallelism, threads);
  tbb::task_arena arena(threads);
  const int width = film.width(), height = film.height();
  constexpr int kTile = 16;
  auto stopRequested = [&] { return options.stop && options.stop->load(); };
  const double budget = options.timeBudgetSeconds;
  std::atomic<bool> budgetSpent{false};
  // Checked before every tile: tiles of a pass still running when the budget ends are skipped.
  auto tileMayStart = [&] {
    if (stopRequested() || budgetSpent.load(std::memory_order_relaxed)) return false;
    if (budget > 0 && elapsed() >= budget) {
      budgetSpent = true;
      return false;
    }
    return true;
  };

  PassCounters counters;
  counters.firstDropped.pixels = uint64_t(width) * height;
  RenderStats stats;
  stats.threads = threads;
  std::optional<GuidingTraining> guiding;
  if (settings.guiding) {
    guiding.emplace(scene, range.end);
    arena.execute([&] { guiding->catchUp(film, integrator, sampler); });
  }
  runPasses(
      film, spp, options, progress, elapsed, stopRequested, budgetSpent,
      [&](uint64_t target) {
        arena.execute([&] {
          tbb::parallel_for(
              tbb::blocked_range2d<int>(0, height, kTile, 0, width, kTile),
              [&](const tbb::blocked_range2d<int>& tile) {
                if (!tileMayStart()) return;
                renderTile(tile, width, range.begin, target, integrator, sampler, film, counters,
                           progress);
                if (options.afterTile)
                  options.afterTile(film, tile.cols().begin(), tile.rows().begin(),
                                    tile.cols().end(), tile.rows().end());
              },
              tbb::simple_partitioner());
        });
        if (guiding) guiding->afterPass(int(film.minSamples()), elapsed());
      },
      stats,
      [&](int done, int samples) {
        // A pass ends where a training iteration does, and renders with the trees trained so far.
        if (!guiding) return samples;
        samples = guiding->capSamples(done, samples);
        guiding->prepare(integrator, done);
        return samples;
      });
  stats.samples = counters.samples;
  stats.rays = counters.rays;
  stats.shadowRays = counters.shadowRays;
  stats.droppedSamples = counters.dropped;
  if (stats.droppedSamples > 0) {
    const uint64_t key = counters.firstDropped.key.load();
    stats.firstDroppedPixel = key % (uint64_t(width) * height);
    stats.firstDroppedSample = key / (uint64_t(width) * height);
  }
  if (guiding) {
    stats.guidingTrainingSeconds = guiding->trainingSeconds();
    stats.guideBytes = guiding->treeBytes();
    stats.guideLeaves = guiding->treeLeaves();
    stats.guidingIterations = guiding->iterationsLearned();
    stats.guideSelectionShares = guiding->selectionShares();
  }
  stats.seconds = elapsed();
  return stats;
}

std::vector<Tile> filmTiles(int width, int height) {
  constexpr int kTile = 16;
  std::vector<Tile> tiles;
  for (int y = 0; y < height; y += kTile)
    for (int x = 0; x < width; x += kTile)
      tiles.push_back({x, y, std::min(x + kTile, width), std::min(y + kTile, height)});
  return tiles;
}

TileRenderer::TileRenderer(const RenderScene& scene, SampleRange range, uint32_t replicate)
    : integrator_(scene), sampler_(makeSampler(scene.settings(), replicate)), first_(range.begin) {}

TileCounts TileRenderer::render(const Tile& tile, uint64_t target, Film& film) const {
  PassCounters pass;
  pass.firstDropped.pixels = uint64_t(film.width()) * film.height();
  renderTile(tbb::blocked_range2d<int>(tile.y0, tile.y1, tile.x0, tile.x1), film.width(), first_,
             target, integrator_, sampler_, film, pass, nullptr);
  return {pass.samples, pass.rays, pass.shadowRays, pass.dropped, pass.firstDropped.key.load()};
}

}  // namespace strata
