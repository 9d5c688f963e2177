#pragma once
// Logging goes through spdlog; one logger, configured once by the app.
#include <memory>
#include <string>

#include <spdlog/spdlog.h>

namespace tnm {

// level: trace, debug, info, warn, error, off. Messages go to stderr.
void init_logging(const std::string& level);

// The formatter init_logging gives the logger: "[level] [scope] message".
std::unique_ptr<spdlog::formatter> make_log_formatter();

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
