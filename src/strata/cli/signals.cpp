#include "strata/cli/signals.h"

#include <unistd.h>

#include "strata/cli/cli.h"

namespace strata {

std::atomic<bool> gStopRequested{false};

namespace {
void onSignal(int) {
  if (gStopRequested.exchange(true)) _exit(kExitInterrupted);
}
}  // namespace

SignalGuard::SignalGuard() {
  gStopRequested = false;
  struct sigaction action {};
  action.sa_handler = onSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, &previousInt_);
  sigaction(SIGTERM, &action, &previousTerm_);
}

SignalGuard::~SignalGuard() {
  sigaction(SIGINT, &previousInt_, nullptr);
  sigaction(SIGTERM, &previousTerm_, nullptr);
}

}  // namespace strata
