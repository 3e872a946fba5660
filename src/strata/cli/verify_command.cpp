#include "strata/cli/verify_command.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>

#include "strata/cli/cli.h"
#include "strata/cli/technique_options.h"
#include "strata/core/error.h"
#include "strata/experiments/verification_renders.h"
#include "strata/samplers/registry.h"
#include "strata/scene/loader.h"
#include "strata/settings/presets.h"

namespace strata {

namespace {

constexpr char kChannels[] = "RGB";

std::string comparisonText(const BlockComparison& c) {
  const std::string where =
      c.blockX < 0 ? std::string("the image") : fmt::format("({}, {})", c.blockX, c.blockY);
  return fmt::format(
      "worst z = {:+.2f} at {} {} against {}: {:.5g} vs {:.5g} (ESS {:.0f} vs {:.0f})", c.z, where,
      kChannels[c.channel], c.other, c.mean, c.otherMean, c.ess, c.otherEss);
}

}  // namespace

CLI::App* addVerifyCommand(CLI::App& app, VerifyArgs& args) {
  CLI::App* verify = app.add_subcommand(
      "verify",
      "check that techniques are unbiased: render each and a ground truth, and z-test them block "
      "by "
      "block and over the image (Sidak-corrected) where the ground truth resolves them; exit 0 "
      "PASS, 1 FAIL, 3 INCONCLUSIVE");
  addLabOptions(verify, args.lab);
  verify->add_option("--spp", args.spp, "samples per pixel of each technique (default 512)")
      ->check(CLI::Range(1, 1 << 20));
  verify
      ->add_option("--reference-spp", args.referenceSpp,
                   "samples per pixel of the ground truth (default 4 x --spp)")
      ->check(CLI::Range(1, 1 << 24));
  verify
      ->add_option("--partner-spp", args.partnerSpp,
                   "samples per pixel of verify's own cross-check partner of the other strategy "
                   "(bsdf for techniques with NEE; mis where the run has none), sobol samples in "
                   "--replicates replicates; 0: none (default 4 x --spp)")
      ->check(CLI::Range(0, 1 << 24));
  verify
      ->add_option("--reference-technique", args.referenceTechnique,
                   "the reference technique: the preset that renders the ground truth, with "
                   "independent samples (default reference: no tricks)")
      ->check(CLI::IsMember([] {
        std::vector<std::string> names;
        for (const Preset& p : integratorPresets()) names.emplace_back(p.name);
        return names;
      }()));
  verify
      ->add_option("--reference-replicates", args.referenceReplicates,
                   "independent replicates of the ground truth: its variance is their spread, with "
                   "Student-t quantiles (default 64)")
      ->check(CLI::Range(2, 4096));
  verify->add_option("--block", args.block, "block side in pixels for the z-test (default 16)")
      ->check(CLI::Range(1, 4096));
  verify
      ->add_option("--replicates", args.replicates,
                   "replicates of every technique: their spread is an honest variance for "
                   "correlated samplers and heavy tails, the film's s^2/n is not (default 8; spp "
                   "is split among them)")
      ->check(CLI::Range(2, 1024));
  verify
      ->add_option("--alpha", args.alpha,
                   "false-alarm rate of the whole run: an honest technique fails with at most "
                   "this probability (default 0.01)")
      ->check(CLI::Range(1e-12, 0.5));
  verify->add_option("--seed", args.seed, "seed of the techniques; the ground truth takes another")
      ->check(CLI::Range(int64_t(0), int64_t(1) << 30));
  // A known bias, for measuring the verdict's power: after the honest judgement, the same films
  // judged again with one technique at a time × (1 + B).
  verify->add_option("--inject-bias", args.injectBias)->delimiter(',')->group("");
  return verify;
}

VerifyPlan verifyPlan(const Scene& scene, const VerifyArgs& args) {
  VerifyPlan plan;
  plan.threads = args.lab.threads;
  const int referenceSpp = args.referenceSpp.value_or(4 * args.spp);
  if (referenceSpp < args.referenceReplicates)
    throw InputError("--reference-spp", "",
                     fmt::format("{} spp cannot make {} replicates (--reference-replicates)",
                                 referenceSpp, args.referenceReplicates));
  const std::vector<VariedTechnique> varied = variedTechniques(scene, args.lab);
  for (size_t i = 0; i < varied.size(); ++i) {
    const VariedTechnique& v = varied[i];
    VerifiedTechnique t{v.label, v.settings, 1, 0};
    // Each technique its own random numbers (seeds are hashed): the cross-checks compare
    // independent estimates.
    t.settings.seed = args.seed + int64_t(i);
    // Replicates for every sampler, independent too: where a block's samples are heavy-tailed the
    // film's s²/n comes from the same few rare samples as the mean, and is small exactly when the
    // mean missed them (veach-mis: `reference`'s 512 independent spp, a block carried by 24
    // effective samples, z = -12 against `nee`); the replicates' spread and its ESS per replicate
    // are the check the ground truth has.
    t.replicates = args.replicates;
    t.settings.spp = std::max(1, args.spp / t.replicates);
    if (const auto problem = samplerConfigProblem(
            t.settings.sampler, {0, t.settings.spp, {t.settings.width, t.settings.height}}))
      throw InputError(
          "--vary " + v.label, "",
          fmt::format("{} spp per replicate ({} / {}): the {} sampler {}", t.settings.spp, args.spp,
                      t.replicates, t.settings.sampler, *problem));
    const auto same = std::find_if(plan.references.begin(), plan.references.end(), [&](auto& r) {
      return r.settings.maxDepth == t.settings.maxDepth;
    });
    t.reference = size_t(same - plan.references.begin());
    if (same == plan.references.end()) {
      TechniqueArgs ref;
      ref.integrator = args.referenceTechnique;
      ref.sampler = "independent";
      ref.maxDepth = t.settings.maxDepth;
      VerifyReference r{withTechnique(scene, ref), args.referenceReplicates};
      r.settings.width = t.settings.width, r.settings.height = t.settings.height;
      r.settings.spp = referenceSpp / args.referenceReplicates;
      r.settings.seed = args.seed + 1'000'003;  // independent of every technique
      plan.references.push_back(r);
    }
    plan.techniques.push_back(t);
  }
  // The partners: techniques that sample lights are cross-checked against `bsdf`, whose noise,
  // not theirs, decides how small a bias the cross-check sees (so a run's own `bsdf` at --spp is
  // not enough); those that do not, against `mis` only where the run has no technique with NEE
  // (otherwise those are the partners, and they are far less noisy than the technique itself).
  // Sobol points in K replicates: lower variance than independent samples at the same cost, and
  // the replicates' spread is honest for them.
  const int partnerSpp = args.partnerSpp.value_or(4 * args.spp);
  if (partnerSpp > 0 && partnerSpp < args.replicates)
    throw InputError("--partner-spp", "",
                     fmt::format("{} spp cannot make {} replicates (--replicates)", partnerSpp,
                                 args.replicates));
  for (size_t r = 0; r < plan.references.size() && partnerSpp > 0; ++r) {
    bool withNee = false, withoutNee = false;
    for (const VerifiedTechnique& t : plan.techniques)
      if (t.reference == r) (t.settings.nee ? withNee : withoutNee) = true;
    const Settings& truth = plan.references[r].settings;
    for (const char* integrator : {"bsdf", "mis"}) {
      if (integrator == std::string("bsdf") ? !withNee : (withNee || !withoutNee)) continue;
      TechniqueArgs partnerArgs;
      partnerArgs.integrator = integrator;
      partnerArgs.sampler = "sobol";
      partnerArgs.maxDepth = truth.maxDepth;
      VerifyPartner p{fmt::format("the partner --integrator {}", integrator),
                      withTechnique(scene, partnerArgs), args.replicates, r};
      p.settings.width = truth.width, p.settings.height = truth.height;
      p.settings.spp = partnerSpp / p.replicates;
      p.settings.seed = args.seed + 2'000'006 + int64_t(r);  // independent of the rest
      plan.partners.push_back(p);
    }
  }
  return plan;
}

namespace {

// A sample count the run's flags can take: --spp and --reference-spp are split evenly over their
// replicates (rounded down), so a suggestion is rounded up to whole replicates — suggesting 515
// spp to 8 replicates would run 8 × 64 = 512 again.
int64_t wholeReplicates(double spp, int replicates) {
  return int64_t(std::ceil(spp / replicates)) * replicates;
}

// One judgement's lines; its exit code.
int printJudgement(const VerifyPlan& plan, const VerifyRenders& renders, const VerifyResult& result,
                   const VerifyArgs& args) {
  fmt::print(
      "pass: every conclusive block's |z| < {:.2f} ({} comparisons) and every image z < {:.2f} "
      "({} comparisons: per technique and channel, the judged blocks' z pooled), a false-alarm "
      "rate of {} for the run; a block is conclusive where each replicate of both sides has an "
      "effective sample size >= {:.1f}\n",
      result.threshold, result.comparisons, result.pooledThreshold, result.pooledComparisons,
      args.alpha, result.minEss);
  bool anyFail = false, anyInconclusive = false;
  double referenceSppNeeded = 0, sppNeeded = 0;
  for (size_t i = 0; i < result.techniques.size(); ++i) {
    const TechniqueVerdict& v = result.techniques[i];
    const VerifiedTechnique& t = plan.techniques[i];
    anyFail = anyFail || v.verdict == Verdict::Fail;
    anyInconclusive = anyInconclusive || v.verdict == Verdict::Inconclusive;
    referenceSppNeeded = std::max(referenceSppNeeded, v.referenceSppNeeded);
    sppNeeded = std::max(sppNeeded, v.sppNeeded);
    fmt::print(
        "{}  {}  ({} × {} spp, {})  blocks {} conclusive, {} cross-checked, {} inconclusive; {}; "
        "image z = {:+.2f} {:+.2f} {:+.2f} (pooled over {} blocks)  ({:.1f} s)\n",
        verdictName(v.verdict), v.label, t.replicates, t.settings.spp, t.settings.sampler,
        v.conclusiveBlocks, v.crossCheckedBlocks, v.inconclusiveBlocks, comparisonText(v.worst),
        v.imageZ[0], v.imageZ[1], v.imageZ[2], v.pooledBlocks, renders.techniqueSeconds[i]);
    if (v.verdict == Verdict::Inconclusive) {
      std::string need;
      if (v.referenceSppNeeded > 0)
        need += fmt::format(" the ground truth needs --reference-spp {};",
                            wholeReplicates(v.referenceSppNeeded, args.referenceReplicates));
      if (v.referenceSawNothing) need += " the ground truth saw no energy in some;";
      if (v.sppNeeded > 0)
        need += fmt::format(" the technique needs --spp {};",
                            wholeReplicates(v.sppNeeded, t.replicates));
      fmt::print("      unresolved blocks:{}\n", need);
    }
  }
  if (anyFail) {
    fmt::print("verdict: FAIL\n");
    return kExitVerifyFailed;
  }
  if (anyInconclusive) {
    std::vector<std::string> ways;
    if (referenceSppNeeded > 0)
      ways.push_back(fmt::format("--reference-spp {}",
                                 wholeReplicates(referenceSppNeeded, args.referenceReplicates)));
    if (sppNeeded > 0)
      ways.push_back(fmt::format("--spp {}", wholeReplicates(sppNeeded, args.replicates)));
    if (args.referenceTechnique != "mis")
      ways.push_back("--reference-technique mis (a reference technique that samples the lights)");
    std::string text;
    for (size_t i = 0; i < ways.size(); ++i) text += (i ? ", or " : "") + ways[i];
    fmt::print(
        "verdict: INCONCLUSIVE — no conclusive block disagrees, but some are unresolved; to decide "
        "them: {}\n",
        text.empty() ? std::string("a ground truth of more samples (--reference-spp)") : text);
    return kExitVerifyInconclusive;
  }
  fmt::print("verdict: PASS\n");
  return kExitOk;
}

}  // namespace

int verifyCommand(const VerifyArgs& args) {
  const Scene scene = loadSceneByPathOrName(args.lab.scene);
  const VerifyPlan plan = verifyPlan(scene, args);
  const Settings& front = plan.techniques.front().settings;
  fmt::print("verify {} ({}×{}, blocks {}×{}, {} techniques)\n", scene.name, front.width,
             front.height, args.block, args.block, plan.techniques.size());
  std::fflush(stdout);
  VerifyProgress progress;
  size_t rendered = 0;
  progress.started = [&](VerifyRenderKind kind, const std::string& label) {
    fmt::print(stderr, "verify: {}…\n",
               kind == VerifyRenderKind::Technique
                   ? fmt::format("{}/{} {}", ++rendered, plan.techniques.size(), label)
                   : label);
  };
  // The ground truth's and the partners' render times on lines of their own.
  size_t partner = 0;
  progress.finished = [&](VerifyRenderKind kind, const std::string&, double seconds) {
    if (kind == VerifyRenderKind::GroundTruth) {
      const VerifyReference& r = plan.references.front();
      fmt::print("ground truth  --integrator {}  ({} × {} spp, independent)  ({:.1f} s)\n",
                 r.settings.integrator, r.replicates, r.settings.spp, seconds);
    } else if (kind == VerifyRenderKind::Partner) {
      const VerifyPartner& p = plan.partners.at(partner++);
      fmt::print("cross-check partner  --integrator {}  ({} × {} spp, {})  ({:.1f} s)\n",
                 p.settings.integrator, p.replicates, p.settings.spp, p.settings.sampler, seconds);
    }
    std::fflush(stdout);
  };
  const VerifyRenders renders = renderVerification(scene, plan, progress);
  const VerifyOptions options{args.block, args.alpha};
  const int code = printJudgement(
      plan, renders, judgeVerification(verifyCandidates(plan, renders), options), args);
  // Each injected bias (tests and the README's measurements) judges the same films again, with
  // the samples of one technique at a time × (1 + B): a bug is in one technique, and a bias
  // common to all would hide from the cross-checks.
  for (double bias : args.injectBias) {
    if (bias == 0) continue;
    fmt::print("with every sample of one technique at a time × {:g}:\n", 1 + bias);
    for (size_t i = 0; i < plan.techniques.size(); ++i) {
      std::vector<VerifyCandidate> candidates = verifyCandidates(plan, renders);
      candidates[i].scale = 1 + bias;
      const TechniqueVerdict v = judgeVerification(candidates, options).techniques[i];
      fmt::print("  {}  {}  {}; image z = {:+.2f} {:+.2f} {:+.2f}\n", verdictName(v.verdict),
                 v.label, comparisonText(v.worst), v.imageZ[0], v.imageZ[1], v.imageZ[2]);
    }
  }
  return code;
}

}  // namespace strata
