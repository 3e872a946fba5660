// Path guiding's learned distribution: Müller, Gross and Novák 2017, "Practical Path Guiding for
// Efficient Light-Transport Simulation" (the SD-tree). A spatial binary tree over the scene's
// bounds; each of its leaves holds a directional quadtree over the square of cylindrical
// coordinates (cos θ, φ) of world directions, whose leaves' energies approximate the incident
// radiance L_i(x, ω) there. The (cos θ, φ) map preserves area (dω = dcos θ dφ = 4π du dv), so the
// quadtree's piecewise-constant density on the square is an exact solid-angle density:
// pdf_ω = pdf_square / (4π).
//
// Training (§3–4 of the paper): a leaf holds two quadtrees, `sampling` (frozen: what the current
// iteration's paths sample from) and `building` (what the iteration's radiance records are splatted
// into). After an iteration, finishIteration() makes `building` the new sampling distribution,
// refines the directional structure from its energy (a quadrant holding more than
// kDirectionalSplitFraction of its tree's energy is subdivided, at most kMaxQuadtreeDepth
// levels; the energy of a quadrant that had no children is taken as spread evenly over them),
// and splits spatial leaves that received more than kSpatialSplitFactor · sqrt(2^k) records in
// iteration k (2^k samples per pixel), halving along x, y, z in turn.
//
// Determinism: a record's value is added as a fixed-point integer (kFixedPointScale) with an
// atomic add, and record counts likewise, so the trees after an iteration are the same whatever
// the order in which threads (or a resumed render's replay) deliver the records: integer sums
// commute exactly.
//
// Parameters (the paper's values): kDirectionalSplitFraction ρ = 0.01, kMaxQuadtreeDepth 20,
// kSpatialSplitFactor c = 12000.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "strata/core/vec.h"

namespace strata {

// The square [0, 1)² of (cos θ, φ): u = (cos θ + 1) / 2, v = φ / (2π), θ from +z.
Point2 directionToSquare(const Vec3& w);
Vec3 squareToDirection(double u, double v);

class DirectionalQuadtree {
 public:
  static constexpr double kDirectionalSplitFraction = 0.01;
  static constexpr int kMaxQuadtreeDepth = 20;
  // Records are summed as integers: value · 2^20, each record at most 2^44 units (a radiance over
  // pdf of 1.6·10⁷), so that 2^20 records of that size still fit a 64-bit sum.
  static constexpr double kFixedPointScale = double(1 << 20);
  static constexpr uint64_t kMaxRecordUnits = uint64_t(1) << 44;

  // One node whose four quadrants are leaves: the uniform density on the sphere.
  DirectionalQuadtree();

  // Training: adds `value` (≥ 0, finite) at direction w. Safe to call from many threads at once.
  void record(const Vec3& w, double value);
  // After the records: every node's quadrant sums from its children's (the records sit in leaf
  // quadrants), so that sample() and pdf() may be used.
  void finishRecords();
  // The same structure refined by this tree's energy (above), every energy zero.
  DirectionalQuadtree refined() const;

  // Sampling (after finishRecords): false when the tree holds no energy (nothing to sample).
  bool hasEnergy() const { return total() > 0; }
  Vec3 sample(Point2 u) const;
  float pdf(const Vec3& w) const;  // solid angle

  size_t nodeCount() const { return nodes_.size(); }
  size_t bytes() const { return nodes_.size() * sizeof(Node); }

 private:
  struct Node {
    uint32_t child[4] = {0, 0, 0, 0};  // 0: the quadrant is a leaf (the root is nobody's child)
    uint64_t energy[4] = {0, 0, 0, 0};
  };
  uint64_t total() const;
  void refineInto(DirectionalQuadtree& out, uint32_t outNode, int oldNode, double oldEnergy[4],
                  double treeEnergy, int depth) const;
  std::vector<Node> nodes_;  // nodes_[0] is the root; children after their parents
};

class SdTree {
 public:
  static constexpr double kSpatialSplitFactor = 12000;

  // A single spatial leaf over [lower, upper] with uniform quadtrees.
  SdTree(Vec3 lower, Vec3 upper);

  // The leaf containing p (points outside the bounds are clamped onto them).
  struct Leaf {
    DirectionalQuadtree sampling, building;
    uint64_t records = 0;  // this iteration's, added atomically
  };
  const Leaf& leafAt(const Vec3& p) const { return leaves_[leafIndex(p)]; }
  // Training: one record of the radiance arriving at p from w over the density w was sampled by.
  void record(const Vec3& p, const Vec3& w, double value);

  // After iteration `iteration` (which took 2^iteration samples per pixel): the records become
  // the sampling distribution, and the structure is refined for the next iteration (above).
  void finishIteration(int iteration);

  size_t leafCount() const { return leaves_.size(); }
  size_t bytes() const;  // the trees' memory: every node of both quadtrees of every leaf

 private:
  struct Node {
    uint32_t child[2] = {0, 0};  // 0: a leaf
    uint32_t leaf = 0;           // the leaf's index into leaves_, when a leaf
  };
  size_t leafIndex(const Vec3& p) const;
  void split(uint32_t node, uint64_t threshold);
  Vec3 lower_, extent_;
  std::vector<Node> nodes_;
  std::vector<Leaf> leaves_;
};

}  // namespace strata
