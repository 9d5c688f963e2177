#include "construct/network_heights.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "construct/sample_heights.hpp"
#include "core/error.hpp"

namespace tnm {

std::vector<Lake> resolve_network_heights(NetworkParts& net, const std::vector<NetworkData>& networks,
                                          std::span<const Vec3> terrain, std::vector<std::string>* warnings) {
  return resolve_network_heights(
      net, networks, [&](std::span<const Vec2> q) { return sample_heights(terrain, q); }, warnings);
}

std::vector<Lake> resolve_network_heights(NetworkParts& net, const std::vector<NetworkData>& networks,
                                          const NetworkHeightSampler& sampler, std::vector<std::string>* warnings) {
  // Lakes: consecutive parts of one lake feature.
  std::vector<Lake> lakes;
  for (std::uint32_t p = 0; p < net.parts.size(); ++p) {
    const NetworkPart& part = net.parts[p];
    if (part.cls != NetworkClass::lake) continue;
    if (lakes.empty() || lakes.back().network != part.network || lakes.back().feature != part.feature)
      lakes.push_back({part.network, part.feature, part.fid, 0.0, p, p});
    lakes.back().end_part = p + 1;
  }
  std::vector<std::uint8_t> lake_sampled(lakes.size(), 0);
  for (std::size_t l = 0; l < lakes.size(); ++l) {
    bool any = false;
    for (std::uint32_t p = lakes[l].first_part; p < lakes[l].end_part && !any; ++p)
      for (std::uint32_t v = net.parts[p].begin; v < net.parts[p].end && !any; ++v) any = std::isfinite(net.xyz[v].z);
    lake_sampled[l] = !any;
  }

  // One batch of queries, in part order so consecutive queries are neighbours.
  std::vector<Vec2> queries;
  std::vector<std::uint32_t> query_vertex;
  {
    std::size_t l = 0;
    for (std::uint32_t p = 0; p < net.parts.size(); ++p) {
      const NetworkPart& part = net.parts[p];
      bool sample_all = false;
      if (part.cls == NetworkClass::lake) {
        while (lakes[l].end_part <= p) ++l;
        sample_all = lake_sampled[l];
        if (!sample_all) continue;
      }
      for (std::uint32_t v = part.begin; v < part.end; ++v)
        if (sample_all || !std::isfinite(net.xyz[v].z)) {
          queries.push_back(net.xyz[v].xy());
          query_vertex.push_back(v);
        }
    }
  }
  if (!queries.empty()) {
    const std::vector<double> z = sampler(queries);
    if (z.size() != queries.size())
      throw RuntimeError(fmt::format("network heights: {} heights for {} queries", z.size(), queries.size()));
    for (std::size_t q = 0; q < z.size(); ++q) {
      net.xyz[query_vertex[q]].z = z[q];
      net.sampled[query_vertex[q]] = 1;
    }
  }

  for (std::size_t l = 0; l < lakes.size(); ++l) {
    Lake& lake = lakes[l];
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    std::size_t missing = 0;
    for (std::uint32_t p = lake.first_part; p < lake.end_part; ++p)
      for (std::uint32_t v = net.parts[p].begin; v < net.parts[p].end; ++v) {
        const double z = net.xyz[v].z;
        if (!std::isfinite(z)) { ++missing; continue; }
        lo = std::min(lo, z);
        hi = std::max(hi, z);
      }
    lake.level = lo;
    const std::string& name = networks[lake.network].input.name;
    if (!lake_sampled[l] && (hi > lo || missing > 0))
      warnings->push_back(fmt::format("lake {} feature {}: shore heights differ ({:.3f} .. {:.3f} m{}), using the minimum {:.3f} m",
                                      name, lake.fid, lo, hi,
                                      missing ? fmt::format(", {} missing", missing) : std::string(), lo));
    for (std::uint32_t p = lake.first_part; p < lake.end_part; ++p)
      for (std::uint32_t v = net.parts[p].begin; v < net.parts[p].end; ++v) {
        net.xyz[v].z = lake.level;
        net.lake[v] = 1;
      }
  }
  return lakes;
}

void flatten_vertices_in_lakes(NetworkParts& net, const LakeIndex& index, const std::vector<Lake>& lakes) {
  if (index.empty()) return;
  for (const NetworkPart& part : net.parts) {
    if (part.cls == NetworkClass::lake) continue;
    for (std::uint32_t v = part.begin; v < part.end; ++v) {
      if (part.cls != NetworkClass::river && !net.sampled[v]) continue;
      const std::uint32_t lake = index.lake_at(net.xyz[v].xy());
      if (lake == kNone) continue;
      net.xyz[v].z = lakes[lake].level;
      net.lake[v] = 1;
    }
  }
}

}  // namespace tnm
