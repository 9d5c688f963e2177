#include "construct/lake_index.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "construct/orient.hpp"

namespace tnm {

LakeIndex::LakeIndex(const std::vector<LakeRing>& rings) {
  std::size_t n_edges = 0;
  for (const auto& r : rings) {
    if (r.points.size() < 3) continue;
    n_edges += r.points.size();
    for (const Vec2& p : r.points) box_.expand(p.x, p.y);
  }
  if (n_edges == 0) return;
  bands_ = static_cast<int>(std::clamp<std::size_t>(n_edges / 2, 1, 1u << 16));
  band_h_ = std::max(box_.height(), 1e-300) / bands_;
  auto band = [&](double y) {
    return std::clamp(static_cast<int>((y - box_.min_y) / band_h_), 0, bands_ - 1);
  };
  band_start_.assign(static_cast<std::size_t>(bands_) + 1, 0);
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<std::uint32_t> fill;
    if (pass == 1) {
      for (std::size_t i = 1; i < band_start_.size(); ++i) band_start_[i] += band_start_[i - 1];
      edges_.resize(band_start_.back());
      fill.assign(band_start_.begin(), band_start_.end() - 1);
    }
    for (const auto& r : rings) {
      if (r.points.size() < 3) continue;
      for (std::size_t i = 0; i < r.points.size(); ++i) {
        const Vec2 a = r.points[i], b = r.points[(i + 1) % r.points.size()];
        const int b0 = band(std::min(a.y, b.y)), b1 = band(std::max(a.y, b.y));
        for (int k = b0; k <= b1; ++k) {
          if (pass == 0) ++band_start_[k + 1];
          else edges_[fill[k]++] = {a, b, r.lake};
        }
      }
    }
  }
}

std::uint32_t LakeIndex::lake_at(Vec2 p, std::uint32_t ignore) const {
  if (edges_.empty() || !box_.contains(p.x, p.y)) return kNone;
  const int k = std::clamp(static_cast<int>((p.y - box_.min_y) / band_h_), 0, bands_ - 1);
  // Crossings of the ray from p towards +x, per lake: a small inline buffer is enough
  // (a row meets a handful of lakes); it spills into a vector otherwise.
  std::array<std::uint32_t, 32> buf;
  std::size_t nbuf = 0;
  std::vector<std::uint32_t> spill;
  for (std::uint32_t i = band_start_[k]; i < band_start_[k + 1]; ++i) {
    const Edge& e = edges_[i];
    if (e.lake == ignore) continue;
    if (p == e.a || p == e.b) return kNone;
    const bool up = e.a.y <= p.y && p.y < e.b.y;
    const bool down = e.b.y <= p.y && p.y < e.a.y;
    if (!up && !down) {
      // A horizontal edge through p is the only other way p can lie on this edge.
      if (e.a.y == p.y && e.b.y == p.y && std::min(e.a.x, e.b.x) <= p.x && p.x <= std::max(e.a.x, e.b.x))
        return kNone;
      continue;
    }
    if (std::max(e.a.x, e.b.x) < p.x) continue;  // the edge is entirely left of p
    const int o = orient2d_filtered(e.a, e.b, p);
    if (o == 0) return kNone;  // on the ring
    if ((up && o > 0) || (down && o < 0)) {
      if (nbuf < buf.size()) buf[nbuf++] = e.lake;
      else spill.push_back(e.lake);
    }
  }
  if (nbuf == 0) return kNone;
  std::uint32_t* first = buf.data();
  std::uint32_t* last = buf.data() + nbuf;
  if (!spill.empty()) {
    spill.insert(spill.end(), first, last);
    first = spill.data();
    last = spill.data() + spill.size();
  }
  std::sort(first, last);
  for (const std::uint32_t* i = first; i != last;) {
    const std::uint32_t* j = i;
    while (j != last && *j == *i) ++j;
    if ((j - i) % 2 == 1) return *i;
    i = j;
  }
  return kNone;
}

}  // namespace tnm
