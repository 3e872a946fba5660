#include "strata/guiding/selection_probability.h"

#include <algorithm>
#include <cmath>

namespace strata {

namespace {
constexpr size_t kPerClass = 1 + SelectionProbability::kCandidates.size();

// A candidate's sum saturates instead of wrapping: min(2^64 − 1, Σ) of non-negative terms is the
// same in any order, so the learned α stays independent of the order of the records.
void addSaturating(uint64_t& sum, uint64_t term) {
  if (__builtin_add_overflow(sum, term, &sum)) sum = UINT64_MAX;
}
}  // namespace

void SelectionProbability::addRecord(uint64_t* slots, int vertexClass, double g, double pdfOwn,
                                     double pdfGuide, double q, double scale) {
  if (!(q > 0) || !std::isfinite(g)) return;
  uint64_t* own = slots + size_t(vertexClass) * kPerClass;
  own[0] += 1;
  const double moment = g * g / (q * scale * scale);
  for (size_t c = 0; c < kCandidates.size(); ++c) {
    const double p = kCandidates[c] * pdfGuide + (1 - kCandidates[c]) * pdfOwn;
    // g > 0 where p_own = 0 is a direction the candidate cannot sample: it can never win.
    const double term = moment > 0 ? (p > 0 ? moment / p : HUGE_VAL) : 0.0;
    addSaturating(own[1 + c],
                  uint64_t(std::min(term * kFixedPointScale, double(kMaxTermUnits)) + 0.5));
  }
}

void SelectionProbability::record(int vertexClass, double g, double pdfOwn, double pdfGuide,
                                  double q, double scale) {
  addRecord(slots_, vertexClass, g, pdfOwn, pdfGuide, q, scale);
}

void SelectionProbability::addSums(const uint64_t* slots) {
  for (size_t i = 0; i < kSlots; ++i) addSaturating(slots_[i], slots[i]);
}

double SelectionProbability::secondMoment(int vertexClass, size_t candidate) const {
  const uint64_t* own = slots_ + size_t(vertexClass) * kPerClass;
  if (own[0] == 0) return 0;
  return double(own[1 + candidate]) / kFixedPointScale / double(own[0]);
}

void SelectionProbability::learn() {
  for (int k = 0; k < kClasses; ++k) {
    uint64_t* own = slots_ + size_t(k) * kPerClass;
    if (own[0] > 0) {
      size_t best = 0;
      double bestCost = double(own[1]);
      for (size_t c = 1; c < kCandidates.size(); ++c)
        if (const double cost = double(own[1 + c]) * kGuidedVertexCost; cost < bestCost)
          best = c, bestCost = cost;
      alpha_[k] = kCandidates[best];
      learnedFrom_[k] = own[0];
    }
    std::fill(own, own + kPerClass, 0);
  }
}

}  // namespace strata
