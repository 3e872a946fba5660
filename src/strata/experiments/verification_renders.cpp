#include "strata/experiments/verification_renders.h"

#include "strata/driver/renderer.h"
#include "strata/render/render_scene.h"

namespace strata {

namespace {

// K replicates of `settings` (replicate k's random numbers: renderer.h), each film kept.
Renders renderReplicateFilms(const RenderScene& rs, int replicates,
                             const std::optional<int>& threads, double& seconds) {
  Renders out;
  RenderControl control;
  control.threads = threads.value_or(0);
  for (int k = 0; k < replicates; ++k) {
    Film film(rs.settings().width, rs.settings().height);
    const RenderStats stats = render(rs, film, control, nullptr, uint32_t(k));
    seconds += stats.seconds;
    out.spp += stats.spp;
    out.replicates.push_back(std::move(film));
  }
  return out;
}

}  // namespace

VerifyRenders renderVerification(const Scene& scene, const VerifyPlan& plan,
                                 const VerifyProgress& progress) {
  VerifyRenders out;
  const auto one = [&](VerifyRenderKind kind, const std::string& label, const Settings& settings,
                       int replicates, std::vector<Renders>& renders,
                       std::vector<double>& seconds) {
    if (progress.started) progress.started(kind, label);
    const RenderScene rs(scene, settings);
    double s = 0;
    renders.push_back(renderReplicateFilms(rs, replicates, plan.threads, s));
    seconds.push_back(s);
    if (progress.finished) progress.finished(kind, label, s);
  };
  for (const VerifyReference& r : plan.references)
    one(VerifyRenderKind::GroundTruth, "the ground truth", r.settings, r.replicates, out.references,
        out.referenceSeconds);
  for (const VerifyPartner& p : plan.partners)
    one(VerifyRenderKind::Partner, p.label, p.settings, p.replicates, out.partners,
        out.partnerSeconds);
  for (const VerifiedTechnique& t : plan.techniques)
    one(VerifyRenderKind::Technique, t.label, t.settings, t.replicates, out.techniques,
        out.techniqueSeconds);
  return out;
}

std::vector<VerifyCandidate> verifyCandidates(const VerifyPlan& plan,
                                              const VerifyRenders& renders) {
  std::vector<VerifyCandidate> out;
  for (size_t i = 0; i < plan.techniques.size(); ++i) {
    const VerifiedTechnique& t = plan.techniques[i];
    out.push_back(
        {t.label, &renders.techniques[i], &renders.references[t.reference], t.settings.nee, 1.0});
  }
  for (size_t i = 0; i < plan.partners.size(); ++i) {
    const VerifyPartner& p = plan.partners[i];
    out.push_back({p.label, &renders.partners[i], &renders.references[p.reference], p.settings.nee,
                   1.0, false});
  }
  return out;
}

}  // namespace strata
