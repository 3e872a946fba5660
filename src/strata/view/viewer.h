// `strata view`'s window loop: keys switch techniques (help: h), the mouse moves the camera, a
// ViewSession renders, and the window shows the mean tone-mapped exactly as a PNG of it would be.
#pragma once

#include "strata/cli/view_command.h"

namespace strata {

// Exit codes as the CLI's: 0 when the window is closed (or Esc), 130 on SIGINT/SIGTERM; bad
// input throws InputError.
int runViewer(ViewArgs& args);

}  // namespace strata
