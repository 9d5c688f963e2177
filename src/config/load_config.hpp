#pragma once
// YAML loader and validator for JobConfig. Schema: configs/README.md.
#include <filesystem>

#include "config/job_config.hpp"

namespace tnm {

// Parses and validates the config file. Every problem found is collected and thrown at
// once as one ConfigError (exit 2), one line each: "FILE:LINE:COL: key: what is wrong
// (expected ...)". Unknown keys are errors. Relative paths are resolved against the
// config file's directory. Checks file existence of inputs (not their contents).
JobConfig load_config(const std::filesystem::path& file);

}  // namespace tnm
