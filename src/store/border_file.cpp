#include "store/border_file.hpp"

#include <array>

#include "core/error.hpp"
#include "store/framed_file.hpp"
#include "store/tile_file.hpp"

// Border file encoding and decoding. The byte layout and what a reader refuses are in
// store/README.md ("Border file"); keep the two in step.

namespace tnm {
namespace {

using store_detail::ByteReader;
using store_detail::ByteWriter;

constexpr std::array<const char*, 2> kTags = {"HEAD", "PNTS"};
constexpr store_detail::FileKind kBorderKind{
    "border", {'T', 'N', 'M', 'B', 'O', 'R', 'D', '\0'}, kBorderFormatVersion, kTags};

// One flag and one min_level per point: the only structure a reader relies on.
void check_lengths(std::size_t points, std::size_t flags, std::size_t min_level, const std::string& prefix) {
  if (flags != points)
    throw RuntimeError(prefix + std::to_string(flags) + " point flags for " + std::to_string(points) +
                       " points");
  if (min_level != points)
    throw RuntimeError(prefix + std::to_string(min_level) + " min_level values for " +
                       std::to_string(points) + " points");
}

}  // namespace

std::string encode_border(const BorderData& b) {
  check_lengths(b.points.size(), b.flags.size(), b.min_level.size(),
                "encode_border: border " + b.name + ": ");
  store_detail::FramedWriter w(kBorderKind, 256 + b.name.size() + b.input_hash.size() + 26 * b.points.size());
  w.section("HEAD", [&](ByteWriter& s) {
    s.str(b.name);
    s.str(b.input_hash);
    s.u64(b.points.size());
  });
  w.section("PNTS", [&](ByteWriter& s) {
    static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles");
    s.array(std::span<const double>(reinterpret_cast<const double*>(b.points.data()), 3 * b.points.size()));
    s.array(std::span<const std::uint8_t>(b.flags));
    s.array(std::span<const std::uint8_t>(b.min_level));
  });
  return w.finish();
}

BorderData decode_border(const std::string& bytes, const std::string& what) {
  const auto sections = store_detail::read_sections(bytes, what, kBorderKind);
  BorderData b;
  std::uint64_t declared = 0;
  store_detail::decode_section(sections[0], what, kTags[0], [&](ByteReader& r) {
    b.name = r.str();
    b.input_hash = r.str();
    declared = r.u64();
  });
  store_detail::decode_section(sections[1], what, kTags[1], [&](ByteReader& r) {
    std::vector<double> xyz;
    r.array(xyz);
    if (xyz.size() % 3) r.fail("coordinate count " + std::to_string(xyz.size()) + " is not a multiple of 3");
    r.array(b.flags);
    r.array(b.min_level);
    b.points.resize(xyz.size() / 3);
    for (std::size_t i = 0; i < b.points.size(); ++i)
      b.points[i] = {xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]};
  });
  if (declared != b.points.size())
    throw RuntimeError(what + ": section HEAD declares " + std::to_string(declared) +
                       " points, section PNTS holds " + std::to_string(b.points.size()));
  check_lengths(b.points.size(), b.flags.size(), b.min_level.size(), what + ": section PNTS: ");
  return b;
}

void write_border(const std::filesystem::path& path, const BorderData& border) {
  write_file_atomic(path, encode_border(border));
}

BorderData read_border(const std::filesystem::path& path) {
  return decode_border(read_file(path), path.string());
}

}  // namespace tnm
