#include "construct/network_parts.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <fmt/format.h>

#include "core/error.hpp"

namespace tnm {

NetworkParts gather_network_parts(const std::vector<NetworkData>& networks, std::vector<std::string>* warnings,
                                  bool keep_every_point) {
  NetworkParts out;
  for (std::uint32_t n = 0; n < networks.size(); ++n) {
    const auto& nd = networks[n];
    const auto& feats = nd.layer.features;
    // io delivers features sorted by fid; sort again (stably) so ids never depend on it.
    std::vector<std::uint32_t> order(feats.size());
    std::iota(order.begin(), order.end(), 0u);
    std::stable_sort(order.begin(), order.end(),
                     [&](std::uint32_t a, std::uint32_t b) { return feats[a].fid < feats[b].fid; });
    for (const std::uint32_t f : order) {
      const Feature& feat = feats[f];
      for (std::uint32_t p = 0; p < feat.parts.size(); ++p) {
        const FeaturePart& part = feat.parts[p];
        NetworkPart np;
        np.network = n;
        np.feature = f;
        np.part = p;
        np.fid = feat.fid;
        np.cls = nd.input.cls;
        np.closed = part.closed;
        np.clipped_start = part.clipped_start;
        np.clipped_end = part.clipped_end;
        np.begin = static_cast<std::uint32_t>(out.xyz.size());
        for (const Vec3& q : part.points) {
          if (!std::isfinite(q.x) || !std::isfinite(q.y))
            throw InputError(fmt::format("network {}: {} layer {} feature {} part {}: non-finite coordinate",
                                         nd.input.name, nd.layer.source, nd.layer.layer, feat.fid, p));
          if (!keep_every_point && out.xyz.size() > np.begin && out.xyz.back().xy() == q.xy()) continue;
          out.xyz.push_back(q);
        }
        if (!keep_every_point && np.closed && out.xyz.size() > np.begin + 1 &&
            out.xyz.back().xy() == out.xyz[np.begin].xy())
          out.xyz.pop_back();
        np.end = static_cast<std::uint32_t>(out.xyz.size());
        if (!keep_every_point && np.end - np.begin < 2) {
          warnings->push_back(fmt::format("network {} feature {} part {}: fewer than 2 distinct points, skipped",
                                          nd.input.name, feat.fid, p));
          out.xyz.resize(np.begin);
          continue;
        }
        out.parts.push_back(np);
      }
    }
  }
  out.sampled.assign(out.xyz.size(), 0);
  out.lake.assign(out.xyz.size(), 0);
  return out;
}

}  // namespace tnm
