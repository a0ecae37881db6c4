#pragma once
// Progress on stderr for long work: shown when enabled (stderr is a terminal or --progress).

#include <chrono>
#include <cstdio>
#include <string>

namespace travex {

/// Prints "label: done/total" on stderr at most a few times a second. Disabled = silent.
class Progress {
 public:
  Progress(std::string label, double total, bool enabled)
      : label_(std::move(label)), total_(total), enabled_(enabled) {}
  ~Progress() { finish(); }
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
  void finish() {
    if (enabled_ && printed_) std::fprintf(stderr, "\r%s: done        \n", label_.c_str());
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
