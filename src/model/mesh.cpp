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
  // Each edge has at most one "up" half-edge (origin < dest) and one "down" one: the up
  // half-edges with their dests, grouped by origin (a counting sort), and each down
  // half-edge a -> b finds its twin b -> a in b's group. Linear, no hash map (so the
  // result does not depend on hashing), and no look-up of another half-edge's dest.
  const std::size_t n = origin_.size(), nv = vertex_bound();
  auto non_manifold = [](VertexId a, VertexId b) {
    return RuntimeError("mesh: edge " + std::to_string(std::min(a, b)) + "-" + std::to_string(std::max(a, b)) +
                        " is non-manifold (used more than twice or twice in one direction)");
  };
  std::vector<std::uint32_t> start(nv + 1, 0);
  for (HalfEdgeId h = 0; h < n; ++h)
    if (origin_[h] < dest(h)) ++start[origin_[h] + 1];
  for (std::size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  struct Up {
    VertexId dest;
    HalfEdgeId h;
  };
  std::vector<Up> up(start[nv]);
  {
    std::vector<std::uint32_t> at(start.begin(), start.end() - 1);
    for (HalfEdgeId h = 0; h < n; ++h)
      if (origin_[h] < dest(h)) up[at[origin_[h]]++] = {dest(h), h};
  }
  for (std::size_t a = 0; a < nv; ++a)
    for (std::uint32_t i = start[a]; i < start[a + 1]; ++i)
      for (std::uint32_t j = start[a]; j < i; ++j)
        if (up[i].dest == up[j].dest) throw non_manifold(static_cast<VertexId>(a), up[i].dest);
  std::fill(twin_.begin(), twin_.end(), kNone);
  for (HalfEdgeId h = 0; h < n; ++h) {
    const VertexId a = origin_[h], b = dest(h);
    if (a < b) continue;
    if (a == b) throw non_manifold(a, b);
    for (std::uint32_t i = start[b]; i < start[b + 1]; ++i)
      if (up[i].dest == a) {
        if (twin_[up[i].h] != kNone) throw non_manifold(a, b);
        twin_[up[i].h] = h;
        twin_[h] = up[i].h;
        break;
      }
  }
  // Down half-edges left without a twin are on the boundary: none may repeat.
  std::vector<std::uint64_t> lonely;
  for (HalfEdgeId h = 0; h < n; ++h)
    if (twin_[h] == kNone && origin_[h] > dest(h))
      lonely.push_back((static_cast<std::uint64_t>(origin_[h]) << 32) | dest(h));
  std::sort(lonely.begin(), lonely.end());
  const auto twice = std::adjacent_find(lonely.begin(), lonely.end());
  if (twice != lonely.end())
    throw non_manifold(static_cast<VertexId>(*twice >> 32), static_cast<VertexId>(*twice & 0xffffffffu));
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
