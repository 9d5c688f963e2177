#include "app/cmd_render.hpp"

#include <fmt/format.h>

#include <iostream>
#include <optional>

#include "core/error.hpp"
#include "core/timer.hpp"
#include "io/crs.hpp"
#include "qa/render_store.hpp"
#include "store/manifest.hpp"

namespace tnm {
namespace {

struct RenderArgs {
  std::string store;
  std::optional<int> level;
  std::string compare;
  std::string aoi;
  std::string aoi_crs;  // --aoi-crs: the CRS --aoi is in
  bool wireframe = false;
  bool no_networks = false;
  int size = 1024;
  double z_factor = 0;
  std::string output;
};
RenderArgs render_args;

std::vector<double> parse_numbers(const std::string& s, const char* option, std::size_t count) {
  std::vector<double> v;
  std::string cur;
  auto flush = [&] {
    std::size_t used = 0;
    double d = 0;
    try {
      d = std::stod(cur, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (cur.empty() || used != cur.size() || !std::isfinite(d))
      throw ConfigError(
          fmt::format("{}: '{}' is not a number (expected {} comma-separated numbers)", option, cur, count));
    v.push_back(d);
    cur.clear();
  };
  for (char c : s) {
    if (c == ',')
      flush();
    else if (c != ' ')
      cur += c;
  }
  flush();
  if (v.size() != count)
    throw ConfigError(fmt::format("{}: '{}' has {} values (expected {})", option, s, v.size(), count));
  return v;
}

}  // namespace

void register_render(CLI::App& app) {
  auto* r = app.add_subcommand("render", "Picture of a level: hillshade with the networks (PNG)");
  r->add_option("store", render_args.store, "store directory")->required();
  r->add_option("--level", render_args.level, "level (0 = coarsest)");
  r->add_option("--compare", render_args.compare, "K1,K2: two levels side by side, same area and scale");
  r->add_option("--aoi", render_args.aoi,
                "minx,miny,maxx,maxy in the working CRS (default: the whole store)");
  r->add_option("--aoi-crs", render_args.aoi_crs,
                "CRS of --aoi (EPSG:n, WKT or PROJ; lon,lat order for EPSG:4326): the picture covers the "
                "box's extent in the working CRS");
  r->add_flag("--wireframe", render_args.wireframe, "draw the triangle edges");
  r->add_flag("--no-networks", render_args.no_networks, "terrain only");
  r->add_option("--size", render_args.size, "width in pixels (of each panel)")->check(CLI::Range(16, 16384));
  r->add_option("--z-factor", render_args.z_factor,
                "hillshade vertical exaggeration (default: from the slopes)")
      ->check(CLI::Range(0.0, 1e6));
  r->add_option("-o,--output", render_args.output, "PNG file")->required();
}

int run_render() {
  Timer t;
  RenderRequest req;
  if (render_args.level && !render_args.compare.empty())
    throw ConfigError("render: give --level K or --compare K1,K2, not both");
  if (render_args.level) {
    if (*render_args.level < 0) throw ConfigError(fmt::format("--level: {} is negative", *render_args.level));
    req.levels = {static_cast<std::size_t>(*render_args.level)};
  } else if (!render_args.compare.empty()) {
    for (const double k : parse_numbers(render_args.compare, "--compare", 2)) {
      if (k < 0 || k != std::floor(k))
        throw ConfigError(fmt::format("--compare: {} is not a level number", k));
      req.levels.push_back(static_cast<std::size_t>(k));
    }
  } else {
    throw ConfigError("render: --level K or --compare K1,K2 is required");
  }
  if (!render_args.aoi.empty()) {
    const auto v = parse_numbers(render_args.aoi, "--aoi", 4);
    if (!(v[0] < v[2] && v[1] < v[3]))
      throw ConfigError(
          fmt::format("--aoi: {} is empty (expected minx,miny,maxx,maxy with min < max)", render_args.aoi));
    req.aoi = Box2{v[0], v[1], v[2], v[3]};
    if (!render_args.aoi_crs.empty()) {
      const Transform to_store(resolve_crs(render_args.aoi_crs, "--aoi-crs"),
                               read_manifest(render_args.store).crs_wkt, "--aoi-crs");
      req.aoi = to_store.apply_bounds(*req.aoi, "--aoi " + render_args.aoi);
    }
  } else if (!render_args.aoi_crs.empty()) {
    throw ConfigError("--aoi-crs: needs --aoi (a box in that CRS)");
  }
  req.width = render_args.size;
  req.style.wireframe = render_args.wireframe;
  req.style.networks = !render_args.no_networks;
  req.style.bridges = !render_args.no_networks;
  req.style.z_factor = render_args.z_factor;
  const RgbImage img = render_store(render_args.store, req);
  const std::filesystem::path out = render_args.output;
  if (out.has_parent_path()) std::filesystem::create_directories(out.parent_path());
  write_png(img, out);
  std::cout << fmt::format("rendered {}x{} to {} in {:.2f} s\n", img.width(), img.height(), out.string(),
                           t.seconds());
  return 0;
}

}  // namespace tnm
