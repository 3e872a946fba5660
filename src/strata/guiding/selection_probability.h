// Path guiding's learned selection probability α: the guide's share of the one-sample mixture
// p_α = α p_guide + (1 − α) p_own (guiding/guided_mixture.h), one α per spatial leaf of the
// SD-tree and per vertex class, fixed for a training iteration (so the mixture's pdf stays exact:
// α is a function of the vertex and of the iterations before, never of the sample's own numbers).
//
// Rule: for iteration k + 1, the candidate α (kCandidates) whose mixture minimises the second
// moment of the direction estimator g / p_α, g = f · |cos θ| · L_i (luminance), estimated from
// iteration k's records by importance reweighting: ∫ g² / p_α dω = E_q[g² / (p_α q)], q the
// density the record's direction was drawn with. This is the criterion whose gradient Müller
// 2019 ("Practical Path Guiding in Production", §10: a learned BSDF sampling fraction) descends;
// with a few candidates a comparison of sums finds it, and the sums can stay integers. The guide
// must also pay for itself: a guided vertex walks the guide's quadtree at NEE's MIS weight and at
// the continuation (its pdf, or its sample), kGuidedVertexCost times an unguided vertex's time
// (measured, README "Path guiding"), so a candidate α > 0 wins only where its second moment times
// that cost is below α = 0's. That is conservative, not the vertex estimator's efficiency
// 1 / ((M − I²) × time): weighing M rather than the variance M − I² keeps α = 0 where the BSDF is
// already fair (M near I²) even if the guide is better still. Deliberately so: the vertex's
// criterion overstates what the guide gains for the pixel — on veach-mis the cost-blind rule chose
// ½ or ¾ for most diffuse records, and a guided sample came out noisier as well as dearer. p_guide
// is iteration k's guide (the one that samples in k + 1 is only known once k has ended): a guide
// that is still improving is judged a little harshly, which errs towards the BSDF. α = 1 is no
// candidate: the own strategy must keep covering the integrand where the guide has no energy.
// Ties go to the smaller α.
//
// Vertex classes (kClasses): 0, the BSDF is diffuse-dominated (Material::glossyLobeAlpha has no
// lobe); 1, a glossy lobe dominates its sampling. They share a leaf but rarely a best α: a narrow
// lobe sampled by half of the guide's coarse cells loses half its samples (veach-mis), a diffuse
// surface gains from the guide where the light comes from a small part of its hemisphere.
// A class without records in an iteration keeps its α; every class starts at
// kInitialSelectionProbability, Müller 2017's fixed 0.5.
//
// Determinism: each term is added as a fixed-point integer (kFixedPointScale) of g² / (p_α q)
// divided by the leaf's scale² (the mean record of the iteration before: it keeps the terms near 1
// whatever the scene's units), into sums that saturate rather than wrap, so the sums do not depend
// on the order of the records. The sums are
// kSlots integers: record() adds to them from one thread; the SD-tree's training adds a record
// into a thread's own copy (addRecord) and merges the copies (addSums; guiding/sd_tree.h).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace strata {

class SelectionProbability {
 public:
  static constexpr int kClasses = 2;
  static constexpr std::array<float, 4> kCandidates{0.0f, 0.25f, 0.5f, 0.75f};
  static constexpr float kInitialSelectionProbability = 0.5f;
  static constexpr double kFixedPointScale = double(1 << 20);
  // A term's ceiling, 2^42 scale² (sums saturate at 2^64 − 1: selection_probability.cpp). The
  // ceiling was 2^20 scale² once, and one record in 160 000 through slit-room's slit exceeded it:
  // clipped, it made α = 0 look better exactly where the BSDF was worst (README "Path guiding").
  static constexpr uint64_t kMaxTermUnits = uint64_t(1) << 62;
  // A guided vertex's time over an unguided one's: Cornell box 1.40, veach-mis 1.38 (guide at
  // every vertex against α = 0 at every vertex, 512 spp, one thread).
  static constexpr double kGuidedVertexCost = 1.4;
  // The statistics as integers: per class its record count, then its candidates' sums.
  static constexpr size_t kSlots = kClasses * (1 + kCandidates.size());

  float alpha(int vertexClass) const { return alpha_[vertexClass]; }

  // One record: g = f |cos θ| L_i, the own strategy's and the guide's pdfs at its direction, q the
  // density it was sampled with, scale the leaf's normaliser (> 0). From one thread.
  void record(int vertexClass, double g, double pdfOwn, double pdfGuide, double q, double scale);
  // The same added into `slots` (kSlots of them), and such slots added in.
  static void addRecord(uint64_t* slots, int vertexClass, double g, double pdfOwn, double pdfGuide,
                        double q, double scale);
  void addSums(const uint64_t* slots);
  // This iteration's estimate of candidate c's ∫ g² / p_α dω / scale² (its mean term).
  double secondMoment(int vertexClass, size_t candidate) const;
  // After the iteration: each class with records takes the α of the smallest sum, a guided one's
  // weighed by kGuidedVertexCost; sums cleared.
  void learn();
  // The records the class's current α was learned from (0: it is still the initial one).
  uint64_t learnedFrom(int vertexClass) const { return learnedFrom_[vertexClass]; }

 private:
  float alpha_[kClasses] = {kInitialSelectionProbability, kInitialSelectionProbability};
  // slots_[k · (1 + candidates)]: class k's records, then its candidates' sums.
  uint64_t slots_[kSlots] = {};
  uint64_t learnedFrom_[kClasses] = {};
};

}  // namespace strata
