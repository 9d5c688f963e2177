#pragma once
// Border files (borders/<name>.tnb): the finest vertices of one tile border, in order
// along the border, with the coarsest level that keeps each (TILING.md pass 4). Both
// tiles of a border read the same file, so they decimate it identically and stay
// watertight. Versioned, checksummed per section, written atomically; the format and
// what a reader refuses are in store/README.md.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/geometry.hpp"

namespace tnm {

inline constexpr std::uint32_t kBorderFormatVersion = 1;

struct BorderData {
  std::string name;                     // BorderKey::name(): "V_3_1", "H_0_2"
  std::vector<Vec3> points;             // the border's finest vertices, sorted along it
  std::vector<std::uint8_t> flags;      // PointFlag bits, one per point
  std::vector<std::uint8_t> min_level;  // coarsest level that keeps the point, one per point
  std::string input_hash;               // hash of the inputs and config the border was built from
  friend bool operator==(const BorderData&, const BorderData&) = default;
};

// Serializes the border (deterministic: the same data gives the same bytes, doubles bit
// for bit). Throws RuntimeError if flags or min_level are not one per point.
std::string encode_border(const BorderData& border);
// Parses bytes; throws RuntimeError naming `what` (the file) on a bad magic, version,
// truncation, checksum mismatch or inconsistent counts.
BorderData decode_border(const std::string& bytes, const std::string& what);

// Atomic write (write_file_atomic) and read of one border file.
void write_border(const std::filesystem::path& path, const BorderData& border);
BorderData read_border(const std::filesystem::path& path);

}  // namespace tnm
