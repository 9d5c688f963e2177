#include "store/manifest.hpp"

#include <cmath>
#include <filesystem>
#include <limits>
#include <set>

#include "core/error.hpp"
#include "store/tile_file.hpp"

namespace tnm {
namespace {

using nlohmann::json;

// Reads typed values out of a JSON object, remembering every missing key so that a
// broken manifest is reported in one message rather than one key per run.
class KeyReader {
 public:
  KeyReader(std::string what, std::vector<std::string>& missing)
      : what_(std::move(what)), missing_(missing) {}

  template <class T>
  void get(const json& obj, const std::string& prefix, const char* key, T& out) {
    const std::string name = prefix + key;
    if (!obj.is_object() || !obj.contains(key)) {
      missing_.push_back(name);
      return;
    }
    try {
      obj.at(key).get_to(out);
    } catch (const json::exception& e) {
      throw RuntimeError(what_ + ": key " + name + " has the wrong type (" + type_name<T>() +
                         " expected, found " + obj.at(key).type_name() + ")");
    }
  }
  // Like get() for a value that must be an array; returns a null pointer if missing.
  const json* array(const json& obj, const std::string& prefix, const char* key) {
    const std::string name = prefix + key;
    if (!obj.is_object() || !obj.contains(key)) {
      missing_.push_back(name);
      return nullptr;
    }
    if (!obj.at(key).is_array())
      throw RuntimeError(what_ + ": key " + name + " has the wrong type (array expected, found " +
                         obj.at(key).type_name() + ")");
    return &obj.at(key);
  }

 private:
  template <class T>
  static const char* type_name() {
    if constexpr (std::is_same_v<T, std::string>)
      return "string";
    else if constexpr (std::is_integral_v<T> && std::is_unsigned_v<T>)
      return "unsigned integer";
    else if constexpr (std::is_integral_v<T>)
      return "integer";
    else if constexpr (std::is_floating_point_v<T>)
      return "number";
    else
      return "value";
  }
  std::string what_;
  std::vector<std::string>& missing_;
};

// nlohmann converts 1.5 or -1 to an integer silently (and truncates to the target
// width); a manifest with such a value is corrupt, so refuse it by name.
template <class T>
void require_integer(const json& obj, const char* key, const std::string& name, const std::string& what) {
  if (!obj.is_object() || !obj.contains(key)) return;  // reported as missing by KeyReader
  const json& v = obj.at(key);
  bool ok = v.is_number_integer();
  if (ok && v.is_number_unsigned()) {
    ok = v.get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<T>::max());
  } else if (ok) {
    const std::int64_t x = v.get<std::int64_t>();
    ok = std::is_signed_v<T> ? x >= static_cast<std::int64_t>(std::numeric_limits<T>::min()) &&
                                   x <= static_cast<std::int64_t>(std::numeric_limits<T>::max())
                             : x >= 0;
  }
  if (!ok)
    throw RuntimeError(what + ": key " + name + " must be an integer in [" +
                       std::to_string(std::numeric_limits<T>::min()) + ", " +
                       std::to_string(std::numeric_limits<T>::max()) + "] (found " + v.dump() + ")");
}

// What a reader of a tiled store relies on: the grid lines increase strictly, every
// tile is inside the grid, and nothing is listed twice.
void check_consistency(const Manifest& m, const std::string& what) {
  if (m.tiling) {
    const ManifestTiling& t = *m.tiling;
    const auto bad = [&](const std::string& why) {
      throw RuntimeError(what + ": key tiling is not a valid grid (" + why + ")");
    };
    if (t.cols < 1 || t.rows < 1)
      bad("cols and rows must be >= 1, found " + std::to_string(t.cols) + " x " + std::to_string(t.rows));
    for (double v : {t.x0, t.y0, t.size_x, t.size_y, t.x_end, t.y_end})
      if (!std::isfinite(v)) bad("a coordinate or size is not finite");
    if (!(t.size_x > 0) || !(t.size_y > 0)) bad("size_x and size_y must be > 0");
    // The last line before the domain edge must lie strictly inside it (TilingScheme::line_x).
    if (!(t.x0 + (t.cols - 1) * t.size_x < t.x_end) || !(t.y0 + (t.rows - 1) * t.size_y < t.y_end))
      bad("x_end / y_end must lie beyond the last interior grid line");
    for (std::size_t i = 0; i < m.tiles.size(); ++i) {
      const ManifestTile& tile = m.tiles[i];
      if (tile.col < 0 || tile.col >= t.cols || tile.row < 0 || tile.row >= t.rows)
        throw RuntimeError(what + ": tiles[" + std::to_string(i) + "] (" + std::to_string(tile.col) + ", " +
                           std::to_string(tile.row) + ") lies outside the " + std::to_string(t.cols) + " x " +
                           std::to_string(t.rows) + " tiling");
    }
  }
  std::set<std::pair<int, int>> tiles;
  for (std::size_t i = 0; i < m.tiles.size(); ++i)
    if (!tiles.insert({m.tiles[i].col, m.tiles[i].row}).second)
      throw RuntimeError(what + ": tiles[" + std::to_string(i) + "] (" + std::to_string(m.tiles[i].col) +
                         ", " + std::to_string(m.tiles[i].row) + ") is listed twice");
  std::set<std::string> borders;
  for (std::size_t i = 0; i < m.borders.size(); ++i)
    if (!borders.insert(m.borders[i].name).second)
      throw RuntimeError(what + ": borders[" + std::to_string(i) + "] " + m.borders[i].name +
                         " is listed twice");
}

}  // namespace

json to_json(const Manifest& m) {
  json j;
  j["format_version"] = m.format_version;
  j["tnm_version"] = m.tnm_version;
  j["job_name"] = m.job_name;
  j["crs_wkt"] = m.crs_wkt;
  j["crs_name"] = m.crs_name;
  j["config_hash"] = m.config_hash;
  j["levels"] = json::array();
  for (const ManifestLevel& l : m.levels)
    j["levels"].push_back({{"level", l.level},
                           {"tolerance", l.tolerance},
                           {"horizontal", l.horizontal},
                           {"vertices", l.vertices},
                           {"triangles", l.triangles},
                           {"link_vertices", l.link_vertices},
                           {"max_error", l.max_error},
                           {"rmse", l.rmse}});
  j["tiles"] = json::array();
  for (const ManifestTile& t : m.tiles)
    j["tiles"].push_back({{"col", t.col},
                          {"row", t.row},
                          {"file", t.file},
                          {"crc32", t.crc32},
                          {"bytes", t.bytes},
                          {"input_hash", t.input_hash}});
  j["networks"] = m.networks;
  j["summary"] = m.summary;
  if (m.tiling) {
    const ManifestTiling& t = *m.tiling;
    j["tiling"] = {{"x0", t.x0},       {"y0", t.y0},       {"size_x", t.size_x}, {"size_y", t.size_y},
                   {"x_end", t.x_end}, {"y_end", t.y_end}, {"cols", t.cols},     {"rows", t.rows}};
  }
  if (!m.borders.empty()) {
    j["borders"] = json::array();
    for (const ManifestBorder& b : m.borders)
      j["borders"].push_back(
          {{"name", b.name}, {"file", b.file}, {"crc32", b.crc32}, {"input_hash", b.input_hash}});
  }
  return j;
}

Manifest manifest_from_json(const json& j, const std::string& what) {
  if (!j.is_object())
    throw RuntimeError(what + ": manifest is not a JSON object (found " + std::string(j.type_name()) + ")");
  Manifest m;
  std::vector<std::string> missing;
  KeyReader r(what, missing);
  require_integer<int>(j, "format_version", "format_version", what);
  r.get(j, "", "format_version", m.format_version);
  if (missing.empty() && (m.format_version > kManifestFormatVersion || m.format_version < 1))
    throw RuntimeError(what + ": manifest format version " + std::to_string(m.format_version) +
                       ", this tnm reads " + std::to_string(kManifestFormatVersion));
  r.get(j, "", "tnm_version", m.tnm_version);
  r.get(j, "", "job_name", m.job_name);
  r.get(j, "", "crs_wkt", m.crs_wkt);
  r.get(j, "", "crs_name", m.crs_name);
  r.get(j, "", "config_hash", m.config_hash);
  if (const json* levels = r.array(j, "", "levels")) {
    for (std::size_t i = 0; i < levels->size(); ++i) {
      const json& e = (*levels)[i];
      const std::string p = "levels[" + std::to_string(i) + "].";
      ManifestLevel l;
      require_integer<int>(e, "level", p + "level", what);
      for (const char* k : {"vertices", "triangles", "link_vertices"})
        require_integer<std::uint64_t>(e, k, p + k, what);
      r.get(e, p, "level", l.level);
      r.get(e, p, "tolerance", l.tolerance);
      r.get(e, p, "horizontal", l.horizontal);
      r.get(e, p, "vertices", l.vertices);
      r.get(e, p, "triangles", l.triangles);
      r.get(e, p, "link_vertices", l.link_vertices);
      r.get(e, p, "max_error", l.max_error);
      r.get(e, p, "rmse", l.rmse);
      m.levels.push_back(l);
    }
  }
  if (const json* tiles = r.array(j, "", "tiles")) {
    for (std::size_t i = 0; i < tiles->size(); ++i) {
      const json& e = (*tiles)[i];
      const std::string p = "tiles[" + std::to_string(i) + "].";
      ManifestTile t;
      require_integer<int>(e, "col", p + "col", what);
      require_integer<int>(e, "row", p + "row", what);
      require_integer<std::uint32_t>(e, "crc32", p + "crc32", what);
      require_integer<std::uint64_t>(e, "bytes", p + "bytes", what);
      r.get(e, p, "col", t.col);
      r.get(e, p, "row", t.row);
      r.get(e, p, "file", t.file);
      r.get(e, p, "crc32", t.crc32);
      r.get(e, p, "bytes", t.bytes);
      r.get(e, p, "input_hash", t.input_hash);
      m.tiles.push_back(t);
    }
  }
  r.get(j, "", "networks", m.networks);
  if (!j.contains("summary"))
    missing.push_back("summary");
  else
    m.summary = j.at("summary");
  // Optional keys: absent means a store written before tiling (one tile, no borders).
  if (j.contains("tiling")) {
    const json& e = j.at("tiling");
    if (!e.is_object())
      throw RuntimeError(what + ": key tiling has the wrong type (object expected, found " + e.type_name() +
                         ")");
    ManifestTiling t;
    require_integer<int>(e, "cols", "tiling.cols", what);
    require_integer<int>(e, "rows", "tiling.rows", what);
    r.get(e, "tiling.", "x0", t.x0);
    r.get(e, "tiling.", "y0", t.y0);
    r.get(e, "tiling.", "size_x", t.size_x);
    r.get(e, "tiling.", "size_y", t.size_y);
    r.get(e, "tiling.", "x_end", t.x_end);
    r.get(e, "tiling.", "y_end", t.y_end);
    r.get(e, "tiling.", "cols", t.cols);
    r.get(e, "tiling.", "rows", t.rows);
    m.tiling = t;
  }
  if (j.contains("borders")) {
    if (const json* borders = r.array(j, "", "borders")) {
      for (std::size_t i = 0; i < borders->size(); ++i) {
        const json& e = (*borders)[i];
        const std::string p = "borders[" + std::to_string(i) + "].";
        ManifestBorder b;
        require_integer<std::uint32_t>(e, "crc32", p + "crc32", what);
        r.get(e, p, "name", b.name);
        r.get(e, p, "file", b.file);
        r.get(e, p, "crc32", b.crc32);
        r.get(e, p, "input_hash", b.input_hash);
        m.borders.push_back(b);
      }
    }
  }
  if (!missing.empty()) {
    std::string list;
    for (const auto& k : missing) list += (list.empty() ? "" : ", ") + k;
    throw RuntimeError(what + ": manifest is missing key" + (missing.size() > 1 ? "s " : " ") + list);
  }
  check_consistency(m, what);
  return m;
}

void write_manifest_file(const std::filesystem::path& file, const Manifest& m) {
  write_file_atomic(file, to_json(m).dump(2) + "\n");
}

void write_manifest(const std::filesystem::path& store, const Manifest& m) {
  write_manifest_file(store / "manifest.json", m);
}

Manifest read_manifest(const std::filesystem::path& store) {
  const std::filesystem::path file = store / "manifest.json";
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw RuntimeError(store.string() + ": not a tnm store (no manifest.json)");
  return read_manifest_file(file);
}

Manifest read_manifest_file(const std::filesystem::path& file) {
  const std::string text = read_file(file);
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw RuntimeError(file.string() + ": not valid JSON (" + e.what() + ")");
  }
  return manifest_from_json(j, file.string());
}

}  // namespace tnm
