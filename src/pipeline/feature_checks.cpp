#include "pipeline/feature_checks.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace tnm {
namespace {

double length_of(const FeaturePart& p) {
  double len = 0;
  for (std::size_t i = 0; i + 1 < p.points.size(); ++i)
    len += std::hypot(p.points[i + 1].x - p.points[i].x, p.points[i + 1].y - p.points[i].y);
  if (p.closed && p.points.size() > 2)
    len += std::hypot(p.points.front().x - p.points.back().x, p.points.front().y - p.points.back().y);
  return len;
}

}  // namespace

void check_network_features(NetworkData& net, const RulesSection& rules, std::vector<std::string>* warnings) {
  const bool skip = rules.on_bad_feature == "skip";
  VectorLayer& layer = net.layer;
  const auto bad = [&](const Feature& f, const std::string& what, Vec2 at) {
    const std::string where = fmt::format("{}:{} fid {}", layer.source, layer.layer, f.fid);
    if (!skip) throw InputError(fmt::format("{}: {}", where, what));
    const std::string w = fmt::format("{}: {} (skipped: on_bad_feature: skip)", where, what);
    spdlog::debug("{}", w);
    if (warnings) warnings->push_back(w);
    layer.skipped.push_back({f.fid, what, at.x, at.y});
  };
  const bool own_z = net.input.z != ZSource::sample;
  std::erase_if(layer.features, [&](Feature& f) {
    if (own_z && rules.outliers)
      for (const FeaturePart& p : f.parts)
        for (const Vec3& q : p.points)
          if (std::isfinite(q.z) && !(q.z >= rules.outlier_min_z && q.z <= rules.outlier_max_z)) {
            bad(f,
                fmt::format("height {} at ({}, {}) is outside rules.outliers [{}, {}]", q.z, q.x, q.y,
                            rules.outlier_min_z, rules.outlier_max_z),
                q.xy());
            return true;
          }
    if (rules.snap > 0)
      std::erase_if(f.parts, [&](const FeaturePart& p) {
        // A piece the domain outline cut short is not the data's fault.
        if (p.clipped_start || p.clipped_end || p.points.empty()) return false;
        const double len = length_of(p);
        if (len >= rules.snap) return false;
        bad(f,
            fmt::format("{} of length {} m at ({}, {}) is shorter than rules.snap ({} m)",
                        p.closed ? "closed link" : "link", len, p.points.front().x, p.points.front().y,
                        rules.snap),
            p.points.front().xy());
        return true;
      });
    return f.parts.empty();
  });
}

std::vector<SkippedFeatureItem> skipped_features(const std::vector<NetworkData>& nets) {
  std::vector<SkippedFeatureItem> out;
  for (const NetworkData& n : nets) {
    std::vector<SkippedFeature> s = n.layer.skipped;
    std::stable_sort(s.begin(), s.end(),
                     [](const SkippedFeature& a, const SkippedFeature& b) { return a.fid < b.fid; });
    for (const SkippedFeature& f : s) {
      SkippedFeatureItem e;
      e.network = n.input.name;
      e.layer = n.layer.layer;
      e.feature = f.fid;
      e.reason = f.reason;
      if (std::isfinite(f.x) && std::isfinite(f.y)) e.at = Vec2{f.x, f.y};
      out.push_back(std::move(e));
    }
  }
  return out;
}

}  // namespace tnm
