#pragma once
// Reading a glb back with tinygltf for the tests: typed accessor data, nodes by name,
// and glTF (y-up) positions turned back into the writer's z-up frame.
#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <array>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "core/geometry.hpp"

namespace tnm::test {

inline tinygltf::Model load_glb(const std::filesystem::path& p) {
  tinygltf::Model m;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  const bool ok = loader.LoadBinaryFromFile(&m, &err, &warn, p.string());
  EXPECT_TRUE(ok) << p << ": " << err;
  EXPECT_TRUE(err.empty()) << err;
  EXPECT_TRUE(warn.empty()) << warn;
  return m;
}

inline const unsigned char* accessor_bytes(const tinygltf::Model& m, int acc, std::size_t elem) {
  const tinygltf::Accessor& a = m.accessors.at(acc);
  const tinygltf::BufferView& v = m.bufferViews.at(a.bufferView);
  const std::size_t stride = a.ByteStride(v);
  return m.buffers.at(v.buffer).data.data() + v.byteOffset + a.byteOffset + elem * stride;
}

inline std::vector<std::array<float, 3>> read_vec3(const tinygltf::Model& m, int acc) {
  const tinygltf::Accessor& a = m.accessors.at(acc);
  EXPECT_EQ(a.componentType, TINYGLTF_COMPONENT_TYPE_FLOAT);
  EXPECT_EQ(a.type, TINYGLTF_TYPE_VEC3);
  std::vector<std::array<float, 3>> out(a.count);
  for (std::size_t i = 0; i < a.count; ++i) std::memcpy(out[i].data(), accessor_bytes(m, acc, i), 12);
  return out;
}

inline std::vector<std::uint32_t> read_indices(const tinygltf::Model& m, int acc) {
  const tinygltf::Accessor& a = m.accessors.at(acc);
  EXPECT_EQ(a.type, TINYGLTF_TYPE_SCALAR);
  std::vector<std::uint32_t> out(a.count);
  for (std::size_t i = 0; i < a.count; ++i) {
    const unsigned char* p = accessor_bytes(m, acc, i);
    if (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) {
      std::uint16_t s;
      std::memcpy(&s, p, 2);
      out[i] = s;
    } else {
      EXPECT_EQ(a.componentType, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT);
      std::memcpy(&out[i], p, 4);
    }
  }
  return out;
}

inline const tinygltf::Node* node_named(const tinygltf::Model& m, const std::string& name) {
  for (const auto& n : m.nodes)
    if (n.name == name) return &n;
  return nullptr;
}

// The root node's translation and a relative glTF position -> the frame point (z up):
// glTF (a, b, c) is frame (a, -c, b).
inline Vec3 frame_point(const std::vector<double>& t, const std::array<float, 3>& p) {
  return {t[0] + p[0], -(t[2] + p[2]), t[1] + p[1]};
}

}  // namespace tnm::test
