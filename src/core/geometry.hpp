#pragma once
// Plain geometry value types in the working CRS (metres). No predicates here: exact
// orientation lives in model/predicates.hpp.
#include <algorithm>
#include <cmath>
#include <limits>

namespace tnm {

struct Vec2 {
  double x = 0, y = 0;
  friend bool operator==(const Vec2&, const Vec2&) = default;
};

struct Vec3 {
  double x = 0, y = 0, z = 0;
  Vec2 xy() const { return {x, y}; }
  friend bool operator==(const Vec3&, const Vec3&) = default;
};

struct Box2 {
  double min_x = std::numeric_limits<double>::infinity();
  double min_y = std::numeric_limits<double>::infinity();
  double max_x = -std::numeric_limits<double>::infinity();
  double max_y = -std::numeric_limits<double>::infinity();

  bool empty() const { return !(min_x <= max_x && min_y <= max_y); }
  void expand(double x, double y) {
    min_x = std::min(min_x, x); min_y = std::min(min_y, y);
    max_x = std::max(max_x, x); max_y = std::max(max_y, y);
  }
  void expand(const Box2& b) { if (!b.empty()) { expand(b.min_x, b.min_y); expand(b.max_x, b.max_y); } }
  bool contains(double x, double y) const { return x >= min_x && x <= max_x && y >= min_y && y <= max_y; }
  bool intersects(const Box2& b) const {
    return !(b.min_x > max_x || b.max_x < min_x || b.min_y > max_y || b.max_y < min_y);
  }
  Box2 inflated(double d) const { return {min_x - d, min_y - d, max_x + d, max_y + d}; }
  double width() const { return max_x - min_x; }
  double height() const { return max_y - min_y; }
  friend bool operator==(const Box2&, const Box2&) = default;
};

// Squared distance from p to segment ab in the plane.
inline double distance2_point_segment(Vec2 p, Vec2 a, Vec2 b) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double len2 = dx * dx + dy * dy;
  double t = len2 > 0 ? ((p.x - a.x) * dx + (p.y - a.y) * dy) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  const double qx = a.x + t * dx - p.x, qy = a.y + t * dy - p.y;
  return qx * qx + qy * qy;
}

}  // namespace tnm
