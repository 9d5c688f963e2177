#pragma once
// Aoi: an export's area of interest, a polygon (one or more disjoint parts, no holes) in
// the store's working CRS, cut into convex pieces so that clipping a triangle or a
// segment against it is a sequence of half-plane clips (export/clip_level.hpp).
//
// A convex ring is one piece. A non-convex ring is triangulated by ear clipping and the
// triangles are merged greedily across their diagonals while the union stays strictly
// convex (Hertel & Mehlhorn 1983: at most 4x the minimum number of convex pieces). The
// pieces tile the polygon exactly: their vertices are the ring's own vertices, so the
// diagonals add no new coordinates.
#include <filesystem>
#include <string>
#include <vector>

#include "core/geometry.hpp"

namespace tnm {

struct AoiPiece {
  std::vector<Vec2> ring;  // strictly convex, counter-clockwise, no repeated closing point
  Box2 bounds;
  // outline[k]: edge ring[k] -> ring[k + 1] lies on the polygon's outline (else it is a
  // diagonal between two pieces, inside the polygon).
  std::vector<std::uint8_t> outline;
};

class Aoi {
 public:
  Aoi() = default;
  // The closed box [min_x, max_x] x [min_y, max_y]; ConfigError if it is empty or not finite.
  static Aoi box(const Box2& b);
  // Parts of a polygon, each an outer ring (either orientation, closing point optional).
  // Repeated points and straight-angle (collinear) vertices are dropped. Throws
  // InputError (naming `what`) for a ring with fewer than 3 distinct corners, zero area,
  // a non-finite coordinate, a self-intersection, or two parts that overlap.
  static Aoi polygon(std::vector<std::vector<Vec2>> parts, const std::string& what = "AOI polygon");

  const std::vector<std::vector<Vec2>>& parts() const { return parts_; }  // CCW, cleaned
  const std::vector<AoiPiece>& pieces() const { return pieces_; }
  const Box2& bounds() const { return bounds_; }
  bool is_box() const { return is_box_; }
  double area() const;  // of the polygon (sum of the parts)

  // Pieces whose bounds meet b (closed), in piece order, appended to out (cleared first).
  void pieces_meeting(const Box2& b, std::vector<std::uint32_t>& out) const;
  // Whether p lies in the closed polygon (in or on some piece; exact predicates).
  bool contains(Vec2 p) const;

 private:
  void build_index();

  std::vector<std::vector<Vec2>> parts_;
  std::vector<AoiPiece> pieces_;
  Box2 bounds_;
  bool is_box_ = false;
  // A uniform grid over bounds_ listing the pieces whose bounds meet each cell.
  int cols_ = 1, rows_ = 1;
  double cell_w_ = 0, cell_h_ = 0;
  std::vector<std::uint32_t> cell_start_, cell_items_;
};

// "minx,miny,maxx,maxy" (commas, optional spaces) -> Aoi::box. ConfigError naming
// --aoi for anything else.
Aoi parse_aoi_box(const std::string& text);

// The box [min_x, max_x] x [min_y, max_y] given in another CRS (`box_crs`: EPSG:n, WKT
// or PROJ; x and y in traditional GIS order, longitude first), as the polygon it covers
// in the store's CRS: its edges densified (64 points each) and transformed. The box
// itself (Aoi::box) when the two CRSs are the same. ConfigError naming --aoi-crs for a
// CRS it cannot resolve; InputError when a point cannot be transformed (a local CRS,
// or outside the projection's domain).
Aoi aoi_box_in_crs(const Box2& box, const std::string& box_crs, const std::string& target_crs_wkt);

// Every polygon of every layer of a vector file (GDAL/OGR: GeoPackage, GeoJSON,
// Shapefile, ...), unioned, reprojected from the file's CRS to `target_crs_wkt` (the
// store's) when they differ; a file without a CRS is taken to be in the target CRS (with
// a warning). InputError naming the file for no polygon, holes, invalid geometry or an
// unreadable file. Curved geometries are linearized by GDAL.
Aoi read_aoi_file(const std::filesystem::path& file, const std::string& target_crs_wkt);

}  // namespace tnm
