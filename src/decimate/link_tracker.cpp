#include "decimate/link_tracker.hpp"

#include <algorithm>
#include <cmath>

namespace tnm {

LinkTracker::LinkTracker(std::span<const LinkChains> finest, std::size_t num_vertices)
    : role_(num_vertices, kOff) {
  std::vector<std::uint32_t> slot(num_vertices, kNone), uses(num_vertices, 0);
  std::vector<std::uint8_t> pinned(num_vertices, 0);
  for (const auto& net : finest) {
    net_links_.push_back(static_cast<std::uint32_t>(net.num_links()));
    for (LinkId l = 0; l < net.num_links(); ++l) {
      const auto c = net.chain(l);
      const auto begin = static_cast<std::uint32_t>(vert_.size());
      link_begin_.push_back(begin);
      for (std::size_t i = 0; i < c.size(); ++i) {
        const auto s = static_cast<std::uint32_t>(vert_.size());
        vert_.push_back(c[i]);
        prev_.push_back(i == 0 ? kNone : s - 1);
        next_.push_back(i + 1 == c.size() ? kNone : s + 1);
        if (i == 0 || i + 1 == c.size()) {
          pinned[c[i]] = 1;
        } else {
          ++uses[c[i]];
          slot[c[i]] = s;
        }
      }
    }
  }
  link_begin_.push_back(static_cast<std::uint32_t>(vert_.size()));
  for (const VertexId v : vert_) {
    if (role_[v] != kOff) continue;
    if (pinned[v] || uses[v] > 1) {
      role_[v] = kPinned;
    } else {
      role_[v] = kSlotted;
      slotted_.push_back({v, slot[v]});
    }
  }
  std::sort(slotted_.begin(), slotted_.end());
}

bool LinkTracker::within(std::uint32_t s, std::span<const Vec3> xyz, double eps, double delta,
                         double* offset) const {
  const std::uint32_t p = prev_[s], q = next_[s];
  const Vec3 a = xyz[vert_[p]], b = xyz[vert_[q]];
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double len2 = dx * dx + dy * dy;
  if (!(len2 > 0)) return false;
  const double delta2 = delta * delta;
  double worst2 = 0;
  for (std::uint32_t i = p + 1; i < q; ++i) {
    const Vec3 c = xyz[vert_[i]];
    double t = ((c.x - a.x) * dx + (c.y - a.y) * dy) / len2;
    t = std::clamp(t, 0.0, 1.0);
    const double ex = a.x + t * dx - c.x, ey = a.y + t * dy - c.y;
    const double d2 = ex * ex + ey * ey;
    if (d2 > delta2) return false;
    if (std::abs(c.z - (a.z + t * (b.z - a.z))) > eps) return false;
    worst2 = std::max(worst2, d2);
  }
  *offset = std::sqrt(worst2);
  return true;
}

void LinkTracker::remove(std::uint32_t s) {
  const std::uint32_t p = prev_[s], q = next_[s];
  next_[p] = q;
  prev_[q] = p;
  role_[vert_[s]] = kOff;
}

LinkTracker::State LinkTracker::state() const {
  State s{prev_, next_, {}};
  for (const auto& [v, slot] : slotted_)
    if (role_[v] != kSlotted) s.unslotted.push_back(v);  // removed
  return s;
}

bool LinkTracker::restore(State s) {
  if (s.prev.size() != prev_.size() || s.next.size() != next_.size()) return false;
  for (const VertexId v : s.unslotted) {
    if (v >= role_.size() || role_[v] != kSlotted) return false;
    role_[v] = kOff;
  }
  prev_ = std::move(s.prev);
  next_ = std::move(s.next);
  return true;
}

std::vector<LinkChains> LinkTracker::chains() const {
  std::vector<LinkChains> out(net_links_.size());
  std::vector<VertexId> chain;
  std::size_t link = 0;
  for (std::size_t n = 0; n < net_links_.size(); ++n)
    for (std::uint32_t l = 0; l < net_links_[n]; ++l, ++link) {
      chain.clear();
      const std::uint32_t begin = link_begin_[link], end = link_begin_[link + 1];
      for (std::uint32_t s = begin; s != kNone && s < end; s = next_[s]) chain.push_back(vert_[s]);
      out[n].add_chain(chain);
    }
  return out;
}

}  // namespace tnm
