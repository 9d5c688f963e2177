#pragma once
// Checksums for files and sections (CRC-32, IEEE polynomial, zlib's implementation) and
// a 64-bit content hash for input fingerprints (words of 8 bytes, little-endian, mixed
// by multiply and rotate, finished by the murmur3 avalanche). Both are deterministic
// across platforms of the same byte order.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace tnm {

std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t seed = 0);
// The CRC-32 of A followed by B from crc(A), crc(B) and B's length (zlib's
// crc32_combine): a file's CRC from its sections' without reading them twice.
std::uint32_t crc32_combine(std::uint32_t crc_a, std::uint32_t crc_b, std::uint64_t size_b);

class Hash64 {
 public:
  void add(const void* data, std::size_t size);
  void add(std::string_view s) {
    add_u64(s.size());
    add(s.data(), s.size());
  }
  void add_u64(std::uint64_t v) { add(&v, sizeof v); }
  void add_double(double v) { add(&v, sizeof v); }
  std::uint64_t value() const;
  std::string hex() const;

 private:
  void mix(std::uint64_t w);
  std::uint64_t h_ = 0x9E3779B97F4A7C15ull;
  std::uint64_t len_ = 0;
  std::uint64_t tail_ = 0;  // bytes of an incomplete word (len_ % 8 of them)
};

}  // namespace tnm
