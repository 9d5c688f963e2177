// YAML loader and validator for JobConfig (schema: configs/README.md).
// The whole tree is walked even after a problem is found, so that one run reports every
// problem at once (STYLE habit 6); each problem points at the YAML node at fault with
// its line and column, names the key path ("networks[1].class") and what was expected.
#include "config/load_config.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "core/error.hpp"

namespace tnm {
namespace {

namespace fs = std::filesystem;
using Names = std::span<const char* const>;

// Allowed keys and values, in the order the messages list them.
constexpr const char* kTopKeys[] = {"job",    "crs",    "terrain", "networks",
                                    "tiling", "levels", "rules",   "outputs"};
constexpr const char* kJobKeys[] = {"name", "output", "threads", "memory_limit"};
constexpr const char* kTerrainKeys[] = {"path", "kind", "layer", "band", "nodata", "z_field", "crs"};
constexpr const char* kNetworkKeys[] = {"name", "path", "layer", "class", "z", "z_field", "where", "crs"};
constexpr const char* kTilingKeys[] = {"tile_size", "halo"};
constexpr const char* kLevelsKeys[] = {"tolerances", "horizontal", "target"};
constexpr const char* kTargetKeys[] = {"percent"};
constexpr const char* kRulesKeys[] = {"snap",           "lakes",         "rivers",  "bridges",
                                      "on_bad_feature", "on_bad_sample", "outliers"};
constexpr const char* kOutlierKeys[] = {"min_z", "max_z"};
constexpr const char* kLakesKeys[] = {"drop_interior"};
constexpr const char* kRiversKeys[] = {"monotone", "flow"};
constexpr const char* kOutputKeys[] = {"format", "level", "path"};

constexpr const char* kTerrainKinds[] = {"auto", "raster", "points"};
constexpr const char* kClasses[] = {"river", "lake", "road", "rail", "coast", "other"};
constexpr const char* kZSources[] = {"geometry", "attribute", "sample"};
constexpr const char* kMonotone[] = {"off", "report", "fix"};
constexpr const char* kFlow[] = {"digitized", "auto"};
constexpr const char* kFailSkip[] = {"fail", "skip"};
constexpr const char* kFormats[] = {"ply", "obj", "gpkg", "glb", "landxml", "geotiff", "geojson", "tiles3d"};

// "a, b or c"
std::string one_of(Names names) {
  std::string s;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) s += (i + 1 == names.size()) ? " or " : ", ";
    s += names[i];
  }
  return s;
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// "; did you mean 'x'?" when one allowed name is a likely typo of s. It goes after the
// "(expected ...)" part so that part reads the same with or without a suggestion.
std::string suggestion(const std::string& s, Names names) {
  const char* best = nullptr;
  std::size_t best_d = 3;  // at most two edits away
  for (const char* n : names) {
    std::size_t d = edit_distance(s, n);
    if (d < best_d && d < std::string_view(n).size()) best = n, best_d = d;
  }
  return best ? fmt::format("; did you mean '{}'?", best) : std::string();
}

bool contains(Names names, std::string_view s) {
  return std::any_of(names.begin(), names.end(), [&](const char* n) { return s == n; });
}

std::string trim(std::string_view s) {
  auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string_view::npos) return {};
  auto e = s.find_last_not_of(" \t\r\n");
  return std::string(s.substr(b, e - b + 1));
}

std::optional<double> parse_double(std::string_view s) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  double v = 0;
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || s.empty() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<long long> parse_integer(std::string_view s) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  long long v = 0;
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || s.empty()) return std::nullopt;
  return v;
}

// "8GiB", "512 MiB", "2GB", "1.5TiB", "4096" (bytes). Units are case-insensitive;
// KB/MB/GB/TB are powers of 1000, KiB/MiB/GiB/TiB powers of 1024.
std::optional<std::uint64_t> parse_size(std::string_view text) {
  std::string s = trim(text);
  // The number may have an exponent ("1e9"); no unit starts with 'e', so this split is safe.
  std::size_t split = s.find_first_not_of("+-0123456789.eE");
  std::string number = trim(s.substr(0, split));
  std::string unit = split == std::string::npos ? std::string() : trim(s.substr(split));
  std::transform(unit.begin(), unit.end(), unit.begin(), [](unsigned char c) { return std::tolower(c); });
  static const std::pair<const char*, double> kUnits[] = {
      {"", 1},      {"b", 1},        {"kb", 1e3},        {"mb", 1e6},           {"gb", 1e9},
      {"tb", 1e12}, {"kib", 1024.0}, {"mib", 1048576.0}, {"gib", 1073741824.0}, {"tib", 1099511627776.0}};
  auto v = parse_double(number);
  if (!v || *v < 0) return std::nullopt;
  for (const auto& [name, factor] : kUnits) {
    if (unit != name) continue;
    double bytes = std::round(*v * factor);
    if (bytes >= 18446744073709551615.0) return std::nullopt;
    return static_cast<std::uint64_t>(bytes);
  }
  return std::nullopt;
}

// GDAL data source strings that are not plain files: virtual file systems
// ("/vsizip/...", "/vsicurl/...") and driver prefixes ("PG:dbname=...", "GPKG:a.gpkg:t").
// They are passed through as written, unresolved and unchecked.
bool is_gdal_connection(const std::string& s) {
  if (s.rfind("/vsi", 0) == 0) return true;
  auto colon = s.find(':');
  if (colon == std::string::npos || colon < 2) return false;  // "C:" would be a drive letter
  return std::all_of(s.begin(), s.begin() + static_cast<std::ptrdiff_t>(colon),
                     [](unsigned char c) { return std::isalnum(c) || c == '_'; }) &&
         std::isalpha(static_cast<unsigned char>(s[0]));
}

// A value in the tree, with the key path that names it and the place to point at.
struct Value {
  YAML::Node node;
  YAML::Mark mark;  // the value's position, or its key's when the value is empty
  std::string path;
};

std::string child(const std::string& parent, std::string_view key) {
  return parent.empty() ? std::string(key) : fmt::format("{}.{}", parent, key);
}

// What a node is, for "got ..." in messages.
std::string describe(const YAML::Node& n) {
  if (n.IsMap()) return "a map";
  if (n.IsSequence()) return fmt::format("a list of {}", n.size());
  if (!n.IsDefined() || n.IsNull()) return "no value";
  return fmt::format("'{}'", n.Scalar());
}

struct Problem {
  int line = 0, column = 0;
  std::string text;
};

// A checked map: unknown and duplicate keys are reported on construction.
class Map {
 public:
  bool valid = false;
  Value self;

  const Value* get(std::string_view key) const {
    for (const auto& [k, v] : entries_)
      if (k == key) return &v;
    return nullptr;
  }

 private:
  friend class Walker;
  std::vector<std::pair<std::string, Value>> entries_;
};

class Walker {
 public:
  Walker(std::string file, fs::path dir) : file_(std::move(file)), dir_(std::move(dir)) {}

  void fail(const YAML::Mark& mark, const std::string& path, const std::string& what) {
    int line = mark.line < 0 ? 1 : mark.line + 1;
    int column = mark.column < 0 ? 1 : mark.column + 1;
    // The document itself has no key path: call it "config".
    problems_.push_back(
        {line, column,
         fmt::format("{}:{}:{}: {}: {}", file_, line, column, path.empty() ? "config" : path, what)});
  }
  void fail(const Value& v, const std::string& what) { fail(v.mark, v.path, what); }

  // All problems, ordered as they appear in the file, one per line.
  std::string report() const {
    auto sorted = problems_;
    std::stable_sort(sorted.begin(), sorted.end(), [](const Problem& a, const Problem& b) {
      return std::pair(a.line, a.column) < std::pair(b.line, b.column);
    });
    std::string s;
    for (const auto& p : sorted) s += (s.empty() ? "" : "\n") + p.text;
    return s;
  }
  bool ok() const { return problems_.empty(); }

  // A map with the given keys. An empty value ("rules:") counts as an empty map.
  Map map(const Value& v, Names allowed, const std::string& expected) {
    Map m;
    m.self = v;
    if (v.node.IsNull()) {
      m.valid = true;
      return m;
    }
    if (!v.node.IsMap()) {
      fail(v, fmt::format("got {} (expected {})", describe(v.node), expected));
      return m;
    }
    m.valid = true;
    for (const auto& kv : v.node) {  // kv is a temporary pair: copy, do not alias, its parts
      const YAML::Node key = kv.first;
      if (!key.IsScalar()) {
        fail(key.Mark(), v.path,
             fmt::format("got {} as a key (expected {})", describe(key), one_of(allowed)));
        continue;
      }
      std::string name = key.Scalar();
      std::string path = child(v.path, name);
      if (!contains(allowed, name)) {
        fail(key.Mark(), path,
             fmt::format("unknown key '{}' (expected {}){}", name, one_of(allowed),
                         suggestion(name, allowed)));
        continue;
      }
      if (m.get(name)) {
        fail(key.Mark(), path, fmt::format("duplicate key '{}' (expected each key once)", name));
        continue;
      }
      const YAML::Node value = kv.second;
      m.entries_.emplace_back(name, Value{value, value.IsNull() ? key.Mark() : value.Mark(), path});
    }
    return m;
  }

  // A list; an empty value counts as an empty list when allow_empty.
  std::optional<std::vector<Value>> list(const Value& v, const std::string& expected, bool allow_empty) {
    if (v.node.IsNull() && allow_empty) return std::vector<Value>{};
    if (!v.node.IsSequence()) {
      fail(v, fmt::format("got {} (expected {})", describe(v.node), expected));
      return std::nullopt;
    }
    std::vector<Value> items;
    for (std::size_t i = 0; i < v.node.size(); ++i) {
      YAML::Node item = v.node[i];
      items.push_back({item, item.IsNull() ? v.mark : item.Mark(), fmt::format("{}[{}]", v.path, i)});
    }
    return items;
  }

  std::optional<std::string> scalar(const Value& v, const std::string& expected) {
    if (v.node.IsScalar()) return v.node.Scalar();
    fail(v, fmt::format("got {} (expected {})", describe(v.node), expected));
    return std::nullopt;
  }

  // A non-empty string.
  std::optional<std::string> text(const Value& v, const std::string& expected) {
    auto s = scalar(v, expected);
    if (s && trim(*s).empty()) {
      fail(v, fmt::format("empty string (expected {})", expected));
      return std::nullopt;
    }
    return s;
  }

  std::optional<double> number(const Value& v, const std::string& expected) {
    auto s = scalar(v, expected);
    if (!s) return std::nullopt;
    auto d = parse_double(*s);
    if (d && v.node.Tag() != "!") return d;
    // A quoted "5" is a string in YAML: say so, since it looks like a number.
    fail(v, d ? fmt::format("'{}' is a quoted string (expected {}; remove the quotes)", *s, expected)
              : fmt::format("'{}' is not a number (expected {})", *s, expected));
    return std::nullopt;
  }

  std::optional<long long> integer(const Value& v, const std::string& expected) {
    auto s = scalar(v, expected);
    if (!s) return std::nullopt;
    auto i = parse_integer(*s);
    if (i && v.node.Tag() != "!") return i;
    fail(v, i ? fmt::format("'{}' is a quoted string (expected {}; remove the quotes)", *s, expected)
              : fmt::format("'{}' is not an integer (expected {})", *s, expected));
    return std::nullopt;
  }

  std::optional<bool> boolean(const Value& v) {
    bool b = false;
    if (v.node.IsScalar() && v.node.Tag() != "!" && YAML::convert<bool>::decode(v.node, b)) return b;
    fail(v, fmt::format("got {} (expected true or false)", describe(v.node)));
    return std::nullopt;
  }

  // One of a fixed set of words; noun names the kind of value ("class", "format").
  std::optional<std::string> choice(const Value& v, const char* noun, Names options) {
    auto s = scalar(v, one_of(options));
    if (!s) return std::nullopt;
    if (contains(options, *s)) return s;
    fail(v,
         fmt::format("unknown {} '{}' (expected {}){}", noun, *s, one_of(options), suggestion(*s, options)));
    return std::nullopt;
  }

  // A non-negative number (a size, a distance).
  std::optional<double> non_negative(const Value& v, const std::string& expected) {
    auto d = number(v, expected);
    if (d && *d < 0) {
      fail(v, fmt::format("{} is negative (expected {})", v.node.Scalar(), expected));
      return std::nullopt;
    }
    return d;
  }

  // A CRS override or the working CRS: kept as written (io resolves it).
  std::optional<std::string> crs(const Value& v, bool allow_auto) {
    std::string expected = allow_auto ? "auto, EPSG:n, WKT or a PROJ string" : "EPSG:n, WKT or a PROJ string";
    auto s = text(v, expected);
    if (!s) return std::nullopt;
    if (parse_integer(*s)) {
      fail(v, fmt::format("bare number '{}' (expected {}, e.g. EPSG:{})", *s, expected, *s));
      return std::nullopt;
    }
    if (!allow_auto && *s == "auto") {
      fail(v, fmt::format("'auto' is only for the working crs (expected {}, or no crs key to use the "
                          "input's own CRS)",
                          expected));
      return std::nullopt;
    }
    return s;
  }

  // A path relative to the config file's directory, made absolute.
  fs::path resolve(const std::string& s) const {
    fs::path raw = dir_ / fs::path(s);  // an absolute s replaces dir_
    fs::path normal = raw.lexically_normal();
    // ".." after a symlinked directory means something else lexically than on disk:
    // keep the literal path if normalising changes whether it exists.
    std::error_code ec1, ec2;
    return fs::exists(raw, ec1) == fs::exists(normal, ec2) ? normal : raw;
  }

  // An input file: resolved and checked to exist (not opened).
  std::optional<fs::path> input_path(const Value& v, const std::string& expected) {
    auto s = text(v, expected);
    if (!s) return std::nullopt;
    if (is_gdal_connection(*s)) return fs::path(*s);  // kept as written, for GDAL to open
    fs::path p = resolve(*s);
    std::error_code ec;
    if (!fs::exists(p, ec)) {
      fail(v, fmt::format("file not found: {}", p.string()));
      return std::nullopt;
    }
    return p;
  }

  // An output path: resolved, not checked.
  std::optional<fs::path> output_path(const Value& v, const std::string& expected) {
    auto s = text(v, expected);
    if (!s) return std::nullopt;
    return resolve(*s);
  }

 private:
  std::string file_;
  fs::path dir_;
  std::vector<Problem> problems_;
};

// ---- sections -------------------------------------------------------------------

void read_job(Walker& w, const Value& v, JobSection& job) {
  Map m = w.map(v, kJobKeys, "a map with " + one_of(kJobKeys));
  if (!m.valid) return;
  if (auto* e = m.get("name"))
    if (auto s = w.text(*e, "a job name")) job.name = *s;
  if (auto* e = m.get("output")) {
    if (auto p = w.output_path(*e, "the store directory")) {
      std::error_code ec;
      if (fs::exists(*p, ec) && !fs::is_directory(*p, ec))
        w.fail(*e,
               fmt::format("{} exists and is not a directory (expected the store directory)", p->string()));
      else
        job.output = *p;
    }
  } else {
    job.output = w.resolve(job.output.string());
  }
  if (auto* e = m.get("threads")) {
    const char* expected = "an integer >= 0; 0 = all cores";
    if (auto i = w.integer(*e, expected)) {
      if (*i < 0 || *i > std::numeric_limits<int>::max())
        w.fail(*e, fmt::format("{} is out of range (expected {})", *i, expected));
      else
        job.threads = static_cast<int>(*i);
    }
  }
  if (auto* e = m.get("memory_limit")) {
    const char* expected = "a size such as 8GiB, 512MiB, 2GB, or bytes; 0 = no limit";
    if (auto s = w.scalar(*e, expected)) {
      if (auto bytes = parse_size(*s))
        job.memory_limit = *bytes;
      else
        w.fail(*e, fmt::format("'{}' is not a size (expected {})", *s, expected));
    }
  }
}

void read_terrain(Walker& w, const Value& v, std::vector<TerrainInput>& out) {
  auto items = w.list(v, "a list of terrain inputs, e.g. [{path: dem.tif}]", false);
  if (!items) return;
  if (items->empty()) w.fail(v, "empty list (expected at least one terrain input, e.g. [{path: dem.tif}])");
  for (const Value& item : *items) {
    Map m = w.map(item, kTerrainKeys, "a map with " + one_of(kTerrainKeys));
    if (!m.valid) continue;
    TerrainInput t;
    if (auto* e = m.get("path")) {
      if (auto p = w.input_path(*e, "the path of a raster or point file")) t.path = *p;
    } else {
      w.fail(item.mark, child(item.path, "path"), "missing (expected the path of a raster or point file)");
    }
    if (auto* e = m.get("kind"))
      if (auto s = w.choice(*e, "kind", kTerrainKinds)) t.kind = *s;
    if (auto* e = m.get("layer"))
      if (auto s = w.text(*e, "a layer name")) t.layer = *s;
    if (auto* e = m.get("band")) {
      if (auto i = w.integer(*e, "a band number >= 1")) {
        if (*i < 1 || *i > std::numeric_limits<int>::max())
          w.fail(*e, fmt::format("{} is out of range (expected a band number >= 1)", *i));
        else
          t.band = static_cast<int>(*i);
      }
    }
    if (auto* e = m.get("nodata"))
      if (auto d = w.number(*e, "the nodata value, a number")) t.nodata = *d;
    if (auto* e = m.get("z_field"))
      if (auto s = w.text(*e, "the name of the height attribute")) t.z_field = *s;
    if (auto* e = m.get("crs"))
      if (auto s = w.crs(*e, false)) t.crs = *s;
    out.push_back(std::move(t));
  }
}

bool valid_network_name(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(),
                                   [](unsigned char c) { return std::isalnum(c) || c == '_' || c == '-'; });
}

// Returns whether the class of every network is known (bridge rules are checked
// against the classes in use only then, to avoid follow-up errors).
bool read_networks(Walker& w, const Value& v, std::vector<NetworkInput>& out) {
  auto items = w.list(v, "a list of networks, e.g. [{name: rivers, path: hydro.gpkg, class: river}]", true);
  if (!items) return false;
  bool classes_known = true;
  std::map<std::string, std::string> names;  // name -> path of the first network using it
  for (const Value& item : *items) {
    Map m = w.map(item, kNetworkKeys, "a map with " + one_of(kNetworkKeys));
    if (!m.valid) {
      classes_known = false;
      continue;
    }
    NetworkInput n;
    auto missing = [&](const char* key, const std::string& expected) {
      w.fail(item.mark, child(item.path, key), fmt::format("missing (expected {})", expected));
    };
    if (auto* e = m.get("name")) {
      const char* expected = "a unique name of letters, digits, _ or -";
      if (auto s = w.text(*e, expected)) {
        if (!valid_network_name(*s)) {
          w.fail(*e, fmt::format("'{}' has characters other than letters, digits, _ or - (expected {})", *s,
                                 expected));
        } else if (auto [it, inserted] = names.emplace(*s, item.path); !inserted) {
          w.fail(*e, fmt::format("duplicate network name '{}', already used by {} (expected unique names)",
                                 *s, it->second));
        } else {
          n.name = *s;
        }
      }
    } else {
      missing("name", "a unique network name, e.g. rivers");
    }
    if (auto* e = m.get("path")) {
      if (auto p = w.input_path(*e, "the path of a vector source")) n.path = *p;
    } else {
      missing("path", "the path of a vector source, e.g. hydro.gpkg");
    }
    if (auto* e = m.get("layer"))
      if (auto s = w.text(*e, "a layer name")) n.layer = *s;
    if (auto* e = m.get("class")) {
      if (auto s = w.choice(*e, "class", kClasses))
        n.cls = *parse_network_class(*s);
      else
        classes_known = false;
    } else {
      missing("class", one_of(kClasses));
      classes_known = false;
    }
    bool z_known = true;  // false when z was given but could not be read
    if (auto* e = m.get("z")) {
      z_known = false;
      if (auto s = w.choice(*e, "z source", kZSources)) {
        n.z = *s == "geometry" ? ZSource::geometry : *s == "attribute" ? ZSource::attribute : ZSource::sample;
        z_known = true;
      }
    }
    if (auto* e = m.get("z_field")) {
      if (auto s = w.text(*e, "the name of the height attribute")) n.z_field = *s;
      if (z_known && n.z != ZSource::attribute)
        w.fail(*e, "is only used with z: attribute (expected z: attribute, or no z_field)");
    } else if (n.z == ZSource::attribute) {
      missing("z_field", "the attribute holding the heights, since z is attribute");
    }
    if (auto* e = m.get("where"))
      if (auto s = w.text(*e, "an OGR attribute filter (SQL WHERE clause)")) n.where = *s;
    if (auto* e = m.get("crs"))
      if (auto s = w.crs(*e, false)) n.crs = *s;
    out.push_back(std::move(n));
  }
  return classes_known;
}

void read_tiling(Walker& w, const Value& v, TilingSection& tiling) {
  Map m = w.map(v, kTilingKeys, "a map with " + one_of(kTilingKeys));
  if (!m.valid) return;
  if (auto* e = m.get("tile_size"))
    if (auto d = w.non_negative(*e, "a tile edge in metres >= 0; 0 = one tile")) tiling.tile_size = *d;
  if (auto* e = m.get("halo"))
    if (auto d = w.non_negative(*e, "a margin in metres >= 0")) tiling.halo = *d;
}

// The numbers of a list; a bad element is reported and skipped.
std::vector<std::pair<double, const Value*>> numbers(Walker& w, const std::vector<Value>& items,
                                                     const std::string& expected) {
  std::vector<std::pair<double, const Value*>> out;
  for (const Value& item : items)
    if (auto d = w.number(item, expected)) out.emplace_back(*d, &item);
  return out;
}

// Returns the number of coarser levels the list asks for (0 if none could be read).
std::size_t read_levels(Walker& w, const Value* v, const Map& top, LevelsSection& levels) {
  if (!v) {
    w.fail(top.self.mark, "levels",
           "missing (expected levels.tolerances, e.g. {tolerances: [0.5, 2, 8]}, or levels.target)");
    return 0;
  }
  Map m = w.map(*v, kLevelsKeys, "a map with " + one_of(kLevelsKeys));
  if (!m.valid) return 0;
  const Value* tol = m.get("tolerances");
  const Value* target = m.get("target");
  if (tol && target)
    w.fail(*target, "given together with levels.tolerances (expected one of tolerances or target)");
  if (!tol && !target)
    w.fail(m.self.mark, child(m.self.path, "tolerances"),
           "missing (expected levels.tolerances, e.g. [0.5, 2, 8], or levels.target)");

  std::size_t count = 0;
  if (tol) {
    const char* expected = "vertical tolerances in metres > 0, strictly increasing, fine to coarse";
    if (auto items = w.list(*tol, std::string("a list of ") + expected, false)) {
      count = items->size();
      if (items->empty()) w.fail(*tol, fmt::format("empty list (expected {})", expected));
      const std::pair<double, const Value*>* prev = nullptr;
      auto values = numbers(w, *items, "a tolerance in metres > 0");
      for (const auto& entry : values) {
        const auto& [d, item] = entry;
        if (d <= 0) {
          w.fail(*item,
                 fmt::format("{} is not > 0 (expected a tolerance in metres > 0)", item->node.Scalar()));
          continue;
        }
        if (prev && d <= prev->first)
          w.fail(*item, fmt::format("{} is not greater than the previous tolerance {} (expected strictly "
                                    "increasing tolerances, fine to coarse)",
                                    item->node.Scalar(), prev->second->node.Scalar()));
        prev = &entry;
      }
      if (values.size() == items->size())
        for (const auto& [d, item] : values) levels.tolerances.push_back(d);
    }
  }
  if (target) {
    Map t = w.map(*target, kTargetKeys, "a map with percent, e.g. {percent: [50, 25, 10]}");
    if (t.valid) {
      const char* expected = "vertex shares of the finest level in (0, 100), strictly decreasing";
      if (auto* p = t.get("percent")) {
        if (auto items = w.list(*p, std::string("a list of ") + expected, false)) {
          if (!tol) count = items->size();
          if (items->empty()) w.fail(*p, fmt::format("empty list (expected {})", expected));
          const std::pair<double, const Value*>* prev = nullptr;
          auto values = numbers(w, *items, "a percentage in (0, 100)");
          for (const auto& entry : values) {
            const auto& [d, item] = entry;
            if (d <= 0 || d >= 100) {
              w.fail(*item, fmt::format("{} is out of range (expected a percentage in (0, 100))",
                                        item->node.Scalar()));
              continue;
            }
            if (prev && d >= prev->first)
              w.fail(*item, fmt::format("{} is not less than the previous percentage {} (expected strictly "
                                        "decreasing percentages, fine to coarse)",
                                        item->node.Scalar(), prev->second->node.Scalar()));
            prev = &entry;
          }
          if (values.size() == items->size() && !tol)
            for (const auto& [d, item] : values) levels.target_percent.push_back(d);
        }
      } else {
        w.fail(t.self.mark, child(t.self.path, "percent"), "missing (expected a list such as [50, 25, 10])");
      }
    }
  }
  if (auto* h = m.get("horizontal")) {
    const char* expected = "horizontal tolerances in metres >= 0, one per level";
    if (auto items = w.list(*h, std::string("a list of ") + expected, false)) {
      bool all = true;
      for (const Value& item : *items) {
        auto d = w.non_negative(item, "a horizontal tolerance in metres >= 0");
        if (d)
          levels.horizontal.push_back(*d);
        else
          all = false;
      }
      if (!all) levels.horizontal.clear();
      if (count > 0 && items->size() != count)
        w.fail(*h, fmt::format("{} values for {} {} (expected one horizontal tolerance per {})",
                               items->size(), count, tol ? "tolerances" : "target percentages",
                               tol ? "vertical tolerance" : "target percentage"));
    }
  }
  return count;
}

std::optional<NetworkClass> bridge_class(Walker& w, const Value& item, const Value& cls,
                                         const std::vector<NetworkInput>& networks, bool networks_ok) {
  auto s = w.scalar(cls, "a network class: " + one_of(kClasses));
  if (!s) return std::nullopt;
  auto c = parse_network_class(*s);
  if (!c) {
    w.fail(cls.mark, item.path,
           fmt::format("unknown class '{}' (expected {}){}", *s, one_of(kClasses), suggestion(*s, kClasses)));
    return std::nullopt;
  }
  bool used =
      std::any_of(networks.begin(), networks.end(), [&](const NetworkInput& n) { return n.cls == *c; });
  if (!used && networks_ok) {
    std::vector<const char*> have;
    for (const NetworkInput& n : networks)
      if (std::find(have.begin(), have.end(), std::string_view(to_string(n.cls))) == have.end())
        have.push_back(to_string(n.cls));
    w.fail(cls.mark, item.path,
           fmt::format("class '{}' is not used by any network (expected {})", *s,
                       have.empty() ? std::string("no bridge rules, since there are no networks")
                                    : "a class of a configured network: " + one_of(have)));
  }
  return c;
}

void read_rules(Walker& w, const Value& v, const std::vector<NetworkInput>& networks, bool networks_ok,
                RulesSection& rules) {
  Map m = w.map(v, kRulesKeys, "a map with " + one_of(kRulesKeys));
  if (!m.valid) return;
  if (auto* e = m.get("snap"))
    if (auto d = w.non_negative(*e, "a distance in metres >= 0")) rules.snap = *d;
  if (auto* e = m.get("lakes")) {
    Map lakes = w.map(*e, kLakesKeys, "a map with drop_interior, e.g. {drop_interior: false}");
    if (lakes.valid)
      if (auto* d = lakes.get("drop_interior"))
        if (auto b = w.boolean(*d)) rules.lakes_drop_interior = *b;
  }
  if (auto* e = m.get("rivers")) {
    Map rivers = w.map(*e, kRiversKeys, "a map with monotone and flow, e.g. {monotone: fix, flow: auto}");
    if (rivers.valid) {
      if (auto* d = rivers.get("monotone"))
        if (auto s = w.choice(*d, "monotone rule", kMonotone))
          rules.rivers_monotone = *s == "off"      ? MonotoneRule::off
                                  : *s == "report" ? MonotoneRule::report
                                                   : MonotoneRule::fix;
      if (auto* d = rivers.get("flow"))
        if (auto s = w.choice(*d, "flow direction", kFlow))
          rules.rivers_flow = *s == "digitized" ? FlowDirection::digitized : FlowDirection::auto_detect;
    }
  }
  if (auto* e = m.get("bridges")) {
    const char* pair = "a pair [upper, lower] of network classes, e.g. [road, river]";
    if (auto items = w.list(*e, std::string("a list of pairs [upper, lower], e.g. [[road, river]]"), true)) {
      std::vector<std::pair<std::pair<NetworkClass, NetworkClass>, std::string>> seen;
      for (const Value& item : *items) {
        if (!item.node.IsSequence() || item.node.size() != 2) {
          w.fail(item, fmt::format("got {} (expected {})", describe(item.node), pair));
          continue;
        }
        auto parts = w.list(item, pair, false);
        auto upper = bridge_class(w, item, (*parts)[0], networks, networks_ok);
        auto lower = bridge_class(w, item, (*parts)[1], networks, networks_ok);
        if (!upper || !lower) continue;
        std::pair<NetworkClass, NetworkClass> rule{*upper, *lower};
        auto same = std::find_if(seen.begin(), seen.end(), [&](const auto& s) { return s.first == rule; });
        auto flipped = std::find_if(seen.begin(), seen.end(), [&](const auto& s) {
          return s.first == std::pair(rule.second, rule.first) && rule.first != rule.second;
        });
        if (same != seen.end())
          w.fail(item, fmt::format("duplicate of {} (expected each pair once)", same->second));
        else if (flipped != seen.end())
          w.fail(item, fmt::format("contradicts {}: each pair of classes has one upper network (expected "
                                   "one of the two)",
                                   flipped->second));
        else
          rules.bridges.push_back(rule), seen.emplace_back(rule, item.path);
      }
    }
  }
  if (auto* e = m.get("on_bad_feature"))
    if (auto s = w.choice(*e, "value", kFailSkip)) rules.on_bad_feature = *s;
  if (auto* e = m.get("on_bad_sample"))
    if (auto s = w.choice(*e, "value", kFailSkip)) rules.on_bad_sample = *s;
  if (auto* e = m.get("outliers")) {
    bool on = true;
    if (e->node.IsScalar() && e->node.Tag() != "!" && YAML::convert<bool>::decode(e->node, on)) {
      if (on) w.fail(*e, "got true (expected off, or a map with min_z and max_z, e.g. {min_z: -500, max_z: 9000})");
      else rules.outliers = false;
    } else {
      Map o = w.map(*e, kOutlierKeys, "off, or a map with min_z and max_z, e.g. {min_z: -500, max_z: 9000}");
      if (o.valid) {
        std::optional<double> lo, hi;
        if (auto* d = o.get("min_z")) lo = w.number(*d, "a height in metres");
        if (auto* d = o.get("max_z")) hi = w.number(*d, "a height in metres");
        if (lo) rules.outlier_min_z = *lo;
        if (hi) rules.outlier_max_z = *hi;
        if (!(rules.outlier_min_z < rules.outlier_max_z)) {
          const Value* at = o.get("max_z") ? o.get("max_z") : o.get("min_z") ? o.get("min_z") : e;
          w.fail(*at, fmt::format("max_z {} is not greater than min_z {} (expected min_z < max_z)",
                                  rules.outlier_max_z, rules.outlier_min_z));
        }
      }
    }
  }
}

void read_outputs(Walker& w, const Value& v, std::size_t num_levels, std::vector<OutputSpec>& out) {
  auto items = w.list(v, "a list of outputs, e.g. [{format: gpkg, level: 0}]", true);
  if (!items) return;
  std::vector<std::pair<std::string, std::string>> targets;  // what a spec writes -> its path in the config
  for (const Value& item : *items) {
    Map m = w.map(item, kOutputKeys, "a map with " + one_of(kOutputKeys));
    if (!m.valid) continue;
    OutputSpec o;
    if (auto* e = m.get("format")) {
      if (auto s = w.choice(*e, "format", kFormats)) o.format = *s;
    } else {
      w.fail(item.mark, child(item.path, "format"), fmt::format("missing (expected {})", one_of(kFormats)));
    }
    if (auto* e = m.get("level")) {
      std::string expected = num_levels > 0 ? fmt::format("a level 0..{}, 0 = coarsest", num_levels - 1)
                                            : std::string("a level >= 0, 0 = coarsest");
      if (auto i = w.integer(*e, expected)) {
        if (*i < 0 || (num_levels > 0 && static_cast<std::size_t>(*i) >= num_levels))
          w.fail(*e, fmt::format("{} is out of range (expected {}; this job has {} levels)", *i, expected,
                                 num_levels));
        else
          o.level = static_cast<int>(*i);
      }
    }
    if (auto* e = m.get("path"))
      if (auto p = w.output_path(*e, "an output file or directory")) o.path = *p;
    // Two outputs writing the same file would overwrite each other.
    if (!o.format.empty()) {
      std::string target =
          o.path.empty() ? fmt::format("{} level {}", o.format, o.level.value_or(0)) : o.path.string();
      auto it =
          std::find_if(targets.begin(), targets.end(), [&](const auto& t) { return t.first == target; });
      if (it != targets.end())
        w.fail(item, fmt::format("writes the same {} as {} (expected distinct outputs)",
                                 o.path.empty() ? "format and level" : "path", it->second));
      else
        targets.emplace_back(target, item.path);
    }
    out.push_back(std::move(o));
  }
}

}  // namespace

JobConfig load_config(const std::filesystem::path& file) {
  const std::string name = file.string();
  std::error_code ec;
  if (!fs::exists(file, ec)) throw ConfigError(fmt::format("{}: config file not found", name));
  if (fs::is_directory(file, ec))
    throw ConfigError(fmt::format("{}: is a directory (expected a YAML file)", name));

  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::ParserException& e) {
    throw ConfigError(fmt::format("{}:{}:{}: YAML syntax error: {}", name, std::max(e.mark.line, 0) + 1,
                                  std::max(e.mark.column, 0) + 1, e.msg));
  } catch (const YAML::BadFile&) {
    throw ConfigError(fmt::format("{}: cannot read the config file", name));
  } catch (const YAML::Exception& e) {
    throw ConfigError(fmt::format("{}:{}:{}: YAML error: {}", name, std::max(e.mark.line, 0) + 1,
                                  std::max(e.mark.column, 0) + 1, e.msg));
  }

  JobConfig cfg;
  cfg.file = fs::absolute(file).lexically_normal();
  Walker w(name, cfg.file.parent_path());
  Value top_value{root, root.Mark(), ""};
  if (root.IsNull()) {
    w.fail(top_value, "empty file (expected a map with terrain and levels)");
    throw ConfigError(w.report());
  }
  Map top = w.map(top_value, kTopKeys, "a map with " + one_of(kTopKeys));
  if (!top.valid) throw ConfigError(w.report());

  if (auto* e = top.get("job"))
    read_job(w, *e, cfg.job);
  else
    cfg.job.output = w.resolve(cfg.job.output.string());
  if (auto* e = top.get("crs"))
    if (auto s = w.crs(*e, true)) cfg.crs = *s;
  if (auto* e = top.get("terrain"))
    read_terrain(w, *e, cfg.terrain);
  else
    w.fail(top.self.mark, "terrain", "missing (expected a list of terrain inputs, e.g. [{path: dem.tif}])");
  bool classes_known = true;
  if (auto* e = top.get("networks")) classes_known = read_networks(w, *e, cfg.networks);
  if (auto* e = top.get("tiling")) read_tiling(w, *e, cfg.tiling);
  std::size_t coarser = read_levels(w, top.get("levels"), top, cfg.levels);
  if (auto* e = top.get("rules")) read_rules(w, *e, cfg.networks, classes_known, cfg.rules);
  if (auto* e = top.get("outputs")) read_outputs(w, *e, coarser > 0 ? coarser + 1 : 0, cfg.outputs);

  if (!w.ok()) throw ConfigError(w.report());
  return cfg;
}

}  // namespace tnm
