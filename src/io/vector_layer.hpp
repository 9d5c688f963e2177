#pragma once
// Network features as read by io/: reprojected to the working CRS and clipped to the
// terrain domain. Lake polygons arrive as closed rings (first == last point dropped,
// closed = true).
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "core/geometry.hpp"
#include "model/curve_network.hpp"

namespace tnm {

struct FeaturePart {
  std::vector<Vec3> points;    // z = NaN where it is to be sampled from the terrain
  bool closed = false;         // a ring: the last point connects back to the first
  bool clipped_start = false;  // the part starts where the domain outline cut it
  bool clipped_end = false;    // the part ends where the domain outline cut it
};

struct Feature {
  std::int64_t fid = -1;            // OGR feature id
  std::vector<FeaturePart> parts;   // after clipping: one or more pieces
  std::vector<std::string> values;  // attribute values, in VectorLayer::fields order
};

// A feature (or part of one) dropped as unusable under on_bad_feature: skip.
struct SkippedFeature {
  std::int64_t fid = -1;
  std::string reason;  // "zero-length link", "self-intersecting link", "unclosed lake", ...
  double x = std::nan(""), y = std::nan("");  // where (working CRS); NaN when it has no position
};

struct VectorLayer {
  std::string source;  // file path
  std::string layer;   // layer name
  std::vector<Field> fields;
  std::vector<Feature> features;  // sorted by fid (deterministic)
  std::vector<SkippedFeature> skipped;  // in reading order (on_bad_feature: skip)
};

}  // namespace tnm
