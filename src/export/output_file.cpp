#include "export/output_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include "core/error.hpp"

namespace tnm {

namespace {
constexpr std::size_t kBufferBytes = 1 << 20;
}

OutputFile::OutputFile(std::filesystem::path out)
    : out_(std::move(out)), tmp_(out_.string() + ".tmp." + std::to_string(::getpid())) {
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd_ < 0) fail("create " + tmp_, errno);
  buf_.reserve(kBufferBytes);
}

OutputFile::~OutputFile() {
  if (committed_) return;
  if (fd_ >= 0) ::close(fd_);
  ::unlink(tmp_.c_str());
}

void OutputFile::fail(const std::string& step, int err) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  ::unlink(tmp_.c_str());
  committed_ = true;  // nothing left to clean up
  throw RuntimeError(out_.string() + ": cannot write (" + step + ": " + std::strerror(err) + ")");
}

void OutputFile::write(const void* data, std::size_t size) {
  if (buf_.size() + size > kBufferBytes) flush();
  if (size > kBufferBytes) {
    const std::string_view big(static_cast<const char*>(data), size);
    buf_.assign(big);
    flush();
    return;
  }
  buf_.append(static_cast<const char*>(data), size);
}

void OutputFile::flush() {
  const char* p = buf_.data();
  std::size_t left = buf_.size();
  while (left > 0) {
    const ssize_t n = ::write(fd_, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail("write " + tmp_, n < 0 ? errno : EIO);
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  buf_.clear();
}

void OutputFile::commit() {
  flush();
  if (::fsync(fd_) != 0) fail("fsync " + tmp_, errno);
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) fail("close " + tmp_, errno);
  if (::rename(tmp_.c_str(), out_.c_str()) != 0) fail("rename " + tmp_, errno);
  committed_ = true;
}

std::time_t output_time() {
  if (const char* e = std::getenv("SOURCE_DATE_EPOCH")) {
    char* end = nullptr;
    const long long v = std::strtoll(e, &end, 10);
    if (end && *end == '\0' && end != e) return static_cast<std::time_t>(v);
  }
  return std::time(nullptr);
}

}  // namespace tnm
