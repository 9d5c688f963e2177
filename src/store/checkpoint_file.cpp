#include "store/checkpoint_file.hpp"

#include <spdlog/spdlog.h>

#include <array>
#include <system_error>

#include "core/error.hpp"
#include "store/framed_file.hpp"
#include "store/tile_file.hpp"

namespace tnm {
namespace {

using store_detail::ByteReader;
using store_detail::ByteWriter;

constexpr std::array<const char*, 3> kTags = {"HEAD", "MESH", "SAMP"};
constexpr store_detail::FileKind kCheckpointKind{
    "checkpoint", {'T', 'N', 'M', 'C', 'K', 'P', 'T', '\0'}, kCheckpointFormatVersion, kTags};

}  // namespace

std::string encode_checkpoint(const LevelCheckpoint& c) {
  const DecimatorState& s = c.state;
  store_detail::FramedWriter w(kCheckpointKind, 1024 + 9 * s.origins.size() + 8 * s.live.size() +
                                                    4 * s.samples.size() + 8 * s.links.prev.size() +
                                                    4 * s.links.unslotted.size() + 4 * s.sample_counts.size());
  w.section("HEAD", [&](ByteWriter& b) {
    b.u64(c.key);
    b.f64(c.max_error);
    b.f64(c.rmse);
    b.f64(c.max_link_offset);
    b.u64(c.collapses);
    b.u64(c.flips);
    b.array(std::span<const VertexId>(c.vetoed));
  });
  w.section("MESH", [&](ByteWriter& b) {
    b.array(std::span<const VertexId>(s.origins));
    b.array(std::span<const HalfEdgeId>(s.twins));
    b.array(std::span<const std::uint8_t>(s.flags));
    b.array(std::span<const VertexId>(s.live));
    b.array(std::span<const HalfEdgeId>(s.out));
  });
  w.section("SAMP", [&](ByteWriter& b) {
    b.array(std::span<const VertexId>(s.samples));
    b.array(std::span<const std::uint32_t>(s.sample_counts));
    b.array(std::span<const std::uint32_t>(s.links.prev));
    b.array(std::span<const std::uint32_t>(s.links.next));
    b.array(std::span<const VertexId>(s.links.unslotted));
  });
  return w.finish();
}

LevelCheckpoint decode_checkpoint(const std::string& bytes, const std::string& what) {
  const auto sections = store_detail::read_sections(bytes, what, kCheckpointKind);
  LevelCheckpoint c;
  DecimatorState& s = c.state;
  store_detail::decode_section(sections[0], what, kTags[0], [&](ByteReader& r) {
    c.key = r.u64();
    c.max_error = r.f64();
    c.rmse = r.f64();
    c.max_link_offset = r.f64();
    c.collapses = r.u64();
    c.flips = r.u64();
    r.array(c.vetoed);
  });
  store_detail::decode_section(sections[1], what, kTags[1], [&](ByteReader& r) {
    r.array(s.origins);
    r.array(s.twins);
    r.array(s.flags);
    r.array(s.live);
    r.array(s.out);
  });
  store_detail::decode_section(sections[2], what, kTags[2], [&](ByteReader& r) {
    r.array(s.samples);
    r.array(s.sample_counts);
    r.array(s.links.prev);
    r.array(s.links.next);
    r.array(s.links.unslotted);
  });
  return c;
}

void write_checkpoint(const std::filesystem::path& path, const LevelCheckpoint& c) {
  // A cache: one lost in a crash is built again, so it is never fsynced.
  write_file_atomic(path, encode_checkpoint(c), Durability::deferred);
}

std::optional<LevelCheckpoint> read_checkpoint(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return std::nullopt;
  try {
    return decode_checkpoint(read_file(path), path.string());
  } catch (const Error& e) {
    spdlog::debug("{} (ignored: the tile is built in full)", e.what());
    return std::nullopt;
  }
}

}  // namespace tnm
