#pragma once
// Invariant checks of the model, used by tests, `tnm info` and QA. Each returns the
// list of problems found (empty = valid), phrased for a human.
#include <span>
#include <string>
#include <vector>

#include "model/tn_model.hpp"

namespace tnm {

// Twin symmetry, twins are reversed edges, every triangle counter-clockwise and
// non-degenerate by exact orientation, no duplicate edges, each used vertex has one
// fan (manifold), and Euler characteristic V - E + F == 1 (a topological disk).
std::vector<std::string> check_mesh(const Mesh& mesh, const PointStore& points);

// Every link chain of the level is a path of constrained mesh edges, has >= 2
// vertices, starts at its from-node's vertex and ends at its to-node's vertex.
std::vector<std::string> check_links(const TNModel& model, std::size_t level);

// Brute-force O(n*m) test that no two link segments of a level cross or overlap
// except at shared chain vertices. For tests on small models.
std::vector<std::string> check_link_crossings(const TNModel& model, std::size_t level);

struct VerticalError {
  double max = 0;         // max |z_sample - z_surface| (m)
  double rmse = 0;
  std::size_t count = 0;  // samples measured
  std::size_t outside = 0;  // samples outside the mesh (not measured)
  std::size_t worst = kNone;  // index of the sample with the max error
};

// Vertical error of the level's surface against samples (x, y, z), located in the
// mesh with a uniform bucket grid over triangles.
VerticalError measure_vertical_error(const Mesh& mesh, const PointStore& points,
                                     std::span<const Vec3> samples);

}  // namespace tnm
