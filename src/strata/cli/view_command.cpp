#include "strata/cli/view_command.h"

#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "strata/core/error.h"

namespace strata {

void addViewCommand(CLI::App& app, ViewArgs& args) {
  CLI::App* view = app.add_subcommand(
      "view",
      "open a window that renders the scene progressively and switches techniques live (keys: "
      "press h in the window); needs a display");
  view->add_option("scene", args.render.scene,
                   "scene file (.json) or built-in scene name (see 'strata scenes')")
      ->required();
  view->add_option("-o,--output", args.render.outputs,
                   "the images the save key (F12 or Ctrl-S) writes, by extension as render's "
                   "(.exr with every setting as metadata, .png as shown, .pfm); in split view "
                   "technique B's get -b before the extension. Default: out/NAME-view.exr and "
                   "out/NAME-view.png");
  addImageOptions(view, args.render,
                  "stop accumulating at this many samples per pixel (default: never; the "
                  "zsobol and stratified samplers need it, as they fix their spp in advance)");
  view->add_option("--split", args.split,
                   "start in split view with technique B given as render switches in one "
                   "argument, e.g. --split '--integrator bsdf' (left: the command line's "
                   "technique, right: B; each gets the same render time)");
  view->add_option("--reference", args.reference,
                   "a reference EXR of the same scene and film: relMSE against it in the title, "
                   "and the error map (key e)");
  view->add_flag("--timings", args.timings,
                 "print, for every change that restarts the render, the milliseconds from the "
                 "input event to the first tiles of the new settings on screen and to their "
                 "first full frame");
}

int viewCommand(ViewArgs& args, char** argv, ViewRunner runner) {
  auto set = [](const char* name) {
    const char* value = std::getenv(name);
    return value && *value;
  };
  if (!set("DISPLAY") && !set("WAYLAND_DISPLAY"))
    throw InputError("strata view", "",
                     "no display: neither DISPLAY nor WAYLAND_DISPLAY is set (the viewer opens a "
                     "window; render writes images without one)");
  if (runner) return runner(args);
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  const std::filesystem::path viewer = exe.parent_path() / "strata-view";
  if (ec) throw InputError("strata view", "", "cannot find this binary (/proc/self/exe)");
  execv(viewer.c_str(), argv);
  throw InputError(viewer.string(), "",
                   std::string("cannot run the viewer: ") + std::strerror(errno) +
                       " (it is built and installed beside strata)");
}

}  // namespace strata
