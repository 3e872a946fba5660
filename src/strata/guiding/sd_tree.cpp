#include "strata/guiding/sd_tree.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numbers>
#include <thread>
#include <utility>

namespace strata {

namespace {

constexpr double kOneBelow = 1.0 - 1.0 / (uint64_t(1) << 53);  // the largest double below 1

double clampUnit(double x) { return std::clamp(x, 0.0, kOneBelow); }

// The quadrant of the unit square that (x, y) lies in (bit 0: right half, bit 1: upper half), and
// (x, y) rescaled into that quadrant.
int quadrantOf(double& x, double& y) {
  const int q = (x >= 0.5 ? 1 : 0) + (y >= 0.5 ? 2 : 0);
  x = clampUnit(2 * x - (q & 1));
  y = clampUnit(2 * y - (q >> 1));
  return q;
}

}  // namespace

Point2 directionToSquare(const Vec3& w) {
  const double cosTheta = std::clamp(double(w.z), -1.0, 1.0);
  // atan2 in float: the double one was a twentieth of a guided render's time.
  double phi = std::atan2(w.y, w.x);
  if (phi < 0) phi += 2 * std::numbers::pi;
  return {float(clampUnit((cosTheta + 1) / 2)), float(clampUnit(phi / (2 * std::numbers::pi)))};
}

Vec3 squareToDirection(double u, double v) {
  const double cosTheta = 2 * u - 1;
  const double sinTheta = std::sqrt(std::max(0.0, 1 - cosTheta * cosTheta));
  const double phi = 2 * std::numbers::pi * v;
  return {float(sinTheta * std::cos(phi)), float(sinTheta * std::sin(phi)), float(cosTheta)};
}

DirectionalQuadtree::DirectionalQuadtree() : nodes_(1) {}

uint64_t DirectionalQuadtree::recordUnits(double value) {
  if (!(value > 0) || !std::isfinite(value)) return 0;
  return uint64_t(std::min(value * kFixedPointScale, double(kMaxRecordUnits)) + 0.5);
}

uint32_t DirectionalQuadtree::slotOf(const Vec3& w) const {
  const Point2 s = directionToSquare(w);
  double x = s.x, y = s.y;
  for (uint32_t node = 0;;) {
    const int q = quadrantOf(x, y);
    if (nodes_[node].child[q] == 0) return 4 * node + uint32_t(q);
    node = nodes_[node].child[q];
  }
}

void DirectionalQuadtree::record(const Vec3& w, double value) {
  if (const uint64_t units = recordUnits(value)) {
    const uint32_t slot = slotOf(w);
    nodes_[slot / 4].energy[slot % 4] += units;
  }
}

void DirectionalQuadtree::addEnergy(const uint64_t* slots) {
  for (size_t i = 0; i < slotCount(); ++i) nodes_[i / 4].energy[i % 4] += slots[i];
}

void DirectionalQuadtree::finishRecords() {
  // Children come after their parents, so walking backwards sums every child before its parent.
  for (size_t n = nodes_.size(); n-- > 0;)
    for (int q = 0; q < 4; ++q)
      if (const uint32_t c = nodes_[n].child[q]) {
        const uint64_t* e = nodes_[c].energy;
        nodes_[n].energy[q] = e[0] + e[1] + e[2] + e[3];
      }
  for (Node& node : nodes_) {
    const uint64_t* e = node.energy;
    const double sum = double(e[0] + e[1] + e[2] + e[3]);
    if (!(sum > 0)) {  // shares of a node that held energy before would be stale: none now
      node.leftShare = 0.5f, node.bottomShare[0] = node.bottomShare[1] = 0.5f;
      std::fill(std::begin(node.density), std::end(node.density), 0.0f);
      continue;
    }
    node.leftShare = float(double(e[0] + e[2]) / sum);
    for (int col = 0; col < 2; ++col)
      if (const uint64_t column = e[col] + e[col + 2])
        node.bottomShare[col] = float(double(e[col]) / double(column));
    for (int q = 0; q < 4; ++q) node.density[q] = float(4 * double(e[q]) / sum);
  }
}

uint64_t DirectionalQuadtree::total() const {
  const uint64_t* e = nodes_[0].energy;
  return e[0] + e[1] + e[2] + e[3];
}

// Subdivides out's node `outNode` where the old tree's energy there (oldEnergy, per quadrant; of
// old node `oldNode`, or −1 where the old tree had a leaf) exceeds the split fraction.
void DirectionalQuadtree::refineInto(DirectionalQuadtree& out, uint32_t outNode, int oldNode,
                                     double oldEnergy[4], double treeEnergy, int depth) const {
  for (int q = 0; q < 4; ++q) {
    if (depth >= kMaxQuadtreeDepth || oldEnergy[q] <= kDirectionalSplitFraction * treeEnergy)
      continue;
    const uint32_t child = uint32_t(out.nodes_.size());
    out.nodes_.emplace_back();
    out.nodes_[outNode].child[q] = child;
    const int oldChild =
        oldNode >= 0 && nodes_[oldNode].child[q] ? int(nodes_[oldNode].child[q]) : -1;
    double childEnergy[4];
    for (int c = 0; c < 4; ++c)
      childEnergy[c] = oldChild >= 0 ? double(nodes_[oldChild].energy[c]) : oldEnergy[q] / 4;
    refineInto(out, child, oldChild, childEnergy, treeEnergy, depth + 1);
  }
}

DirectionalQuadtree DirectionalQuadtree::refined() const {
  DirectionalQuadtree out;
  const double treeEnergy = double(total());
  if (!(treeEnergy > 0)) {
    // Nothing was learned: keep the structure, with the energies cleared.
    out.nodes_ = nodes_;
    for (Node& n : out.nodes_) std::fill(std::begin(n.energy), std::end(n.energy), 0);
    return out;
  }
  double rootEnergy[4];
  for (int q = 0; q < 4; ++q) rootEnergy[q] = double(nodes_[0].energy[q]);
  refineInto(out, 0, 0, rootEnergy, treeEnergy, 1);
  return out;
}

// Each level picks a column by its share of the node's energy, then a quadrant of that column by
// its share of the column's, reusing the two numbers rescaled (so the square's stratification is
// kept down to the leaf); the point is uniform inside the leaf.
Vec3 DirectionalQuadtree::sample(Point2 u) const {
  float ignored;
  return sample(u, ignored);
}

Vec3 DirectionalQuadtree::sample(Point2 u, float& pdf) const {
  double x = u.x, y = u.y, originX = 0, originY = 0, size = 1, density = 1;
  for (uint32_t node = 0;;) {
    const double pLeft = nodes_[node].leftShare;
    const int col = x < pLeft ? 0 : 1;
    x = clampUnit(col == 0 ? x / pLeft : (x - pLeft) / (1 - pLeft));
    const double pBottom = nodes_[node].bottomShare[col];
    const int row = y < pBottom ? 0 : 1;
    y = clampUnit(row == 0 ? y / pBottom : (y - pBottom) / (1 - pBottom));
    size *= 0.5;
    originX += col * size;
    originY += row * size;
    density *= nodes_[node].density[col + 2 * row];  // as pdf() multiplies, in the same order
    const uint32_t child = nodes_[node].child[col + 2 * row];
    if (child == 0) {
      pdf = float(density / (4 * std::numbers::pi));
      return squareToDirection(originX + size * x, originY + size * y);
    }
    node = child;
  }
}

// The square's density at the leaf holding w is Π 4 · e_quadrant / e_node over the levels above
// it; over the sphere that is divided by the map's Jacobian 4π.
float DirectionalQuadtree::pdf(const Vec3& w) const {
  const Point2 s = directionToSquare(w);
  double x = s.x, y = s.y, density = 1;
  for (uint32_t node = 0;;) {
    const int q = quadrantOf(x, y);
    density *= nodes_[node].density[q];  // 0 where the node holds no energy
    if (nodes_[node].child[q] == 0 || density == 0) break;
    node = nodes_[node].child[q];
  }
  return float(density / (4 * std::numbers::pi));
}

SdTree::SdTree(Vec3 lower, Vec3 upper)
    : lower_(lower), extent_(upper - lower), nodes_(kNormalClasses), leaves_(kNormalClasses) {
  // A flat scene (a plane) still needs a box with volume to normalise into.
  for (float* e : {&extent_.x, &extent_.y, &extent_.z}) *e = std::max(*e, 1e-6f);
  for (uint32_t c = 0; c < kNormalClasses; ++c) nodes_[c].leaf = c;
  layOutSums();
}

namespace {
constexpr size_t kSelectionAt = 1;  // a leaf's sums: its records, its selection statistics, …
constexpr size_t kQuadrantsAt = kSelectionAt + SelectionProbability::kSlots;  // … its quadrants
std::atomic<uint64_t> nextSumsLayout{1};  // 0 is no thread's layout
}  // namespace

void SdTree::layOutSums() {
  sumsAt_.resize(leaves_.size() + 1);
  sumsAt_[0] = 0;
  for (size_t i = 0; i < leaves_.size(); ++i)
    sumsAt_[i + 1] = sumsAt_[i] + kQuadrantsAt + leaves_[i].building.slotCount();
  sumsLayout_ = nextSumsLayout.fetch_add(1, std::memory_order_relaxed);
  threadSums_.clear();
}

uint64_t* SdTree::threadSums() {
  // A thread remembers the layout it last recorded into; a layout number is never reused, so a
  // match is this tree in this iteration. Otherwise (its first record here, or a thread that
  // records for two trees in turn) it finds or registers its sums under the lock.
  thread_local uint64_t layout = 0;
  thread_local uint64_t* sums = nullptr;
  if (layout != sumsLayout_) {
    const std::lock_guard<std::mutex> lock(*sumsMutex_);
    const std::thread::id self = std::this_thread::get_id();
    auto mine = std::find_if(threadSums_.begin(), threadSums_.end(),
                             [&](const ThreadSums& t) { return t.thread == self; });
    sums = mine != threadSums_.end()
               ? mine->sums.get()
               : threadSums_
                     .emplace_back(ThreadSums{self, std::make_unique<uint64_t[]>(sumsAt_.back())})
                     .sums.get();
    layout = sumsLayout_;
  }
  return sums;
}

void SdTree::mergeSums() {
  for (const ThreadSums& t : threadSums_)
    for (size_t i = 0; i < leaves_.size(); ++i) {
      const uint64_t* leafSums = t.sums.get() + sumsAt_[i];
      leaves_[i].records += leafSums[0];
      leaves_[i].selection.addSums(leafSums + kSelectionAt);
      leaves_[i].building.addEnergy(leafSums + kQuadrantsAt);
    }
  threadSums_.clear();
}

namespace {
// 2 · (the normal's dominant axis) + (1 if it points down that axis).
uint32_t normalClass(const Vec3& n) {
  const float ax = std::fabs(n.x), ay = std::fabs(n.y), az = std::fabs(n.z);
  const int axis = ax >= ay && ax >= az ? 0 : (ay >= az ? 1 : 2);
  return uint32_t(2 * axis + (n[axis] < 0 ? 1 : 0));
}
}  // namespace

uint32_t SdTree::leafIndex(const Vec3& p, const Vec3& n) const {
  double q[3];
  for (int a = 0; a < 3; ++a) q[a] = clampUnit((double(p[a]) - lower_[a]) / extent_[a]);
  uint32_t node = normalClass(n);
  for (int depth = 0; nodes_[node].child[0] != 0; ++depth) {
    const int axis = depth % 3;
    const int side = q[axis] >= 0.5 ? 1 : 0;
    q[axis] = clampUnit(2 * q[axis] - side);
    node = nodes_[node].child[side];
  }
  return nodes_[node].leaf;
}

void SdTree::record(const Record& r) {
  const uint32_t index = r.leaf == kUnknownLeaf ? leafIndex(r.p, r.n) : r.leaf;
  const Leaf& leaf = leaves_[index];
  uint64_t* sums = threadSums() + sumsAt_[index];
  sums[0] += 1;
  if (const uint64_t units = DirectionalQuadtree::recordUnits(r.radiance / r.pdf))
    sums[kQuadrantsAt + leaf.building.slotOf(r.w)] += units;
  if (leaf.recordScale > 0 && leaf.sampling.hasEnergy())
    SelectionProbability::addRecord(sums + kSelectionAt, r.vertexClass, r.bsdfCosine * r.radiance,
                                    r.pdfOwn, r.pdfGuide >= 0 ? r.pdfGuide : leaf.sampling.pdf(r.w),
                                    r.pdf, leaf.recordScale);
}

// A leaf with more records than the threshold becomes two, each with a copy of its quadtrees and
// half its records (the paper's assumption that they spread evenly), split again if still above.
void SdTree::split(uint32_t node, uint64_t threshold) {
  const uint32_t leaf = nodes_[node].leaf;
  if (leaves_[leaf].records <= threshold) return;
  leaves_[leaf].records /= 2;
  const uint32_t second = uint32_t(leaves_.size());
  Leaf copy = leaves_[leaf];
  leaves_.push_back(std::move(copy));
  const uint32_t a = uint32_t(nodes_.size());
  nodes_.resize(nodes_.size() + 2);
  nodes_[a].leaf = leaf;
  nodes_[a + 1].leaf = second;
  nodes_[node].child[0] = a;
  nodes_[node].child[1] = a + 1;
  split(a, threshold);
  split(a + 1, threshold);
}

void SdTree::finishIteration(int iteration) {
  mergeSums();
  for (Leaf& leaf : leaves_) {
    leaf.building.finishRecords();
    leaf.selection.learn();
    leaf.recordScale = leaf.records > 0 ? leaf.building.energy() / double(leaf.records) : 0;
    leaf.sampling = leaf.building;
    leaf.building = leaf.sampling.refined();
  }
  const auto threshold = uint64_t(kSpatialSplitFactor * std::sqrt(std::ldexp(1.0, iteration)));
  // Only the nodes that are leaves now (split appends its new nodes after these).
  const size_t nodes = nodes_.size();
  for (uint32_t n = 0; n < nodes; ++n)
    if (nodes_[n].child[0] == 0) split(n, threshold);
  for (Leaf& leaf : leaves_) leaf.records = 0;
  layOutSums();
}

SdTree::SelectionShares SdTree::selectionShares() const {
  SelectionShares shares{};
  for (int k = 0; k < SelectionProbability::kClasses; ++k) {
    double total = 0;
    for (const Leaf& leaf : leaves_) {
      const auto& candidates = SelectionProbability::kCandidates;
      const size_t c =
          size_t(std::find(candidates.begin(), candidates.end(), leaf.selection.alpha(k)) -
                 candidates.begin());
      shares[k][c] += double(leaf.selection.learnedFrom(k));
      total += double(leaf.selection.learnedFrom(k));
    }
    if (total > 0)
      for (double& s : shares[k]) s /= total;
  }
  return shares;
}

size_t SdTree::bytes() const {
  size_t total = nodes_.size() * sizeof(Node) + leaves_.size() * sizeof(Leaf);
  for (const Leaf& leaf : leaves_) total += leaf.sampling.bytes() + leaf.building.bytes();
  return total;
}

}  // namespace strata
