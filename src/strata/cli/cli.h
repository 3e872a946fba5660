// The strata command line. runCli is main() minus the process: tests call it in-process.
// Exit codes: 0 success, 1 internal error or a failed `strata verify`, 2 bad input (one line on
// stderr naming file and place), 3 an inconclusive `strata verify` (nothing failed, something
// unresolved), 130 interrupted (the image of the samples so far is written).
#pragma once

#include <chrono>

namespace strata {

inline constexpr int kExitOk = 0;
inline constexpr int kExitInternal = 1;
inline constexpr int kExitVerifyFailed = 1;  // a technique failed its z-test (strata verify)
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitVerifyInconclusive = 3;  // nothing failed, some blocks unresolved
inline constexpr int kExitInterrupted = 130;       // 128 + SIGINT, the shell's convention

// When this process began — its exec, before the dynamic loader and static initialisers, which
// take tens of milliseconds that a --time-budget must count too. Read from Linux's
// /proc/self/stat (in clock ticks, so up to one tick early); now() where that cannot be read.
std::chrono::steady_clock::time_point processStartTime();

// Runs `strata view` in this process: strata-view's main passes it (cli/view_command.h); strata's
// own main does not, and `strata view` then execs strata-view.
struct ViewArgs;
using ViewRunner = int (*)(ViewArgs& args);

// `start`: when the run began, from which --time-budget and the stats' total_seconds count (main
// passes processStartTime(); a test calling in-process, the call's own time).
int runCli(int argc, char** argv,
           std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now(),
           ViewRunner view = nullptr);

}  // namespace strata
