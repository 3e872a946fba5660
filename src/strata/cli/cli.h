// The strata command line. runCli is main() minus the process: tests call it in-process.
// Exit codes: 0 success, 1 internal error, 2 bad input (one line on stderr naming file and place).
#pragma once

namespace strata {

inline constexpr int kExitOk = 0;
inline constexpr int kExitInternal = 1;
inline constexpr int kExitBadInput = 2;

int runCli(int argc, char** argv);

}  // namespace strata
