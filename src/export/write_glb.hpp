#pragma once
// glTF 2.0 binary (glb) of one level: the terrain surface and the selected networks,
// written with tinygltf. Used by the single-file glb export (export_glb, a merged
// level) and by the 3D Tiles export (one glb per tile and level).
//
// Layout: one scene, one root node "tnm" whose translation (double precision) is the
// content's centre in frame coordinates; the positions (float32) are relative to it,
// as 3D Tiles producers do, so float32 loses nothing at planet scale. Its children:
// - node/mesh "terrain": TRIANGLES, POSITION + NORMAL (per vertex, area-weighted from
//   the triangles) + indices; counter-clockwise seen from above;
// - one node/mesh per network that has at least one segment, named after the
//   network: LINES (two indices per segment of each link's chain), POSITION, unlit
//   (KHR_materials_unlit) in a colour per network class. The line points are the
//   surface vertices' own coordinates, transformed by the same function, so the lines
//   lie exactly on the terrain.
// Axes: glTF is y-up, so a frame point (x, y, z) (z up: ECEF, or east/north/up in the
// working CRS) is stored as (x, z, -y). A 3D Tiles 1.1 client applies the standard
// y-up -> z-up rotation to glTF content, which maps it back to (x, y, z) in ECEF.
// asset.extras.tnm holds the level, its tolerance, the frame and the working CRS.
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "export/gltf_frame.hpp"
#include "export/level_surface.hpp"
#include "export/network_lines.hpp"

namespace tnm {

// What a glb holds, in frame coordinates (z up, metres, double).
struct GlbContent {
  GltfFrame::Kind frame = GltfFrame::Kind::ecef;
  int level = 0;
  Vec3 center;                                          // the root node's translation (z up)
  std::vector<Vec3> positions;                          // terrain vertices
  std::vector<std::array<std::uint32_t, 3>> triangles;  // indices into positions, CCW from above
  std::vector<NetworkLines> networks;                   // points in frame coordinates
};

// Transforms a working-CRS surface and its network lines into `frame`; the centre is
// the frame point of the centre of the surface's bounding box (x, y and z). This is
// the plug-in point for other transformations of what is exported (an AOI clip
// transforms the LevelSurface and the NetworkLines before this). Throws ConfigError
// naming `what` when the surface has no triangle, InputError when a point cannot be
// transformed.
GlbContent glb_content(LevelSurface surface, std::vector<NetworkLines> networks, const GltfFrame& frame,
                       const std::string& what);

struct GlbMeta {
  double tolerance = 0;  // the level's certified ε_k (m)
  std::string crs_name;  // the working CRS, for asset.extras
};

struct GlbStats {
  std::uint64_t bytes = 0;
  std::size_t vertices = 0, triangles = 0, line_segments = 0;
};

// Writes `content` to `out` atomically (temporary name, then rename). RuntimeError
// naming `out` when writing fails.
GlbStats write_glb(const GlbContent& content, const GlbMeta& meta, const std::filesystem::path& out);

}  // namespace tnm
