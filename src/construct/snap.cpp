#include "construct/snap.hpp"

#include <algorithm>
#include <cmath>
#include <span>

#include "construct/orient.hpp"
#include "construct/point_grid.hpp"
#include "model/point_store.hpp"

namespace tnm {

std::uint64_t snap_samples(WorkPoints& points, const NetworkParts& net, double snap) {
  const std::uint32_t n = points.first_network;
  if (!(snap >= 0) || n == 0 || net.parts.empty()) return 0;
  const std::span<const Vec3> samples(points.xyz.data(), n);
  Box2 box;
  for (const Vec3& p : samples) box.expand(p.x, p.y);
  // A sample off a segment by a rounding (a post on a network line whose vertex is a
  // rounded cut or crossing point) is on it: the triangulation keeps it beside the
  // constraint, as the third vertex of a sliver, and a crossing on that constraint then
  // found no room and was moved to the constraint's nearer end (32 m away, random seed
  // 350). Such a sample goes whatever `snap` is; one exactly on the segment stays when
  // snap is 0 and becomes a vertex of the network.
  const double near = 1e-9 * std::max({box.width(), box.height(), 1.0});
  const double reach = std::max(snap, near);
  // About 4 samples per cell, never smaller than the snap distance.
  const double spacing = std::sqrt(std::max(box.width() * box.height(), 1e-18) / n);
  const PointGrid grid(samples, std::max(reach, 2 * spacing));
  const double snap2 = snap * snap, near2 = near * near;
  std::uint64_t dropped = 0;
  auto segment = [&](Vec2 a, Vec2 b) {
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    const int steps = std::max(1, static_cast<int>(std::ceil(len / grid.cell())));
    for (int s = 0; s < steps; ++s) {
      const double t0 = static_cast<double>(s) / steps, t1 = static_cast<double>(s + 1) / steps;
      Box2 piece;
      piece.expand(a.x + t0 * (b.x - a.x), a.y + t0 * (b.y - a.y));
      piece.expand(a.x + t1 * (b.x - a.x), a.y + t1 * (b.y - a.y));
      grid.for_each_in_box(piece.inflated(reach), [&](std::uint32_t i) {
        if (points.flags[i] == 0 || (points.flags[i] & kFixedPointFlags)) return;
        const double d2 = distance2_point_segment(samples[i].xy(), a, b);
        if (d2 < snap2 || (d2 < near2 && orient2d_filtered(a, b, samples[i].xy()) != 0)) {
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
