#pragma once
// Checksums for files and sections (CRC-32, IEEE polynomial) and a 64-bit FNV-1a
// content hash for input fingerprints. Both are deterministic across platforms.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace tnm {

std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t seed = 0);

class Hash64 {
 public:
  void add(const void* data, std::size_t size);
  void add(std::string_view s) { add_u64(s.size()); add(s.data(), s.size()); }
  void add_u64(std::uint64_t v) { add(&v, sizeof v); }
  void add_double(double v) { add(&v, sizeof v); }
  std::uint64_t value() const { return h_; }
  std::string hex() const;

 private:
  std::uint64_t h_ = 1469598103934665603ull;
};

}  // namespace tnm
