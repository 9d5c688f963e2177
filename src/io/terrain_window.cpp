// The tiled-job side of the terrain readers (TILING.md): the raster lattice tile lines
// snap to, the extent and outline of an input without reading its samples, and the
// samples of one working-CRS window, identical to read_terrain's there.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>

#include "core/error.hpp"
#include "io/convex_hull.hpp"
#include "io/crs.hpp"
#include "io/input_shape.hpp"
#include "io/readers.hpp"
#include "io/terrain_readers.hpp"

namespace tnm {

std::optional<RasterLattice> raster_lattice(const TerrainInfo& info, const std::string& working_wkt) {
  const auto& gt = info.geotransform;
  if (!info.is_raster || info.cols < 1 || info.rows < 1) return std::nullopt;
  if (gt[2] != 0 || gt[4] != 0 || gt[1] == 0 || gt[5] == 0) return std::nullopt;
  if (!same_crs(info.crs_wkt, working_wkt)) return std::nullopt;
  // The south-west post, through the same expression as the readers' post (c, r):
  // gt0 + (c + .5) gt1 + (r + .5) gt2 with gt2 == 0 adds an exact zero.
  const double c = gt[1] > 0 ? 0.0 : info.cols - 1.0;
  const double r = gt[5] < 0 ? info.rows - 1.0 : 0.0;
  RasterLattice l;
  l.x_first = gt[0] + (c + 0.5) * gt[1] + (r + 0.5) * gt[2];
  l.y_first = gt[3] + (c + 0.5) * gt[4] + (r + 0.5) * gt[5];
  l.dx = std::abs(gt[1]);
  l.dy = std::abs(gt[5]);
  l.cols = info.cols;
  l.rows = info.rows;
  return l;
}

Box2 terrain_extent(const TerrainInput& in, const std::filesystem::path& base_dir,
                    const std::string& working_wkt) {
  const std::string path = io_detail::resolve_path(in.path, base_dir);
  io_detail::OpenedTerrain o = io_detail::open_terrain(in, path);
  return io_detail::input_shape(in, path, working_wkt, o)->extent;
}

std::vector<Vec2> terrain_outline(const TerrainInput& in, const std::filesystem::path& base_dir,
                                  const std::string& working_wkt) {
  const std::string path = io_detail::resolve_path(in.path, base_dir);
  io_detail::OpenedTerrain o = io_detail::open_terrain(in, path);
  return io_detail::input_shape(in, path, working_wkt, o)->outline;
}

std::vector<Vec2> terrain_domain(const std::vector<TerrainInput>& inputs,
                                 const std::filesystem::path& base_dir, const std::string& working_wkt,
                                 std::vector<std::string>* warnings) {
  if (inputs.size() == 1) return terrain_outline(inputs[0], base_dir, working_wkt);
  std::vector<Vec3> corners;
  double covered = 0;  // the inputs' areas summed (overlaps counted twice)
  for (const TerrainInput& in : inputs) {
    const std::vector<Vec2> o = terrain_outline(in, base_dir, working_wkt);
    covered += std::abs(io_detail::signed_area2(o)) / 2;
    for (const Vec2& p : o) corners.push_back({p.x, p.y, 0});
  }
  std::vector<Vec2> hull = io_detail::convex_hull(corners);
  const double area = std::abs(io_detail::signed_area2(hull)) / 2;
  if (warnings && covered < 0.95 * area)
    warnings->push_back(fmt::format(
        "terrain: the {} inputs cover about {:.0f} % of their convex hull, the domain networks are "
        "clipped to: networks over the gaps are kept, with heights from the samples around them "
        "(where a tile has no sample near them, the run stops with an error)",
        inputs.size(), 100 * covered / std::max(area, 1e-300)));
  return hull;
}

struct TerrainWindowReader::Impl {
  TerrainInput in;
  std::string path, working_wkt, on_bad_sample;
  std::shared_ptr<const io_detail::InputShape> shape;
  io_detail::OpenedTerrain opened;                   // not opened for an indexed point layer
  std::optional<io_detail::RasterBoxReader> raster;  // a raster's
};

TerrainWindowReader::TerrainWindowReader(const TerrainInput& in, const std::filesystem::path& base_dir,
                                         const std::string& working_wkt, const std::string& on_bad_sample)
    : impl_(std::make_unique<Impl>()) {
  if (on_bad_sample != "fail" && on_bad_sample != "skip") {
    throw ConfigError(fmt::format("rules.on_bad_sample: '{}' is not one of fail, skip", on_bad_sample));
  }
  Impl& m = *impl_;
  m.in = in;
  m.path = io_detail::resolve_path(in.path, base_dir);
  m.working_wkt = working_wkt;
  m.on_bad_sample = on_bad_sample;
  m.shape = io_detail::cached_input_shape(in, m.path, working_wkt);
  if (m.shape && m.shape->points.index) return;
  m.opened = io_detail::open_terrain(in, m.path);
  m.shape = io_detail::input_shape(in, m.path, working_wkt, m.opened);
  if (m.opened.raster) m.raster.emplace(*m.opened.ds, m.opened.input, m.path, working_wkt);
}

TerrainWindowReader::~TerrainWindowReader() = default;

TerrainSamples TerrainWindowReader::read(const Box2& window) {
  Impl& m = *impl_;
  TerrainSamples s;
  if (!m.opened.ds)
    s = io_detail::read_indexed_points_box(m.shape->points, m.on_bad_sample, window);
  else if (m.raster)
    s = m.raster->read(window, m.on_bad_sample);
  else
    s = io_detail::read_points_box(*m.opened.ds, m.opened.input, m.path, m.working_wkt, m.on_bad_sample,
                                   window, m.shape->points);
  s.domain = m.shape->outline;
  return s;
}

TerrainSamples read_terrain_window(const TerrainInput& in, const std::filesystem::path& base_dir,
                                   const std::string& working_wkt, const Box2& window,
                                   const std::string& on_bad_sample) {
  return TerrainWindowReader(in, base_dir, working_wkt, on_bad_sample).read(window);
}

}  // namespace tnm
