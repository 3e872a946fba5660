// `strata view SCENE [render switches]` — the live viewer (issue 26). Its options are defined here,
// so `strata view --help`, the man page and the completions know them, and both processes parse
// them alike; the window itself is another program, strata-view (src/strata/view/), which alone
// links against a display library (SDL2): strata checks the display and execs strata-view from
// beside itself (bin/ in the build tree and the installed prefix alike), which parses the same
// command line through runCli and runs the viewer.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "strata/cli/cli.h"
#include "strata/cli/render_command.h"

namespace strata {

struct ViewArgs {
  // SCENE, the film, --spp (where accumulation stops), the techniques, the window's starting
  // exposure and tone curve, --seed, --threads, and the images the save key writes (-o).
  RenderArgs render;
  std::string split;      // technique B's flags: starts in split view
  std::string reference;  // an EXR: relMSE in the title, the error map
  bool timings = false;   // print each restart's key-to-screen latency
};

void addViewCommand(CLI::App& app, ViewArgs& args);

// Without a display (neither DISPLAY nor WAYLAND_DISPLAY set): InputError. Then `runner` if given,
// else exec strata-view from this binary's directory with the same arguments (argv).
int viewCommand(ViewArgs& args, char** argv, ViewRunner runner);

}  // namespace strata
