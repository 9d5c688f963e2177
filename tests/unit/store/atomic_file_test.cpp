#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "store/tile_file.hpp"
#include "unit/store/tiny_model.hpp"

namespace tnm {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class AtomicFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("tnm_store_test_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    ::chmod(dir_.c_str(), 0755);
    fs::remove_all(dir_);
  }
  // Names in dir_ that look like temporary files.
  std::vector<std::string> temp_files() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir_))
      if (e.path().filename().string().find(".tmp.") != std::string::npos) out.push_back(e.path().string());
    return out;
  }
  fs::path dir_;
};

std::string error_of(const auto& fn) {
  try {
    fn();
  } catch (const RuntimeError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST_F(AtomicFile, WritesReplacesAndLeavesNoTemp) {
  const fs::path p = dir_ / "a.bin";
  const std::string first("first\0with nul", 14);
  write_file_atomic(p, first);
  EXPECT_EQ(read_file(p), first);
  write_file_atomic(p, "second");
  EXPECT_EQ(read_file(p), "second");
  write_file_atomic(p, "");
  EXPECT_EQ(read_file(p), "");
  EXPECT_THAT(temp_files(), ::testing::IsEmpty());
}

TEST_F(AtomicFile, DeferredDurabilityWritesTheSameAndSyncsLater) {
  const fs::path p = dir_ / "t.bin";
  write_file_atomic(p, "old", Durability::deferred);
  write_file_atomic(p, std::string("new\0bytes", 9), Durability::deferred);
  EXPECT_EQ(read_file(p), std::string("new\0bytes", 9));
  EXPECT_TRUE(temp_files().empty());
  sync_file(p);
  sync_file(dir_ / "missing.bin");  // nothing to sync
  sync_directory(dir_);
  try {
    sync_directory(dir_ / "missing");
    ADD_FAILURE() << "no error for a missing directory";
  } catch (const RuntimeError& e) {
    EXPECT_THAT(e.what(), HasSubstr("missing"));
  }
  // A failed deferred write keeps the old file, as a durable one does.
  EXPECT_THROW(write_file_atomic(
                   p,
                   [](const FileOut& out) {
                     out("half of it");
                     throw RuntimeError("the encoder gave up");
                   },
                   Durability::deferred),
               RuntimeError);
  EXPECT_EQ(read_file(p), std::string("new\0bytes", 9));
  EXPECT_TRUE(temp_files().empty());
}

TEST_F(AtomicFile, ParentIsARegularFile) {
  const fs::path blocker = dir_ / "not_a_dir";
  write_file_atomic(blocker, "x");
  const fs::path p = blocker / "tile.tnt";
  const std::string msg = error_of([&] { write_file_atomic(p, "data"); });
  EXPECT_THAT(msg, HasSubstr(p.string() + ": cannot write ("));
  EXPECT_THAT(msg, HasSubstr("Not a directory"));
  EXPECT_EQ(read_file(blocker), "x");
  EXPECT_THAT(temp_files(), ::testing::IsEmpty());
}

TEST_F(AtomicFile, ReadOnlyDirectoryKeepsTheOldFile) {
  const fs::path p = dir_ / "tile.tnt";
  write_file_atomic(p, "old");
  ASSERT_EQ(::chmod(dir_.c_str(), 0555), 0);
  // Root ignores directory permissions: run the write as "nobody" when we are root
  // (the real uid stays 0, so seteuid(0) restores it), else skip.
  const bool as_root = ::geteuid() == 0;
  if (as_root && ::seteuid(65534) != 0) GTEST_SKIP() << "running as root and cannot drop to uid 65534";
  const std::string msg = error_of([&] { write_file_atomic(p, "new"); });
  if (as_root) {
    ASSERT_EQ(::seteuid(0), 0);
  }
  EXPECT_THAT(msg, HasSubstr(p.string() + ": cannot write (create " + p.string() + ".tmp."));
  EXPECT_THAT(msg, HasSubstr("Permission denied"));
  EXPECT_EQ(read_file(p), "old");
  EXPECT_THAT(temp_files(), ::testing::IsEmpty());
}

// A write that fails half-way (here: the file size limit, which fails like a full disk,
// with EFBIG instead of ENOSPC) removes the temp file and keeps the old content.
TEST_F(AtomicFile, FailedWriteKeepsTheOldFile) {
  const fs::path p = dir_ / "tile.tnt";
  write_file_atomic(p, "old content");
  struct rlimit old_limit {};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old_limit), 0);
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  struct rlimit small = old_limit;
  small.rlim_cur = 4096;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  const std::string msg = error_of([&] { write_file_atomic(p, std::string(1 << 20, 'x')); });
  ::setrlimit(RLIMIT_FSIZE, &old_limit);
  std::signal(SIGXFSZ, old_handler);
  EXPECT_THAT(msg, HasSubstr(p.string() + ": cannot write (write " + p.string() + ".tmp."));
  EXPECT_THAT(msg, HasSubstr("File too large"));
  EXPECT_EQ(read_file(p), "old content");
  EXPECT_THAT(temp_files(), ::testing::IsEmpty());
}

TEST_F(AtomicFile, AProducerThatThrowsKeepsTheOldFile) {
  const fs::path p = dir_ / "tile.tnt";
  write_file_atomic(p, "old content");
  EXPECT_THROW(write_file_atomic(p,
                                 [](const FileOut& out) {
                                   out("half of it");
                                   throw RuntimeError("the encoder gave up");
                                 }),
               RuntimeError);
  EXPECT_EQ(read_file(p), "old content");
  EXPECT_THAT(temp_files(), ::testing::IsEmpty());
  write_file_atomic(p, [](const FileOut& out) {
    out("new ");
    out("content");
  });
  EXPECT_EQ(read_file(p), "new content");
}

TEST_F(AtomicFile, ReadFileNamesThePath) {
  const fs::path p = dir_ / "missing.tnt";
  EXPECT_EQ(error_of([&] { read_file(p); }), p.string() + ": cannot read (No such file or directory)");
  EXPECT_THAT(error_of([&] { read_file(dir_); }), HasSubstr("cannot read (Is a directory)"));
}

TEST_F(AtomicFile, TileFilesRoundTripAndNameThemselvesInErrors) {
  const fs::path p = dir_ / "0_0.tnt";
  const TNModel m = test::tiny_model();
  write_tile(p, m);
  const TNModel back = read_tile(p);
  EXPECT_EQ(back.levels, m.levels);
  EXPECT_EQ(back.networks, m.networks);
  EXPECT_EQ(read_file(p), encode_tile(m));
  // A crash mid-write leaves at worst a truncated temp file, never a short tile: but a
  // short tile copied in by hand is refused by name.
  std::string bytes = read_file(p);
  write_file_atomic(p, bytes.substr(0, bytes.size() / 2));
  EXPECT_THAT(error_of([&] { read_tile(p); }), HasSubstr(p.string() + ": truncated at byte"));
}

}  // namespace
}  // namespace tnm
