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
  // Half-edges grouped by origin (a counting sort); the twin of a->b is the b->a in b's
  // group. Linear, and no hash map, so the result does not depend on hashing.
  const std::size_t n = origin_.size(), nv = vertex_bound();
  std::vector<std::uint32_t> start(nv + 1, 0);
  for (const VertexId v : origin_) ++start[v + 1];
  for (std::size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  std::vector<HalfEdgeId> by_origin(n);
  {
    std::vector<std::uint32_t> at(start.begin(), start.end() - 1);
    for (std::size_t h = 0; h < n; ++h) by_origin[at[origin_[h]]++] = static_cast<HalfEdgeId>(h);
  }
  // The half-edges a -> b (from a's group).
  auto count_from = [&](VertexId a, VertexId b, HalfEdgeId* found) {
    std::size_t c = 0;
    for (std::uint32_t i = start[a]; i < start[a + 1]; ++i)
      if (dest(by_origin[i]) == b) {
        ++c;
        *found = by_origin[i];
      }
    return c;
  };
  std::fill(twin_.begin(), twin_.end(), kNone);
  for (std::size_t h = 0; h < n; ++h) {
    const VertexId a = origin(static_cast<HalfEdgeId>(h)), b = dest(static_cast<HalfEdgeId>(h));
    HalfEdgeId same = kNone, opposite = kNone;
    const std::size_t forward = count_from(a, b, &same), backward = count_from(b, a, &opposite);
    if (forward > 1 || backward > 1)
      throw RuntimeError("mesh: edge " + std::to_string(std::min(a, b)) + "-" + std::to_string(std::max(a, b)) +
                         " is non-manifold (used " + std::to_string(forward + backward) +
                         " times or twice in one direction)");
    twin_[h] = opposite;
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
