#pragma once
// Index types shared by every module. Indices are 32-bit: a tile holds far fewer than
// 4 billion vertices, and flat uint32 arrays halve the memory of a mesh.
#include <cstdint>
#include <limits>

namespace tnm {

using VertexId = std::uint32_t;
using HalfEdgeId = std::uint32_t;
using TriangleId = std::uint32_t;
using NodeId = std::uint32_t;
using LinkId = std::uint32_t;

inline constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

}  // namespace tnm
