#pragma once
// Wall-clock stage timer and peak resident memory (getrusage).
#include <chrono>
#include <cstddef>

namespace tnm {

class Timer {
 public:
  Timer() : start_(std::chrono::steady_clock::now()) {}
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  void reset() { start_ = std::chrono::steady_clock::now(); }

 private:
  std::chrono::steady_clock::time_point start_;
};

// Peak resident set size of this process so far, in bytes.
std::size_t peak_rss_bytes();

}  // namespace tnm
