#pragma once
// Files made durable while a job goes on. Durability::deferred writes start the disk's
// write-back at once (sync_file_range) but leave the wait to the fsync before the
// commit point; on ext4 that first fsync then waits for every byte still in flight,
// which after a 4.2M-cell job of 150 MB was 0.08 s with both cores idle. A
// BackgroundSync fsyncs each file handed to it on a thread of its own (it waits on the
// disk, it does not compute), in order, so that the sync before the commit point finds
// little left. It is only ahead of that sync: an fsync failing here is ignored, since
// the caller's own sync_file of the same file reports it.
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <filesystem>
#include <mutex>
#include <thread>

namespace tnm {

class BackgroundSync {
 public:
  BackgroundSync();
  ~BackgroundSync();  // syncs what is queued, then stops
  BackgroundSync(const BackgroundSync&) = delete;
  BackgroundSync& operator=(const BackgroundSync&) = delete;

  // Queues a file written with Durability::deferred (safe from any thread).
  void add(std::filesystem::path file);
  // Waits until every file added so far is synced (or failed).
  void wait();

 private:
  void run();
  std::mutex m_;
  std::condition_variable work_, idle_;
  std::deque<std::filesystem::path> queue_;
  std::size_t busy_ = 0;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace tnm
