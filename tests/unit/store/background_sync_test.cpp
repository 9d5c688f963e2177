// BackgroundSync: files handed over from several threads are synced in the background,
// wait() returns once all are, a missing file is no error and does not stall it, and
// destruction with files still queued finishes them and returns.
#include "store/background_sync.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "store/tile_file.hpp"

namespace tnm {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("tnm_bgsync_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(BackgroundSync, FilesFromSeveralThreadsAreSyncedAndLeftIntact) {
  const fs::path dir = fresh_dir("threads");
  BackgroundSync sync;
  std::vector<std::thread> writers;
  for (int t = 0; t < 4; ++t)
    writers.emplace_back([&, t] {
      for (int i = 0; i < 25; ++i) {
        const fs::path f = dir / (std::to_string(t) + "_" + std::to_string(i));
        write_file_atomic(f, std::string(1000 + i, static_cast<char>('a' + t)), Durability::deferred);
        sync.add(f);
      }
    });
  for (auto& w : writers) w.join();
  sync.wait();
  for (int t = 0; t < 4; ++t)
    for (int i = 0; i < 25; ++i)
      EXPECT_EQ(read_file(dir / (std::to_string(t) + "_" + std::to_string(i))),
                std::string(1000 + i, static_cast<char>('a' + t)));
  sync.wait();  // nothing queued: returns at once
  fs::remove_all(dir);
}

TEST(BackgroundSync, AMissingFileIsSkipped) {
  const fs::path dir = fresh_dir("missing");
  BackgroundSync sync;
  sync.add(dir / "not-there");
  write_file_atomic(dir / "there", "x", Durability::deferred);
  sync.add(dir / "there");
  sync.wait();
  EXPECT_EQ(read_file(dir / "there"), "x");
  EXPECT_FALSE(fs::exists(dir / "not-there"));
  fs::remove_all(dir);
}

TEST(BackgroundSync, DestructionFinishesWhatIsQueued) {
  const fs::path dir = fresh_dir("destroy");
  {
    BackgroundSync sync;
    for (int i = 0; i < 50; ++i) {
      write_file_atomic(dir / std::to_string(i), std::string(4096, 'z'), Durability::deferred);
      sync.add(dir / std::to_string(i));
    }
  }  // returns: the thread synced the queue and stopped
  EXPECT_EQ(read_file(dir / "49"), std::string(4096, 'z'));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace tnm
