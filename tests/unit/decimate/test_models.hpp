#pragma once
// Finest-level TN-models for the decimation tests, built directly from a seeded fractal
// grid (no construct module): two counter-clockwise triangles per cell, and networks
// whose links follow mesh edges (a river with a tributary, a lake ring, a road that
// crosses the river at a bridge vertex).
#include <cstdint>
#include <vector>

#include "model/tn_model.hpp"
#include "support/synthetic.hpp"

namespace tnm::test {

struct GridModelSpec {
  int cols = 60, rows = 50;
  double spacing = 10;   // metres between posts (x)
  double stretch_y = 1;  // y spacing = spacing * stretch_y (inexact values: near-collinear posts)
  std::uint32_t seed = 1;
  double relief = 100;                 // metres
  bool alternate_diagonals = true;     // else every cell is split south-west to north-east
  bool networks = true;                // river + tributary, lake, road with a bridge
  bool lake = true, tributary = true;  // parts of the networks that change heights
  bool round_lake = false;          // lake outline: a staircase circle (many corners) instead of a rectangle
  bool flat_west_half = false;      // posts with c < cols/2 all at one height
  double plane_x = 0, plane_y = 0;  // if either is set: z = plane_x*x + plane_y*y + 10 (no fractal)
  bool lattice = true;              // the model carries its post lattice (as a raster's does)
};

struct GridModel {
  TNModel model;
  GridModelSpec spec;
  std::size_t river = 0, lake = 0, road = 0;  // network indices (when networks are on)
  double lake_z = 0;
  std::vector<VertexId> lake_vertices;  // ring and interior
  double flat_z = 0;
};

GridModel make_grid_model(const GridModelSpec& spec);

inline VertexId grid_vertex(const GridModelSpec& s, int c, int r) {
  return static_cast<VertexId>(r * s.cols + c);
}

}  // namespace tnm::test
