// The renders of `strata verify`: every technique, every reference and every cross-check partner
// of a plan, each as independent replicates (driver/replicates.h), kept film by film for the
// judgement
// (lab/verification.h), which needs each replicate's spread and each sample's second moment.
// Rendered once: a caller may judge them several times (the test judges the same films honest
// and with a known bias).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "strata/lab/verification.h"
#include "strata/scene/scene.h"
#include "strata/settings/settings.h"

namespace strata {

struct VerifiedTechnique {
  std::string label;  // its flags, as typed
  Settings settings;  // spp: per replicate
  int replicates = 1;
  size_t reference = 0;  // index into VerifyPlan::references
};

struct VerifyReference {
  Settings settings;  // spp: per replicate
  int replicates = 1;
};

// verify's own render of the other strategy, a cross-check partner of the techniques of one
// reference (lab/verification.h): not judged, only compared with.
struct VerifyPartner {
  std::string label;
  Settings settings;  // spp: per replicate
  int replicates = 1;
  size_t reference = 0;  // index into VerifyPlan::references
};

struct VerifyPlan {
  std::vector<VerifiedTechnique> techniques;
  std::vector<VerifyReference> references;
  std::vector<VerifyPartner> partners;
  std::optional<int> threads;
};

struct VerifyRenders {
  std::vector<Renders> techniques, references, partners;  // as in the plan
  std::vector<double> techniqueSeconds, referenceSeconds, partnerSeconds;
};

// Renders the references first, then the partners, then the techniques; `started` is told before
// each render (its kind and label), `finished` after it with its seconds.
enum class VerifyRenderKind { GroundTruth, Partner, Technique };
struct VerifyProgress {
  std::function<void(VerifyRenderKind kind, const std::string& label)> started;
  std::function<void(VerifyRenderKind kind, const std::string& label, double seconds)> finished;
};
VerifyRenders renderVerification(const Scene& scene, const VerifyPlan& plan,
                                 const VerifyProgress& progress = {});

// The candidates of the judgement: each technique against its reference (scale 1: set one's
// scale for a known bias), in the plan's order, then the partners (not verified).
std::vector<VerifyCandidate> verifyCandidates(const VerifyPlan& plan, const VerifyRenders& renders);

}  // namespace strata
