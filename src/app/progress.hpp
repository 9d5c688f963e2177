#pragma once
// The CLI's progress displays for core/progress.hpp: a one-line terminal bar with tiles
// done, cells/s and ETA (redrawn in place on stderr), or plain lines every 10 % for logs
// and CI. `auto` picks the bar when stderr is a terminal.
#include <chrono>
#include <string>

#include "core/progress.hpp"

namespace tnm {

class ProgressDisplay {
 public:
  // mode: "auto", "plain" or "none".
  explicit ProgressDisplay(const std::string& mode);
  ~ProgressDisplay();
  Progress progress() {
    return mode_ == Mode::none ? Progress{} : Progress{&ProgressDisplay::callback, this};
  }

 private:
  enum class Mode { none, plain, bar };
  static int callback(double complete, const char* message, void* data);
  void show(double complete, const char* message);

  Mode mode_ = Mode::none;
  std::chrono::steady_clock::time_point start_;
  int last_decile_ = -1;
  bool drawn_ = false;
};

}  // namespace tnm
