// Piecewise-constant distributions on [0, 1] and [0, 1]², sampled by inverting their CDFs (PBR
// 4th ed., §A.5 "Sampling 1D and 2D functions"; pbrt-v4's PiecewiseConstant1D/2D).
//
// Distribution1D: n cells of width 1/n with weights w_i ≥ 0. Density p(x) = w_i / I in cell i,
// I = Σ w_i / n (the function's integral over [0, 1]). sample(u) finds the cell whose CDF interval
// holds u and places x linearly inside it, so x has exactly that density.
// Distribution2D: width × height cells, row y covering v ∈ [y/h, (y+1)/h). The marginal
// distribution over rows (weights: each row's integral) picks v, the chosen row's conditional
// distribution picks u; p(u, v) = p(v) · p(u | v) = w_xy / I, I the mean of all weights.
//
// The CDFs are in double: a dim cell beside a bright one (a texel beside the sun of an environment
// map) can have a CDF step far below float resolution near 1, and its sampled frequency must match
// the density pdf() reports. A function that is zero everywhere has density 0 everywhere (sample()
// then reports pdf 0); a zero cell is never sampled. Each pair is χ²-tested in
// distribution2d_test.cpp.
#pragma once

#include <algorithm>
#include <span>
#include <vector>

#include "strata/core/vec.h"

namespace strata {

// The cell of x ∈ [0, 1] among n equal cells: ⌊x · n⌋, with x = 1 in the last cell. Exact (x · n
// in double), so every user of a distribution agrees with it on which cell a point lies in.
inline int cellIndex(float x, int n) { return std::clamp(int(double(x) * n), 0, n - 1); }

class Distribution1D {
 public:
  // Weights must be finite and ≥ 0.
  explicit Distribution1D(std::span<const float> weights);

  struct Sample {
    float x;    // in [0, 1), inside cell `index`
    float pdf;  // density of x on [0, 1]
    int index;
  };
  Sample sample(float u) const;  // u ∈ [0, 1)
  float pdf(float x) const;      // 0 outside [0, 1]

  int size() const { return int(weights_.size()); }
  double integral() const { return integral_; }

 private:
  float cellPdf(int i) const { return integral_ > 0 ? float(weights_[i] / integral_) : 0.0f; }

  std::vector<float> weights_;
  std::vector<double> cdf_;  // size + 1 entries, from 0 to 1
  double integral_ = 0;
};

class Distribution2D {
 public:
  // Row-major weights, width × height of them, each finite and ≥ 0.
  Distribution2D(std::span<const float> weights, int width, int height);

  struct Sample {
    Point2 uv;
    float pdf;  // density of uv on [0, 1]²
  };
  Sample sample(Point2 u) const;  // u.y picks the row, u.x the column within it
  float pdf(Point2 uv) const;     // 0 outside [0, 1]²

  int width() const { return width_; }
  int height() const { return height_; }
  double integral() const { return marginal_.integral(); }

 private:
  int width_, height_;
  std::vector<Distribution1D> conditionals_;  // one per row
  Distribution1D marginal_;
};

}  // namespace strata
