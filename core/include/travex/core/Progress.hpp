#pragma once
// Progress on stderr for long work: shown when enabled (stderr is a terminal or --progress).

#include <chrono>
#include <cstdio>
#include <string>
#include <utility>

namespace travex {

/// Prints "label: done/total" on stderr at most a few times a second, then one last line that
/// says how the work ended: "label: done" from finish(), another outcome from finish(outcome),
/// "label: stopped" when it is destroyed unfinished (an exception, an early return): never
/// "done" for work that did not complete. Disabled = silent; nothing is printed at the end of a
/// bar that never printed an update.
class Progress {
 public:
  Progress(std::string label, double total, bool enabled)
      : label_(std::move(label)), total_(total), enabled_(enabled) {}
  ~Progress() { finish("stopped"); }
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  /// Reports `done` of `total` (same unit as the constructor's total).
  void update(double done) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    if (printed_ && now - last_ < std::chrono::milliseconds(250)) return;
    last_ = now;
    printed_ = true;
    if (total_ > 0)
      std::fprintf(stderr, "\r%s: %.0f%%   ", label_.c_str(), 100.0 * done / total_);
    else
      std::fprintf(stderr, "\r%s: %.0f   ", label_.c_str(), done);
    std::fflush(stderr);
  }
  /// Ends the bar's line with "label: `outcome`" (nothing when no update printed since the last
  /// finish).
  void finish(const std::string& outcome = "done") {
    if (enabled_ && printed_) {
      std::fprintf(stderr, "\r%s: %s        \n", label_.c_str(), outcome.c_str());
      std::fflush(stderr);
    }
    printed_ = false;
  }

 private:
  std::string label_;
  double total_;
  bool enabled_;
  bool printed_ = false;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace travex
