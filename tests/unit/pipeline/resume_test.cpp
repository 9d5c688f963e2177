#include "pipeline/resume.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "core/checksum.hpp"
#include "core/error.hpp"
#include "store/tile_file.hpp"
#include "unit/store/tiny_model.hpp"

namespace tnm {
namespace {
namespace fs = std::filesystem;

struct Store {
  fs::path dir = fs::temp_directory_path() / ("tnm_resume_test_" + std::to_string(::getpid()));
  Store() {
    fs::remove_all(dir);
    fs::create_directories(dir / "tiles");
  }
  ~Store() { fs::remove_all(dir); }
  ManifestTile tile(int c, int r, const std::string& bytes, const std::string& hash) {
    const std::string rel = "tiles/" + TileKey{c, r}.name() + ".tnt";
    write_file_atomic(dir / rel, bytes);
    return {c, r, rel, crc32(bytes.data(), bytes.size()), bytes.size(), hash};
  }
};

TileRecord final_only(const ManifestTile& e) { return {e, {{e.input_hash, {}}}, ""}; }

TEST(ResumeState, ReusesOnlyAnIntactFileWithTheSameInputHash) {
  Store s;
  const ManifestTile a = s.tile(0, 0, "tile zero", "h0");
  const ManifestTile b = s.tile(1, 0, "tile one", "h1");
  ResumeState(s.dir, true).record({0, 0}, final_only(a));
  ResumeState(s.dir, true).record({1, 0}, final_only(b));
  const ResumeState r(s.dir, true);
  ASSERT_TRUE(r.reusable({0, 0}, "h0"));
  EXPECT_EQ(r.reusable({0, 0}, "h0")->crc32, a.crc32);
  EXPECT_FALSE(r.reusable({0, 0}, "other"));      // inputs changed
  EXPECT_FALSE(r.reusable({2, 0}, "h0"));         // never built
  write_file_atomic(s.dir / b.file, "tile 0ne");  // same size, other bytes
  EXPECT_FALSE(r.reusable({1, 0}, "h1"));
  fs::remove(s.dir / a.file);
  EXPECT_FALSE(r.reusable({0, 0}, "h0"));
  // Without --resume nothing is reused.
  s.tile(0, 0, "tile zero", "h0");
  EXPECT_FALSE(ResumeState(s.dir, false).reusable({0, 0}, "h0"));
  EXPECT_TRUE(ResumeState(s.dir, true).reusable({0, 0}, "h0"));
}

// A tile built in two rounds: the first evaluation's vetoes are known without its file
// (the file holds the second build), so a replay of the rounds builds nothing.
TEST(ResumeState, EarlierEvaluationsGiveTheirVetoes) {
  Store s;
  const ManifestTile second = s.tile(2, 1, "round 2 build", "h_round2");
  const TileRecord rec{second, {{"h_round1", {{"V_2_1", 7}, {"H_2_1", 3}}}, {"h_round2", {}}}, ""};
  ResumeState(s.dir, true).record({2, 1}, rec);
  const ResumeState r(s.dir, true);
  ASSERT_TRUE(r.known_vetoes({2, 1}, "h_round1"));
  EXPECT_EQ(*r.known_vetoes({2, 1}, "h_round1"), (BorderVetoes{{"V_2_1", 7}, {"H_2_1", 3}}));
  EXPECT_FALSE(r.reusable({2, 1}, "h_round1"));
  ASSERT_TRUE(r.known_vetoes({2, 1}, "h_round2"));
  EXPECT_TRUE(r.known_vetoes({2, 1}, "h_round2")->empty());
  EXPECT_TRUE(r.reusable({2, 1}, "h_round2"));
  EXPECT_FALSE(r.known_vetoes({2, 1}, "h_other"));
  ASSERT_NE(r.find({2, 1}), nullptr);
  EXPECT_EQ(to_json(*r.find({2, 1})), to_json(rec));
  const auto back = tile_record_from_json(to_json(rec));
  ASSERT_TRUE(back);
  EXPECT_EQ(back->rounds, rec.rounds);
  EXPECT_FALSE(tile_record_from_json(nlohmann::json{{"col", 1}}));
}

TEST(ResumeState, ManifestEntriesBackUpMissingRecords) {
  Store s;
  const ManifestTile a = s.tile(0, 0, "first", "h0");
  Manifest m;
  m.tiles = {a};
  write_manifest(s.dir, m);
  {
    const ResumeState r(s.dir, true);
    EXPECT_TRUE(r.reusable({0, 0}, "h0"));
    ASSERT_TRUE(r.known_vetoes({0, 0}, "h0"));  // a finished run's tile vetoed nothing
    EXPECT_TRUE(r.known_vetoes({0, 0}, "h0")->empty());
  }
  // A later (killed) run rebuilt the tile for other inputs: its record wins.
  const ManifestTile a2 = s.tile(0, 0, "second", "h0b");
  ResumeState(s.dir, true).record({0, 0}, final_only(a2));
  const ResumeState r(s.dir, true);
  EXPECT_FALSE(r.reusable({0, 0}, "h0"));
  EXPECT_TRUE(r.reusable({0, 0}, "h0b"));
  // A tile without data has no file to check.
  ResumeState(s.dir, true).record({3, 3}, final_only({3, 3, "", 0, 0, "empty"}));
  EXPECT_TRUE(ResumeState(s.dir, true).reusable({3, 3}, "empty"));
  // A foreign or broken record is ignored.
  std::ofstream(s.dir / "tiles" / "9_9.json") << "{not json";
  EXPECT_TRUE(ResumeState(s.dir, true).reusable({0, 0}, "h0b"));
  EXPECT_EQ(tile_record_path(s.dir, {3, 3}), s.dir / "tiles" / "3_3.json");
}

// Two valid tiles of the same size have the same whole-file CRC-32 (each section ends
// with its own CRC, so the file is a chain of CRC codewords): a record compares the
// content hash, so a tile rewritten with other heights is never taken for the old one.
TEST(ResumeState, ContentHashTellsSameSizeTilesApart) {
  Store s;
  TNModel m = test::tiny_model();
  const std::string a = encode_tile(m);
  m.points.points()[3].z += 0.5;
  const std::string b = encode_tile(m);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_NE(a, b);
  EXPECT_EQ(crc32(a.data(), a.size()), crc32(b.data(), b.size()));  // the blind spot
  const ManifestTile e = s.tile(0, 0, a, "h");
  ResumeState(s.dir, true).record({0, 0}, TileRecord{e, {{"h", {}}}, content_hash(a)});
  EXPECT_TRUE(ResumeState(s.dir, true).reusable({0, 0}, "h"));
  write_file_atomic(s.dir / e.file, b);
  EXPECT_FALSE(ResumeState(s.dir, true).reusable({0, 0}, "h"));
}

TEST(ResumeState, StaleTemporariesOfDeadProcessesAreRemoved) {
  Store s;
  const std::string mine = ".tmp." + std::to_string(::getpid());
  std::ofstream(s.dir / "tiles" / ("0_0.tnt" + mine)) << "being written";
  std::ofstream(s.dir / "tiles" / "1_0.tnt.tmp.999999999") << "left by a killed run";
  std::ofstream(s.dir / ("manifest.json.tmp.999999998")) << "{";
  std::ofstream(s.dir / "tiles" / "2_0.tnt") << "a tile";
  EXPECT_EQ(remove_stale_temporaries(s.dir), 2u);
  EXPECT_TRUE(fs::exists(s.dir / "tiles" / ("0_0.tnt" + mine)));  // this process is alive
  EXPECT_TRUE(fs::exists(s.dir / "tiles" / "2_0.tnt"));
  EXPECT_FALSE(fs::exists(s.dir / "tiles" / "1_0.tnt.tmp.999999999"));
}

TEST(EnsureDirectory, NamesThePathWhenAComponentIsAFile) {
  Store s;
  std::ofstream(s.dir / "blocker") << "x";
  try {
    ensure_directory(s.dir / "blocker" / "store" / "tiles");
    FAIL() << "no error";
  } catch (const RuntimeError& e) {
    EXPECT_NE(std::string(e.what()).find("blocker/store/tiles: cannot create the directory"),
              std::string::npos)
        << e.what();
  }
  EXPECT_NO_THROW(ensure_directory(s.dir / "a" / "b"));
  EXPECT_TRUE(fs::is_directory(s.dir / "a" / "b"));
}

}  // namespace
}  // namespace tnm
