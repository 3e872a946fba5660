#include "strata/lab/verification.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "strata/lab/statistics.h"

namespace strata {

const char* verdictName(Verdict v) {
  return v == Verdict::Pass ? "PASS" : v == Verdict::Fail ? "FAIL" : "INCONCLUSIVE";
}

namespace {

// What one block and channel of a Renders adds up to; sums, so that blocks join into the image.
struct Sums {
  double pixels = 0;
  std::vector<double> replicateSums;  // per replicate: Σ over pixels of the pixel means
  double variance = 0, dof = 0;       // K = 1: Σ pixels' s²/n, and Σ (n − 1)
  double x1 = 0, x2 = 0;              // Σx and Σx² over every sample: the ESS

  void add(const Sums& o) {
    pixels += o.pixels;
    replicateSums.resize(o.replicateSums.size());
    for (size_t k = 0; k < o.replicateSums.size(); ++k) replicateSums[k] += o.replicateSums[k];
    variance += o.variance, dof += o.dof, x1 += o.x1, x2 += o.x2;
  }
};

struct Estimate {
  double mean, variance, dof, ess;
  double essPerReplicate;  // what each of the K means the variance comes from rests on
  bool sawNothing;         // no sample carried energy
};

Estimate estimate(const Sums& s, double scale) {
  const size_t k = s.replicateSums.size();
  double mean = 0;
  for (double r : s.replicateSums) mean += r / s.pixels;
  mean /= double(k);
  double variance = 0, dof = INFINITY;
  if (k == 1) {
    variance = s.variance / (s.pixels * s.pixels);
    if (s.dof > 0) dof = s.dof;
  } else {
    for (double r : s.replicateSums) variance += (r / s.pixels - mean) * (r / s.pixels - mean);
    variance /= double(k - 1) * double(k);  // s²_K / K
    dof = double(k - 1);
  }
  const double ess = s.x2 > 0 ? s.x1 * s.x1 / s.x2 : 0;
  return {mean * scale, variance * scale * scale, dof, ess, ess / double(k), s.x2 <= 0};
}

// Per block (row-major) and channel, the Sums of every replicate film.
std::vector<Sums> blockSums(const Renders& r, int block, int blocksX, int blocksY) {
  std::vector<Sums> cells(size_t(blocksX) * blocksY * 3);
  for (Sums& s : cells) s.replicateSums.assign(r.replicates.size(), 0.0);
  for (size_t k = 0; k < r.replicates.size(); ++k) {
    const Film& film = r.replicates[k];
    for (int y = 0; y < film.height(); ++y)
      for (int x = 0; x < film.width(); ++x) {
        const PixelStats& p = film.at(x, y);
        const double n = double(p.count);
        for (int c = 0; c < 3; ++c) {
          Sums& s = cells[(size_t(y / block) * blocksX + x / block) * 3 + c];
          if (k == 0) s.pixels += 1;
          s.replicateSums[k] += p.mean[c];
          s.variance += p.varianceOfMean(c);
          s.dof += n > 1 ? n - 1 : 0;
          s.x1 += n * p.mean[c];
          s.x2 += p.m2[c] + n * p.mean[c] * p.mean[c];
        }
      }
  }
  return cells;
}

// z of a difference of two estimates; two exact (zero-variance) means must agree.
double zOf(const Estimate& a, const Estimate& b) {
  const double diff = a.mean - b.mean, variance = a.variance + b.variance;
  if (variance > 0)
    return equivalentZ(diff / std::sqrt(variance),
                       welchDegreesOfFreedom(a.variance, a.dof, b.variance, b.dof));
  return std::fabs(diff) > 1e-9 ? std::copysign(INFINITY, diff) : 0.0;
}

// The image z, a technique's blocks pooled (docs/techniques.md, "Verification"): a
// bias that scales the image by 1 + β moves block b's z (Welch's t as a z, equivalentZ) by
// β·μ_b/σ_b, so Stouffer's Z = Σ u_b·z_b / √(Σ u²_b) with u_b = μ_b/σ_b has the largest mean,
// β·√(Σ μ²_b/σ²_b) (Cauchy–Schwarz): it is the inverse-variance-weighted mean relative difference
// (δ_b = Δ_b/μ_b, of variance σ²_b/μ²_b) in units of its standard error. Under no bias the z_b of
// distinct blocks are independent N(0, 1) (each pixel's random numbers are its own; zsobol's
// neighbouring blocks are negatively correlated, which only makes Z's variance smaller), so Z is
// N(0, 1) — each block's few degrees of freedom were spent in its own equivalentZ — provided the
// weights do not depend on the z_b: weights from each block's replicate spread favour the blocks
// whose spread, the z's denominator, came out small (false alarms at 12 % for a nominal 5 %,
// verification_test.cpp). So σ_b in u_b is the films' √(s²/n), from every sample (its scale is
// wrong for correlated samplers: that only moves the weights off the optimum), and μ_b the two
// sides' average.
double filmVariance(const Sums& s, double scale) {
  const double k = double(s.replicateSums.size());
  return scale * scale * s.variance / (k * k * s.pixels * s.pixels);
}

struct Pool {
  double weightedZ = 0, weights2 = 0;
  int blocks = 0;
  void add(double z, double meanA, double filmVarianceA, double meanB, double filmVarianceB) {
    const double variance = filmVarianceA + filmVarianceB;
    if (!(variance > 0)) return;  // two exact means: the block test has judged them
    const double u = 0.5 * (meanA + meanB) / std::sqrt(variance);
    weightedZ += u * z, weights2 += u * u;
    ++blocks;
  }
  double z() const { return weights2 > 0 ? weightedZ / std::sqrt(weights2) : 0.0; }
};

// The estimate a technique is compared with in one block and channel: the inverse-variance
// combination of every independent estimate that resolves it — the ground truth and the
// techniques of the other strategy — weighted by the films' s²/n (blind to the replicate
// spread, as the pool's weights are: weights from the spread favour the members whose spread,
// and so mostly whose mean, came out small), with the spread's variance Σ w²·v_j and its
// Welch–Satterthwaite degrees of freedom. Members that saw no energy are exact: they decide alone.
struct Combination {
  Estimate estimate{0, 0, INFINITY, 0, 0, true};
  double filmVariance = 0;
  std::vector<size_t> members;  // indices into the member list of the block
};

struct Member {
  Estimate estimate;
  double filmVariance;
};

Combination combine(const std::vector<Member>& members) {
  Combination out;
  bool exact = false;
  for (const Member& m : members) exact = exact || !(m.filmVariance > 0);
  double weights = 0;
  for (size_t j = 0; j < members.size(); ++j)
    if (exact ? !(members[j].filmVariance > 0) : true) {
      out.members.push_back(j);
      if (!exact) weights += 1 / members[j].filmVariance;
    }
  if (exact) {
    out.estimate = members[out.members.front()].estimate;
    out.estimate.variance = 0, out.estimate.dof = INFINITY;
    return out;
  }
  Estimate& e = out.estimate;
  double parts = 0;  // Σ (w²v)²/ν: Welch–Satterthwaite
  e.sawNothing = false;
  for (size_t j : out.members) {
    const Member& m = members[j];
    const double w = 1 / (m.filmVariance * weights), part = w * w * m.estimate.variance;
    e.mean += w * m.estimate.mean;
    e.variance += part;
    if (!std::isinf(m.estimate.dof)) parts += part * part / m.estimate.dof;
    out.filmVariance += w * w * m.filmVariance;
    e.ess += m.estimate.ess;
  }
  e.dof = parts > 0 ? e.variance * e.variance / parts : INFINITY;
  return out;
}

}  // namespace

VerifyResult judgeVerification(const std::vector<VerifyCandidate>& candidates,
                               const VerifyOptions& options) {
  if (candidates.empty()) return {};
  const Film& first = candidates.front().renders->replicates.front();
  const int width = first.width(), height = first.height(), block = options.block;
  for (const VerifyCandidate& c : candidates)
    for (const Renders* r : {c.renders, c.reference})
      for (const Film& f : r->replicates)
        if (f.width() != width || f.height() != height || block < 1)
          throw std::invalid_argument("judgeVerification: films of different sizes, or block < 1");
  const int blocksX = (width + block - 1) / block, blocksY = (height + block - 1) / block;
  const int blocks = blocksX * blocksY;

  std::map<const Renders*, std::vector<Sums>> sums;
  for (const VerifyCandidate& c : candidates)
    for (const Renders* r : {c.renders, c.reference})
      if (!sums.count(r)) sums.emplace(r, blockSums(*r, block, blocksX, blocksY));

  // The cross-check partners: every other candidate of the other strategy against the same
  // reference (verify's own partner renders among them). One comparison per verified technique,
  // block and channel — against the combination — and one pooled per technique and channel, so
  // the Šidák thresholds are fixed in advance: half of α for the block comparisons, half for the
  // pooled ones, which are few and so judged at a much lower threshold.
  std::vector<std::vector<size_t>> partners(candidates.size());
  VerifyResult result;
  for (size_t i = 0; i < candidates.size(); ++i) {
    for (size_t j = 0; j < candidates.size(); ++j)
      if (candidates[j].reference == candidates[i].reference &&
          candidates[j].samplesLights != candidates[i].samplesLights)
        partners[i].push_back(j);
    if (!candidates[i].verified) continue;
    result.comparisons += 3 * blocks;
    result.pooledComparisons += 3;
  }
  result.blocks = blocks;
  result.threshold = zThreshold(options.alpha / 2, result.comparisons);
  result.pooledThreshold = zThreshold(options.alpha / 2, result.pooledComparisons);
  result.minEss = result.threshold * result.threshold;
  const double zStar = result.threshold, minEss = result.minEss;
  const auto resolved = [&](const Estimate& e) { return e.essPerReplicate >= minEss; };
  const auto comparable = [&](const Estimate& a, const Estimate& b) {
    return (a.sawNothing && b.sawNothing) || (resolved(a) && resolved(b));
  };

  for (size_t i = 0; i < candidates.size(); ++i) {
    const VerifyCandidate& cand = candidates[i];
    if (!cand.verified) continue;
    const std::vector<Sums>& test = sums.at(cand.renders);
    const std::vector<Sums>& ref = sums.at(cand.reference);
    TechniqueVerdict v;
    v.label = cand.label;
    bool failed = false;
    Pool image[3];
    for (int b = 0; b < blocks; ++b) {
      const int bx = (b % blocksX) * block, by = (b / blocksX) * block;
      bool conclusive = true, covered = true;
      for (int c = 0; c < 3; ++c) {
        const size_t cell = size_t(b) * 3 + c;
        const Estimate a = estimate(test[cell], cand.scale), r = estimate(ref[cell], 1);
        // The members that resolve the block, and their names: the ground truth first.
        std::vector<Member> members;
        std::vector<std::string> names;
        const bool againstTruth = comparable(a, r);
        if (againstTruth) {
          members.push_back({r, filmVariance(ref[cell], 1)});
          names.push_back("the ground truth");
        }
        for (size_t j : partners[i]) {
          const VerifyCandidate& partner = candidates[j];
          const Sums& other = sums.at(partner.renders)[cell];
          const Estimate e = estimate(other, partner.scale);
          if (!comparable(a, e)) continue;
          members.push_back({e, filmVariance(other, partner.scale)});
          names.push_back(partner.label);
        }
        conclusive = conclusive && againstTruth;
        if (!members.empty()) {
          const Combination with = combine(members);
          const double z = zOf(a, with.estimate);
          if (std::fabs(z) > std::fabs(v.worst.z) || v.worst.blockX < 0) {
            std::string other;
            for (size_t j : with.members) other += (other.empty() ? "" : " + ") + names[j];
            v.worst = {z, bx, by, c, a.mean, with.estimate.mean, a.ess, with.estimate.ess, other};
          }
          failed = failed || !(std::fabs(z) < zStar);
          image[c].add(z, a.mean, filmVariance(test[cell], cand.scale), with.estimate.mean,
                       with.filmVariance);
          continue;
        }
        covered = false;
        const auto needed = [&](const Estimate& e, int spp, double& most) {
          if (resolved(e)) return;
          if (e.ess > 0) most = std::max(most, std::ceil(spp * minEss / e.essPerReplicate));
        };
        needed(r, cand.reference->spp, v.referenceSppNeeded);
        needed(a, cand.renders->spp, v.sppNeeded);
        v.referenceSawNothing = v.referenceSawNothing || r.sawNothing;
      }
      if (conclusive)
        ++v.conclusiveBlocks;
      else if (covered)
        ++v.crossCheckedBlocks;
      else
        ++v.inconclusiveBlocks;
    }
    for (int c = 0; c < 3; ++c) {
      v.imageZ[c] = image[c].z();
      failed = failed || !(std::fabs(v.imageZ[c]) < result.pooledThreshold);
    }
    v.pooledBlocks = image[0].blocks;
    v.verdict =
        failed ? Verdict::Fail : (v.inconclusiveBlocks > 0 ? Verdict::Inconclusive : Verdict::Pass);
    result.techniques.push_back(v);
  }
  return result;
}

}  // namespace strata
