// The switches that make a technique — preset, sampler, NEE, MIS, light selection, RIS,
// directions, triangle and environment sampling, Russian roulette, max depth — shared by
// `strata render` and by the lab's `--vary` (`strata verify`), so a variant is written exactly as
// a render's flags.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

#include "strata/scene/scene.h"
#include "strata/settings/settings.h"

namespace strata {

struct TechniqueArgs {
  std::optional<std::string> integrator, sampler, lightSelect, risSource;
  std::optional<int> maxDepth, risCandidates;
  std::optional<RisWeight> risWeight;
  bool russianRoulette = false, noRussianRoulette = false;
  bool nee = false, noNee = false;
  bool guiding = false, noGuiding = false;
  bool lightVisibility = false, noLightVisibility = false;
  std::optional<MisMode> mis;
  std::optional<DirectionSampling> directions;
  std::optional<TriangleSampling> triangleSampling;
  std::optional<EnvironmentSampling> envSampling;
  std::optional<GuideSelection> guideSelection;
};

void addTechniqueOptions(CLI::App* app, TechniqueArgs& t);

// A CLI11 transformer from the names of a table of (name, enum value) pairs (settings.h) to its
// values; the help shows just the names: {a,b,c}.
template <typename Enum, size_t N>
CLI::CheckedTransformer choices(const std::pair<std::string_view, Enum> (&names)[N]) {
  std::vector<std::pair<std::string, Enum>> pairs;
  std::string list;
  for (const auto& [name, value] : names) {
    pairs.emplace_back(name, value);
    list += (list.empty() ? "" : ",") + std::string(name);
  }
  CLI::CheckedTransformer t(CLI::TransformPairs<Enum>(pairs.begin(), pairs.end()),
                            CLI::ignore_case);
  t.description("{" + list + "}");
  return t;
}

// The scene's settings under the preset (--integrator, default mis; the scene's render.sampler
// beats the preset's), then every switch given.
Settings withTechnique(const Scene& scene, const TechniqueArgs& t);

// A warning on stderr for each given switch that changes nothing under `s`.
void warnIneffective(const Settings& s, const TechniqueArgs& t);

// One --vary axis "key=v1,v2,…" as the flag lists of its values: "integrator=nee,mis" gives
// {"--integrator", "nee"}, {"--integrator", "mis"}; the values on and off of a flag give "--key"
// and "--no-key" ("nee=on,off"). Throws InputError naming the axis when it has no '=' or values.
std::vector<std::vector<std::string>> varyAxisFlags(const std::string& axis);

// The cartesian product of --vary axes as flag lists, the first axis slowest; {{}} for no axes.
std::vector<std::vector<std::string>> varyProduct(const std::vector<std::string>& axes);

// The flags that parse into t (parseTechniqueFlags' inverse), in addTechniqueOptions' order:
// what a technique is on a command line.
std::vector<std::string> techniqueFlags(const TechniqueArgs& t);

// The flags as typed ("--integrator nee --sampler sobol"), or "(the scene's defaults)".
std::string flagsLabel(const std::vector<std::string>& flags);

// Parses technique flags (as varyAxisFlags makes them) into t; throws InputError naming `what`.
void parseTechniqueFlags(const std::vector<std::string>& flags, TechniqueArgs& t,
                         const std::string& what);

// The film: `size` pixels along the scene's longer side, or `width` or `height` alone with the
// other side from the scene's aspect, or both as given; the scene's own film when none is given.
struct FilmSize {
  int width, height;
};
FilmSize resolveFilmSize(const Settings& scene, std::optional<int> size, std::optional<int> width,
                         std::optional<int> height);

// What the lab's commands (verify, study) share: SCENE, --vary, --size, --threads.
struct LabArgs {
  std::string scene;
  std::vector<std::string> vary;
  int size = 128;
  std::optional<int> threads;
};
void addLabOptions(CLI::App* app, LabArgs& args);

// A lab command's techniques: the product of the --vary axes (default
// integrator=reference,bsdf,nee,mis), each with its flags, label and settings on a film of
// args.size pixels along the scene's longer side (its aspect kept).
struct VariedTechnique {
  std::vector<std::string> flags;
  std::string label;
  Settings settings;
};
std::vector<VariedTechnique> variedTechniques(const Scene& scene, const LabArgs& args);

}  // namespace strata
