// strata as a Python module (issue 27): the one file that sees pybind11. Every call goes through
// the code the command line runs — the scene loader's entry point, the render command's settings,
// render and metadata (cli/render_command.h), the lab's functions — and every keyword through the
// command line's own option definitions (cli/command_line.h): a keyword is a long option with '_'
// for '-', its value is parsed and checked exactly as on the command line, so the two cannot
// drift. python/strata/__init__.py documents the module for its users.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <future>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "strata/cli/cli.h"
#include "strata/cli/command_line.h"
#include "strata/cli/python_script.h"
#include "strata/cli/signals.h"
#include "strata/core/error.h"
#include "strata/experiments/verification_renders.h"
#include "strata/image/compare.h"
#include "strata/lab/mc.h"
#include "strata/render/render_scene.h"
#include "strata/scene/file_source.h"
#include "strata/scene/loader.h"

namespace py = pybind11;

namespace strata {
namespace {

// The render command's options that are no keyword of strata.render: outputs are Image.save's
// (and --exposure / --tone-map its keywords), and checkpoints and the sample replay are the
// command line's alone.
const std::set<std::string> kNotRenderKeywords = {"output",           "stats",    "checkpoint",
                                                  "checkpoint-every", "resume",   "debug-pixel",
                                                  "debug-sample",     "exposure", "tone-map"};

// A bad scene: the loader's one line, "FILE: PLACE: MESSAGE" (strata.SceneError, a ValueError).
struct SceneError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The type of strata.RenderInterrupted (a KeyboardInterrupt raised from Python's error, never
// thrown in C++).
struct RenderInterruptedTag {};

// A keyword's name for an option's ("light-select" → "light_select").
std::string keywordOf(std::string option) {
  std::replace(option.begin(), option.end(), '-', '_');
  return option;
}

// Whether `name` is the "off" of another option ("no-nee" of "nee"; "no-report" is its own).
bool isNegation(const std::vector<CommandOption>& options, const std::string& name) {
  return name.rfind("no-", 0) == 0 &&
         std::any_of(options.begin(), options.end(),
                     [&](const CommandOption& o) { return o.name == name.substr(3); });
}

// The command line's message with each option named as its keyword: "--spp: must be …" →
// "spp: must be …", "--no-nee" → "nee=False".
std::string inKeywords(std::string message, const std::string& command) {
  std::vector<CommandOption> options = commandOptions(command);
  std::sort(options.begin(), options.end(),
            [](const auto& a, const auto& b) { return a.name.size() > b.name.size(); });
  const auto replaceAll = [&](const std::string& from, const std::string& to) {
    for (size_t at = message.find(from); at != std::string::npos;
         at = message.find(from, at + to.size()))
      message.replace(at, from.size(), to);
  };
  for (const CommandOption& o : options)
    if (isNegation(options, o.name))
      replaceAll("--" + o.name, keywordOf(o.name.substr(3)) + "=False");
  for (const CommandOption& o : options) replaceAll("--" + o.name, keywordOf(o.name));
  const std::string prefix = "command line: ";
  return message.rfind(prefix, 0) == 0 ? message.substr(prefix.size()) : message;
}

// Keywords as the command's flags: `key=value` → "--key value", a list → the option once per
// element, True/False → "--key" / "--no-key". Unknown keywords and a flag given anything but a
// bool raise ValueError naming them.
std::vector<std::string> flagsOf(const py::kwargs& kwargs, const std::string& command,
                                 const std::set<std::string>& excluded, const std::string& caller) {
  const std::vector<CommandOption> options = commandOptions(command);
  const auto find = [&](const std::string& name) -> const CommandOption* {
    if (excluded.count(name)) return nullptr;
    for (const CommandOption& o : options)
      if (o.name == name) return &o;
    return nullptr;
  };
  std::vector<std::string> flags;
  for (const auto& [key, value] : kwargs) {
    const std::string keyword = py::str(key);
    std::string name = keyword;
    std::replace(name.begin(), name.end(), '_', '-');
    const CommandOption* option = find(name);
    if (!option || isNegation(options, name)) {
      std::string known;
      for (const CommandOption& o : options)
        if (!excluded.count(o.name) && !isNegation(options, o.name))
          known += (known.empty() ? "" : ", ") + keywordOf(o.name);
      throw py::value_error(caller + ": unknown keyword '" + keyword + "' (keywords: " + known +
                            ")");
    }
    if (!option->takesValue) {
      if (!py::isinstance<py::bool_>(value))
        throw py::value_error(keyword + ": must be True or False, got " +
                              std::string(py::repr(value)));
      if (value.cast<bool>())
        flags.push_back("--" + name);
      else if (find("no-" + name))
        flags.push_back("--no-" + name);
      continue;
    }
    const bool many = py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value);
    for (const py::handle item :
         many ? py::iterable(value.cast<py::object>()) : py::iterable(py::make_tuple(value))) {
      flags.push_back("--" + name);
      flags.push_back(py::str(item));
    }
  }
  return flags;
}

// `work()`, whose InputError — a value the command refuses — becomes a ValueError in the
// keywords' names.
template <class Work>
auto checkedAs(const std::string& command, Work work) {
  try {
    return work();
  } catch (const InputError& e) {
    throw py::value_error(inKeywords(e.what(), command));
  }
}

// Parses the command with `positionals` and the keywords' flags; bad values raise ValueError in
// the keywords' names.
CommandArgs parseKeywords(const std::string& command, const std::vector<std::string>& positionals,
                          const py::kwargs& kwargs, const std::set<std::string>& excluded,
                          const std::string& caller) {
  std::vector<std::string> words = {command};
  words.insert(words.end(), positionals.begin(), positionals.end());
  const std::vector<std::string> flags = flagsOf(kwargs, command, excluded, caller);
  words.insert(words.end(), flags.begin(), flags.end());
  return checkedAs(command, [&] {
    CommandArgs args;
    parseCommandLine(words, args);
    return args;
  });
}

// Runs `work` on a thread of its own with the GIL released, so that other Python threads run,
// while this thread checks for signals every 50 ms: a Ctrl-C (KeyboardInterrupt, or whatever a
// Python signal handler raises) sets `stop`, which ends the work after the tiles in flight. The
// work's result, and the Python error the signal raised, if any, for the caller to raise.
template <class Result>
struct Interruptible {
  Result result;
  std::optional<py::error_already_set> signal;
};
template <class Work>
auto runReleasingGil(Work work, std::atomic<bool>& stop) -> Interruptible<decltype(work())> {
  std::optional<py::error_already_set> signal;
  std::future<decltype(work())> done = std::async(std::launch::async, std::move(work));
  {
    py::gil_scoped_release release;
    while (done.wait_for(std::chrono::milliseconds(50)) != std::future_status::ready) {
      py::gil_scoped_acquire acquire;
      if (!signal && PyErr_CheckSignals() != 0) {
        signal.emplace();  // takes the error PyErr_CheckSignals set
        stop = true;
      }
    }
  }
  return {done.get(), std::move(signal)};
}

// A loaded scene and its render-time scene, whose ray-query structure every render of it shares
// (RenderScene's sharing constructor: the study's way).
struct PyScene {
  std::shared_ptr<const RenderScene> base;
  const Scene& scene() const { return base->scene(); }
};

// A scene in the scene format given as a Python dict: the JSON text for the name "<dict>", every
// other file (meshes, textures) from the disk, relative to the current directory.
class DictFileSource : public FileSource {
 public:
  static constexpr const char* kName = "<dict>";
  explicit DictFileSource(std::string json) : json_(std::move(json)) {}
  std::string read(const std::string& path) const override {
    return path == kName ? json_ : DiskFileSource().read(path);
  }

 private:
  std::string json_;
};

PyScene pyLoad(const py::object& scene) {
  std::optional<std::string> json;
  std::string path;
  if (py::isinstance<py::dict>(scene))
    json = py::str(py::module_::import("json").attr("dumps")(scene));
  else if (py::isinstance<py::str>(scene) || py::hasattr(scene, "__fspath__"))
    path = py::str(py::module_::import("os").attr("fspath")(scene));
  else
    throw py::type_error("strata.load: a scene is a built-in name, a path or a dict, got " +
                         std::string(py::repr(scene)));
  py::gil_scoped_release release;
  try {
    Scene loaded = json ? loadScene(DictFileSource(*json), DictFileSource::kName)
                        : loadSceneByPathOrName(path);
    const Settings defaults = resolveSettings(loaded, RenderArgs{});
    return {std::make_shared<const RenderScene>(std::move(loaded), defaults)};
  } catch (const InputError& e) {
    throw SceneError(e.what());
  }
}

PyScene sceneOf(const py::object& scene) {
  if (py::isinstance<PyScene>(scene)) return scene.cast<PyScene>();
  return pyLoad(scene);
}

// A rendered (or read, or made) image: `image` holds the pixels the numpy views look at.
struct PyImage {
  Image image;
  double seconds = 0;
};

py::object metadataValue(const MetadataValue& v) {
  return std::visit([](const auto& x) -> py::object { return py::cast(x); }, v);
}

// A view of `pixels` (3 floats a pixel, row 0 at the top) as an H×W×3 array that keeps `owner`
// alive: no copy.
py::array pixelsOf(const py::object& owner, std::vector<float>& pixels, int width, int height) {
  const py::ssize_t w = width, h = height, f = sizeof(float);
  return py::array_t<float>({h, w, py::ssize_t(3)}, {w * 3 * f, 3 * f, f}, pixels.data(), owner);
}

std::vector<float> floatsOf(const py::array& array, int& width, int& height, const char* what) {
  const auto a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(array);
  if (!a || a.ndim() != 3 || a.shape(2) != 3)
    throw py::value_error(std::string(what) + ": must be an H×W×3 array of numbers");
  height = int(a.shape(0)), width = int(a.shape(1));
  return std::vector<float>(a.data(), a.data() + a.size());
}

PyImage imageOf(const py::object& image) {
  if (py::isinstance<PyImage>(image)) return image.cast<PyImage>();
  const std::string path = py::str(py::module_::import("os").attr("fspath")(image));
  py::gil_scoped_release release;
  try {
    return {readExr(path), 0};
  } catch (const InputError& e) {
    throw py::value_error(e.what());
  }
}

py::object pyRender(const py::object& sceneArg, const py::kwargs& kwargs) {
  const auto start = std::chrono::steady_clock::now();
  // The positional only fills the command's required SCENE; the scene itself is loaded here.
  const CommandArgs parsed =
      parseKeywords("render", {"scene"}, kwargs, kNotRenderKeywords, "strata.render");
  const RenderArgs& args = parsed.render;
  const PyScene scene = sceneOf(sceneArg);
  const Settings settings =
      checkedAs("render", [&] { return resolveSettings(scene.scene(), args); });
  std::atomic<bool> stop{false};
  const RenderControl control = renderControl(args, start, &stop);
  auto rendered = runReleasingGil(
      [&] {
        const RenderScene rs(*scene.base, settings);
        RenderResult r = renderImage(rs, args, Film(settings.width, settings.height), control);
        printWarnings(rs, r, args);
        return r;
      },
      stop);
  py::object image =
      py::cast(PyImage{std::move(rendered.result.image), rendered.result.stats.seconds});
  if (rendered.signal) {
    if (!rendered.signal->matches(PyExc_KeyboardInterrupt)) throw std::move(*rendered.signal);
    // The partial image rides on the exception: its spp is what every pixel reached.
    const py::object interrupted =
        py::module_::import("strata._core")
            .attr("RenderInterrupted")(
                "the render was interrupted at " + std::to_string(rendered.result.stats.spp) +
                " spp; the image of the samples so far is the exception's .image");
    interrupted.attr("image") = image;
    PyErr_SetObject(interrupted.get_type().ptr(), interrupted.ptr());
    throw py::error_already_set();
  }
  return image;
}

py::list pyMc(const std::string& experiment, const py::kwargs& kwargs) {
  const McArgs args = parseKeywords("mc", {experiment}, kwargs, {"output", "csv"}, "strata.mc").mc;
  const McExperiment e = [&] {
    py::gil_scoped_release release;
    return runMcExperiment(args.experiment, args.samples, args.seed);
  }();
  py::list rows;
  for (const McEstimatorResult& r : e.estimators) {
    py::dict row;
    row["experiment"] = e.name;
    row["estimator"] = r.name;
    row["truth"] = e.truth;
    row["mean"] = r.mean;
    row["standard_error"] = r.standardError();
    row["variance"] = r.variance;
    row["variance_error"] = r.varianceError;
    row["theory_mean"] = r.theoryMean;
    row["theory_variance"] = r.theoryVariance;
    row["cost"] = r.cost;
    row["samples"] = r.samples;
    rows.append(row);
  }
  return rows;
}

py::list pyVerify(const py::object& sceneArg, const py::kwargs& kwargs) {
  const VerifyArgs args =
      parseKeywords("verify", {"scene"}, kwargs, {"inject-bias"}, "strata.verify").verify;
  const PyScene scene = sceneOf(sceneArg);
  const VerifyPlan plan = checkedAs("verify", [&] { return verifyPlan(scene.scene(), args); });
  // renderVerification has no stop: a Ctrl-C is raised when its renders are done.
  std::atomic<bool> unused{false};
  auto run = runReleasingGil(
      [&] {
        const VerifyRenders renders = renderVerification(scene.scene(), plan);
        return std::pair(
            renders.techniqueSeconds,
            judgeVerification(verifyCandidates(plan, renders), {args.block, args.alpha}));
      },
      unused);
  if (run.signal) throw std::move(*run.signal);
  const auto& [seconds, result] = run.result;
  py::list rows;
  for (size_t i = 0; i < result.techniques.size(); ++i) {
    const TechniqueVerdict& v = result.techniques[i];
    py::dict row;
    row["technique"] = v.label;
    row["verdict"] = verdictName(v.verdict);
    row["conclusive_blocks"] = v.conclusiveBlocks;
    row["cross_checked_blocks"] = v.crossCheckedBlocks;
    row["inconclusive_blocks"] = v.inconclusiveBlocks;
    row["worst_z"] = v.worst.z;
    row["image_z"] = py::make_tuple(v.imageZ[0], v.imageZ[1], v.imageZ[2]);
    row["threshold"] = result.threshold;
    row["image_threshold"] = result.pooledThreshold;
    row["reference_spp_needed"] = v.referenceSppNeeded;
    row["spp_needed"] = v.sppNeeded;
    row["spp"] = plan.techniques[i].settings.spp * plan.techniques[i].replicates;
    row["replicates"] = plan.techniques[i].replicates;
    row["seconds"] = seconds[i];
    rows.append(row);
  }
  return rows;
}

// The study engine of `strata study` itself, which writes DIR/results.csv (read into rows by
// strata.study, python/strata/__init__.py). Its SignalGuard is the command's: while it runs, a
// Ctrl-C keeps the finished rows, as on the command line.
void pyStudy(const std::string& scene, const py::kwargs& kwargs) {
  StudyArgs args = parseKeywords("study", {scene}, kwargs, {}, "strata.study").study;
  args.commandLine = "strata.study(" + std::string(py::repr(py::str(scene))) + ", …) from Python";
  auto run = runReleasingGil(
      [&] {
        try {
          return std::pair(studyCommand(args), std::string());
        } catch (const InputError& e) {
          return std::pair(kExitBadInput, std::string(e.what()));
        }
      },
      gStopRequested);
  if (run.signal) throw std::move(*run.signal);
  const auto& [code, error] = run.result;
  if (code == kExitBadInput) throw py::value_error(inKeywords(error, "study"));
  if (code == kExitInterrupted) {
    PyErr_SetString(PyExc_KeyboardInterrupt,
                    "the study was interrupted; its finished rows are kept");
    throw py::error_already_set();
  }
}

py::dict pyCompare(const py::object& testArg, const py::object& referenceArg) {
  const PyImage test = imageOf(testArg), reference = imageOf(referenceArg);
  ImageComparison c;
  try {
    c = compareWithHonestZ(test.image, reference.image);
  } catch (const InputError& e) {
    throw py::value_error(e.what());
  }
  py::dict out;
  out["mse"] = c.mse;
  out["rel_mse"] = c.relMse;
  out["bias"] = py::make_tuple(c.bias[0], c.bias[1], c.bias[2]);
  out["z"] = c.hasZ ? py::object(py::make_tuple(c.z[0], c.z[1], c.z[2])) : py::none();
  const DebiasedError d = debiasedError(test.image, reference.image);
  out["debiased_mse"] = d.mse;
  out["debiased_rel_mse"] = d.relMse;
  return out;
}

}  // namespace
}  // namespace strata

PYBIND11_MODULE(_core, m) {
  using namespace strata;
  m.doc() = "strata's C++ library; see the package strata";
  py::register_exception<SceneError>(m, "SceneError", PyExc_ValueError);
  static py::exception<RenderInterruptedTag> renderInterrupted(m, "RenderInterrupted",
                                                               PyExc_KeyboardInterrupt);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

  py::class_<PyScene>(m, "Scene")
      .def_property_readonly("name", [](const PyScene& s) { return s.scene().name; })
      .def_property_readonly("width", [](const PyScene& s) { return s.scene().settings.width; })
      .def_property_readonly("height", [](const PyScene& s) { return s.scene().settings.height; })
      .def_property_readonly("triangles", [](const PyScene& s) { return s.scene().mesh.size(); })
      .def_property_readonly("warnings", [](const PyScene& s) { return s.scene().warnings; })
      .def("__repr__", [](const PyScene& s) {
        return "<strata.Scene " + s.scene().name + ", " + std::to_string(s.scene().mesh.size()) +
               " triangles>";
      });

  py::class_<PyImage>(m, "Image")
      .def(py::init([](const py::array& rgb, const std::optional<py::array>& variance,
                       const std::optional<py::dict>& metadata) {
             PyImage out;
             out.image.rgb = floatsOf(rgb, out.image.width, out.image.height, "rgb");
             if (variance) {
               int w = 0, h = 0;
               out.image.variance = floatsOf(*variance, w, h, "variance");
               if (w != out.image.width || h != out.image.height)
                 throw py::value_error("variance: must have the shape of rgb");
             }
             if (metadata)
               for (const auto& [key, value] : *metadata) {
                 if (py::isinstance<py::bool_>(value))
                   out.image.metadata[py::str(key)] =
                       std::string(value.cast<bool>() ? "true" : "false");
                 else if (py::isinstance<py::int_>(value))
                   out.image.metadata[py::str(key)] = value.cast<int>();
                 else if (py::isinstance<py::float_>(value))
                   out.image.metadata[py::str(key)] = value.cast<float>();
                 else
                   out.image.metadata[py::str(key)] = std::string(py::str(value));
               }
             return out;
           }),
           py::arg("rgb"), py::arg("variance") = py::none(), py::arg("metadata") = py::none())
      .def_property_readonly("width", [](const PyImage& i) { return i.image.width; })
      .def_property_readonly("height", [](const PyImage& i) { return i.image.height; })
      .def_property_readonly("rgb",
                             [](py::object self) {
                               PyImage& i = self.cast<PyImage&>();
                               return pixelsOf(self, i.image.rgb, i.image.width, i.image.height);
                             })
      .def_property_readonly("variance",
                             [](py::object self) -> py::object {
                               PyImage& i = self.cast<PyImage&>();
                               if (i.image.variance.empty()) return py::none();
                               return pixelsOf(self, i.image.variance, i.image.width,
                                               i.image.height);
                             })
      .def_property_readonly("spp",
                             [](const PyImage& i) -> py::object {
                               const auto spp = i.image.metadata.find("spp");
                               return spp == i.image.metadata.end() ? py::none()
                                                                    : metadataValue(spp->second);
                             })
      .def_property_readonly("seconds", [](const PyImage& i) { return i.seconds; })
      .def_property_readonly("metadata",
                             [](const PyImage& i) {
                               py::dict d;
                               for (const auto& [key, value] : i.image.metadata)
                                 d[py::str(key)] = metadataValue(value);
                               return d;
                             })
      .def(
          "save",
          [](const PyImage& i, const py::object& path, const py::kwargs& kwargs) {
            const std::string file = py::str(py::module_::import("os").attr("fspath")(path));
            std::set<std::string> excluded;
            for (const CommandOption& o : commandOptions("render"))
              if (o.name != "exposure" && o.name != "tone-map") excluded.insert(o.name);
            const DisplayTransform display =
                parseKeywords("render", {"scene"}, kwargs, excluded, "Image.save").render.display;
            py::gil_scoped_release release;
            writeImage(i.image, file, display);
          },
          py::arg("path"))
      .def("__repr__", [](const PyImage& i) {
        return "<strata.Image " + std::to_string(i.image.width) + "x" +
               std::to_string(i.image.height) + ">";
      });

  m.def("load", &pyLoad, py::arg("scene"));
  m.def("render", &pyRender, py::arg("scene"));
  m.def(
      "read_exr", [](const py::object& path) { return imageOf(path); }, py::arg("path"));
  m.def("compare", &pyCompare, py::arg("test"), py::arg("reference"));
  m.def("mc", &pyMc, py::arg("experiment"));
  m.def("verify", &pyVerify, py::arg("scene"));
  m.def("_study", &pyStudy, py::arg("scene"));
  m.def("_add_script_place", &addScriptPlace, py::arg("directory"));
  m.def("render_keywords", [] {
    std::vector<std::string> out;
    const std::vector<CommandOption> options = commandOptions("render");
    for (const CommandOption& o : options)
      if (!kNotRenderKeywords.count(o.name) && !isNegation(options, o.name))
        out.push_back(keywordOf(o.name));
    return out;
  });
  m.def("command_options", [](const std::string& command) {
    std::vector<std::string> out;
    for (const CommandOption& o : commandOptions(command)) out.push_back(keywordOf(o.name));
    return out;
  });
}
