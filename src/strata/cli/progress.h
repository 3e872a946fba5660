// Progress on stderr while rendering: a live bar (percent, elapsed, ETA, M samples/s) when stderr
// is a terminal, a plain line every few seconds otherwise (logs, CI), nothing when quiet. A render
// with a time budget shows its progress through the budget and the spp reached so far.
#pragma once

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

#include "strata/driver/renderer.h"

namespace strata {

// The progress line after `elapsed` seconds (percent, time, ETA, rate), and the fraction done.
std::string progressText(const RenderProgress& progress, double elapsed, double* fraction);

// The bar's line, `[###...] text`, fitted to a terminal of `columns` (issue 23: at 60 columns a
// line longer than the terminal wrapped, and every redraw added a line): the bar narrows first,
// down to nothing, then the text is cut. Never longer than columns - 1 (the cursor's cell).
std::string progressBarLine(const std::string& text, double fraction, int columns);

class ProgressReporter {
 public:
  enum class Mode { Quiet, Bar, Lines };
  static Mode modeFor(bool quiet);  // Bar if stderr is a terminal

  ProgressReporter(const RenderProgress& progress, Mode mode);
  ~ProgressReporter();  // stops the display thread and ends the bar's line

 private:
  void run();
  void print(bool final);

  const RenderProgress& progress_;
  Mode mode_;
  std::chrono::steady_clock::time_point start_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace strata
