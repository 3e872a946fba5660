#include "strata/sampling/distribution2d.h"

#include <cmath>
#include <stdexcept>

namespace strata {

namespace {

std::vector<Distribution1D> makeRows(std::span<const float> weights, int width, int height) {
  if (width < 1 || height < 1 || weights.size() != size_t(width) * size_t(height))
    throw std::invalid_argument("Distribution2D: weights do not match width × height");
  std::vector<Distribution1D> rows;
  rows.reserve(size_t(height));
  for (int y = 0; y < height; ++y) rows.emplace_back(weights.subspan(size_t(y) * width, width));
  return rows;
}

std::vector<float> rowIntegrals(const std::vector<Distribution1D>& rows) {
  std::vector<float> integrals;
  integrals.reserve(rows.size());
  for (const Distribution1D& row : rows) integrals.push_back(float(row.integral()));
  return integrals;
}

}  // namespace

Distribution1D::Distribution1D(std::span<const float> weights)
    : weights_(weights.begin(), weights.end()), cdf_(weights.size() + 1, 0.0) {
  if (weights_.empty()) throw std::invalid_argument("Distribution1D: no weights");
  const int n = size();
  for (int i = 0; i < n; ++i) {
    if (!(std::isfinite(weights_[i]) && weights_[i] >= 0))
      throw std::invalid_argument("Distribution1D: weights must be finite and >= 0");
    cdf_[i + 1] = cdf_[i] + double(weights_[i]) / n;
  }
  integral_ = cdf_[n];
  for (int i = 1; i <= n; ++i) cdf_[i] = integral_ > 0 ? cdf_[i] / integral_ : double(i) / n;
  // Exactly 1 from the last positive weight on, so that every u < 1 falls in a cell of positive
  // weight (rounding could otherwise leave a sliver below 1 to a trailing zero cell).
  int last = n;
  while (integral_ > 0 && weights_[last - 1] == 0) --last;
  std::fill(cdf_.begin() + last, cdf_.end(), 1.0);
}

Distribution1D::Sample Distribution1D::sample(float u) const {
  const int n = size();
  const double uu = std::clamp(double(u), 0.0, std::nextafter(1.0, 0.0));
  // The cell i with cdf[i] ≤ u < cdf[i+1]: never a zero-width (zero-weight) one.
  const int i = int(std::upper_bound(cdf_.begin(), cdf_.end(), uu) - cdf_.begin()) - 1;
  const double t = (uu - cdf_[i]) / (cdf_[i + 1] - cdf_[i]);
  float x = float((i + t) / n);
  // Rounding to float may carry x across a cell edge: keep it in the cell it was sampled in.
  while (cellIndex(x, n) > i) x = std::nextafter(x, 0.0f);
  while (cellIndex(x, n) < i) x = std::nextafter(x, 1.0f);
  return {x, cellPdf(i), i};
}

float Distribution1D::pdf(float x) const {
  if (!(x >= 0 && x <= 1)) return 0;
  return cellPdf(cellIndex(x, size()));
}

Distribution2D::Distribution2D(std::span<const float> weights, int width, int height)
    : width_(width),
      height_(height),
      conditionals_(makeRows(weights, width, height)),
      marginal_(rowIntegrals(conditionals_)) {}

Distribution2D::Sample Distribution2D::sample(Point2 u) const {
  const Distribution1D::Sample row = marginal_.sample(u.y);
  const Distribution1D::Sample column = conditionals_[row.index].sample(u.x);
  return {{column.x, row.x}, row.pdf * column.pdf};
}

float Distribution2D::pdf(Point2 uv) const {
  if (!(uv.x >= 0 && uv.x <= 1 && uv.y >= 0 && uv.y <= 1)) return 0;
  return marginal_.pdf(uv.y) * conditionals_[cellIndex(uv.y, height_)].pdf(uv.x);
}

}  // namespace strata
