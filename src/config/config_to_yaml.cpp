#include "config/config_to_yaml.hpp"

#include <fmt/format.h>

#include <string_view>

namespace tnm {
namespace {

// A YAML double-quoted scalar: safe for any text (WKT with quotes and newlines too).
std::string quote(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20)
          out += fmt::format("\\x{:02x}", static_cast<unsigned char>(c));
        else
          out += c;
    }
  }
  return out + "\"";
}

std::string numbers(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += fmt::format("{}{}", i ? ", " : "", v[i]);
  return s + "]";
}

const char* z_name(ZSource z) {
  switch (z) {
    case ZSource::geometry:
      return "geometry";
    case ZSource::attribute:
      return "attribute";
    case ZSource::sample:
      return "sample";
  }
  return "sample";
}

const char* monotone_name(MonotoneRule m) {
  switch (m) {
    case MonotoneRule::off:
      return "off";
    case MonotoneRule::report:
      return "report";
    case MonotoneRule::fix:
      return "fix";
  }
  return "fix";
}

}  // namespace

std::string config_to_yaml(const JobConfig& cfg) {
  std::string y;
  auto line = [&](std::string_view s) { (y += s) += '\n'; };
  line("# Effective configuration (tnm): every default written out, paths absolute.");
  line("job:");
  line(fmt::format("  name: {}", quote(cfg.job.name)));
  line(fmt::format("  output: {}", quote(cfg.job.output.string())));
  line(fmt::format("  threads: {}", cfg.job.threads));
  line(fmt::format("  memory_limit: {}", cfg.job.memory_limit));
  line(fmt::format("crs: {}", quote(cfg.crs)));
  line("terrain:");
  for (const TerrainInput& t : cfg.terrain) {
    line(fmt::format("  - path: {}", quote(t.path.string())));
    line(fmt::format("    kind: {}", t.kind));
    if (!t.layer.empty()) line(fmt::format("    layer: {}", quote(t.layer)));
    line(fmt::format("    band: {}", t.band));
    if (t.nodata) line(fmt::format("    nodata: {}", *t.nodata));
    if (!t.z_field.empty()) line(fmt::format("    z_field: {}", quote(t.z_field)));
    if (!t.crs.empty()) line(fmt::format("    crs: {}", quote(t.crs)));
  }
  line(cfg.networks.empty() ? "networks: []" : "networks:");
  for (const NetworkInput& n : cfg.networks) {
    line(fmt::format("  - name: {}", quote(n.name)));
    line(fmt::format("    path: {}", quote(n.path.string())));
    if (!n.layer.empty()) line(fmt::format("    layer: {}", quote(n.layer)));
    line(fmt::format("    class: {}", to_string(n.cls)));
    line(fmt::format("    z: {}", z_name(n.z)));
    if (!n.z_field.empty()) line(fmt::format("    z_field: {}", quote(n.z_field)));
    if (!n.where.empty()) line(fmt::format("    where: {}", quote(n.where)));
    if (!n.crs.empty()) line(fmt::format("    crs: {}", quote(n.crs)));
  }
  line("tiling:");
  line(fmt::format("  tile_size: {}", cfg.tiling.tile_size));
  line(fmt::format("  halo: {}", cfg.tiling.halo));
  line("levels:");
  if (!cfg.levels.tolerances.empty()) line(fmt::format("  tolerances: {}", numbers(cfg.levels.tolerances)));
  if (!cfg.levels.target_percent.empty())
    line(fmt::format("  target: {{percent: {}}}", numbers(cfg.levels.target_percent)));
  if (!cfg.levels.horizontal.empty()) line(fmt::format("  horizontal: {}", numbers(cfg.levels.horizontal)));
  line("rules:");
  line(fmt::format("  snap: {}", cfg.rules.snap));
  line(fmt::format("  lakes: {{drop_interior: {}}}", cfg.rules.lakes_drop_interior));
  line(fmt::format("  rivers: {{monotone: {}, flow: {}}}", monotone_name(cfg.rules.rivers_monotone),
                   cfg.rules.rivers_flow == FlowDirection::digitized ? "digitized" : "auto"));
  std::string bridges = "[";
  for (std::size_t i = 0; i < cfg.rules.bridges.size(); ++i)
    bridges += fmt::format("{}[{}, {}]", i ? ", " : "", to_string(cfg.rules.bridges[i].first),
                           to_string(cfg.rules.bridges[i].second));
  line(fmt::format("  bridges: {}]", bridges));
  line(fmt::format("  on_bad_feature: {}", cfg.rules.on_bad_feature));
  line(fmt::format("  on_bad_sample: {}", cfg.rules.on_bad_sample));
  if (cfg.rules.outliers)
    line(fmt::format("  outliers: {{min_z: {}, max_z: {}}}", cfg.rules.outlier_min_z, cfg.rules.outlier_max_z));
  else
    line("  outliers: off");
  line(cfg.outputs.empty() ? "outputs: []" : "outputs:");
  for (const OutputSpec& o : cfg.outputs) {
    line(fmt::format("  - format: {}", o.format));
    if (o.level) line(fmt::format("    level: {}", *o.level));
    if (!o.path.empty()) line(fmt::format("    path: {}", quote(o.path.string())));
  }
  return y;
}

}  // namespace tnm
