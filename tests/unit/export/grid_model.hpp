#pragma once
// A seeded synthetic tile for the glTF / 3D Tiles tests: a fractal grid in a real CRS,
// one level per stride (the coarsest first: level k uses every strides[k]-th post), and
// a network "ridge" along the middle row whose chain at each level is that level's
// posts on the row (so it runs along mesh edges).
#include <string>
#include <vector>

#include "io/crs.hpp"
#include "model/tn_model.hpp"
#include "support/synthetic.hpp"

namespace tnm::test {

inline std::string utm13n_wkt() { return resolve_crs("EPSG:32613", "test"); }

// cols and rows must be 1 + a multiple of every stride; the middle row too.
inline TNModel grid_model(const Grid& g, const std::vector<int>& strides, const std::string& crs_wkt) {
  TNModel m;
  m.crs_wkt = crs_wkt;
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) m.points.add(g.post(c, r), kPointTerrain);
  const auto id = [&](int c, int r) { return static_cast<VertexId>(r * g.cols + c); };
  CurveNetwork ridge{"ridge", NetworkClass::road, {}, {}, {}};
  const int mid = (g.rows - 1) / 2;
  ridge.nodes = {{0, id(0, mid), NodeKind::end}, {1, id(g.cols - 1, mid), NodeKind::end}};
  ridge.links = {{0, 0, 1, 1, 0, {}}};
  m.networks = {ridge};
  for (int s : strides) {
    Level lv;
    lv.tolerance = 10.0 * (s - 1);
    for (int r = 0; r + s < g.rows; r += s)
      for (int c = 0; c + s < g.cols; c += s) {
        lv.mesh.add_triangle(id(c, r), id(c + s, r), id(c + s, r + s));
        lv.mesh.add_triangle(id(c, r), id(c + s, r + s), id(c, r + s));
      }
    lv.mesh.build_twins();
    LinkChains lc;
    std::vector<VertexId> chain;
    for (int c = 0; c < g.cols; c += s) chain.push_back(id(c, mid));
    lc.add_chain(chain);
    lv.chains = {lc};
    m.levels.push_back(std::move(lv));
  }
  return m;
}

}  // namespace tnm::test
