#include "progress.hpp"

#include <unistd.h>
#include <cstdio>

namespace leapcast::app {

Progress::Progress(bool quiet)
    : quiet_(quiet), tty_(::isatty(STDERR_FILENO) != 0), start_(std::chrono::steady_clock::now()) {}

void Progress::update(const std::string& stage, double fraction) {
  if (quiet_) return;
  if (stage != stage_) {
    if (tty_ && !stage_.empty()) std::fputc('\n', stderr);
    stage_ = stage;
    last_percent_ = -1;
    start_ = std::chrono::steady_clock::now();
  }
  const int percent = fraction <= 0 ? 0 : (fraction >= 1 ? 100 : int(fraction * 100.0));
  // Without a terminal only quarter marks are printed, so logs stay readable.
  if (percent == last_percent_ || (!tty_ && percent % 25 != 0)) return;
  last_percent_ = percent;
  if (tty_) {
    const int width = 30, filled = percent * width / 100;
    std::fprintf(stderr, "\r%-22s [%.*s%*s] %3d%%", stage.c_str(), filled,
                 "##############################", width - filled, "", percent);
  } else {
    std::fprintf(stderr, "%s: %d%%\n", stage.c_str(), percent);
  }
  std::fflush(stderr);
}

void Progress::finish(const std::string& stage) {
  if (quiet_) return;
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  if (tty_ && stage == stage_) std::fputc('\n', stderr);
  std::fprintf(stderr, "%s: done in %.2f s\n", stage.c_str(), s);
  stage_.clear();
  start_ = std::chrono::steady_clock::now();
}

}  // namespace leapcast::app
