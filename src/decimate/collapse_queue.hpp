#pragma once
// CollapseQueue: an indexed binary min-heap of vertices keyed by the vertical error
// their cheapest collapse would cause. Ties are broken by the squared length of the
// collapsing edge (short edges first, which keeps flat regions coarsening evenly so
// their fans stay small) and then by vertex id, so the order is a pure function of
// the input. Each vertex has at most one entry (updated in place), so memory stays
// O(vertices) however many times keys change; stale keys are handled by the caller,
// which re-derives a vertex's true cost when it reaches the top (lazy evaluation).
#include <cstdint>
#include <vector>

#include "core/ids.hpp"

namespace tnm {

class CollapseQueue {
 public:
  struct Entry {
    double err;   // lower bound or exact cost (m)
    double len2;  // squared length of the collapsing edge (m^2)
    VertexId v;
  };

  void reset(std::size_t num_vertices) {
    heap_.clear();
    pos_.assign(num_vertices, kNone);
  }
  bool empty() const { return heap_.empty(); }
  std::size_t size() const { return heap_.size(); }
  VertexId top() const { return heap_.front().v; }
  const Entry& top_entry() const { return heap_.front(); }
  bool contains(VertexId v) const { return pos_[v] != kNone; }

  // Inserts v or changes its key.
  void set(VertexId v, double err, double len2) {
    const Entry e{err, len2, v};
    std::uint32_t i = pos_[v];
    if (i == kNone) {
      i = static_cast<std::uint32_t>(heap_.size());
      heap_.push_back(e);
      pos_[v] = i;
      up(i);
      return;
    }
    const bool smaller = less(e, heap_[i]);
    heap_[i] = e;
    if (smaller)
      up(i);
    else
      down(i);
  }

  // Appends without ordering; call heapify() after a batch of append().
  void append(VertexId v, double err, double len2) {
    pos_[v] = static_cast<std::uint32_t>(heap_.size());
    heap_.push_back({err, len2, v});
  }
  void heapify() {
    for (std::size_t i = heap_.size() / 2; i-- > 0;) down(static_cast<std::uint32_t>(i));
  }

  void remove(VertexId v) {
    const std::uint32_t i = pos_[v];
    if (i == kNone) return;
    pos_[v] = kNone;
    const Entry last = heap_.back();
    heap_.pop_back();
    if (i == heap_.size()) return;
    heap_[i] = last;
    pos_[last.v] = i;
    if (i > 0 && less(last, heap_[(i - 1) / 2]))
      up(i);
    else
      down(i);
  }

 private:
  static bool less(const Entry& a, const Entry& b) {
    if (a.err != b.err) return a.err < b.err;
    if (a.len2 != b.len2) return a.len2 < b.len2;
    return a.v < b.v;
  }
  void up(std::uint32_t i) {
    const Entry e = heap_[i];
    while (i > 0) {
      const std::uint32_t p = (i - 1) / 2;
      if (!less(e, heap_[p])) break;
      heap_[i] = heap_[p];
      pos_[heap_[i].v] = i;
      i = p;
    }
    heap_[i] = e;
    pos_[e.v] = i;
  }
  void down(std::uint32_t i) {
    const Entry e = heap_[i];
    const auto n = static_cast<std::uint32_t>(heap_.size());
    for (;;) {
      std::uint32_t c = 2 * i + 1;
      if (c >= n) break;
      if (c + 1 < n && less(heap_[c + 1], heap_[c])) ++c;
      if (!less(heap_[c], e)) break;
      heap_[i] = heap_[c];
      pos_[heap_[i].v] = i;
      i = c;
    }
    heap_[i] = e;
    pos_[e.v] = i;
  }

  std::vector<Entry> heap_;
  std::vector<std::uint32_t> pos_;
};

}  // namespace tnm
