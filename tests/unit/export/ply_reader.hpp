#pragma once
// A small PLY reader for exactly what write_ply promises; fails the test on anything else.
#include <gtest/gtest.h>

#include <array>
#include <bit>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/geometry.hpp"

namespace tnm::test {

struct Ply {
  std::vector<std::string> header;
  std::vector<Vec3> vertices;
  std::vector<std::array<std::uint32_t, 3>> faces;
};

template <class U>
inline U get_le(const std::string& b, std::size_t& at) {
  U v = 0;
  for (std::size_t i = 0; i < sizeof(U); ++i)
    v |= static_cast<U>(static_cast<unsigned char>(b[at + i])) << (8 * i);
  at += sizeof(U);
  return v;
}

inline Ply read_ply(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string b = ss.str();
  Ply ply;
  std::size_t at = 0;
  std::size_t nv = 0, nf = 0;
  for (;;) {
    const std::size_t eol = b.find('\n', at);
    if (eol == std::string::npos) {
      ADD_FAILURE() << "no end_header";
      return ply;
    }
    const std::string line = b.substr(at, eol - at);
    at = eol + 1;
    ply.header.push_back(line);
    if (line.rfind("element vertex ", 0) == 0) nv = std::stoul(line.substr(15));
    if (line.rfind("element face ", 0) == 0) nf = std::stoul(line.substr(13));
    if (line == "end_header") break;
  }
  EXPECT_EQ(b.size(), at + 24 * nv + 13 * nf) << "body size";
  if (b.size() != at + 24 * nv + 13 * nf) return ply;
  for (std::size_t i = 0; i < nv; ++i) {
    Vec3 v;
    v.x = std::bit_cast<double>(get_le<std::uint64_t>(b, at));
    v.y = std::bit_cast<double>(get_le<std::uint64_t>(b, at));
    v.z = std::bit_cast<double>(get_le<std::uint64_t>(b, at));
    ply.vertices.push_back(v);
  }
  for (std::size_t i = 0; i < nf; ++i) {
    EXPECT_EQ(static_cast<unsigned char>(b[at]), 3u) << "face " << i;
    ++at;
    std::array<std::uint32_t, 3> f;
    for (auto& x : f) x = get_le<std::uint32_t>(b, at);
    ply.faces.push_back(f);
  }
  return ply;
}

}  // namespace tnm::test
