#include "strata/cli/technique_options.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>

#include "strata/core/error.h"
#include "strata/lights/light_samplers.h"
#include "strata/samplers/registry.h"
#include "strata/scene/loader.h"
#include "strata/settings/presets.h"

namespace strata {

namespace {

// An option taking one of the names of `items` (each with a name and a description), all listed
// in its help.
template <class Items>
void addNamedOption(CLI::App* app, const std::string& flag, std::optional<std::string>& target,
                    std::string help, const Items& items) {
  std::vector<std::string> names;
  for (const auto& item : items) {
    names.emplace_back(item.name);
    help += fmt::format("\n  {} — {}", item.name, item.description);
  }
  app->add_option(flag, target, help)->check(CLI::IsMember(names));
}

}  // namespace

void addTechniqueOptions(CLI::App* app, TechniqueArgs& t) {
  app->add_option("--max-depth", t.maxDepth,
                  "maximum number of bounces: 0 = emission only, 1 = direct light only")
      ->check(CLI::Range(0, kMaxDepth));
  addNamedOption(app, "--integrator", t.integrator,
                 "estimator preset (default mis):", integratorPresets());
  addNamedOption(
      app, "--sampler", t.sampler,
      "sample generator (overrides render.sampler; default: the preset's — sobol, or independent "
      "for reference):",
      samplerInfos());
  app->add_flag("--nee", t.nee, "next event estimation on (default: the preset's)");
  app->add_flag("--no-nee", t.noNee, "next event estimation off")->excludes("--nee");
  app->add_option("--mis", t.mis,
                  "how NEE and BSDF-sampled light hits combine: none (NEE rule of slide 29), "
                  "balance (balance heuristic), power (power heuristic, beta = 2); default: the "
                  "preset's")
      ->transform(choices(kMisModeNames));
  struct Choice {
    std::string_view name, description;
  };
  std::vector<Choice> lightSelections;
  for (const LightSamplerInfo& info : lightSamplerInfos())
    lightSelections.push_back({info.name, info.description});
  lightSelections.push_back(
      {kRisLightSelect,
       "resampled importance sampling: --ris-candidates candidates from --ris-source, one kept "
       "by its unshadowed contribution (Talbot et al. 2005; slides 62-63)"});
  // The defaults named in the help are the settings' own, so that the help cannot drift from them;
  // the registry's descriptions name none (it serves both options, whose defaults differ).
  const Settings defaults;
  addNamedOption(app, "--light-select", t.lightSelect,
                 fmt::format("light selection for NEE (default {}):", defaults.lightSelect),
                 lightSelections);
  CLI::Option* visibility = app->add_flag(
      "--light-visibility", t.lightVisibility,
      "bvh and power weigh each triangle light by the share of its emission that gets away from "
      "it (16 rays per triangle when the scene is made; counted in the render's seconds; "
      "default on)");
  app->add_flag("--no-light-visibility", t.noLightVisibility,
                "bvh and power weigh each light by its power alone (the lecture's light array)")
      ->excludes(visibility);
  addNamedOption(app, "--ris-source", t.risSource,
                 fmt::format("where --light-select ris draws its candidates from (default {}):",
                             defaults.risSource),
                 lightSamplerInfos());
  app->add_option("--ris-candidates", t.risCandidates,
                  "M, the candidates RIS draws per shadow ray (default 8)")
      ->check(CLI::Range(1, 1024));
  app->add_option("--ris-weight", t.risWeight,
                  "RIS's estimate: talbot (unbiased, Talbot et al. 2005; default), slide (the "
                  "lecture's I_coarse * I_resampled as a pmf: a teaching variant, M times too "
                  "bright), slide-normalized (slide / M: unbiased, targets p^ * p_source)")
      ->transform(choices(kRisWeightNames));
  app->add_option("--directions", t.directions,
                  "continuation directions at non-specular vertices: uniform (hemisphere) or "
                  "bsdf (importance sampled); default: the preset's")
      ->transform(choices(kDirectionSamplingNames));
  app->add_option("--triangle-sampling", t.triangleSampling,
                  "points on triangle lights: area (uniform area, converted to solid angle) or "
                  "spherical (uniform solid angle, Arvo 1995); default area")
      ->transform(choices(kTriangleSamplingNames));
  app->add_option("--env-sampling", t.envSampling,
                  "directions towards the environment for NEE: importance (a map: by luminance * "
                  "sin(theta) over its texels; a constant sky: cosine-weighted about the normal; "
                  "default) or uniform (over the sphere)")
      ->transform(choices(kEnvironmentSamplingNames));
  CLI::Option* rr = app->add_flag(
      "--rr", t.russianRoulette,
      "Russian roulette: unbiased throughput-based termination after 3 bounces (default: the "
      "preset's: off for reference, on for the others)");
  app->add_flag("--no-rr", t.noRussianRoulette, "no Russian roulette")->excludes(rr);
  CLI::Option* guiding = app->add_flag(
      "--guiding", t.guiding,
      "path guiding: directions mixed with an SD-tree (Mueller et al. 2017) learned in the "
      "first 5 passes (31 spp), which count in the image, at a share (0 to 3/4) each tree leaf "
      "learns; default off");
  app->add_flag("--no-guiding", t.noGuiding, "no path guiding (the default)")->excludes(guiding);
  app->add_option("--guide-selection", t.guideSelection,
                  "the guide's share of the directions with --guiding: learned (per tree leaf, "
                  "0 to 3/4, where it pays for the guide's cost; default) or half (1/2 "
                  "everywhere, Mueller et al. 2017)")
      ->transform(choices(kGuideSelectionNames));
}

Settings withTechnique(const Scene& scene, const TechniqueArgs& t) {
  Settings s = withPreset(scene.settings, t.integrator.value_or(integratorPresets()[0].name));
  s.maxDepth = t.maxDepth.value_or(s.maxDepth);
  s.sampler = t.sampler.value_or(scene.sampler.value_or(s.sampler));
  if (t.nee) s.nee = true;
  if (t.noNee) s.nee = false;
  if (t.russianRoulette) s.russianRoulette = true;
  if (t.noRussianRoulette) s.russianRoulette = false;
  if (t.guiding) s.guiding = true;
  if (t.noGuiding) s.guiding = false;
  if (t.lightVisibility) s.lightVisibility = true;
  if (t.noLightVisibility) s.lightVisibility = false;
  s.mis = t.mis.value_or(s.mis);
  s.lightSelect = t.lightSelect.value_or(s.lightSelect);
  s.risSource = t.risSource.value_or(s.risSource);
  s.risCandidates = t.risCandidates.value_or(s.risCandidates);
  s.risWeight = t.risWeight.value_or(s.risWeight);
  s.directions = t.directions.value_or(s.directions);
  s.triangleSampling = t.triangleSampling.value_or(s.triangleSampling);
  s.envSampling = t.envSampling.value_or(s.envSampling);
  s.guideSelection = t.guideSelection.value_or(s.guideSelection);
  return s;
}

void warnIneffective(const Settings& s, const TechniqueArgs& t) {
  const std::pair<std::string_view, bool> given[] = {
      {"mis", t.mis.has_value()},
      {"light_select", t.lightSelect.has_value()},
      {"light_visibility", t.lightVisibility || t.noLightVisibility},
      {"ris_source", t.risSource.has_value()},
      {"ris_candidates", t.risCandidates.has_value()},
      {"ris_weight", t.risWeight.has_value()},
      {"triangle_sampling", t.triangleSampling.has_value()},
      {"env_sampling", t.envSampling.has_value()},
      {"rr", t.russianRoulette},
      {"guiding", t.guiding},
      {"guide_selection", t.guideSelection.has_value()}};
  for (const IneffectiveSetting& setting : ineffectiveSettings(s))
    for (const auto& [flag, wasGiven] : given)
      if (flag == setting.name && wasGiven) {
        std::string option(flag);
        std::replace(option.begin(), option.end(), '_', '-');
        fmt::print(stderr, "strata: warning: --{} has no effect {} (integrator {}{})\n", option,
                   setting.reason, s.integrator, t.noNee ? ", --no-nee" : "");
      }
}

std::vector<std::vector<std::string>> varyAxisFlags(const std::string& axis) {
  const size_t eq = axis.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == axis.size())
    throw InputError("--vary " + axis, "",
                     "expected KEY=VALUE[,VALUE...], e.g. integrator=nee,mis");
  const std::string key = axis.substr(0, eq);
  std::vector<std::vector<std::string>> out;
  size_t begin = eq + 1;
  while (begin <= axis.size()) {
    const size_t end = std::min(axis.find(',', begin), axis.size());
    const std::string value = axis.substr(begin, end - begin);
    if (value.empty()) throw InputError("--vary " + axis, "", "an empty value");
    if (value == "on")
      out.push_back({"--" + key});
    else if (value == "off")
      out.push_back({"--no-" + key});
    else
      out.push_back({"--" + key, value});
    begin = end + 1;
  }
  return out;
}

std::vector<std::vector<std::string>> varyProduct(const std::vector<std::string>& axes) {
  std::vector<std::vector<std::string>> out = {{}};
  for (const std::string& axis : axes) {
    std::vector<std::vector<std::string>> next;
    for (const auto& prefix : out)
      for (const auto& flags : varyAxisFlags(axis)) {
        next.push_back(prefix);
        next.back().insert(next.back().end(), flags.begin(), flags.end());
      }
    out = std::move(next);
  }
  return out;
}

std::vector<std::string> techniqueFlags(const TechniqueArgs& t) {
  std::vector<std::string> f;
  auto option = [&](const char* flag, const auto& value) {
    if (value) f.insert(f.end(), {flag, fmt::format("{}", *value)});
  };
  auto named = [&](const char* flag, const auto& value, const auto& names) {
    if (value) f.insert(f.end(), {flag, std::string(nameOf(names, *value))});
  };
  option("--max-depth", t.maxDepth);
  option("--integrator", t.integrator);
  option("--sampler", t.sampler);
  if (t.nee) f.push_back("--nee");
  if (t.noNee) f.push_back("--no-nee");
  named("--mis", t.mis, kMisModeNames);
  option("--light-select", t.lightSelect);
  option("--ris-source", t.risSource);
  option("--ris-candidates", t.risCandidates);
  named("--ris-weight", t.risWeight, kRisWeightNames);
  named("--directions", t.directions, kDirectionSamplingNames);
  named("--triangle-sampling", t.triangleSampling, kTriangleSamplingNames);
  named("--env-sampling", t.envSampling, kEnvironmentSamplingNames);
  if (t.russianRoulette) f.push_back("--rr");
  if (t.noRussianRoulette) f.push_back("--no-rr");
  if (t.guiding) f.push_back("--guiding");
  if (t.noGuiding) f.push_back("--no-guiding");
  if (t.lightVisibility) f.push_back("--light-visibility");
  if (t.noLightVisibility) f.push_back("--no-light-visibility");
  named("--guide-selection", t.guideSelection, kGuideSelectionNames);
  return f;
}

std::string flagsLabel(const std::vector<std::string>& flags) {
  std::string s;
  for (const std::string& f : flags) s += (s.empty() ? "" : " ") + f;
  return s.empty() ? "(the scene's defaults)" : s;
}

void parseTechniqueFlags(const std::vector<std::string>& flags, TechniqueArgs& t,
                         const std::string& what) {
  CLI::App app;
  addTechniqueOptions(&app, t);
  std::vector<std::string> reversed(flags.rbegin(), flags.rend());  // CLI11 parses from the back
  try {
    app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    throw InputError(what, "", e.what());
  }
}

void addLabOptions(CLI::App* app, LabArgs& args) {
  app->add_option("scene", args.scene, "scene file (.json) or built-in scene name")->required();
  app->add_option(
      "--vary", args.vary,
      "an axis of techniques, KEY=V1,V2,... with KEY any render switch (integrator, sampler, "
      "light-select, mis, ris-candidates, max-depth, ...; on/off for flags: nee=on,off); repeat "
      "for a cartesian product. Default: integrator=reference,bsdf,nee,mis");
  app->add_option("--size", args.size,
                  "the film's longer side in pixels; the scene's aspect is kept (default 128)")
      ->check(CLI::Range(8, 4096));
  app->add_option("--threads", args.threads, "worker threads (default: all cores)")
      ->check(CLI::Range(1, 1024));
}

FilmSize resolveFilmSize(const Settings& scene, std::optional<int> size, std::optional<int> width,
                         std::optional<int> height) {
  const double aspect = double(scene.width) / scene.height;
  auto side = [](double pixels) { return std::max(1, int(std::lround(pixels))); };
  if (size) width = aspect >= 1 ? *size : side(*size * aspect);
  if (size) height = aspect >= 1 ? side(*size / aspect) : *size;
  if (width && !height) height = side(*width / aspect);
  if (height && !width) width = side(*height * aspect);
  return {width.value_or(scene.width), height.value_or(scene.height)};
}

std::vector<VariedTechnique> variedTechniques(const Scene& scene, const LabArgs& args) {
  const auto [width, height] = resolveFilmSize(scene.settings, args.size, {}, {});
  const std::vector<std::string> axes =
      args.vary.empty() ? std::vector<std::string>{"integrator=reference,bsdf,nee,mis"} : args.vary;
  std::vector<VariedTechnique> out;
  for (const std::vector<std::string>& flags : varyProduct(axes)) {
    TechniqueArgs t;
    parseTechniqueFlags(flags, t, "--vary " + flagsLabel(flags));
    Settings s = withTechnique(scene, t);
    s.width = width, s.height = height;
    out.push_back({flags, flagsLabel(flags), s});
  }
  return out;
}

}  // namespace strata
