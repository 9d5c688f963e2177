#pragma once
// BucketQueue: a monotone-friendly priority queue of vertices for small integer keys
// (error bands). Each band is a bitmap over vertex ids; the top is the lowest id in the
// lowest non-empty band, found by scanning forward from a per-band cursor. Popping in
// this order sweeps the tile in id (i.e. roughly spatial) order within a band, so the
// memory the collapses touch stays in cache, and every operation is O(1) amortised
// instead of a binary heap's O(log n) cache misses. The order equals a heap keyed by
// (band, id): it is a pure function of the keys.
#include <algorithm>
#include <bit>
#include <cstdint>
#include <vector>

#include "core/ids.hpp"

namespace tnm {

class BucketQueue {
 public:
  void reset(std::size_t num_vertices, std::uint32_t bands) {
    words_ = (num_vertices + 63) / 64;
    bits_.assign(words_ * bands, 0);
    cursor_.assign(bands, words_);
    count_.assign(bands, 0);
    band_.assign(num_vertices, kNoBand);
    size_ = 0;
    lowest_ = bands;
  }
  bool empty() const { return size_ == 0; }
  bool contains(VertexId v) const { return band_[v] != kNoBand; }
  std::uint32_t band_of(VertexId v) const { return band_[v]; }  // valid if contains(v)

  void set(VertexId v, std::uint32_t band) {
    if (band_[v] == band) return;
    remove(v);
    const std::size_t w = v / 64;
    bits_[band * words_ + w] |= std::uint64_t{1} << (v % 64);
    band_[v] = static_cast<std::uint8_t>(band);
    ++count_[band];
    ++size_;
    cursor_[band] = std::min(cursor_[band], w);
    lowest_ = std::min<std::uint32_t>(lowest_, band);
  }

  void remove(VertexId v) {
    const std::uint32_t b = band_[v];
    if (b == kNoBand) return;
    bits_[b * words_ + v / 64] &= ~(std::uint64_t{1} << (v % 64));
    band_[v] = kNoBand;
    --count_[b];
    --size_;
  }

  // Lowest id of the lowest non-empty band (queue must not be empty).
  VertexId top() {
    while (count_[lowest_] == 0) ++lowest_;
    const std::uint64_t* row = bits_.data() + lowest_ * words_;
    std::size_t w = cursor_[lowest_];
    while (row[w] == 0) ++w;
    cursor_[lowest_] = w;
    return static_cast<VertexId>(w * 64 + static_cast<std::size_t>(std::countr_zero(row[w])));
  }

 private:
  static constexpr std::uint32_t kNoBand = 0xff;
  std::size_t words_ = 0, size_ = 0;
  std::uint32_t lowest_ = 0;
  std::vector<std::uint64_t> bits_;   // band-major bitmaps
  std::vector<std::size_t> cursor_;   // per band: no set bit before this word
  std::vector<std::uint32_t> count_;  // per band
  std::vector<std::uint8_t> band_;    // per vertex, kNoBand if not queued
};

}  // namespace tnm
