// Every switch of a render in one struct: film, sampling, and the estimator's techniques. The
// struct's defaults are the `mis` preset (the CLI's default); presets (settings/presets.h) only
// set switches. describeSettings() is the one serialisation of all of them: EXR metadata, the
// stats JSON and the checkpoint fingerprint are all made from it, so a new switch added there
// reaches all three.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace strata {

// How a path picks its next direction at a non-specular vertex (specular lobes are always
// sampled by their BSDF: no other strategy can hit a delta distribution).
enum class DirectionSampling {
  Uniform,  // uniform hemisphere, pdf 1/(2π): the reference, no importance sampling (slide 11)
  Bsdf,     // the BSDF's own sample(): cosine-weighted for diffuse, GGX VNDF for glossy
};

// How next event estimation and BSDF-sampled light hits are combined (slides 28–29, MIS).
enum class MisMode {
  None,     // NEE alone counts direct light; emission found by the path counts only at the first
            // vertex and after a specular bounce (the lecture's rule)
  Balance,  // both count, weighted w_a = p_a / (p_a + p_b) (Veach 1997, balance heuristic)
  Power,    // w_a = p_a² / (p_a² + p_b²) (the power heuristic with β = 2, as in PBR)
};

// How RIS (`light_select` = "ris", integrators/ris.h) turns its candidates into an estimate.
enum class RisWeight {
  Talbot,  // pick ∝ p̂/p_source, W = Σ(p̂/p_source) / (M p̂(y)) (Talbot et al. 2005)
  Slide,   // the lecture's pmf I_coarse · p̂(y)/Σp̂ taken at face value: M times too bright
  SlideNormalized,  // the same divided by M: unbiased, but it targets p̂ · p_source
};

// Points on triangle lights for NEE.
enum class TriangleSampling {
  Area,       // uniform on the area, converted to solid angle
  Spherical,  // uniform in the subtended solid angle (Arvo 1995)
};

// How next event estimation samples the environment (lights/environment_light.h).
enum class EnvironmentSampling {
  Uniform,     // uniform over the sphere, pdf 1/(4π): no importance sampling
  Importance,  // a map: ∝ luminance · sin θ over its texels; a constant sky: cosine about n
};

// Path guiding's selection probability α, the guide's share of the continuation
// (guiding/guided_mixture.h).
enum class GuideSelection {
  Learned,  // each SD-tree leaf learns α from its records, weighed by a guided vertex's cost
            // (guiding/selection_probability.h)
  Half,     // α = ½ everywhere: Müller et al. 2017's fixed one-sample MIS
};

inline constexpr std::pair<std::string_view, DirectionSampling> kDirectionSamplingNames[] = {
    {"uniform", DirectionSampling::Uniform}, {"bsdf", DirectionSampling::Bsdf}};
inline constexpr std::pair<std::string_view, MisMode> kMisModeNames[] = {
    {"none", MisMode::None}, {"balance", MisMode::Balance}, {"power", MisMode::Power}};
inline constexpr std::pair<std::string_view, TriangleSampling> kTriangleSamplingNames[] = {
    {"area", TriangleSampling::Area}, {"spherical", TriangleSampling::Spherical}};
inline constexpr std::pair<std::string_view, EnvironmentSampling> kEnvironmentSamplingNames[] = {
    {"uniform", EnvironmentSampling::Uniform}, {"importance", EnvironmentSampling::Importance}};
inline constexpr std::pair<std::string_view, GuideSelection> kGuideSelectionNames[] = {
    {"learned", GuideSelection::Learned}, {"half", GuideSelection::Half}};
inline constexpr std::pair<std::string_view, RisWeight> kRisWeightNames[] = {
    {"talbot", RisWeight::Talbot},
    {"slide", RisWeight::Slide},
    {"slide-normalized", RisWeight::SlideNormalized}};

// The light selection that resamples candidates of another one (integrators/ris.h); the other
// names of `light_select` are the light samplers of lights/light_samplers.h.
inline constexpr std::string_view kRisLightSelect = "ris";

template <class Enum, size_t N>
constexpr std::string_view nameOf(const std::pair<std::string_view, Enum> (&names)[N], Enum e) {
  for (const auto& [name, value] : names)
    if (value == e) return name;
  return "?";
}

// Seeds are int32-sized so that they are typed integer attributes in EXR files.
inline constexpr int64_t kMaxSeed = 2147483647;

struct Settings {
  // Film.
  int width = 256;
  int height = 256;
  // Sampling.
  int spp = 16;
  int64_t seed = 0;
  std::string sampler = "sobol";  // samplers/registry.h
  // Estimator: the name of the preset the switches started from, then the switches.
  std::string integrator = "mis";
  int maxDepth = 16;  // bounces: 0 = emission only, 1 = direct light only
  DirectionSampling directions = DirectionSampling::Bsdf;
  bool nee = true;  // one shadow ray per non-specular vertex
  MisMode mis = MisMode::Balance;
  // Light selection: a name of lights/light_samplers.h, or kRisLightSelect; bvh by issue 9's
  // study and issue 24's equal-time table (README "Many lights").
  std::string lightSelect = "bvh";
  // The power-weighed light samplers (bvh, power) weigh each triangle light by the share of its
  // emission that gets away from it (render/light_visibility.h; README "Many lights").
  bool lightVisibility = true;
  // Where RIS draws its candidates from (a light sampler): bvh, the best at equal spp everywhere
  // measured and the only source with which RIS beats uniform selection on veach-mis (issue 24).
  std::string risSource = "bvh";
  int risCandidates = 8;  // RIS's M
  RisWeight risWeight = RisWeight::Talbot;
  TriangleSampling triangleSampling = TriangleSampling::Area;
  EnvironmentSampling envSampling = EnvironmentSampling::Importance;
  bool russianRoulette = true;  // unbiased throughput-based termination after 3 bounces
  // Path guiding (guiding/sd_tree.h, driver/guiding_training.h): continuation directions mixed
  // with an SD-tree trained during the render's first passes. Off in every preset (measured:
  // README "Path guiding").
  bool guiding = false;
  GuideSelection guideSelection = GuideSelection::Learned;
};

// One setting as it is written out: name (as on the command line, with '_' for '-') and value.
struct SettingValue {
  std::string_view name;
  std::variant<bool, int64_t, std::string> value;
};
std::vector<SettingValue> describeSettings(const Settings& settings);

// The switches that change nothing for these settings (e.g. a MIS heuristic without NEE), by
// their describeSettings() names and why, so a CLI can warn about those the user gave.
struct IneffectiveSetting {
  std::string_view name, reason;
};
std::vector<IneffectiveSetting> ineffectiveSettings(const Settings& settings);

}  // namespace strata
