// Drives the integrator over the film: progressive sample passes (1, 2, 4, … spp, capped), each
// pass over the whole image in parallel 16×16 tiles (oneTBB), up to the settings' spp with their
// seed and sampler. Pixel p's sample i always uses the random numbers of (seed, p, i) and a pixel's
// samples are added in index order, so the result is bit-identical for any thread count, any tile
// schedule, and across stop and resume: every pixel simply continues from its own next sample index
// (PixelStats::nextSample).
//
// A render stops early, between tiles, when `stop` is set (SIGINT) or its time budget is spent.
// A budget is kept rather than overrun by up to a whole pass: each pass after the first is sized
// from the previous one's measured seconds per spp to fit in the time left (planPassSamples), and
// a tile not yet started when the budget runs out is left for good (a pass cut short is what a
// slow first pass or a misjudged rate costs). Every pixel is then still an unbiased estimate of
// its own samples, each a pure function of (seed, pixel, sample index): the same budget may reach
// different spp, never different numbers for a sample.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <vector>

#include "strata/guiding/sd_tree.h"
#include "strata/image/film.h"
#include "strata/integrators/path_integrator.h"
#include "strata/render/render_scene.h"
#include "strata/samplers/registry.h"

namespace strata {

// How a render runs (nothing here changes the image; the settings say what is rendered).
struct RenderControl {
  int threads = 0;  // 0: all cores
  int maxSamplesPerPass = 64;
  double timeBudgetSeconds = 0;                // 0: none; else the render ends by it (above)
  const std::atomic<bool>* stop = nullptr;     // set by a signal handler: abandon remaining tiles
  std::function<void(const Film&)> afterPass;  // e.g. periodic checkpoints
  // Called on the thread that rendered a tile, right after it: the pixels [x0, x1) × [y0, y1) are
  // final for this pass (the live viewer's first frame of new settings, shown tile by tile).
  // Tiles finish concurrently: the callee synchronises.
  std::function<void(const Film&, int x0, int y0, int x1, int y1)> afterTile;
};

// Live counters another thread may read while rendering (progress display).
struct RenderProgress {
  std::atomic<uint64_t> samplesDone{0};
  std::atomic<int> sppDone{0};  // samples every pixel has, after the last finished pass
  uint64_t samplesTotal = 0;
  double timeBudgetSeconds = 0;  // a budgeted render's progress is time, not samples
};

struct RenderStats {
  int spp = 0;              // samples every pixel has (the film's minimum)
  int sppMax = 0;           // the most any pixel has (more than spp only after an interrupted pass)
  uint64_t samples = 0;     // samples taken in this run
  uint64_t rays = 0;        // ray queries: one primary per sample, bounces and shadow rays
  uint64_t shadowRays = 0;  // of those, NEE's occlusion queries
  double seconds = 0;
  double lastPassStartSeconds = 0;  // when the last pass began (≤ the time budget, if any)
  int threads = 0;
  bool interrupted = false;      // stopped by `stop`
  bool budgetExhausted = false;  // stopped by the time budget before reaching spp
  uint64_t droppedSamples = 0;   // non-finite or negative radiance samples, never added to the film
  uint64_t firstDroppedPixel = 0, firstDroppedSample = 0;  // valid when droppedSamples > 0
  // Path guiding (driver/guiding_training.h): seconds until training ended (0: it did not), the
  // training iterations learned, the SD-tree's memory and spatial leaves, and the learned selection
  // probabilities (SdTree::selectionShares).
  double guidingTrainingSeconds = 0;
  int guidingIterations = 0;
  size_t guideBytes = 0, guideLeaves = 0;
  SdTree::SelectionShares guideSelectionShares{};
};

// The number of samples in pass k (0-based) after `done` samples of `target`: 1, 2, 4, … capped.
int samplesInPass(int passIndex, int done, int target, int maxPerPass);

// Pass k under a time budget: samplesInPass, but no more samples per pixel than fit in
// `secondsLeft` at `secondsPerSpp` (the last pass's seconds over its spp; 0 before any pass has
// been measured) — and at least 1 while any time is left, a last pass the deadline cuts at a tile
// boundary, so the budget is used to its end. 0 once no time is left.
int plannedSamplesInPass(int passIndex, int done, int target, int maxPerPass, double secondsLeft,
                         double secondsPerSpp);

// Pass k's samples under `control`: plannedSamplesInPass with the budget's seconds left after
// `elapsedSeconds` when it has one, else samplesInPass.
int samplesInPass(int passIndex, int done, int target, const RenderControl& control,
                  double elapsedSeconds, double secondsPerSpp);

// render()'s progressive passes, for renderers that do a pass's work elsewhere (distributed/):
// each pass sized by samplesInPass; renderPass(target) brings the film's pixels up to `target`
// samples as far as the stop and the budget let it (it may set budgetSpent); then the progress
// and afterPass — until `spp`, stopRequested() or the budget. Sets stats' spp, sppMax,
// lastPassStartSeconds, interrupted and budgetExhausted. planPass(done, samples), if given, may
// shorten a pass before it starts (path guiding ends passes where its training iterations end).
void runPasses(Film& film, int spp, const RenderControl& control, RenderProgress* progress,
               const std::function<double()>& elapsed, const std::function<bool()>& stopRequested,
               std::atomic<bool>& budgetSpent, const std::function<void(uint64_t)>& renderPass,
               RenderStats& stats, const std::function<int(int, int)>& planPass = {});

// The sampler the settings name, configured with their spp and resolution and with the seed of
// `replicate`: replicate 0 is the settings' seed itself, replicate k > 0 a hash of (seed, k) —
// an independent re-randomisation (new scrambles, permutations and random numbers) of the same
// estimator (driver/replicates.h).
AnySampler makeSampler(const Settings& settings, uint32_t replicate = 0);

// Brings `film` (which may hold a resumed render's samples) up to scene.settings().spp, with the
// random numbers of `replicate`.
RenderStats render(const RenderScene& scene, Film& film, const RenderControl& control,
                   RenderProgress* progress = nullptr, uint32_t replicate = 0);

// Sample indices [begin, end) of every pixel of a render of settings().spp samples.
struct SampleRange {
  uint64_t begin = 0, end = 0;
};

// Like render(), but the film's sample n of a pixel is sample range.begin + n of the whole
// render's sequence, and the film is brought up to range.end − range.begin samples. The sampler
// is configured for the whole render (its spp: zsobol's and stratified's points depend on it), so
// the films of disjoint ranges together hold exactly the samples of the whole render
// (`strata render --sample-range`, `strata merge`).
RenderStats renderSampleRange(const RenderScene& scene, Film& film, SampleRange range,
                              const RenderControl& control, RenderProgress* progress = nullptr,
                              uint32_t replicate = 0);

// For renderers that hand tiles out themselves (distributed/): the film's 16×16 tiles, rows of
// tiles from the top, and one tile brought up to a number of samples — the very work render()'s
// passes do, so a pixel's samples are the same numbers added in the same order.
struct Tile {
  int x0, y0, x1, y1;  // pixels [x0, x1) × [y0, y1)
};
std::vector<Tile> filmTiles(int width, int height);

struct TileCounts {
  uint64_t samples = 0, rays = 0, shadowRays = 0, dropped = 0;
  uint64_t firstDroppedKey = UINT64_MAX;  // sample index × pixels + pixel of the first dropped
};

class TileRenderer {
 public:
  TileRenderer(const RenderScene& scene, SampleRange range, uint32_t replicate = 0);
  // Brings every pixel of `tile` in `film` up to `target` samples of the range.
  TileCounts render(const Tile& tile, uint64_t target, Film& film) const;

 private:
  PathIntegrator integrator_;
  AnySampler sampler_;
  uint64_t first_;
};

}  // namespace strata
