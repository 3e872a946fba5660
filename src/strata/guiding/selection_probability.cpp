#include "strata/guiding/selection_probability.h"

#include <algorithm>
#include <atomic>
#include <cmath>

namespace strata {

void SelectionProbability::record(int vertexClass, double g, double pdfOwn, double pdfGuide,
                                  double q, double scale) {
  if (!(q > 0) || !std::isfinite(g)) return;
  std::atomic_ref<uint64_t>(records_[vertexClass]).fetch_add(1, std::memory_order_relaxed);
  const double moment = g * g / (q * scale * scale);
  for (size_t c = 0; c < kCandidates.size(); ++c) {
    const double p = kCandidates[c] * pdfGuide + (1 - kCandidates[c]) * pdfOwn;
    // g > 0 where p_own = 0 is a direction the candidate cannot sample: it can never win.
    const double term = moment > 0 ? (p > 0 ? moment / p : HUGE_VAL) : 0.0;
    const auto units = uint64_t(std::min(term * kFixedPointScale, double(kMaxTermUnits)) + 0.5);
    std::atomic_ref<uint64_t>(sums_[vertexClass][c]).fetch_add(units, std::memory_order_relaxed);
  }
}

double SelectionProbability::secondMoment(int vertexClass, size_t candidate) const {
  if (records_[vertexClass] == 0) return 0;
  return double(sums_[vertexClass][candidate]) / kFixedPointScale / double(records_[vertexClass]);
}

void SelectionProbability::learn() {
  for (int k = 0; k < kClasses; ++k) {
    if (records_[k] > 0) {
      const uint64_t* s = sums_[k];
      alpha_[k] = kCandidates[size_t(std::min_element(s, s + kCandidates.size()) - s)];
      learnedFrom_[k] = records_[k];
    }
    records_[k] = 0;
    std::fill(std::begin(sums_[k]), std::end(sums_[k]), 0);
  }
}

}  // namespace strata
