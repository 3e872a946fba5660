// Statistics for tests that must be able to fail: critical values derived from a stated false
// alarm rate α (Šidák-corrected when one test is many comparisons), never hand-tuned constants.
#pragma once

namespace strata::test {

// Φ⁻¹(p): the standard normal quantile.
double normalQuantile(double p);

// Per-comparison α so that m independent comparisons together raise a false alarm with
// probability α (Šidák): 1 − (1 − α)^(1/m).
double sidakAlpha(double alpha, int comparisons);

// The two-sided z threshold for false-alarm rate α over m comparisons.
double zThreshold(double alpha, int comparisons = 1);

// Regularised upper incomplete gamma Q(a, x): the χ² survival function is Q(dof/2, χ²/2).
double gammaQ(double a, double x);

}  // namespace strata::test
