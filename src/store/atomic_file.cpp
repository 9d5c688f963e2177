// write_file_atomic and read_file (declared in store/tile_file.hpp).
//
// Guarantee: after write_file_atomic returns, `path` holds exactly `bytes` and survives
// a crash (data and directory entry fsynced; with Durability::deferred once the caller
// has called sync_file and sync_directory); if it throws, `path` is unchanged and no
// temporary file is left behind. A reader never sees a half-written file because the
// new content only becomes visible through rename(2), which is atomic on POSIX.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include "core/error.hpp"
#include "store/tile_file.hpp"

namespace tnm {
namespace {

[[noreturn]] void fail_write(const std::filesystem::path& path, const std::string& step, int err) {
  throw RuntimeError(path.string() + ": cannot write (" + step + ": " + std::strerror(err) + ")");
}

// Test-only fault injection, for tests that cannot shrink a file system (no mount
// privilege): with TNM_TEST_FAIL_WRITE=<text> set, writing any path that contains
// <text> fails half-way with ENOSPC, exactly as a full disk would (the temporary file
// is removed and the error is thrown).
bool injected_disk_full(const std::filesystem::path& path) {
  static const char* const pattern = std::getenv("TNM_TEST_FAIL_WRITE");
  return pattern != nullptr && *pattern != '\0' && path.string().find(pattern) != std::string::npos;
}

}  // namespace

void write_file_atomic(const std::filesystem::path& path, const std::string& bytes, Durability durability) {
  write_file_atomic(
      path, [&](const FileOut& out) { out(bytes); }, durability);
}

void write_file_atomic(const std::filesystem::path& path, const std::function<void(const FileOut&)>& produce,
                       Durability durability) {
  const std::string tmp = path.string() + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) fail_write(path, "create " + tmp, errno);

  bool abandoned = false;  // the temporary file is gone (abandon), or must still go
  const auto abandon = [&](const std::string& step, int err, bool close_fd) {
    if (close_fd) ::close(fd);
    ::unlink(tmp.c_str());
    abandoned = true;
    fail_write(path, step, err);
  };
  const bool full = injected_disk_full(path);
  const FileOut out = [&](std::string_view bytes) {
    const char* p = bytes.data();
    std::size_t left = bytes.size();
    if (full) left /= 2;  // the disk fills half-way through the first write
    while (left > 0) {
      const ssize_t n = ::write(fd, p, left);
      if (n < 0) {
        if (errno == EINTR) continue;
        abandon("write " + tmp, errno, true);
      }
      if (n == 0) abandon("write " + tmp, EIO, true);
      p += n;
      left -= static_cast<std::size_t>(n);
    }
    if (full) abandon("write " + tmp, ENOSPC, true);
  };
  try {
    produce(out);
  } catch (...) {
    if (!abandoned) {
      ::close(fd);
      ::unlink(tmp.c_str());
    }
    throw;
  }
  const bool now = durability == Durability::now;
  if (now && ::fsync(fd) != 0) abandon("fsync " + tmp, errno, true);
  // Deferred: the write-back starts now, without waiting for it, so that the disk works
  // while the job computes and the fsync before the commit point finds little to do.
  if (!now) ::sync_file_range(fd, 0, 0, SYNC_FILE_RANGE_WRITE);
  if (::close(fd) != 0) abandon("close " + tmp, errno, false);
  if (::rename(tmp.c_str(), path.c_str()) != 0) abandon("rename " + tmp, errno, false);
  if (!now) return;

  // Make the rename itself durable.
  std::filesystem::path dir = path.parent_path();
  if (dir.empty()) dir = ".";
  try {
    sync_directory(dir);
  } catch (const RuntimeError& e) {
    throw RuntimeError(path.string() + ": cannot write (" + e.what() + ")");
  }
}

void sync_file(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT) return;
    throw RuntimeError(path.string() + ": cannot sync (open: " + std::strerror(errno) + ")");
  }
  if (::fsync(fd) != 0) {
    const int err = errno;
    ::close(fd);
    throw RuntimeError(path.string() + ": cannot sync (fsync: " + std::strerror(err) + ")");
  }
  ::close(fd);
}

// Some file systems cannot fsync a directory (EINVAL); the files are in place by then,
// so that alone is not an error.
void sync_directory(const std::filesystem::path& dir) {
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0) throw RuntimeError("open directory " + dir.string() + ": " + std::strerror(errno));
  if (::fsync(dfd) != 0 && errno != EINVAL && errno != ENOTSUP) {
    const int err = errno;
    ::close(dfd);
    throw RuntimeError("fsync directory " + dir.string() + ": " + std::strerror(err));
  }
  ::close(dfd);
}

std::string read_file(const std::filesystem::path& path) {
  const auto fail = [&](int err) -> void {
    throw RuntimeError(path.string() + ": cannot read (" + std::strerror(err) + ")");
  };
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) fail(errno);
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int err = errno;
    ::close(fd);
    fail(err);
  }
  if (S_ISDIR(st.st_mode)) {
    ::close(fd);
    fail(EISDIR);
  }
  // Read straight into the string (one copy, not two), sized by fstat; a file that
  // changed size meanwhile is read to its end all the same.
  std::string out;
  const auto expected = static_cast<std::size_t>(st.st_size > 0 ? st.st_size : 0);
  out.reserve(expected);
  out.resize(expected);
  std::size_t got = 0;
  auto read_some = [&](char* into, std::size_t n) -> std::size_t {
    for (;;) {
      const ssize_t r = ::read(fd, into, n);
      if (r >= 0) return static_cast<std::size_t>(r);
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      fail(err);
    }
  };
  while (got < expected) {
    const std::size_t n = read_some(out.data() + got, expected - got);
    if (n == 0) break;
    got += n;
  }
  out.resize(got);
  if (got == expected) {
    char buf[1 << 16];
    while (const std::size_t n = read_some(buf, sizeof buf)) out.append(buf, n);
  }
  ::close(fd);
  return out;
}

}  // namespace tnm
