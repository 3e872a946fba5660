// The judgement of `strata verify`: films in, verdicts out (docs/techniques.md, "Verification").
// Each technique is compared block by block and channel by channel with the ground truth (the
// reference technique's render) and the other strategy's estimates, and the verdict never blames
// a technique for what they cannot resolve:
//   - every side of a comparison is an honest estimate: K ≥ 2 independent replicates give the
//     block mean's variance as their spread s²_K/K with K − 1 degrees of freedom (Student t);
//     K = 1 (independent samples only) the film's s²/n. The difference is Welch's t, with
//     Welch–Satterthwaite degrees of freedom, judged at the Šidák threshold of the whole run;
//   - a block is conclusive only where both sides resolve it: the effective sample size of each
//     replicate's contributions, ESS/K with ESS = (Σx)²/Σx² over the block's samples, is at least
//     z*² (z* the run's threshold). The t test takes each of the K replicate means for normal; a
//     mean carried by E effective samples behaves like a count of E rare events, of relative
//     error 1/√E, which cannot fall z* standard errors below its mean unless E ≥ z*². Under that,
//     the normal model, and the variance that comes from those few samples, mean nothing — and
//     the events rarer still, which the side never saw, are what it misses (veach-mis: the
//     brute-force reference sees Veach's small lights through the glossy plates a few times per
//     replicate, ESS/K ≈ 3.5, and its block mean is 0.40 where bsdf and nee agree on 0.59);
//   - a technique is compared, block by block, with the inverse-variance combination of every
//     independent estimate that resolves the block: the ground truth and the run's techniques
//     of the other strategy (one that samples lights, NEE, against one that does not), among them
//     verify's own partner renders. Independent estimators of the same integral, whose failure
//     modes differ: their agreement is evidence where the ground truth has none, and together
//     their noise is far below the ground truth's alone (brute force, on small lights);
//   - a bias adds up over blocks where a per-block maximum does not: per technique and channel,
//     the z of every judged block (against its combination) is pooled
//     by Stouffer's weighted sum into the inverse-variance-weighted mean relative difference in
//     units of its standard error (the most powerful linear test of a bias that scales the
//     image); these few pooled tests get half of α, the many block tests the other half.
// A technique FAILs when a comparison (a block or a pool) disagrees; it PASSes when every block
// was conclusive (the ground truth among its combination) or cross-checked, and agreed; otherwise
// it is INCONCLUSIVE, with the spp the ground truth (or the technique) would need to resolve what
// was not.
#pragma once

#include <string>
#include <vector>

#include "strata/image/film.h"

namespace strata {

// A technique's renders: K ≥ 1 films of the same settings with independent random numbers.
// K = 1 is honest only for independent samples of a light tail (its variance is the film's s²/n);
// verify renders K ≥ 2 for every technique.
struct Renders {
  std::vector<Film> replicates;
  int spp = 0;  // samples per pixel, over all replicates
};

struct VerifyCandidate {
  std::string label;
  const Renders* renders;
  const Renders* reference;  // the ground truth it is compared with (one per max depth)
  bool samplesLights;        // NEE: the cross-check pairs it with techniques that do not
  double scale = 1;          // every sample × scale: a known bias, for tests of the verifier
  bool verified = true;      // false: a cross-check partner only (verify's own), not judged
};

struct VerifyOptions {
  int block = 16;
  double alpha = 0.01;  // false-alarm rate of the whole run
};

// One comparison of a block (or of the image, blockX = blockY = −1) and channel.
struct BlockComparison {
  double z = 0;  // Welch's t as the normal z of the same tail (equivalentZ), signed
  int blockX = -1, blockY = -1, channel = 0;
  double mean = 0, otherMean = 0;
  double ess = 0, otherEss = 0;  // effective sample sizes of the two sides
  std::string other;  // what it was compared with: "the ground truth + LABEL + …", the members
                      // of the combination
};

enum class Verdict { Pass, Fail, Inconclusive };
const char* verdictName(Verdict v);  // PASS, FAIL, INCONCLUSIVE

struct TechniqueVerdict {
  std::string label;
  Verdict verdict = Verdict::Pass;
  int conclusiveBlocks = 0;      // every channel resolved by it and by the ground truth
  int crossCheckedBlocks = 0;    // the rest, every channel resolved by a cross-check
  int inconclusiveBlocks = 0;    // the rest
  BlockComparison worst;         // the largest |z| of its conclusive comparisons (FAIL: the first)
  double imageZ[3] = {0, 0, 0};  // the pooled z per channel (0 where nothing was judged)
  int pooledBlocks = 0;          // blocks in the pool of channel R
  // Where blocks stayed inconclusive: the spp that would give the least resolved of them ESS/K =
  // z*² (ESS grows in proportion to spp), 0 when the side saw no energy there at all (unknown).
  double referenceSppNeeded = 0, sppNeeded = 0;
  bool referenceSawNothing = false;  // an inconclusive block where the ground truth saw zero
};

struct VerifyResult {
  double threshold = 0;        // z*: every conclusive block's |z| must stay below it
  double pooledThreshold = 0;  // the same for the pooled comparisons
  double minEss = 0;           // z*²
  int comparisons = 0;         // block comparisons of the run (3 per verified technique and
                               // block), for Šidák (α/2)
  int pooledComparisons = 0;  // pooled comparisons of the run (3 per technique), for Šidák (α/2)
  int blocks = 0;             // per technique
  std::vector<TechniqueVerdict> techniques;  // the verified candidates', in their order
};

VerifyResult judgeVerification(const std::vector<VerifyCandidate>& candidates,
                               const VerifyOptions& options);

}  // namespace strata
