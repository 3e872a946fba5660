// SIGINT / SIGTERM while a command works: the first asks it to stop after the tiles in flight
// (`render` then writes the image of the samples so far; `study` keeps the rows it finished); the
// second exits at once with code 130 — every output is written to a temporary file and renamed,
// so even then no half-written file is left behind.
#pragma once

#include <atomic>
#include <csignal>

namespace strata {

// Set by the first signal while a SignalGuard lives; RenderControl::stop points here.
extern std::atomic<bool> gStopRequested;

class SignalGuard {
 public:
  SignalGuard();
  ~SignalGuard();
  SignalGuard(const SignalGuard&) = delete;
  SignalGuard& operator=(const SignalGuard&) = delete;

 private:
  struct sigaction previousInt_ {};
  struct sigaction previousTerm_ {};
};

}  // namespace strata
