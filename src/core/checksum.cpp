#include "core/checksum.hpp"

#include <zlib.h>

#include <algorithm>
#include <cstdio>
#include <cstring>

namespace tnm {
namespace {

constexpr std::uint64_t kMul1 = 0x87C37B91114253D5ull;
constexpr std::uint64_t kMul2 = 0x4CF5AD432745937Full;

std::uint64_t rotl(std::uint64_t x, int r) { return (x << r) | (x >> (64 - r)); }

}  // namespace

std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t seed) {
  const auto* p = static_cast<const Bytef*>(data);
  uLong c = seed;
  // crc32_z takes a size_t length; chunks keep the call portable to 32-bit z_size_t.
  constexpr std::size_t kChunk = std::size_t{1} << 30;
  do {
    const std::size_t n = std::min(size, kChunk);
    c = ::crc32_z(c, p, n);
    p += n;
    size -= n;
  } while (size > 0);
  return static_cast<std::uint32_t>(c);
}

std::uint32_t crc32_combine(std::uint32_t crc_a, std::uint32_t crc_b, std::uint64_t size_b) {
  return static_cast<std::uint32_t>(::crc32_combine64(crc_a, crc_b, static_cast<z_off64_t>(size_b)));
}

void Hash64::mix(std::uint64_t w) {
  h_ ^= rotl(w * kMul1, 31) * kMul2;
  h_ = rotl(h_, 27) * 5 + 0x52DCE729;
}

// Bytes are consumed as little-endian words; a short tail is zero-padded, and the total
// length is folded in at the end, so "ab" + "c" and "a" + "bc" hash alike (a stream)
// while different lengths do not.
void Hash64::add(const void* data, std::size_t size) {
  const auto* p = static_cast<const unsigned char*>(data);
  std::size_t used = len_ % 8;
  len_ += size;
  if (used) {  // complete the word a previous call left open (kept in the low bytes of tail)
    const std::size_t take = std::min(size, 8 - used);
    std::memcpy(reinterpret_cast<unsigned char*>(&tail_) + used, p, take);
    p += take;
    size -= take;
    used += take;
    if (used < 8) return;
    mix(tail_);
    tail_ = 0;
  }
  for (; size >= 8; p += 8, size -= 8) {
    std::uint64_t w;
    std::memcpy(&w, p, 8);
    mix(w);
  }
  if (size) {
    tail_ = 0;
    std::memcpy(&tail_, p, size);
  }
}

std::uint64_t Hash64::value() const {
  std::uint64_t h = h_;
  if (len_ % 8) {
    h ^= rotl(tail_ * kMul1, 31) * kMul2;
  }
  h ^= len_;
  h ^= h >> 33;
  h *= 0xFF51AFD7ED558CCDull;
  h ^= h >> 33;
  h *= 0xC4CEB9FE1A85EC53ull;
  h ^= h >> 33;
  return h;
}

std::string Hash64::hex() const {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(value()));
  return buf;
}

}  // namespace tnm
