// tnm-core: the program (started by the tnm launcher, launcher.cpp). Subcommands are thin: parse arguments,
// call the library, print. This is the only place where errors become exit codes (DESIGN.md section 5): 0 ok,
// 1 runtime failure, 2 usage or config error, 3 bad input data.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "app/commands.hpp"
#include "core/error.hpp"
#include "core/huge_pages.hpp"
#include "core/log.hpp"

int main(int argc, char** argv) {
  using namespace tnm;
  reexec_with_huge_pages(argv, HeapUse::one_job);
  CLI::App app{"tnm: multi-resolution terrain models with curve networks (TN-model)"};
  app.require_subcommand(1);
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error or off")->capture_default_str();
  register_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : static_cast<int>(ExitCode::usage_or_config);
  }
  try {
    init_logging(log_level);
    const char* tunables = std::getenv("GLIBC_TUNABLES");
    spdlog::debug("allocator tunables: {}", tunables ? tunables : "none");
    const int rc = run_selected_command(app);
    // Done: every file is written and closed. Exit without running the static
    // destructors and exit handlers of the ~120 libraries GDAL brings (about 8 ms
    // after a run, longer than some commands), once the output is flushed.
    std::cout.flush();
    spdlog::shutdown();
    std::fflush(nullptr);
    std::_Exit(rc);
  } catch (const Error& e) {
    std::fprintf(stderr, "tnm: error: %s\n", e.what());
    return static_cast<int>(e.code());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tnm: internal error: %s\n", e.what());
    return static_cast<int>(ExitCode::runtime_failure);
  }
}
