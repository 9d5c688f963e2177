#include "core/checksum.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

namespace tnm {

TEST(Checksum, Crc32MatchesTheStandardCheckValue) {
  const char* s = "123456789";
  EXPECT_EQ(crc32(s, 9), 0xCBF43926u);
  EXPECT_EQ(crc32(s + 4, 5, crc32(s, 4)), 0xCBF43926u);  // incremental
}

TEST(Checksum, Hash64IsStableAndSensitive) {
  Hash64 a, b, c;
  a.add("terrain");
  b.add("terrain");
  c.add("terrian");
  EXPECT_EQ(a.value(), b.value());
  EXPECT_NE(a.value(), c.value());
  EXPECT_EQ(a.hex().size(), 16u);
}

}  // namespace tnm

namespace tnm {

// The hash is a stream: how the bytes are split into calls does not matter, while every
// single bit and the length do (random buffers, every split point, every bit flip).
TEST(Checksum, Hash64IsAStreamAndSeesEveryBit) {
  std::uint64_t state = 12345;
  auto rnd = [&] { return state = state * 6364136223846793005ull + 1442695040888963407ull; };
  for (std::size_t n : {0u, 1u, 7u, 8u, 9u, 23u, 64u, 101u}) {
    std::vector<unsigned char> buf(n);
    for (auto& b : buf) b = static_cast<unsigned char>(rnd() >> 56);
    Hash64 whole;
    whole.add(buf.data(), n);
    for (std::size_t cut = 0; cut <= n; ++cut)
      for (std::size_t cut2 = cut; cut2 <= n; cut2 += 3) {
        Hash64 parts;
        parts.add(buf.data(), cut);
        parts.add(buf.data() + cut, cut2 - cut);
        parts.add(buf.data() + cut2, n - cut2);
        ASSERT_EQ(parts.value(), whole.value()) << n << " split at " << cut << ", " << cut2;
      }
    std::set<std::uint64_t> seen{whole.value()};
    for (std::size_t i = 0; i < 8 * n; ++i) {
      auto flipped = buf;
      flipped[i / 8] ^= static_cast<unsigned char>(1u << (i % 8));
      Hash64 h;
      h.add(flipped.data(), n);
      EXPECT_TRUE(seen.insert(h.value()).second) << "bit " << i << " of " << n;
    }
    Hash64 longer;
    longer.add(buf.data(), n);
    longer.add("\0", 1);
    EXPECT_NE(longer.value(), whole.value()) << n;
  }
}

TEST(Checksum, Crc32OfLargeBuffersIsIncremental) {
  std::vector<unsigned char> buf(3 << 20);
  for (std::size_t i = 0; i < buf.size(); ++i) buf[i] = static_cast<unsigned char>(i * 2654435761u >> 24);
  const std::uint32_t whole = crc32(buf.data(), buf.size());
  EXPECT_EQ(crc32(buf.data() + 1000, buf.size() - 1000, crc32(buf.data(), 1000)), whole);
}

TEST(Checksum, Crc32CombineIsTheCrcOfTheConcatenation) {
  std::string s(100000, '\0');
  std::uint64_t x = 88172645463325252ull;
  for (char& c : s) {
    x ^= x << 13, x ^= x >> 7, x ^= x << 17;
    c = static_cast<char>(x);
  }
  for (std::size_t cut : {std::size_t{0}, std::size_t{1}, std::size_t{4095}, std::size_t{65536}, s.size()}) {
    const std::uint32_t a = crc32(s.data(), cut), b = crc32(s.data() + cut, s.size() - cut);
    EXPECT_EQ(crc32_combine(a, b, s.size() - cut), crc32(s.data(), s.size())) << cut;
  }
}

}  // namespace tnm
