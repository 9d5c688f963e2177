#pragma once
// Typed errors. Library code throws these, naming the file, line, key, tile or feature
// at fault; only src/app turns them into process exit codes (DESIGN.md section 5).
#include <stdexcept>
#include <string>

namespace tnm {

enum class ExitCode : int {
  ok = 0,
  runtime_failure = 1,  // I/O failure, internal error, a check that failed at run time
  usage_or_config = 2,  // bad command line or configuration
  bad_input = 3,        // input data that cannot be used
};

class Error : public std::runtime_error {
 public:
  Error(ExitCode code, const std::string& what) : std::runtime_error(what), code_(code) {}
  ExitCode code() const { return code_; }

 private:
  ExitCode code_;
};

// Configuration or command-line problem: "FILE:LINE:COL: key: what is wrong (expected ...)".
class ConfigError : public Error {
 public:
  explicit ConfigError(const std::string& what) : Error(ExitCode::usage_or_config, what) {}
};

// Input data problem: names the file, layer, feature id and location.
class InputError : public Error {
 public:
  explicit InputError(const std::string& what) : Error(ExitCode::bad_input, what) {}
};

// Failure at run time that is not the input's fault (disk, corrupted store, bug).
class RuntimeError : public Error {
 public:
  explicit RuntimeError(const std::string& what) : Error(ExitCode::runtime_failure, what) {}
};

}  // namespace tnm
