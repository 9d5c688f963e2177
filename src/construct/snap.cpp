#include "construct/snap.hpp"

#include <cmath>
#include <span>

#include "construct/point_grid.hpp"
#include "model/point_store.hpp"

namespace tnm {

std::uint64_t snap_samples(WorkPoints& points, const NetworkParts& net, double snap) {
  const std::uint32_t n = points.first_network;
  if (!(snap > 0) || n == 0 || net.parts.empty()) return 0;
  const std::span<const Vec3> samples(points.xyz.data(), n);
  Box2 box;
  for (const Vec3& p : samples) box.expand(p.x, p.y);
  // About 4 samples per cell, never smaller than the snap distance.
  const double spacing = std::sqrt(std::max(box.width() * box.height(), 1e-18) / n);
  const PointGrid grid(samples, std::max(snap, 2 * spacing));
  const double snap2 = snap * snap;
  std::uint64_t dropped = 0;
  auto segment = [&](Vec2 a, Vec2 b) {
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    const int steps = std::max(1, static_cast<int>(std::ceil(len / grid.cell())));
    for (int s = 0; s < steps; ++s) {
      const double t0 = static_cast<double>(s) / steps, t1 = static_cast<double>(s + 1) / steps;
      Box2 piece;
      piece.expand(a.x + t0 * (b.x - a.x), a.y + t0 * (b.y - a.y));
      piece.expand(a.x + t1 * (b.x - a.x), a.y + t1 * (b.y - a.y));
      grid.for_each_in_box(piece.inflated(snap), [&](std::uint32_t i) {
        if (points.flags[i] == 0 || (points.flags[i] & kFixedPointFlags)) return;
        if (distance2_point_segment(samples[i].xy(), a, b) < snap2) {
          points.flags[i] = 0;
          ++dropped;
        }
      });
    }
  };
  for (const NetworkPart& part : net.parts) {
    for (std::uint32_t v = part.begin; v + 1 < part.end; ++v) segment(net.xyz[v].xy(), net.xyz[v + 1].xy());
    if (part.closed && part.end - part.begin > 2) segment(net.xyz[part.end - 1].xy(), net.xyz[part.begin].xy());
  }
  return dropped;
}

}  // namespace tnm
