#include "model/mesh.hpp"

#include <algorithm>
#include <string>

#include "core/error.hpp"

namespace tnm {

TriangleId Mesh::add_triangle(VertexId a, VertexId b, VertexId c) {
  const auto t = static_cast<TriangleId>(num_triangles());
  origin_.insert(origin_.end(), {a, b, c});
  twin_.insert(twin_.end(), {kNone, kNone, kNone});
  flags_.insert(flags_.end(), {0, 0, 0});
  return t;
}

void Mesh::reserve_triangles(std::size_t n) {
  origin_.reserve(3 * n);
  twin_.reserve(3 * n);
  flags_.reserve(3 * n);
}

void Mesh::clear() {
  origin_.clear();
  twin_.clear();
  flags_.clear();
}

void Mesh::build_twins() {
  // Sort half-edges by their undirected key; equal keys are twins. O(n log n) and no
  // hash map, so the result does not depend on hashing.
  const std::size_t n = origin_.size();
  std::vector<HalfEdgeId> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<HalfEdgeId>(i);
  auto key = [this](HalfEdgeId h) {
    const VertexId a = origin(h), b = dest(h);
    return std::pair{std::min(a, b), std::max(a, b)};
  };
  std::sort(order.begin(), order.end(), [&](HalfEdgeId x, HalfEdgeId y) {
    const auto kx = key(x), ky = key(y);
    return kx != ky ? kx < ky : x < y;
  });
  std::fill(twin_.begin(), twin_.end(), kNone);
  for (std::size_t i = 0; i < n;) {
    std::size_t j = i + 1;
    while (j < n && key(order[j]) == key(order[i])) ++j;
    if (j - i > 2 || (j - i == 2 && origin(order[i]) == origin(order[i + 1]))) {
      throw RuntimeError("mesh: edge " + std::to_string(key(order[i]).first) + "-" +
                         std::to_string(key(order[i]).second) +
                         " is non-manifold (used " + std::to_string(j - i) +
                         " times or twice in one direction)");
    }
    if (j - i == 2) {
      twin_[order[i]] = order[i + 1];
      twin_[order[i + 1]] = order[i];
    }
    i = j;
  }
}

std::size_t Mesh::vertex_bound() const {
  VertexId m = 0;
  bool any = false;
  for (VertexId v : origin_) { m = std::max(m, v); any = true; }
  return any ? static_cast<std::size_t>(m) + 1 : 0;
}

std::vector<HalfEdgeId> Mesh::outgoing_half_edges() const {
  std::vector<HalfEdgeId> out(vertex_bound(), kNone);
  for (HalfEdgeId h = 0; h < origin_.size(); ++h)
    if (out[origin_[h]] == kNone) out[origin_[h]] = h;
  // Rotate clockwise (next(twin(h))) until the boundary: that half-edge starts the
  // fan, so next_around() from it visits every triangle. Interior fans close.
  for (auto& start : out) {
    if (start == kNone) continue;
    HalfEdgeId h = start;
    while (twin_[h] != kNone) {
      h = next(twin_[h]);
      if (h == start) break;
    }
    start = h;
  }
  return out;
}

void Mesh::remap_vertices(std::span<const VertexId> new_of_old) {
  for (auto& v : origin_) v = new_of_old[v];
}

}  // namespace tnm
