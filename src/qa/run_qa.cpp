#include "qa/run_qa.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <optional>

#include "core/timer.hpp"
#include "qa/histogram_png.hpp"
#include "qa/inspect_store.hpp"
#include "qa/level_canvas.hpp"
#include "qa/render_store.hpp"
#include "store/manifest.hpp"
#include "store/tile_file.hpp"

namespace tnm {
namespace fs = std::filesystem;
namespace {

// A square area of half-size `half` around (x, y).
Box2 around(double x, double y, double half) { return {x - half, y - half, x + half, y + half}; }

}  // namespace

QaReport run_qa(const QaOptions& opt) {
  Timer timer;
  const Manifest m = read_manifest(opt.store);
  fs::create_directories(opt.out);
  const std::size_t nlev = m.levels.size();

  // Whole-domain canvases, fed while the checks visit each tile.
  std::optional<Box2> extent;
  std::vector<LevelCanvas> domain;
  std::vector<std::size_t> domain_levels;
  if (opt.renders && nlev > 0) {
    extent = store_extent(opt.store, m);
    if (!extent->empty() && extent->width() > 0 && extent->height() > 0) {
      const auto [w, h] = panel_size(*extent, opt.render_width);
      domain_levels = {nlev - 1};
      if (nlev > 1) domain_levels.push_back(0);
      for (std::size_t i = 0; i < domain_levels.size(); ++i) domain.emplace_back(*extent, w, h);
    } else {
      extent.reset();
    }
  }
  QaReport r = inspect_store(opt.store, opt.keep_per_check, [&](const TNModel& model, const std::string&) {
    for (std::size_t i = 0; i < domain.size(); ++i)
      if (domain_levels[i] < model.levels.size()) domain[i].add_tile(model, domain_levels[i]);
  });

  // Histograms.
  for (QaLevel& L : r.levels) {
    if (L.histogram.counts.empty()) continue;
    L.histogram_png = fmt::format("hist_level_{}.png", L.level);
    write_png(draw_histogram(L.histogram, fmt::format("LEVEL {} ERRORS (M)", L.level)),
              opt.out / L.histogram_png);
  }

  if (!domain.empty()) {
    const double zf = domain[0].suggested_z_factor();
    const char* names[] = {"render_finest.png", "render_coarsest.png"};
    for (std::size_t i = 0; i < domain.size(); ++i) {
      const RgbImage img = compose_panels({domain[i].finish(zf)}, {level_label(m, domain_levels[i])});
      write_png(img, opt.out / names[i]);
      r.renders.push_back({names[i],
                           fmt::format("The whole domain at the {} level ({}), hillshade with the networks.",
                                       i == 0 ? "finest" : "coarsest", level_label(m, domain_levels[i])),
                           img.width(), img.height()});
    }

    // Close-ups: the largest error (finest next to the level where it is), and the first
    // failing finding that has a place (finest level, with edges).
    const double spacing = std::sqrt(extent->width() * extent->height() /
                                     std::max<double>(1.0, static_cast<double>(r.levels.back().vertices)));
    const double half = std::min(25 * spacing, 0.5 * std::max(extent->width(), extent->height()));
    std::size_t worst_level = nlev;
    for (std::size_t k = 0; k < r.levels.size(); ++k)
      if (!std::isnan(r.levels[k].worst_x) && r.levels[k].max_error > 0 &&
          (worst_level == nlev || r.levels[k].max_error > r.levels[worst_level].max_error))
        worst_level = k;
    const int cw = std::max(200, opt.render_width / 2);
    if (worst_level < nlev) {
      const QaLevel& L = r.levels[worst_level];
      RenderRequest req;
      req.levels = {nlev - 1, worst_level};
      req.aoi = around(L.worst_x, L.worst_y, half);
      req.width = cw;
      req.style.wireframe = true;
      req.marker = Vec2{L.worst_x, L.worst_y};
      const RgbImage img = render_store(opt.store, req);
      write_png(img, opt.out / "render_worst.png");
      r.renders.push_back(
          {"render_worst.png",
           fmt::format("The largest error: {:.3f} m at level {} in tile {} at ({:.1f}, {:.1f}) "
                       "(marked), the finest level on the left, level {} on the right, triangle "
                       "edges drawn.",
                       L.max_error, worst_level, L.worst_tile, L.worst_x, L.worst_y, worst_level),
           img.width(), img.height()});
    }
    std::optional<QaFinding> placed;
    for (const QaFinding& f : r.findings.kept())
      if (f.severity == QaSeverity::fail && f.has_xy()) {
        placed = f;
        break;
      }
    if (placed) {
      const QaFinding& f = *placed;
      RenderRequest req;
      const std::size_t k = f.level >= 0 && static_cast<std::size_t>(f.level) < nlev ? f.level : nlev - 1;
      req.levels = {k};
      req.aoi = around(f.x, f.y, std::max(4 * spacing, half / 4));
      req.width = cw;
      req.style.wireframe = true;
      req.marker = Vec2{f.x, f.y};
      const RgbImage img = render_store(opt.store, req);
      write_png(img, opt.out / "render_failure.png");
      r.renders.push_back(
          {"render_failure.png",
           fmt::format("The first failing check with a place, {}, at ({:.1f}, {:.1f}) (marked), level {} "
                       "with its triangle edges: {}",
                       f.check, f.x, f.y, k, f.message),
           img.width(), img.height()});
    }
  }

  r.seconds = timer.seconds();
  r.peak_rss = peak_rss_bytes();
  write_file_atomic(opt.out / "report.json", to_json(r).dump(2) + "\n");
  write_file_atomic(opt.out / "report.html", report_html(r));
  spdlog::debug("qa: {} in {:.2f} s", r.status, r.seconds);
  return r;
}

}  // namespace tnm
