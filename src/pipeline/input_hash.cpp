#include "pipeline/input_hash.hpp"

#include "config/config_to_yaml.hpp"
#include "store/tile_file.hpp"

namespace tnm {

std::string tile_config_hash(const JobConfig& cfg) {
  JobConfig c = cfg;
  c.job = JobSection{};  // name, output, threads, memory_limit do not change a tile
  c.outputs.clear();
  Hash64 h;
  h.add(config_to_yaml(c));
  return h.hex();
}

Hash64 start_input_hash(const char* kind, const std::string& config_hash, const std::string& wkt) {
  Hash64 h;
  h.add(std::string("tnm ") + kTnmVersion);
  h.add_u64(kTileFormatVersion);
  h.add_u64(kBorderFormatVersion);
  h.add(kind);
  h.add(config_hash);
  h.add(wkt);
  return h;
}

void hash_points(Hash64& h, std::span<const Vec3> points) {
  h.add_u64(points.size());
  if (!points.empty()) h.add(points.data(), points.size() * sizeof(Vec3));
}

void hash_bytes(Hash64& h, std::span<const std::uint8_t> bytes) {
  h.add_u64(bytes.size());
  if (!bytes.empty()) h.add(bytes.data(), bytes.size());
}

void hash_terrain(Hash64& h, const TerrainSamples& t) {
  hash_points(h, t.points);
  hash_bytes(h, t.point_flags);
  h.add_u64(t.domain.size());
  for (const Vec2& p : t.domain) {
    h.add_double(p.x);
    h.add_double(p.y);
  }
}

void hash_networks(Hash64& h, const std::vector<NetworkData>& nets) {
  h.add_u64(nets.size());
  for (const NetworkData& n : nets) {
    h.add(n.input.name);
    h.add_u64(static_cast<std::uint64_t>(n.input.cls));
    h.add_u64(static_cast<std::uint64_t>(n.input.z));
    h.add(n.layer.source);
    h.add(n.layer.layer);
    h.add_u64(n.layer.fields.size());
    for (const Field& f : n.layer.fields) {
      h.add(f.name);
      h.add_u64(static_cast<std::uint64_t>(f.type));
    }
    h.add_u64(n.layer.features.size());
    for (const Feature& f : n.layer.features) {
      h.add_u64(static_cast<std::uint64_t>(f.fid));
      h.add_u64(f.values.size());
      for (const std::string& v : f.values) h.add(v);
      h.add_u64(f.parts.size());
      for (const FeaturePart& p : f.parts) {
        hash_points(h, p.points);
        h.add_u64((p.closed ? 1u : 0u) | (p.clipped_start ? 2u : 0u) | (p.clipped_end ? 4u : 0u));
      }
    }
  }
}

void hash_border(Hash64& h, const BorderData& b) {
  h.add(b.name);
  h.add(b.input_hash);
  hash_points(h, b.points);
  hash_bytes(h, b.flags);
  hash_bytes(h, b.min_level);
}

}  // namespace tnm
