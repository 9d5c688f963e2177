#include "core/log.hpp"

#include <gtest/gtest.h>
#include <spdlog/pattern_formatter.h>
#include <spdlog/sinks/ostream_sink.h>

#include <sstream>
#include <thread>

namespace tnm {
namespace {

TEST(LogScope, NestsAndIsPerThread) {
  EXPECT_EQ(LogScope::current(), "");
  {
    const LogScope a("tile 1_2");
    EXPECT_EQ(LogScope::current(), "tile 1_2");
    {
      const LogScope b("border V_1_2");
      EXPECT_EQ(LogScope::current(), "border V_1_2");
    }
    EXPECT_EQ(LogScope::current(), "tile 1_2");
    std::string other = "unset";
    std::thread([&] { other = LogScope::current(); }).join();
    EXPECT_EQ(other, "");  // another thread's work is not this tile's
  }
  EXPECT_EQ(LogScope::current(), "");
}

// The app's logger prints the scope before every message, whoever logs it.
TEST(LogScope, TheLoggerPatternNamesTheScope) {
  init_logging("info");
  std::ostringstream out;
  auto sink = std::make_shared<spdlog::sinks::ostream_sink_mt>(out);
  sink->set_formatter(make_log_formatter());
  auto logger = spdlog::default_logger();
  logger->sinks().clear();
  logger->sinks().push_back(sink);
  {
    const LogScope scope("tile 3_0");
    spdlog::info("built");
  }
  spdlog::warn("done");
  EXPECT_EQ(out.str(), "[info] [tile 3_0] built\n[warning] done\n");
}

}  // namespace
}  // namespace tnm
