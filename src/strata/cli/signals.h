// SIGINT / SIGTERM while a command works: the first asks it to stop after the tiles in flight
// (`render` then writes the image of the samples so far; `study` keeps the rows it finished); the
// second exits at once with code 130 — every output is written to a temporary file and renamed,
// so even then no half-written file is left behind, and the temporary files the guard was given
// (the outputs' temporaryPathFor names) are removed before it exits.
#pragma once

#include <atomic>
#include <csignal>
#include <string>
#include <vector>

namespace strata {

// Set by the first signal while a SignalGuard lives; RenderControl::stop points here.
extern std::atomic<bool> gStopRequested;

class SignalGuard {
 public:
  // `temporaries`: files the second signal removes (unlink(2) is async-signal-safe).
  explicit SignalGuard(std::vector<std::string> temporaries = {});
  ~SignalGuard();
  SignalGuard(const SignalGuard&) = delete;
  SignalGuard& operator=(const SignalGuard&) = delete;

 private:
  std::vector<std::string> temporaries_;
  struct sigaction previousInt_ {};
  struct sigaction previousTerm_ {};
};

}  // namespace strata
