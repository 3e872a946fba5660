#include "strata/cli/progress.h"

#include <fmt/core.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <string>

namespace strata {

ProgressReporter::Mode ProgressReporter::modeFor(bool quiet) {
  if (quiet) return Mode::Quiet;
  return isatty(STDERR_FILENO) ? Mode::Bar : Mode::Lines;
}

ProgressReporter::ProgressReporter(const RenderProgress& progress, Mode mode)
    : progress_(progress), mode_(mode), start_(std::chrono::steady_clock::now()) {
  if (mode_ != Mode::Quiet) thread_ = std::thread([this] { run(); });
}

ProgressReporter::~ProgressReporter() {
  if (!thread_.joinable()) return;
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
  print(true);
}

void ProgressReporter::run() {
  const auto interval =
      mode_ == Mode::Bar ? std::chrono::milliseconds(200) : std::chrono::seconds(10);
  std::unique_lock lock(mutex_);
  while (!wake_.wait_for(lock, interval, [this] { return stop_; })) print(false);
}

std::string progressText(const RenderProgress& progress, double elapsed, double* fraction) {
  const double done = static_cast<double>(progress.samplesDone.load());
  const double total = static_cast<double>(std::max<uint64_t>(progress.samplesTotal, 1));
  const double rate = elapsed > 0 ? done / elapsed : 0;
  // A budgeted render ends at the budget or at its spp, whichever comes first: progress is the
  // larger of the two fractions, and the ETA the sooner end.
  const double budget = progress.timeBudgetSeconds;
  const double sampleFraction = std::min(1.0, done / total);
  *fraction =
      budget > 0 ? std::max(sampleFraction, std::min(1.0, elapsed / budget)) : sampleFraction;
  double eta = rate > 0 ? (total - done) / rate : 0;
  if (budget > 0) eta = std::min(eta, std::max(0.0, budget - elapsed));
  const std::string time = budget > 0 ? fmt::format("{:.1f}s of {:.1f}s budget  {} spp", elapsed,
                                                    budget, progress.sppDone.load())
                                      : fmt::format("{:.1f}s elapsed", elapsed);
  return fmt::format("{:5.1f}%  {}  ETA {:.1f}s  {:.2f} M samples/s", 100 * *fraction, time, eta,
                     rate * 1e-6);
}

std::string progressBarLine(const std::string& text, double fraction, int columns) {
  constexpr int kWidest = 30;
  const int room = columns - 1 - int(text.size()) - 3;  // "[", "] " around the bar
  const int width = std::min(kWidest, room);
  if (width < 5) return text.substr(0, size_t(std::max(0, columns - 1)));
  const int filled = static_cast<int>(std::clamp(fraction, 0.0, 1.0) * width);
  return fmt::format("[{}{}] {}", std::string(filled, '#'), std::string(width - filled, '.'), text);
}

void ProgressReporter::print(bool final) {
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  double fraction = 0;
  const std::string text = progressText(progress_, elapsed, &fraction);
  if (mode_ == Mode::Bar) {
    winsize size{};
    const int columns =
        ioctl(STDERR_FILENO, TIOCGWINSZ, &size) == 0 && size.ws_col > 0 ? size.ws_col : 80;
    // \r and the erase-to-end-of-line: a shorter line leaves no tail of the last one.
    fmt::print(stderr, "\r{}\x1b[K", progressBarLine(text, fraction, columns));
    if (final) fmt::print(stderr, "\n");
  } else if (!final) {
    fmt::print(stderr, "progress: {}\n", text);
  }
  std::fflush(stderr);
}

}  // namespace strata
