#pragma once
// Logging goes through spdlog; one logger, configured once by the app.
#include <string>

#include <spdlog/spdlog.h>

namespace tnm {

// level: trace, debug, info, warn, error, off. Messages go to stderr.
void init_logging(const std::string& level);

// Names the unit of work (a tile "tile 3_1", a border "border V_2_0") in every log line
// written by this thread while the scope lives, whatever module writes it: the logger's
// pattern prints "[<tag>] " before the message. Scopes nest (the inner tag wins).
class LogScope {
 public:
  explicit LogScope(std::string tag);
  ~LogScope();
  LogScope(const LogScope&) = delete;
  LogScope& operator=(const LogScope&) = delete;
  // The innermost tag of this thread ("" outside any scope).
  static const std::string& current();

 private:
  std::string previous_;
};

}  // namespace tnm
