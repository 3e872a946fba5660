#include "strata/cli/signals.h"

#include <unistd.h>

#include "strata/cli/cli.h"

namespace strata {

std::atomic<bool> gStopRequested{false};

namespace {

// The live guard's temporary files; set before its handler is installed, read only by it.
std::atomic<const std::vector<std::string>*> gTemporaries{nullptr};

void onSignal(int) {
  if (!gStopRequested.exchange(true)) return;
  if (const std::vector<std::string>* files = gTemporaries.load())
    for (const std::string& file : *files) unlink(file.c_str());
  _exit(kExitInterrupted);
}

}  // namespace

SignalGuard::SignalGuard(std::vector<std::string> temporaries)
    : temporaries_(std::move(temporaries)) {
  gStopRequested = false;
  gTemporaries = &temporaries_;
  struct sigaction action {};
  action.sa_handler = onSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, &previousInt_);
  sigaction(SIGTERM, &action, &previousTerm_);
}

SignalGuard::~SignalGuard() {
  sigaction(SIGINT, &previousInt_, nullptr);
  sigaction(SIGTERM, &previousTerm_, nullptr);
  gTemporaries = nullptr;
}

}  // namespace strata
