#include "strata/cli/verify_command.h"

#include <fmt/core.h>

#include <chrono>
#include <cmath>
#include <map>

#include "strata/cli/cli.h"
#include "strata/cli/technique_options.h"
#include "strata/core/error.h"
#include "strata/lab/statistics.h"
#include "strata/render/render_scene.h"
#include "strata/driver/replicates.h"
#include "strata/samplers/registry.h"
#include "strata/scene/loader.h"

namespace strata {

namespace {

struct VerifiedTechnique {
  std::string label;  // its flags, as typed
  Settings settings;
  int replicates;
};

Film renderFilm(const Scene& scene, const Settings& settings, int replicates,
                const std::optional<int>& threads) {
  const RenderScene rs(scene, settings);
  RenderControl control;
  control.threads = threads.value_or(0);
  return renderReplicates(rs, replicates, control).film;
}

// The injected bias of the test-only switch: every sample × (1 + bias), as a biased technique
// would give — its mean and its spread.
void scaleFilm(Film& film, double factor) {
  for (PixelStats& p : film.pixels())
    for (int c = 0; c < 3; ++c) {
      p.mean[c] *= factor;
      p.m2[c] *= factor * factor;
    }
}

constexpr char kChannels[] = "RGB";

}  // namespace

CLI::App* addVerifyCommand(CLI::App& app, VerifyArgs& args) {
  CLI::App* verify = app.add_subcommand(
      "verify",
      "check that techniques are unbiased: render each and the reference preset, and z-test them "
      "block by block and over the image (Sidak-corrected); exit 1 if any fails");
  addLabOptions(verify, args.lab);
  verify->add_option("--spp", args.spp, "samples per pixel of each technique (default 512)")
      ->check(CLI::Range(1, 1 << 20));
  verify
      ->add_option("--reference-spp", args.referenceSpp,
                   "samples per pixel of the reference (default 2048)")
      ->check(CLI::Range(1, 1 << 20));
  // ≥ 8: a block's variance sums ≥ 64 pixels' estimates, each with K − 1 degrees of freedom, so
  // its z is close enough to normal for the normal threshold (one pixel of 8 replicates would be
  // a Student t with 7 and raise false alarms far beyond α).
  verify
      ->add_option("--block", args.block, "block side in pixels for the z-test, >= 8 (default 16)")
      ->check(CLI::Range(8, 4096));
  verify
      ->add_option("--replicates", args.replicates,
                   "replicates for correlated samplers: their variance is honest, the film's "
                   "s^2/n is not (default 8; spp is split among them)")
      ->check(CLI::Range(2, 1024));
  verify
      ->add_option("--alpha", args.alpha,
                   "false-alarm rate of the whole run: an honest technique fails with at most "
                   "this probability (default 0.01)")
      ->check(CLI::Range(1e-12, 0.5));
  verify->add_option("--seed", args.seed, "seed of the techniques; the reference takes another")
      ->check(CLI::Range(int64_t(0), int64_t(1) << 30));
  verify->add_option("--inject-bias", args.injectBias)->group("");  // tests: a known bias
  return verify;
}

int verifyCommand(const VerifyArgs& args) {
  const Scene scene = loadSceneByPathOrName(args.lab.scene);
  std::vector<VerifiedTechnique> techniques;
  for (const VariedTechnique& v : variedTechniques(scene, args.lab)) {
    Settings s = v.settings;
    s.seed = args.seed;
    const int k = s.sampler == "independent" ? 1 : args.replicates;
    s.spp = std::max(1, args.spp / k);
    if (const auto problem = samplerConfigProblem(s.sampler, {0, s.spp, {s.width, s.height}}))
      throw InputError("--vary " + v.label, "",
                       fmt::format("{} spp per replicate ({} / {}): the {} sampler {}", s.spp,
                                   args.spp, k, s.sampler, *problem));
    techniques.push_back({v.label, s, k});
  }
  const int width = techniques.front().settings.width, height = techniques.front().settings.height;
  const int blocks =
      ((width + args.block - 1) / args.block) * ((height + args.block - 1) / args.block);
  const int perTechnique = 3 * blocks + 3;
  const double z = zThreshold(args.alpha, perTechnique * int(techniques.size()));
  fmt::print(
      "verify {} ({}×{}, blocks {}×{}: {} comparisons per technique, {} techniques; pass: every "
      "|z| < "
      "{:.2f}, a false alarm rate of {} for the run)\n",
      scene.name, width, height, args.block, args.block, perTechnique, techniques.size(), z,
      args.alpha);

  std::map<int, Film> references;  // by max depth: a technique is compared with its own depth
  bool allPass = true;
  for (size_t i = 0; i < techniques.size(); ++i) {
    const VerifiedTechnique& t = techniques[i];
    const auto start = std::chrono::steady_clock::now();
    auto found = references.find(t.settings.maxDepth);
    if (found == references.end()) {
      TechniqueArgs ref;
      ref.integrator = "reference";
      ref.sampler = "independent";
      ref.maxDepth = t.settings.maxDepth;
      Settings s = withTechnique(scene, ref);
      s.width = width, s.height = height, s.spp = args.referenceSpp;
      s.seed = args.seed + 1'000'003;  // independent of every technique
      fmt::print(stderr, "verify: the reference ({} spp, max depth {})…\n", s.spp, s.maxDepth);
      found =
          references.emplace(t.settings.maxDepth, renderFilm(scene, s, 1, args.lab.threads)).first;
    }
    fmt::print(stderr, "verify: {}/{} {}…\n", i + 1, techniques.size(), t.label);
    Film film = renderFilm(scene, t.settings, t.replicates, args.lab.threads);
    if (args.injectBias != 0) scaleFilm(film, 1 + args.injectBias);
    const BlockZTest r = blockZTest(film, found->second, args.block);
    bool pass = std::fabs(r.worstZ) < z;
    for (double iz : r.imageZ) pass = pass && std::fabs(iz) < z;
    allPass = allPass && pass;
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    fmt::print(
        "{}  {}  ({} × {} spp, {})  worst block z = {:+.2f} at ({}, {}) {}: {:.5g} vs {:.5g}; "
        "image z = {:+.2f} {:+.2f} {:+.2f}  ({:.1f} s)\n",
        pass ? "PASS" : "FAIL", t.label, t.replicates, t.settings.spp, t.settings.sampler, r.worstZ,
        r.blockX, r.blockY, kChannels[r.channel], r.testMean, r.referenceMean, r.imageZ[0],
        r.imageZ[1], r.imageZ[2], seconds);
    std::fflush(stdout);
  }
  return allPass ? kExitOk : kExitVerifyFailed;
}

}  // namespace strata
