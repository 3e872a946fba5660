#include "strata/driver/guiding_training.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <cfloat>

namespace strata {

namespace {

// Sample index where training iteration k begins (2^k − 1).
uint64_t iterationStart(int k) { return (uint64_t(1) << k) - 1; }

constexpr int kLast = GuidingTraining::kTrainingIterations;
// ⌊log2(sample + 1)⌋: the iteration holding the sample (kLast: after the training).
int iterationOf(uint64_t sample) { return std::min(kLast, int(std::bit_width(sample + 1)) - 1); }

// The spatial tree spans the scene's shapes at both ends of their motion.
SdTree treeOverScene(const Scene& scene) {
  Vec3 lower(FLT_MAX), upper(-FLT_MAX);
  auto extend = [&](const Vec3& p) {
    lower = Vec3(std::min(lower.x, p.x), std::min(lower.y, p.y), std::min(lower.z, p.z));
    upper = Vec3(std::max(upper.x, p.x), std::max(upper.y, p.y), std::max(upper.z, p.z));
  };
  for (size_t i = 0; i < scene.mesh.positions.size(); ++i) {
    extend(scene.mesh.positions[i]);
    if (scene.mesh.moves()) extend(scene.mesh.positions[i] + scene.mesh.motions[i]);
  }
  for (const Sphere& s : scene.spheres)
    for (float t : {0.0f, 1.0f}) {
      extend(s.centerAt(t) - Vec3(s.radius));
      extend(s.centerAt(t) + Vec3(s.radius));
    }
  if (lower.x > upper.x) lower = upper = Vec3(0.0f);  // nothing to hit: any box will do
  return SdTree(lower, upper);
}

}  // namespace

GuidingTraining::GuidingTraining(const RenderScene& scene, uint64_t sampleLimit)
    : tree_(treeOverScene(scene.scene())), sampleLimit_(sampleLimit) {}

int GuidingTraining::capSamples(int done, int samples) const {
  const int k = iterationOf(uint64_t(done));
  if (k == kLast) return samples;
  return int(std::min<uint64_t>(uint64_t(samples), iterationStart(k + 1) - uint64_t(done)));
}

void GuidingTraining::prepare(PathIntegrator& integrator, int done) {
  // Iteration k's records build the tree of the samples from 2^(k+1) − 1 on; where the render
  // ends before them, recording would be work for nothing (the image is the same either way).
  const int k = iterationOf(uint64_t(done));
  const bool recordsUsed = k < kLast && iterationStart(k + 1) < sampleLimit_;
  integrator.setGuide(&tree_, recordsUsed);
}

void GuidingTraining::afterPass(int done, double elapsedSeconds) {
  while (learned_ < kLast && uint64_t(done) >= iterationStart(learned_ + 1)) {
    tree_.finishIteration(learned_++);
    if (learned_ == kLast) trainingSeconds_ = elapsedSeconds;
  }
}

void GuidingTraining::catchUp(const Film& film, PathIntegrator& integrator,
                              const AnySampler& sampler) {
  const uint64_t fewest = film.minSamples(), most = film.maxSamples();
  const int width = film.width();
  for (int k = 0; k < kLast && iterationStart(k) < most; ++k) {
    integrator.setGuide(&tree_, true);
    const uint64_t end = iterationStart(k + 1);
    tbb::parallel_for(
        tbb::blocked_range<int>(0, film.height()), [&](const tbb::blocked_range<int>& rows) {
          PathCounters ignored;
          const std::function<void(uint64_t, const Color&)> discard = [](uint64_t, const Color&) {};
          for (int y = rows.begin(); y < rows.end(); ++y)
            for (int x = 0; x < width; ++x)
              integrator.samplePixel(sampler, {x, y}, iterationStart(k),
                                     std::min(end, film.at(x, y).nextSample()), ignored, discard);
        });
    if (fewest < end) break;  // the film is inside iteration k: its passes will finish it
    tree_.finishIteration(k);
    learned_ = k + 1;
  }
}

}  // namespace strata
