#pragma once
// Bulk start of a raster's first level: the plain part of the post grid coarsened at
// once to the conforming right-triangle (bintree) triangulation whose triangles fit
// their posts within select_eps; every removed post becomes a sample of the triangle
// holding it, checked exactly (orientation) to lie within eps vertically. The greedy
// collapses of the first level (Decimator::run_level) then go on from there, with the
// same certificate as if they had removed those posts themselves. The algorithm is
// described in lattice_start.cpp.
#include <cstdint>
#include <span>
#include <vector>

#include "core/geometry.hpp"
#include "model/mesh.hpp"
#include "model/tn_model.hpp"

namespace tnm {

struct LatticeStart {
  Mesh mesh;  // the coarsened surface (twins built); empty when nothing was removed
  // The removed vertices, each triangle's in one range, ranges in triangle order, its
  // worst sample first; counts: per triangle of mesh.
  std::vector<VertexId> samples;
  std::vector<std::uint32_t> counts;
  std::size_t removed = 0;
};

// finest: a valid triangulated disk over points; lattice: its raster posts; keep[v] != 0
// for vertices that must stay (locked, on a link). Posts near anything else than plain
// grid cells (a network, a kept or outline vertex, a cell the mesh does not split into
// two plain triangles, the lattice's edge) stay, as do their cells' triangles. Returns
// removed == 0 when the lattice does not describe the mesh or nothing can go.
LatticeStart lattice_start(const Mesh& finest, std::span<const Vec3> points, const LatticeVertices& lattice,
                           std::span<const std::uint8_t> keep, double select_eps, double eps);

}  // namespace tnm
