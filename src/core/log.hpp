#pragma once
// Logging goes through spdlog; one logger, configured once by the app.
#include <spdlog/spdlog.h>

namespace tnm {

// level: trace, debug, info, warn, error, off. Messages go to stderr.
void init_logging(const std::string& level);

}  // namespace tnm
