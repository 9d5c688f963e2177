#pragma once
// TriangleLocator: finds the triangle of a level's mesh that holds a point (x, y), with a
// uniform bucket grid over the triangles' bounding boxes (about one cell per triangle).
// Used to measure vertical errors and to sample a surface; the mesh and points must
// outlive the locator.
#include <cstdint>
#include <optional>
#include <vector>

#include "core/geometry.hpp"
#include "model/mesh.hpp"
#include "model/point_store.hpp"

namespace tnm {

class TriangleLocator {
 public:
  TriangleLocator(const Mesh& mesh, const PointStore& points);

  // The surface height at (x, y) by linear interpolation in the triangle holding it
  // (a point on an edge or vertex counts as inside, within 1e-9 in barycentric terms);
  // nullopt outside the mesh.
  std::optional<double> height(double x, double y) const;
  // The triangle holding (x, y), or kNone.
  TriangleId locate(double x, double y) const;

 private:
  int cell_x(double x) const;
  int cell_y(double y) const;

  const Mesh& mesh_;
  const PointStore& points_;
  Box2 box_;
  int nx_ = 1, ny_ = 1;
  double cw_ = 1, ch_ = 1;
  std::vector<std::uint32_t> start_;
  std::vector<TriangleId> items_;
};

}  // namespace tnm
