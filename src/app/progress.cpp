#include "app/progress.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace tnm {

ProgressDisplay::ProgressDisplay(const std::string& mode) : start_(std::chrono::steady_clock::now()) {
  if (mode == "plain")
    mode_ = Mode::plain;
  else if (mode == "auto")
    mode_ = isatty(fileno(stderr)) ? Mode::bar : Mode::plain;
}

ProgressDisplay::~ProgressDisplay() {
  if (drawn_) std::fputc('\n', stderr);
}

int ProgressDisplay::callback(double complete, const char* message, void* data) {
  static_cast<ProgressDisplay*>(data)->show(complete, message);
  return 1;
}

void ProgressDisplay::show(double complete, const char* message) {
  complete = std::clamp(complete, 0.0, 1.0);
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const std::string eta =
      complete > 0 && complete < 1 ? fmt::format("ETA {:.0f} s", elapsed * (1 - complete) / complete) : "";
  if (mode_ == Mode::plain) {
    const int decile = static_cast<int>(std::floor(complete * 10));
    if (decile == last_decile_) return;
    last_decile_ = decile;
    std::fprintf(stderr, "progress %3d%%  %s  %.1f s  %s\n", decile * 10, message, elapsed, eta.c_str());
    return;
  }
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(std::lround(complete * kWidth));
  std::fprintf(stderr, "\r[%s%s] %3.0f%%  %s  %s\x1b[K", std::string(filled, '#').c_str(),
               std::string(kWidth - filled, '.').c_str(), complete * 100, message, eta.c_str());
  std::fflush(stderr);
  drawn_ = true;
}

}  // namespace tnm
