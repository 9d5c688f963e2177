#pragma once
// LinkTracker: the link chains of the level being built, kept against the finest
// chains. Every chain position of the finest level is a slot; the current chain of a
// link is a doubly linked list over its slots, so dropping a vertex is O(1) and the
// original vertices a simplified segment stands for are the slots between its ends.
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
  std::uint32_t slot(VertexId v) const { return slot_[v]; }
  // True for chain ends (nodes) and vertices used at several chain positions.
  bool pinned(VertexId v) const { return pinned_[v] != 0; }
  bool on_chain(VertexId v) const { return slot_[v] != kNone || pinned_[v] != 0; }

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
  std::vector<std::uint32_t> slot_;         // per vertex
  std::vector<std::uint8_t> pinned_;        // per vertex
  std::vector<std::uint32_t> link_begin_;   // first slot of each link (all networks), + end
  std::vector<std::uint32_t> net_links_;    // links per network
};

}  // namespace tnm
