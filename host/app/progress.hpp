// Progress on a terminal for long work (prep, phantoms, fly-throughs).
#pragma once

#include <chrono>
#include <string>

namespace leapcast::app {

// Draws "stage [#####     ] 42%" on stderr, redrawn in place when stderr is a terminal and as a
// few plain lines otherwise (so CI logs stay short). finish() prints the elapsed time.
class Progress {
 public:
  explicit Progress(bool quiet = false);
  void update(const std::string& stage, double fraction);
  void finish(const std::string& stage);

 private:
  bool quiet_;
  bool tty_;
  std::string stage_;
  int last_percent_ = -1;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace leapcast::app
