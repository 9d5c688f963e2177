#pragma once
// Internal: a point layer's features, reprojected and bucketed on disk, for the window
// reads of a tiled job when the layer has no fast spatial filter (CSV, GeoJSON, a
// shapefile without .qix). Without it every window parses the whole file again: a
// 1M-point CSV in 25 tiles took 1.1-1.9 s per tile window, 48 s for the borders.
//
// The index is built in the one streaming pass that learns the layer's outline
// (scan_points) and lives in an unlinked temporary file in the temporary directory
// (TMPDIR, else /tmp), gone when the process ends however it ends. Memory: one
// offset per bucket; a window read holds the buckets it overlaps.
#include <cstdint>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/geometry.hpp"

namespace tnm::io_detail {

// One point of a feature, in the working CRS. A point whose height is bad (null, not
// a number, not finite) but whose position is known has bad > 0: PointIndex::message.
struct IndexedPoint {
  double x = 0, y = 0, z = 0;
  std::int64_t fid = 0;
  std::uint64_t seq = 0;  // its place in the layer's reading order
  std::uint32_t bad = 0;
  std::uint32_t unused = 0;
};

class PointIndex {
  struct File;

 public:
  // Collects the points in reading order (seq increasing), then buckets them.
  class Builder {
   public:
    Builder();
    ~Builder();
    Builder(const Builder&) = delete;
    Builder& operator=(const Builder&) = delete;
    // seq: the point's place in the reading order (points may come in another order).
    void add(double x, double y, double z, std::int64_t fid, std::uint64_t seq);
    void add_bad(double x, double y, std::int64_t fid, std::uint64_t seq, const std::string& what);
    std::shared_ptr<const PointIndex> finish();

   private:
    void flush();
    std::unique_ptr<File> file_;
    std::vector<IndexedPoint> buffer_;
    std::vector<std::string> messages_;
    std::unordered_map<std::string, std::uint32_t> message_index_;
    std::uint64_t count_ = 0;
    Box2 extent_;
  };

  ~PointIndex();
  // The points whose x, y lie in the closed box, in reading order. Thread-safe.
  std::vector<IndexedPoint> in_box(const Box2& box) const;
  // The reason a point with bad > 0 was not used ("z_field 'z' is null", ...).
  const std::string& message(std::uint32_t bad) const { return messages_.at(bad - 1); }
  std::uint64_t size() const { return offsets_.empty() ? 0 : offsets_.back(); }

 private:
  PointIndex() = default;
  std::unique_ptr<File> file_;
  Box2 extent_;
  int nx_ = 1, ny_ = 1;
  double sx_ = 1, sy_ = 1;                // bucket size
  std::vector<std::uint64_t> offsets_;  // first point of bucket b (row-major), then the count
  std::vector<std::string> messages_;
  int column(double x) const;
  int row(double y) const;
};

}  // namespace tnm::io_detail
