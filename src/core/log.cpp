#include "core/log.hpp"

#include <spdlog/pattern_formatter.h>
#include <spdlog/sinks/stdout_color_sinks.h>

#include "core/error.hpp"

namespace tnm {
namespace {

thread_local std::string t_scope;

// "%*" in the pattern: "[tile 3_1] " inside a LogScope, nothing outside.
class ScopeFlag : public spdlog::custom_flag_formatter {
 public:
  void format(const spdlog::details::log_msg&, const std::tm&, spdlog::memory_buf_t& dest) override {
    if (t_scope.empty()) return;
    dest.push_back('[');
    dest.append(t_scope.data(), t_scope.data() + t_scope.size());
    dest.push_back(']');
    dest.push_back(' ');
  }
  std::unique_ptr<custom_flag_formatter> clone() const override { return std::make_unique<ScopeFlag>(); }
};

}  // namespace

LogScope::LogScope(std::string tag) : previous_(std::move(t_scope)) { t_scope = std::move(tag); }
LogScope::~LogScope() { t_scope = std::move(previous_); }
const std::string& LogScope::current() { return t_scope; }

std::unique_ptr<spdlog::formatter> make_log_formatter() {
  auto formatter = std::make_unique<spdlog::pattern_formatter>();
  formatter->add_flag<ScopeFlag>('*').set_pattern("%^[%l]%$ %*%v");
  return formatter;
}

void init_logging(const std::string& level) {
  auto logger = spdlog::stderr_color_mt("tnm");
  logger->set_formatter(make_log_formatter());
  const auto lv = spdlog::level::from_str(level);
  if (lv == spdlog::level::off && level != "off")
    throw ConfigError("--log-level: unknown level '" + level +
                      "' (expected trace, debug, info, warn, error or off)");
  logger->set_level(lv);
  spdlog::set_default_logger(logger);
}

}  // namespace tnm
