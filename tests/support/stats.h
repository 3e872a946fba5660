// Statistics for tests that must be able to fail: critical values derived from a stated false
// alarm rate α (Šidák-corrected when one test is many comparisons), never hand-tuned constants.
#pragma once

#include "strata/lab/statistics.h"

namespace strata::test {

// Φ⁻¹, Šidák's per-comparison α and the z threshold: the library's (lab/statistics.h), which
// `strata verify` uses too.
using strata::normalQuantile;
using strata::sidakAlpha;
using strata::zThreshold;

// Regularised upper incomplete gamma Q(a, x): the χ² survival function is Q(dof/2, χ²/2).
double gammaQ(double a, double x);

}  // namespace strata::test
