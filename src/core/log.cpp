#include "core/log.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>

#include "core/error.hpp"

namespace tnm {

void init_logging(const std::string& level) {
  auto logger = spdlog::stderr_color_mt("tnm");
  logger->set_pattern("%^[%l]%$ %v");
  const auto lv = spdlog::level::from_str(level);
  if (lv == spdlog::level::off && level != "off")
    throw ConfigError("--log-level: unknown level '" + level +
                      "' (expected trace, debug, info, warn, error or off)");
  logger->set_level(lv);
  spdlog::set_default_logger(logger);
}

}  // namespace tnm
