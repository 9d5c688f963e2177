#include "export/output_dir.hpp"

#include <fcntl.h>
#include <stdio.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <system_error>

#include "core/error.hpp"

namespace tnm {
namespace fs = std::filesystem;

OutputDir::OutputDir(fs::path dir, std::string marker) : dir_(std::move(dir)), marker_(std::move(marker)) {
  while (dir_.has_filename() == false && dir_.has_parent_path() && dir_ != dir_.parent_path())
    dir_ = dir_.parent_path();  // "out/tiles/" -> "out/tiles"
  if (dir_.empty()) throw ConfigError("export: empty output directory name");
  check_replaceable();
  tmp_ = fs::path(dir_.string() + ".tmp-" + std::to_string(::getpid()));
  std::error_code ec;
  fs::remove_all(tmp_, ec);  // our own pid: a leftover of this very process
  if (dir_.has_parent_path()) fs::create_directories(dir_.parent_path(), ec);
  if (!fs::create_directory(tmp_, ec) || ec)
    throw RuntimeError(dir_.string() + ": cannot create " + tmp_.string() + " (" + ec.message() + ")");
}

OutputDir::~OutputDir() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(tmp_, ec);
}

void OutputDir::check_replaceable() const {
  std::error_code ec;
  const auto st = fs::symlink_status(dir_, ec);
  if (!fs::exists(st)) return;
  if (!fs::is_directory(st))
    throw ConfigError(dir_.string() + ": exists and is not a directory (refusing to replace it)");
  if (fs::is_empty(dir_, ec) || fs::exists(dir_ / marker_)) return;
  throw ConfigError(
      dir_.string() + ": exists, is not empty and holds no " + marker_ +
      " (an export replaces only a previous output of its kind; remove it or choose another -o)");
}

void OutputDir::commit() {
  check_replaceable();  // again: it may have changed while we worked
  std::error_code ec;
  if (fs::exists(fs::symlink_status(dir_, ec))) {
    if (::renameat2(AT_FDCWD, tmp_.c_str(), AT_FDCWD, dir_.c_str(), RENAME_EXCHANGE) == 0) {
      committed_ = true;
      fs::remove_all(tmp_, ec);  // now the previous output
      return;
    }
    // No RENAME_EXCHANGE on this file system: move the old one aside, then rename.
    const fs::path old(dir_.string() + ".old-" + std::to_string(::getpid()));
    fs::remove_all(old, ec);
    if (::rename(dir_.c_str(), old.c_str()) != 0)
      throw RuntimeError(dir_.string() + ": cannot move the previous output aside (" + std::strerror(errno) +
                         ")");
    if (::rename(tmp_.c_str(), dir_.c_str()) != 0) {
      const int err = errno;
      ::rename(old.c_str(), dir_.c_str());
      throw RuntimeError(dir_.string() + ": cannot rename " + tmp_.string() + " into place (" +
                         std::strerror(err) + ")");
    }
    committed_ = true;
    fs::remove_all(old, ec);
    return;
  }
  if (::rename(tmp_.c_str(), dir_.c_str()) != 0)
    throw RuntimeError(dir_.string() + ": cannot rename " + tmp_.string() + " into place (" +
                       std::strerror(errno) + ")");
  committed_ = true;
}

}  // namespace tnm
