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
// iteration k (2^k samples per pixel), halving along x, y, z in turn. Each leaf also learns the
// selection probability its mixture will use (guiding/selection_probability.h).
//
// The spatial key includes the surface's orientation: six spatial trees, one per dominant axis
// and sign of the normal on the side the path arrives from (kNormalClasses). Surfaces facing
// apart — a floor and the ceiling above it, both in one leaf of a coarse tree — see their light
// from opposite hemispheres; in one quadtree the ceiling's bright incident light (from a lamp
// below it) would draw the floor's guided directions into the floor. (Müller 2017's tree is
// spatial only; its films of a million pixels split space finely enough that few leaves hold
// both. At 128² a leaf spans floor to ceiling.)
//
// Determinism: a record's value is added as a fixed-point integer (kFixedPointScale), and record
// counts likewise, so the trees after an iteration are the same whatever the order in which
// threads (or a resumed render's replay) deliver the records: integer sums commute exactly.
// Each thread adds into its own copy of the iteration's sums (every leaf's record count, selection
// statistics and building-quadtree quadrants, one flat array), merged into the tree when the
// iteration ends: shared sums with atomic adds made two threads fight over the few leaves' cache
// lines, and a training sample cost 1.7× an unguided one on two threads against 1.3× on one.
//
// Parameters (the paper's values): kDirectionalSplitFraction ρ = 0.01, kMaxQuadtreeDepth 20,
// kSpatialSplitFactor c = 12000.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "strata/core/vec.h"
#include "strata/guiding/selection_probability.h"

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

  // Training from one thread: adds `value` (≥ 0, finite) at direction w.
  void record(const Vec3& w, double value);
  // The same in parts, as the SD-tree's training adds from many threads (each into its own sums,
  // below): the record's integer units (0: nothing to add), the slot (4 · node + quadrant) of the
  // leaf quadrant holding w, and a copy of the slots' sums added in.
  static uint64_t recordUnits(double value);
  uint32_t slotOf(const Vec3& w) const;
  size_t slotCount() const { return 4 * nodes_.size(); }
  void addEnergy(const uint64_t* slots);
  // After the records: every node's quadrant sums from its children's (the records sit in leaf
  // quadrants), so that sample() and pdf() may be used.
  void finishRecords();
  // The same structure refined by this tree's energy (above), every energy zero.
  DirectionalQuadtree refined() const;

  // Sampling (after finishRecords): false when the tree holds no energy (nothing to sample).
  bool hasEnergy() const { return total() > 0; }
  double energy() const { return double(total()) / kFixedPointScale; }  // the records' sum
  Vec3 sample(Point2 u) const;
  // The same, and the density of the leaf it drew from: pdf(w), without a second walk down the
  // tree (they differ only where float rounding carries w across a leaf's edge).
  Vec3 sample(Point2 u, float& pdf) const;
  float pdf(const Vec3& w) const;  // solid angle

  size_t nodeCount() const { return nodes_.size(); }
  size_t bytes() const { return nodes_.size() * sizeof(Node); }

 private:
  struct Node {
    uint32_t child[4] = {0, 0, 0, 0};  // 0: the quadrant is a leaf (the root is nobody's child)
    uint64_t energy[4] = {0, 0, 0, 0};
    // From the energies by finishRecords, so that sampling and pdf lookups divide nothing: the
    // left column's share, each column's bottom quadrant's share of it, and each quadrant's
    // density relative to the node's (4 e_q / Σ e).
    float leftShare = 0.5f, bottomShare[2] = {0.5f, 0.5f}, density[4] = {0, 0, 0, 0};
  };
  uint64_t total() const;
  void refineInto(DirectionalQuadtree& out, uint32_t outNode, int oldNode, double oldEnergy[4],
                  double treeEnergy, int depth) const;
  std::vector<Node> nodes_;  // nodes_[0] is the root; children after their parents
};

class SdTree {
 public:
  static constexpr double kSpatialSplitFactor = 12000;
  static constexpr int kNormalClasses = 6;

  // One spatial leaf over [lower, upper] per normal class, with uniform quadtrees.
  SdTree(Vec3 lower, Vec3 upper);

  struct Leaf {
    DirectionalQuadtree sampling, building;
    SelectionProbability selection;
    uint64_t records = 0;    // this iteration's (merged from the threads' sums at its end)
    double recordScale = 0;  // the mean record value of the iteration before (selection's scale)
  };
  // The leaf containing p for a surface of normal n (points outside the bounds are clamped onto
  // them).
  uint32_t leafIndexAt(const Vec3& p, const Vec3& n) const { return leafIndex(p, n); }
  const Leaf& leaf(uint32_t index) const { return leaves_[index]; }
  const Leaf& leafAt(const Vec3& p, const Vec3& n) const { return leaves_[leafIndex(p, n)]; }

  // What a path vertex tells the training: the radiance arriving at p along w, and how w was
  // sampled there.
  struct Record {
    Vec3 p, n, w;       // where, the normal on the arriving side, towards the light
    double radiance;    // the estimate of L_i(p, w) (luminance)
    double pdf;         // the density w was drawn with
    double pdfOwn;      // the path's own strategy's density at w
    double bsdfCosine;  // f(wo, w) |cos θ| (luminance)
    int vertexClass;    // SelectionProbability's class of the vertex
    // What the vertex's sampling already looked up, so that recording need not again: the leaf
    // (leafIndexAt(p, n); kUnknownLeaf: record() finds it) and its sampling quadtree's pdf at w
    // (negative: record() evaluates it where the selection statistics need it).
    uint32_t leaf = kUnknownLeaf;
    double pdfGuide = -1;
  };
  static constexpr uint32_t kUnknownLeaf = ~uint32_t(0);
  // Training: radiance / pdf into the leaf's building quadtree, and the selection statistics.
  // Safe from many threads at once (each adds to its own sums).
  void record(const Record& r);

  // After iteration `iteration` (which took 2^iteration samples per pixel): the records become
  // the sampling distribution, and the structure is refined for the next iteration (above).
  void finishIteration(int iteration);

  size_t leafCount() const { return leaves_.size(); }
  // What the selection probabilities learned: for each vertex class and candidate α, the share of
  // the records (of the iteration they were learned from) in leaves that chose it.
  using SelectionShares = std::array<std::array<double, SelectionProbability::kCandidates.size()>,
                                     SelectionProbability::kClasses>;
  SelectionShares selectionShares() const;
  size_t bytes() const;  // the trees' memory: every node of both quadtrees of every leaf

 private:
  struct Node {
    uint32_t child[2] = {0, 0};  // 0: a leaf
    uint32_t leaf = 0;           // the leaf's index into leaves_, when a leaf
  };
  uint32_t leafIndex(const Vec3& p, const Vec3& n) const;
  void split(uint32_t node, uint64_t threshold);
  // The calling thread's sums of this iteration (registered on its first record), laid out as
  // sumsAt_: per leaf its record count, its SelectionProbability::kSlots, its building quadtree's
  // slots. A new layout (a new, process-wide unique sumsLayout_) after every iteration.
  uint64_t* threadSums();
  void layOutSums();
  void mergeSums();
  Vec3 lower_, extent_;
  std::vector<Node> nodes_;  // nodes_[c] is normal class c's root
  std::vector<Leaf> leaves_;
  std::vector<size_t> sumsAt_;  // per leaf, and the total at the end
  uint64_t sumsLayout_ = 0;
  std::unique_ptr<std::mutex> sumsMutex_ = std::make_unique<std::mutex>();
  struct ThreadSums {
    std::thread::id thread;
    std::unique_ptr<uint64_t[]> sums;  // zeroed when made
  };
  std::vector<ThreadSums> threadSums_;
};

}  // namespace strata
