#pragma once
// The framing of the store's binary files (tile .tnt, border .tnb), parsed independently
// of the decoder (store/README.md), for tests that corrupt files on purpose.
#include <cstdint>
#include <string>
#include <vector>

#include "core/checksum.hpp"

namespace tnm::test {

struct SectionPos {
  std::string tag;
  std::size_t header = 0, payload = 0, length = 0;  // byte offsets / payload length
};
inline std::uint32_t get_u32(const std::string& b, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= std::uint32_t(static_cast<unsigned char>(b[at + i])) << (8 * i);
  return v;
}
inline std::uint64_t get_u64(const std::string& b, std::size_t at) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= std::uint64_t(static_cast<unsigned char>(b[at + i])) << (8 * i);
  return v;
}
inline void put_u32(std::string& b, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + i] = static_cast<char>(v >> (8 * i));
}
inline void put_u64(std::string& b, std::size_t at, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) b[at + i] = static_cast<char>(v >> (8 * i));
}
inline std::vector<SectionPos> sections_of(const std::string& b) {
  std::vector<SectionPos> out;
  std::size_t at = 16;
  for (std::uint32_t i = 0, n = get_u32(b, 12); i < n; ++i) {
    SectionPos s{b.substr(at, 4), at, at + 12, get_u64(b, at + 4)};
    out.push_back(s);
    at = s.payload + s.length + 4;
  }
  return out;
}
// Recomputes the checksums of every section and of the trailer after a deliberate edit,
// so the decoder sees a well-framed file with bad content.
inline void reseal(std::string& b) {
  for (const auto& s : sections_of(b))
    put_u32(b, s.payload + s.length, crc32(b.data() + s.payload, s.length));
  const std::size_t trailer = b.size() - 12;
  put_u32(b, trailer + 8, crc32(b.data(), trailer));
}

}  // namespace tnm::test
