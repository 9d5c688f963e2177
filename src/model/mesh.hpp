#pragma once
// Mesh: compact half-edge structure for one level (DESIGN.md section 2).
//
// Triangle t owns half-edges 3t, 3t+1, 3t+2 in counter-clockwise order; next() and
// prev() are implicit. Stored per half-edge: the origin vertex, the twin half-edge
// (kNone on the mesh boundary) and a flag byte. Half-edge h runs from origin(h) to
// origin(next(h)); it belongs to triangle h/3.
#include <cstdint>
#include <span>
#include <vector>

#include "core/ids.hpp"

namespace tnm {

// Half-edge flag bits.
enum EdgeFlag : std::uint8_t {
  kEdgeConstrained = 1u << 0,  // part of a network link (or another forced edge)
  kEdgeBorder = 1u << 1,       // on a tile border
  // Network classes whose links run along this edge (several may share one edge).
  kEdgeRiver = 1u << 2,
  kEdgeLake = 1u << 3,
  kEdgeRoad = 1u << 4,
  kEdgeRail = 1u << 5,
  kEdgeCoast = 1u << 6,
  kEdgeOther = 1u << 7,
};

class Mesh {
 public:
  static HalfEdgeId next(HalfEdgeId h) { return 3 * (h / 3) + (h + 1) % 3; }
  static HalfEdgeId prev(HalfEdgeId h) { return 3 * (h / 3) + (h + 2) % 3; }
  static TriangleId triangle(HalfEdgeId h) { return h / 3; }

  std::size_t num_triangles() const { return origin_.size() / 3; }
  std::size_t num_half_edges() const { return origin_.size(); }

  VertexId origin(HalfEdgeId h) const { return origin_[h]; }
  VertexId dest(HalfEdgeId h) const { return origin_[next(h)]; }
  HalfEdgeId twin(HalfEdgeId h) const { return twin_[h]; }
  std::uint8_t flags(HalfEdgeId h) const { return flags_[h]; }
  bool is_boundary(HalfEdgeId h) const { return twin_[h] == kNone; }
  bool is_constrained(HalfEdgeId h) const { return (flags_[h] & kEdgeConstrained) != 0; }
  VertexId vertex(TriangleId t, int i) const { return origin_[3 * t + i]; }

  void set_origin(HalfEdgeId h, VertexId v) { origin_[h] = v; }
  void set_twin(HalfEdgeId h, HalfEdgeId t) { twin_[h] = t; }
  void set_flags(HalfEdgeId h, std::uint8_t f) { flags_[h] = f; }
  void add_flags(HalfEdgeId h, std::uint8_t f) { flags_[h] |= f; }

  // Appends triangle (a, b, c), which must be counter-clockwise; twins start as kNone.
  TriangleId add_triangle(VertexId a, VertexId b, VertexId c);
  void reserve_triangles(std::size_t n);
  void clear();

  // Recomputes every twin from the origins (an edge shared by two triangles in
  // opposite directions). Throws RuntimeError if an edge is used more than twice or
  // twice in the same direction (a non-manifold input).
  void build_twins();

  // Largest vertex id used + 1 (0 for an empty mesh).
  std::size_t vertex_bound() const;

  // For each vertex < vertex_bound(), one outgoing half-edge (kNone if unused). For a
  // vertex on the boundary it is the outgoing boundary half-edge, so a rotation with
  // next_around() visits the whole fan.
  std::vector<HalfEdgeId> outgoing_half_edges() const;

  // Rotates counter-clockwise around origin(h): the next outgoing half-edge, or kNone
  // at the boundary.
  HalfEdgeId next_around(HalfEdgeId h) const {
    const HalfEdgeId t = twin_[prev(h)];
    return t;
  }

  // Renumbers vertices: v becomes new_of_old[v].
  void remap_vertices(std::span<const VertexId> new_of_old);

  std::span<const VertexId> origins() const { return origin_; }
  std::span<const HalfEdgeId> twins() const { return twin_; }
  std::span<const std::uint8_t> all_flags() const { return flags_; }

  // Raw access for serialization and kernels working on flat arrays.
  std::vector<VertexId>& origin_array() { return origin_; }
  std::vector<HalfEdgeId>& twin_array() { return twin_; }
  std::vector<std::uint8_t>& flag_array() { return flags_; }

  friend bool operator==(const Mesh&, const Mesh&) = default;

 private:
  std::vector<VertexId> origin_;
  std::vector<HalfEdgeId> twin_;
  std::vector<std::uint8_t> flags_;
};

}  // namespace tnm
