// Per-level figures of one tile: counts, certificate, vertical errors against the
// samples (every vertex of the finest level), histogram, mesh invariants.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "model/checks.hpp"
#include "qa/tile_checks.hpp"
#include "qa/triangle_locator.hpp"

namespace tnm {
namespace {

constexpr int kHistogramBins = 40;

// The configured ε_k of level k (levels numbered 0 coarsest .. N finest), if known.
std::optional<double> configured_tolerance(const QaRules& rules, std::size_t k, std::size_t nlevels) {
  if (k + 1 == nlevels) return 0.0;
  if (rules.tolerances.size() + 1 != nlevels) return std::nullopt;
  return rules.tolerances[nlevels - 2 - k];
}

}  // namespace

void check_level_errors(const TNModel& m, const std::string& tile, const QaRules& rules, QaReport& r) {
  const std::size_t nlev = m.levels.size();
  if (r.levels.size() < nlev) r.levels.resize(nlev);
  const auto samples = m.points.points();
  for (std::size_t k = 0; k < nlev; ++k) {
    const Level& lv = m.levels[k];
    QaLevel& L = r.levels[k];
    L.level = static_cast<int>(k);
    const double eps = configured_tolerance(rules, k, nlev).value_or(lv.tolerance);
    if (L.histogram.counts.empty() && eps > 0) {
      L.histogram.lo = -eps;
      L.histogram.hi = eps;
      L.histogram.counts.assign(kHistogramBins, 0);
    }
    L.tolerance = std::max(L.tolerance, eps);
    L.certified = std::max(L.certified, lv.tolerance);
    L.decimator_max = std::max(L.decimator_max, lv.max_error);
    L.horizontal = std::max(L.horizontal, lv.horizontal);
    L.triangles += lv.mesh.num_triangles();
    for (const auto& c : lv.chains) L.link_vertices += c.vertices.size();

    for (const std::string& p : check_mesh(lv.mesh, m.points))
      r.findings.add(QaFinding::fail("mesh_valid", fmt::format("tile {} level {}: {}", tile, k, p))
                         .on_tile(tile)
                         .on_level(static_cast<int>(k)));
    if (lv.tolerance > eps * (1 + 1e-12) + 1e-12)
      r.findings.add(
          QaFinding::warn("certificate_raised",
                          fmt::format("tile {} level {}: certified {:.6g} m, configured ε = {:.6g} m", tile,
                                      k, lv.tolerance, eps))
              .on_tile(tile)
              .on_level(static_cast<int>(k))
              .with_value(lv.tolerance));

    // A vertex of the level has error 0 by definition; every other sample is located.
    std::vector<std::uint8_t> used(m.points.size(), 0);
    for (const VertexId v : lv.mesh.origins())
      if (v < used.size()) used[v] = 1;
    std::uint64_t nverts = 0;
    for (const auto u : used) nverts += u;
    L.vertices += nverts;
    std::optional<TriangleLocator> loc;
    const double slack = 1e-6 * std::max(1.0, lv.tolerance);
    std::uint64_t over = 0, outside = 0;
    double worst = -1;
    std::size_t worst_i = 0;
    double worst_surface = 0;
    for (std::size_t i = 0; i < samples.size(); ++i) {
      double e = 0, surface = samples[i].z;
      if (!used[i]) {
        if (!loc) loc.emplace(lv.mesh, m.points);
        const auto h = loc->height(samples[i].x, samples[i].y);
        if (!h) {
          ++outside;
          continue;
        }
        surface = *h;
        e = samples[i].z - surface;
        L.histogram.add(e);
      }
      ++L.samples;
      L.sum2 += e * e;
      const double a = std::abs(e);
      if (a > lv.tolerance + slack) ++over;
      if (a > worst) {
        worst = a;
        worst_i = i;
        worst_surface = surface;
      }
    }
    L.outside += outside;
    if (worst >= 0 && (worst > L.max_error || std::isnan(L.worst_x))) {
      L.max_error = std::max(L.max_error, worst);
      L.worst_x = samples[worst_i].x;
      L.worst_y = samples[worst_i].y;
      L.worst_z = samples[worst_i].z;
      L.worst_surface = worst_surface;
      L.worst_tile = tile;
    }
    L.rmse = L.samples ? std::sqrt(L.sum2 / static_cast<double>(L.samples)) : 0;
    if (over)
      r.findings.add(
          QaFinding::fail(
              "max_error",
              fmt::format("tile {} level {}: {} sample(s) farther than ε = {:.6g} m from the surface; "
                          "worst {:.6g} m at ({:.3f}, {:.3f}) (sample z {:.3f}, surface z {:.3f})",
                          tile, k, over, lv.tolerance, worst, samples[worst_i].x, samples[worst_i].y,
                          samples[worst_i].z, worst_surface))
              .on_tile(tile)
              .on_level(static_cast<int>(k))
              .at(samples[worst_i].x, samples[worst_i].y)
              .with_value(worst));
    if (outside)
      r.findings.add(QaFinding::warn("samples_outside",
                                     fmt::format("tile {} level {}: {} sample(s) outside the level's mesh",
                                                 tile, k, outside))
                         .on_tile(tile)
                         .on_level(static_cast<int>(k))
                         .with_value(static_cast<double>(outside)));
  }
}

}  // namespace tnm
