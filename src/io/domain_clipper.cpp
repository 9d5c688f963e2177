#include "io/domain_clipper.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "core/error.hpp"
#include "model/predicates.hpp"

namespace tnm::io_detail {
namespace {

double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }
Vec2 sub(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
double dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }

Vec3 lerp(const Vec3& a, const Vec3& b, double t) {
  if (t <= 0) return a;
  if (t >= 1) return b;
  return {a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), a.z + t * (b.z - a.z)};
}

}  // namespace

DomainClipper::DomainClipper(std::vector<Vec2> outline) : outline_(std::move(outline)) {
  if (outline_.size() < 3) throw RuntimeError("domain outline has fewer than 3 vertices");
  for (Vec2 p : outline_) box_.expand(p.x, p.y);
  const double w = std::max(box_.width(), 1e-300), h = std::max(box_.height(), 1e-300);
  // Rounding of computed cut points is ~1e-16 relative; 1e-12 leaves room while
  // keeping "on the outline" far below any survey precision.
  tol_ = 1e-12 * std::max({box_.width(), box_.height(), std::abs(box_.max_x), std::abs(box_.max_y),
                           std::abs(box_.min_x), std::abs(box_.min_y), 1.0});
  const std::size_t m = outline_.size();
  const double cell = std::sqrt(w * h / static_cast<double>(m)) * 2;
  cols_ = std::clamp(static_cast<int>(w / cell) + 1, 1, 1024);
  rows_ = std::clamp(static_cast<int>(h / cell) + 1, 1, 1024);
  sx_ = cols_ / w;
  sy_ = rows_ / h;
  std::vector<std::uint32_t> count(static_cast<std::size_t>(cols_) * rows_ + 1, 0);
  const auto cells = [&](std::size_t e, auto&& f) {
    const Vec2 a = outline_[e], b = outline_[(e + 1) % m];
    Box2 eb;
    eb.expand(a.x, a.y);
    eb.expand(b.x, b.y);
    eb = eb.inflated(tol_);
    const int c0 = std::clamp(static_cast<int>((eb.min_x - box_.min_x) * sx_), 0, cols_ - 1);
    const int c1 = std::clamp(static_cast<int>((eb.max_x - box_.min_x) * sx_), 0, cols_ - 1);
    const int r0 = std::clamp(static_cast<int>((eb.min_y - box_.min_y) * sy_), 0, rows_ - 1);
    const int r1 = std::clamp(static_cast<int>((eb.max_y - box_.min_y) * sy_), 0, rows_ - 1);
    for (int r = r0; r <= r1; ++r)
      for (int c = c0; c <= c1; ++c) f(static_cast<std::size_t>(r) * cols_ + c);
  };
  for (std::size_t e = 0; e < m; ++e) cells(e, [&](std::size_t k) { ++count[k + 1]; });
  for (std::size_t k = 1; k < count.size(); ++k) count[k] += count[k - 1];
  cell_items_.resize(count.back());
  std::vector<std::uint32_t> fill(count.begin(), count.end() - 1);
  for (std::size_t e = 0; e < m; ++e)
    cells(e, [&](std::size_t k) { cell_items_[fill[k]++] = static_cast<std::uint32_t>(e); });
  cell_start_ = std::move(count);
  seen_.assign(m, 0);
}

template <class F>
void DomainClipper::for_edges_near(const Box2& b, F&& f) const {
  if (!b.intersects(box_.inflated(tol_))) return;
  if (++stamp_ == 0) {  // wrapped: reset the stamps
    std::fill(seen_.begin(), seen_.end(), 0);
    stamp_ = 1;
  }
  const int c0 = std::clamp(static_cast<int>((b.min_x - box_.min_x) * sx_), 0, cols_ - 1);
  const int c1 = std::clamp(static_cast<int>((b.max_x - box_.min_x) * sx_), 0, cols_ - 1);
  const int r0 = std::clamp(static_cast<int>((b.min_y - box_.min_y) * sy_), 0, rows_ - 1);
  const int r1 = std::clamp(static_cast<int>((b.max_y - box_.min_y) * sy_), 0, rows_ - 1);
  for (int r = r0; r <= r1; ++r) {
    for (int c = c0; c <= c1; ++c) {
      const std::size_t k = static_cast<std::size_t>(r) * cols_ + c;
      for (std::uint32_t x = cell_start_[k]; x < cell_start_[k + 1]; ++x) {
        const std::uint32_t e = cell_items_[x];
        if (seen_[e] == stamp_) continue;
        seen_[e] = stamp_;
        f(e);
      }
    }
  }
}

bool DomainClipper::on_outline(Vec2 p) const {
  bool on = false;
  const std::size_t m = outline_.size();
  const double tol2 = tol_ * tol_;
  for_edges_near(Box2{p.x - tol_, p.y - tol_, p.x + tol_, p.y + tol_}, [&](std::uint32_t e) {
    if (!on && distance2_point_segment(p, outline_[e], outline_[(e + 1) % m]) <= tol2) on = true;
  });
  return on;
}

bool DomainClipper::contains(Vec2 p) const {
  if (!box_.inflated(tol_).contains(p.x, p.y)) return false;
  if (on_outline(p)) return true;
  // Crossing number of the ray from p towards +x, over the edges of p's grid row.
  const std::size_t m = outline_.size();
  bool inside = false;
  for_edges_near(Box2{p.x, p.y, box_.max_x, p.y}, [&](std::uint32_t e) {
    const Vec2 a = outline_[e], b = outline_[(e + 1) % m];
    if ((a.y > p.y) == (b.y > p.y)) return;
    // Exact side test instead of computing the crossing's x.
    const int o = orient2d(a, b, p);
    if (b.y > a.y ? o > 0 : o < 0) inside = !inside;
  });
  return inside;
}

std::vector<DomainClipper::Piece> DomainClipper::clip(std::span<const Vec3> line) const {
  std::vector<Piece> pieces;
  const std::size_t n = line.size();
  if (n < 2) return pieces;
  const std::size_t m = outline_.size();
  Box2 lb;
  for (const Vec3& p : line) lb.expand(p.x, p.y);
  if (!lb.intersects(box_.inflated(tol_))) return pieces;

  Piece cur;
  bool open = false;  // cur is being built
  std::vector<double> ts;
  bool prev_in = false;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const Vec3 &A = line[i], &B = line[i + 1];
    const Vec2 a = A.xy(), b = B.xy();
    ts.assign({0.0, 1.0});
    Box2 sb;
    sb.expand(a.x, a.y);
    sb.expand(b.x, b.y);
    const Vec2 ab = sub(b, a);
    bool touched = false;
    for_edges_near(sb.inflated(tol_), [&](std::uint32_t e) {
      const Vec2 c = outline_[e], d = outline_[(e + 1) % m];
      if (!segments_intersect(a, b, c, d)) return;
      touched = true;
      const double den = cross(ab, sub(d, c));
      if (den != 0) {
        ts.push_back(std::clamp(cross(sub(c, a), sub(d, c)) / den, 0.0, 1.0));
      } else {  // collinear overlap: its ends
        const double l2 = dot(ab, ab);
        ts.push_back(std::clamp(dot(sub(c, a), ab) / l2, 0.0, 1.0));
        ts.push_back(std::clamp(dot(sub(d, a), ab) / l2, 0.0, 1.0));
      }
    });
    std::sort(ts.begin(), ts.end());
    ts.erase(std::unique(ts.begin(), ts.end()), ts.end());
    for (std::size_t k = 0; k + 1 < ts.size(); ++k) {
      const double t0 = ts[k], t1 = ts[k + 1];
      // A segment that does not meet the outline keeps the side its start is on.
      const bool in = (touched || i == 0) ? contains(lerp(A, B, 0.5 * (t0 + t1)).xy()) : prev_in;
      prev_in = in;
      if (in && !open) {
        cur = Piece{};
        cur.points.push_back(lerp(A, B, t0));
        cur.clipped_start = !(i == 0 && t0 == 0.0) || on_outline(cur.points.front().xy());
        open = true;
      } else if (!in && open) {
        cur.clipped_end = true;
        pieces.push_back(std::move(cur));
        open = false;
      }
      if (in) {
        const Vec3 end = lerp(A, B, t1);
        if (end.x != cur.points.back().x || end.y != cur.points.back().y) {
          // Interior breakpoints (a touch of the outline) are not vertices: drop them.
          if (t1 < 1.0 && k + 2 < ts.size()) {
            const Vec3 next_mid = lerp(A, B, 0.5 * (t1 + ts[k + 2]));
            if (contains(next_mid.xy())) continue;
          }
          cur.points.push_back(end);
        }
      }
    }
  }
  if (open) {
    cur.clipped_end = on_outline(cur.points.back().xy());
    pieces.push_back(std::move(cur));
  }
  if (pieces.size() == 1 && pieces[0].points.size() == n && !pieces[0].clipped_start &&
      !pieces[0].clipped_end) {
    pieces[0].whole = true;
  }
  // A piece of a single point (the line touched the outline) has no length.
  std::erase_if(pieces, [](const Piece& p) { return p.points.size() < 2; });
  return pieces;
}

}  // namespace tnm::io_detail
