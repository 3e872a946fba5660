// Path guiding's training within a render's passes (settings.guiding; the SD-tree is
// guiding/sd_tree.h). Training iteration k is, in every pixel, the samples with indices
// [2^k − 1, 2^(k+1) − 1) — 2^k spp, doubling as in Müller et al. 2017 §4 — for
// k = 0 … kTrainingIterations − 1 (31 spp in all); every later sample uses the last tree. Iteration
// k's paths sample from the tree learned in iteration k − 1 (iteration 0 from none: the path's own
// strategy alone) and record into the next, which is built once every pixel has finished
// iteration k. So the tree a sample uses is a function of its index alone (not of --spp or of the
// time budget), and each sample is unbiased given its tree.
//
// kTrainingIterations = 5, measured (README "Path guiding"): Müller trains until about half the
// budget. Here training on (7 iterations, 127 spp) or for the whole render (the doubling never
// stopping, each iteration using the tree of the one before) learns better trees — more leaves, a
// larger learned α — but a recorded sample costs about a fifth more, and the better trees gained
// at most 3 % per sample (at 32 s; nothing at 8 s): at 8 s and 32 s both did worse at equal time
// than stopping at 31 spp.
//
// Which samples count: all of them, the training iterations' too (each is an unbiased estimate
// with its own, fixed, tree, drawn from its own random numbers; measured, README).
//
// Recording is skipped in an iteration whose tree no sample will use (one ending at or after
// --spp): the image is the same, the work is saved.
//
// Determinism: the records are summed as integers (guiding/sd_tree.h), so the trees do not depend
// on the order threads deliver them in; a pass never crosses an iteration's end (capSamples). A
// checkpoint holds the film only: a resumed render replays the training samples the film already
// holds (catchUp: their paths are traced again for their records, nothing is added to the film),
// which rebuilds the very trees, so a resumed image is bit-identical to an uninterrupted one. The
// replay costs the training time again, within the resumed run's time budget.
#pragma once

#include <cstddef>

#include "strata/guiding/sd_tree.h"
#include "strata/image/film.h"
#include "strata/integrators/path_integrator.h"
#include "strata/render/render_scene.h"
#include "strata/samplers/registry.h"

namespace strata {

class GuidingTraining {
 public:
  static constexpr int kTrainingIterations = 5;

  // sampleLimit: the render's sample count (--spp; strata's ceiling when a time budget ends it).
  GuidingTraining(const RenderScene& scene, uint64_t sampleLimit);

  // The samples a pass starting at `done` (every pixel's next sample index at least) may take
  // without crossing the end of a training iteration: `samples`, or fewer.
  int capSamples(int done, int samples) const;
  // Points the integrator at the trees for the pass starting at `done`.
  void prepare(PathIntegrator& integrator, int done);
  // After a pass, every pixel at `done` or beyond: learns from the iteration it finished, if any.
  void afterPass(int done, double elapsedSeconds);
  // Before a resumed film's first pass: replays the training samples it holds (see above).
  void catchUp(const Film& film, PathIntegrator& integrator, const AnySampler& sampler);

  // The seconds from the render's start until the last training iteration was learned (its
  // samples' rendering included; 0 while training), the iterations learned, and the tree's memory.
  double trainingSeconds() const { return trainingSeconds_; }
  int iterationsLearned() const { return learned_; }
  size_t treeBytes() const { return tree_.bytes(); }
  size_t treeLeaves() const { return tree_.leafCount(); }
  SdTree::SelectionShares selectionShares() const { return tree_.selectionShares(); }

 private:
  SdTree tree_;
  uint64_t sampleLimit_;
  int learned_ = 0;  // training iterations learned from
  double trainingSeconds_ = 0;
};

}  // namespace strata
