#include "store/background_sync.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <utility>

namespace tnm {

BackgroundSync::BackgroundSync() : thread_([this] { run(); }) {}

BackgroundSync::~BackgroundSync() {
  {
    const std::lock_guard lock(m_);
    stop_ = true;
  }
  work_.notify_one();
  thread_.join();
}

void BackgroundSync::add(std::filesystem::path file) {
  {
    const std::lock_guard lock(m_);
    queue_.push_back(std::move(file));
  }
  work_.notify_one();
}

void BackgroundSync::wait() {
  std::unique_lock lock(m_);
  idle_.wait(lock, [&] { return queue_.empty() && busy_ == 0; });
}

void BackgroundSync::run() {
  std::unique_lock lock(m_);
  for (;;) {
    work_.wait(lock, [&] { return stop_ || !queue_.empty(); });
    if (queue_.empty()) return;  // stopping, nothing left
    const std::filesystem::path file = std::move(queue_.front());
    queue_.pop_front();
    ++busy_;
    lock.unlock();
    if (const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC); fd >= 0) {
      (void)::fsync(fd);  // a failure is the caller's sync_file's to report
      ::close(fd);
    }
    lock.lock();
    --busy_;
    if (queue_.empty() && busy_ == 0) idle_.notify_all();
  }
}

}  // namespace tnm
