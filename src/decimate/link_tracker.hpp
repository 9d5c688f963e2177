#pragma once
// LinkTracker: the link chains of the level being built, kept against the finest
// chains. Every chain position of the finest level is a slot; the current chain of a
// link is a doubly linked list over its slots, so dropping a vertex is O(1) and the
// original vertices a simplified segment stands for are the slots between its ends.
#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

#include "core/geometry.hpp"
#include "model/level.hpp"

namespace tnm {

class LinkTracker {
 public:
  LinkTracker() = default;
  LinkTracker(std::span<const LinkChains> finest, std::size_t num_vertices);

  // The slot of v if v is an interior vertex of exactly one chain position (the only
  // chain vertices decimation may remove), else kNone.
  std::uint32_t slot(VertexId v) const {
    if (role_[v] != kSlotted) return kNone;
    const auto it = std::lower_bound(slotted_.begin(), slotted_.end(), std::pair{v, std::uint32_t{0}});
    return it->second;
  }
  // True for chain ends (nodes) and vertices used at several chain positions.
  bool pinned(VertexId v) const { return role_[v] == kPinned; }
  bool on_chain(VertexId v) const { return role_[v] != kOff; }

  VertexId prev_vertex(std::uint32_t s) const { return vert_[prev_[s]]; }
  VertexId next_vertex(std::uint32_t s) const { return vert_[next_[s]]; }

  // Whether dropping slot s keeps every original chain vertex between its current
  // neighbours within delta (2D distance) of the new segment and within eps of the
  // segment's linear height profile. *offset receives the largest 2D distance.
  bool within(std::uint32_t s, std::span<const Vec3> xyz, double eps, double delta, double* offset) const;

  void remove(std::uint32_t s);

  // The current chains, one LinkChains per network, in link order.
  std::vector<LinkChains> chains() const;

  // What removals change (the rest follows from the finest chains): the chain
  // neighbours of every slot and the vertices that lost their slot.
  struct State {
    std::vector<std::uint32_t> prev, next;
    std::vector<VertexId> unslotted;  // ascending
    friend bool operator==(const State&, const State&) = default;
  };
  State state() const;
  // s must come from a tracker built from the same finest chains and vertex count.
  bool restore(State s);

 private:
  std::vector<VertexId> vert_;              // every finest chain, flat
  std::vector<std::uint32_t> prev_, next_;  // current chain neighbours of a slot
  // Per vertex (one byte: most vertices are on no chain); the slots of the slotted
  // ones, by vertex. A removed slot's vertex is kOff.
  static constexpr std::uint8_t kOff = 0, kPinned = 1, kSlotted = 2;
  std::vector<std::uint8_t> role_;
  std::vector<std::pair<VertexId, std::uint32_t>> slotted_;  // ascending
  std::vector<std::uint32_t> link_begin_;   // first slot of each link (all networks), + end
  std::vector<std::uint32_t> net_links_;    // links per network
};

}  // namespace tnm
