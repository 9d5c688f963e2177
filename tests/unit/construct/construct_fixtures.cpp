#include "construct_fixtures.hpp"

#include <cmath>
#include <cstdlib>
#include <limits>

#include <fmt/format.h>
#include <gmp.h>
#include <mpfr.h>

#include "core/log.hpp"
#include "model/checks.hpp"

namespace tnm::test {

TerrainSamples grid_terrain(const Grid& g) {
  TerrainSamples t;
  t.points = g.posts();
  t.grid_cols = g.cols;
  t.grid_rows = g.rows;
  t.post_index.resize(t.points.size());
  for (std::size_t i = 0; i < t.points.size(); ++i) t.post_index[i] = static_cast<std::uint32_t>(i);
  const Vec3 lo = g.post(0, 0), hi = g.post(g.cols - 1, g.rows - 1);
  t.domain = {{lo.x, lo.y}, {hi.x, lo.y}, {hi.x, hi.y}, {lo.x, hi.y}};
  return t;
}

TerrainSamples scattered_terrain(const Box2& box, int n, std::uint32_t seed) {
  Rng rng(seed);
  TerrainSamples t;
  for (int i = 0; i < n; ++i) {
    const double x = rng.uniform(box.min_x, box.max_x), y = rng.uniform(box.min_y, box.max_y);
    const double u = (x - box.min_x) / box.width(), v = (y - box.min_y) / box.height();
    t.points.push_back({x, y, 100 * std::sin(3 * u) * std::cos(2 * v) + 20 * u});
  }
  t.domain = {{box.min_x, box.min_y}, {box.max_x, box.min_y}, {box.max_x, box.max_y}, {box.min_x, box.max_y}};
  return t;
}

NetworkData make_network(const std::string& name, NetworkClass cls, const std::vector<std::vector<Vec3>>& parts,
                         bool closed, ZSource z) {
  NetworkData nd;
  nd.input.name = name;
  nd.input.cls = cls;
  nd.input.z = z;
  nd.layer.source = name + ".gpkg";
  nd.layer.layer = name;
  nd.layer.fields = {{"name", Field::Type::string}};
  std::int64_t fid = 1;
  for (const auto& pts : parts) {
    Feature f;
    f.fid = fid++;
    FeaturePart p;
    p.points = pts;
    p.closed = closed;
    f.parts.push_back(p);
    f.values = {fmt::format("f{}", f.fid)};
    nd.layer.features.push_back(std::move(f));
  }
  return nd;
}

RulesSection plain_rules(MonotoneRule monotone) {
  RulesSection r;
  r.snap = 0;
  r.rivers_monotone = monotone;
  r.rivers_flow = FlowDirection::digitized;
  r.bridges.clear();
  return r;
}

std::string model_problems(const TNModel& m, bool crossings) {
  std::vector<std::string> all = check_mesh(m.finest().mesh, m.points);
  for (auto& s : check_links(m, m.levels.size() - 1)) all.push_back(s);
  if (crossings)
    for (auto& s : check_link_crossings(m, m.levels.size() - 1)) all.push_back(s);
  std::string out;
  for (std::size_t i = 0; i < all.size() && i < 10; ++i) out += all[i] + "\n";
  if (all.size() > 10) out += fmt::format("... {} problems\n", all.size());
  return out;
}

std::uint32_t find_point(const TNModel& m, Vec2 p) {
  for (std::uint32_t i = 0; i < m.points.size(); ++i)
    if (m.points[i].xy() == p) return i;
  return kNone;
}

Vec2 exact_intersection_rounded(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  mpq_t q[12];
  for (auto& x : q) mpq_init(x);
  auto set = [](mpq_t r, double v) { mpq_set_d(r, v); };
  set(q[0], a.x); set(q[1], a.y); set(q[2], b.x); set(q[3], b.y);
  set(q[4], c.x); set(q[5], c.y); set(q[6], d.x); set(q[7], d.y);
  mpq_t ux, uy, vx, vy, den, num, t1, t2;
  for (auto* x : {ux, uy, vx, vy, den, num, t1, t2}) mpq_init(x);
  mpq_sub(ux, q[2], q[0]); mpq_sub(uy, q[3], q[1]);
  mpq_sub(vx, q[6], q[4]); mpq_sub(vy, q[7], q[5]);
  mpq_mul(t1, ux, vy); mpq_mul(t2, uy, vx); mpq_sub(den, t1, t2);
  mpq_sub(q[8], q[4], q[0]); mpq_sub(q[9], q[5], q[1]);  // c - a
  mpq_mul(t1, q[8], vy); mpq_mul(t2, q[9], vx); mpq_sub(num, t1, t2);
  mpq_div(num, num, den);  // t
  mpq_mul(t1, num, ux); mpq_add(q[10], q[0], t1);
  mpq_mul(t2, num, uy); mpq_add(q[11], q[1], t2);
  mpfr_t r;
  mpfr_init2(r, 53);
  mpfr_set_q(r, q[10], MPFR_RNDN);
  const double x = mpfr_get_d(r, MPFR_RNDN);
  mpfr_set_q(r, q[11], MPFR_RNDN);
  const double y = mpfr_get_d(r, MPFR_RNDN);
  mpfr_clear(r);
  for (auto& x2 : q) mpq_clear(x2);
  for (auto* x2 : {ux, uy, vx, vy, den, num, t1, t2}) mpq_clear(x2);
  return {x, y};
}

}  // namespace tnm::test

namespace {
// TNM_DEBUG=1 turns on the construct stage logs in any test.
const bool debug_logs = [] {
  if (std::getenv("TNM_DEBUG")) spdlog::set_level(spdlog::level::debug);
  return true;
}();
}  // namespace
