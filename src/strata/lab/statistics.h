// The statistics of strata's unbiasedness checks (the test suite's and `strata verify`'s): critical
// values from a stated false-alarm rate α, Šidák-corrected when one check is many comparisons, and
// the block z-test of an image against a reference — never a hand-tuned constant.
#pragma once

#include <string>

#include "strata/image/film.h"

namespace strata {

// Φ⁻¹(p): the standard normal quantile.
double normalQuantile(double p);

// Per-comparison α so that m independent comparisons together raise a false alarm with
// probability α (Šidák): 1 − (1 − α)^(1/m).
double sidakAlpha(double alpha, int comparisons);

// The two-sided z threshold for false-alarm rate α over m comparisons.
double zThreshold(double alpha, int comparisons = 1);

// The Student t distribution with ν degrees of freedom (ν may be fractional, as Welch–
// Satterthwaite gives; ν = ∞ is the normal): its upper tail P(T > t), and, signed like t,
// the z of the same upper tail: a t statistic judged at the threshold of zThreshold.
double studentUpperTail(double t, double dof);
double equivalentZ(double t, double dof);

// Welch–Satterthwaite: the degrees of freedom of a difference of two independent means with
// variance estimates v1, v2 of ν1, ν2 degrees of freedom (∞ for one known to double precision).
double welchDegreesOfFreedom(double v1, double dof1, double v2, double dof2);

// The film tiled by blocks of side `block` (smaller at the right and bottom edges), each
// channel's block mean compared with the reference's: z = Δ / √(σ²_test + σ²_ref), both from the
// films' varianceOfMean (s²/n for independent samples, s²_K/K over replicates). A block where
// both variances are 0 must agree exactly (|z| = ∞ otherwise). Also the same over the whole
// image, per channel.
struct BlockZTest {
  double worstZ = 0;                        // signed, the largest |z| over blocks and channels
  int blockX = 0, blockY = 0, channel = 0;  // where (pixel of the block's corner)
  double testMean = 0, referenceMean = 0;   // of that block and channel
  int comparisons = 0;                      // blocks × 3
  double imageZ[3] = {0, 0, 0};             // whole-image mean, per channel
};
BlockZTest blockZTest(const Film& test, const Film& reference, int block);

}  // namespace strata
