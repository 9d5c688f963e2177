// write_geojson: the networks of a LevelExtract as one GeoJSON FeatureCollection,
// streamed through a buffered atomic file.
#include <charconv>
#include <set>

#include "core/error.hpp"
#include "export/extract_writers.hpp"
#include "export/output_file.hpp"
#include "export/reproject.hpp"
#include "export/text_format.hpp"

namespace tnm {
namespace {

void append_id(std::string& b, std::uint32_t v) {
  if (v == kNone)
    b += "null";
  else
    b += std::to_string(v);
}

// An attribute as its field's JSON type: numbers that parse as numbers, else a string.
void append_value(std::string& b, Field::Type type, const std::string& v) {
  if (v.empty()) {
    b += "null";
    return;
  }
  const char* s = v.data();
  const char* e = s + v.size();
  if (type == Field::Type::integer) {
    std::int64_t i = 0;
    const auto r = std::from_chars(s, e, i);
    if (r.ec == std::errc() && r.ptr == e) {
      b += std::to_string(i);
      return;
    }
  } else if (type == Field::Type::real) {
    double d = 0;
    const auto r = std::from_chars(s, e, d);
    if (r.ec == std::errc() && r.ptr == e && std::isfinite(d)) {
      append_double(b, d);
      return;
    }
  }
  append_json_string(b, v);
}

}  // namespace

void write_geojson(const LevelExtract& x, const std::filesystem::path& out) {
  OutputFile f(out);
  std::string b;
  b.reserve(1 << 16);
  const auto flush = [&](bool force) { drain(f, b, force); };
  b += "{\"type\":\"FeatureCollection\",\"name\":";
  append_json_string(b, "tnm level " + std::to_string(x.level) + " networks");
  append_geojson_crs(b, x.crs_wkt);
  b += ",\"features\":[\n";
  bool first = true;
  // A feature's opening up to its network and (tiled) tile properties.
  const auto open_feature = [&](const std::string& network, std::uint32_t tile) {
    if (!first) b += ",\n";
    first = false;
    b += "{\"type\":\"Feature\",\"properties\":{\"network\":";
    append_json_string(b, network);
    if (x.tiled) {
      b += ",\"tile\":";
      append_json_string(b, x.tiles.at(tile));
    }
  };
  for (const ExtractNetwork& net : x.networks) {
    // Property names: the fixed ones, then the input fields (renamed on a clash).
    std::set<std::string> used = {"network", "link_id", "from_node", "to_node", "feature", "part"};
    if (x.tiled) used.insert("tile");
    std::vector<std::string> names;
    for (std::size_t i = 0; i < net.fields.size(); ++i) {
      const std::string base = net.fields[i].name.empty() ? "field_" + std::to_string(i) : net.fields[i].name;
      std::string name = base;
      for (int k = 2; used.count(name); ++k) name = base + "_" + std::to_string(k);
      used.insert(name);
      names.push_back(name);
    }
    for (const ExtractLink& l : net.links) {
      open_feature(net.name, l.tile);
      b += ",\"link_id\":";
      append_id(b, l.id);
      b += ",\"from_node\":";
      append_id(b, l.from);
      b += ",\"to_node\":";
      append_id(b, l.to);
      b += ",\"feature\":" + std::to_string(l.feature) + ",\"part\":" + std::to_string(l.part);
      for (std::size_t i = 0; i < net.fields.size(); ++i) {
        b += ',';
        append_json_string(b, names[i]);
        b += ':';
        if (i < l.values.size())
          append_value(b, net.fields[i].type, l.values[i]);
        else
          b += "null";
      }
      b += "},\"geometry\":";
      append_json_line(b, l.points);
      b += '}';
      flush(false);
    }
    for (const ExtractNode& n : net.nodes) {
      open_feature(net.name, n.tile);
      b += ",\"node_id\":";
      append_id(b, n.id);
      b += ",\"kind\":";
      append_json_string(b, to_string(n.kind));
      b += ",\"own_z\":";
      if (n.has_own_z)
        append_double(b, n.own_z);
      else
        b += "null";
      b += "},\"geometry\":";
      if (n.has_position) {
        b += "{\"type\":\"Point\",\"coordinates\":";
        append_json_coord(b, {n.position.x, n.position.y, n.z()});
        b += '}';
      } else {
        b += "null";
      }
      b += '}';
      flush(false);
    }
  }
  b += "\n]}\n";
  flush(true);
  f.commit();
}

}  // namespace tnm
