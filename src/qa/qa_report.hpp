#pragma once
// QaReport: what `tnm qa` found in a store (report.json is its JSON form, report.html
// its page). The checks, their order and severities are listed in kQaChecks; the status
// is FAIL when any finding of severity fail exists, and names the first one in check
// order (then tile order, level, position), so the same store always gives the same
// status line.
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace tnm {

enum class QaSeverity : std::uint8_t { warn, fail };
const char* to_string(QaSeverity s);

// One check of the catalogue (kQaChecks, in report order).
struct QaCheck {
  const char* name;     // "river_uphill"
  const char* section;  // "levels", "topology", "hydrology", "borders", "input", "store"
  const char* what;     // one line: what a finding of this check means
};
extern const std::vector<QaCheck> kQaChecks;
// Position of a check in kQaChecks; throws std::out_of_range for an unknown name.
std::size_t qa_check_index(const std::string& name);

// One problem at one place. Fields that do not apply are left empty / -1 / NaN.
struct QaFinding {
  std::string check;  // a kQaChecks name
  QaSeverity severity = QaSeverity::fail;
  std::string message;  // for a human, self-contained (names tile, level, link, position)
  std::string tile;     // "C_R"
  int level = -1;
  std::string network;
  std::int64_t link = -1;     // link id in the tile
  std::int64_t feature = -1;  // input feature id (OGR FID) of the link
  std::string border;         // "V_1_0"
  double x = std::numeric_limits<double>::quiet_NaN();
  double y = std::numeric_limits<double>::quiet_NaN();
  double value = std::numeric_limits<double>::quiet_NaN();  // the measured quantity (m or count)
  bool has_xy() const { return !std::isnan(x) && !std::isnan(y); }

  // Built as QaFinding::fail("lake_flat", msg).on_tile("1_0").at(x, y).with_value(d).
  static QaFinding make(std::string check, QaSeverity s, std::string message) {
    QaFinding f;
    f.check = std::move(check);
    f.severity = s;
    f.message = std::move(message);
    return f;
  }
  static QaFinding fail(std::string check, std::string message) {
    return make(std::move(check), QaSeverity::fail, std::move(message));
  }
  static QaFinding warn(std::string check, std::string message) {
    return make(std::move(check), QaSeverity::warn, std::move(message));
  }
  QaFinding& on_tile(std::string t) {
    tile = std::move(t);
    return *this;
  }
  QaFinding& on_level(int k) {
    level = k;
    return *this;
  }
  QaFinding& on_network(std::string n) {
    network = std::move(n);
    return *this;
  }
  QaFinding& on_feature(std::int64_t f) {
    feature = f;
    return *this;
  }
  QaFinding& on_link(std::string n, std::int64_t l, std::int64_t f) {
    network = std::move(n);
    link = l;
    feature = f;
    return *this;
  }
  QaFinding& on_border(std::string b) {
    border = std::move(b);
    return *this;
  }
  QaFinding& at(double px, double py) {
    x = px;
    y = py;
    return *this;
  }
  QaFinding& with_value(double v) {
    value = v;
    return *this;
  }
};

// Findings, kept per check up to a cap (counts are always complete).
class QaFindings {
 public:
  explicit QaFindings(std::size_t keep_per_check = 200) : keep_(keep_per_check) {}
  void add(QaFinding f);
  // Every finding kept, in check order, each check's in the order they were added.
  std::vector<QaFinding> kept() const;
  std::uint64_t count(const std::string& check) const;
  std::uint64_t count(const std::string& check, QaSeverity s) const;
  bool any_fail() const;
  // The first fail finding in check order (then insertion order); nullopt if none.
  std::optional<QaFinding> first_fail() const;

 private:
  struct PerCheck {
    std::vector<QaFinding> kept;
    std::uint64_t warn = 0, fail = 0;
  };
  std::size_t keep_;
  std::map<std::size_t, PerCheck> by_check_;  // kQaChecks index -> findings
};

// A histogram of signed vertical errors (sample z - surface z) over [lo, hi].
struct QaHistogram {
  double lo = 0, hi = 0;
  std::vector<std::uint64_t> counts;
  std::uint64_t below = 0, above = 0;  // outside [lo, hi]
  void add(double e);
};

struct QaLevel {
  int level = 0;
  double tolerance = 0;      // ε_k as configured (config.yaml), else the manifest's
  double certified = 0;      // max over tiles of the level's certificate (Level::tolerance)
  double decimator_max = 0;  // max over tiles of Level::max_error (the decimator's bookkeeping)
  double horizontal = 0;     // δ_k
  std::uint64_t vertices = 0, triangles = 0, link_vertices = 0;  // sums over tiles
  std::uint64_t samples = 0;  // samples measured (every finest vertex of every tile)
  std::uint64_t outside = 0;  // samples outside the level's mesh (not measured)
  double max_error = 0;       // measured here (m)
  double rmse = 0;
  double worst_x = std::numeric_limits<double>::quiet_NaN(), worst_y = worst_x, worst_z = worst_x;
  double worst_surface = worst_x;
  std::string worst_tile;
  double manifest_max_error = 0, manifest_rmse = 0;  // what manifest.json says
  QaHistogram histogram;                             // samples that are not vertices of the level
  std::string histogram_png;                         // file name in the output directory ("" = not drawn)
  double sum2 = 0;                                   // running sum of squared errors (for rmse)
};

struct QaNetworkLevel {
  int level = 0;
  std::uint64_t nodes = 0, links = 0;  // declared (the same ids at every level)
  std::uint64_t nodes_present = 0,
                links_present = 0;  // node vertex in the mesh / chain of >= 2 vertices in it
  std::uint64_t link_vertices = 0;
};

struct QaNetwork {
  std::string name;
  std::string cls;
  std::vector<QaNetworkLevel> levels;  // index = level
  bool equal_across_levels = true;
};

struct QaBridge {
  std::string tile;
  std::string upper_network, lower_network;
  std::uint32_t upper_node = 0, lower_node = 0;
  double x = 0, y = 0, deck_z = 0, water_z = 0;
};

struct QaBorderLevel {
  int level = 0;
  std::uint64_t vertices_a = 0, vertices_b = 0;  // on the border line in each tile
  std::uint64_t mismatches = 0;                  // unmatched or differing vertices (expected 0)
};

struct QaBorder {
  std::string name;
  std::vector<std::string> tiles;  // the tiles that have data along it (0, 1 or 2)
  bool compared = false;           // two tiles: compared vertex for vertex
  std::string note;                // why not compared
  std::vector<QaBorderLevel> levels;
  std::uint64_t file_mismatches = 0;  // vertices (all levels, both tiles) that differ from the border file
};

struct QaSkipped {
  std::string reason;
  std::uint64_t count = 0;
  std::optional<std::pair<double, double>> first;
};

struct QaSkippedFeature {
  std::string network, layer, reason;
  std::int64_t feature = -1;
  double x = std::numeric_limits<double>::quiet_NaN(), y = x;
};

struct QaInput {
  std::uint64_t cells = 0;         // raster posts over the domain (manifest summary)
  std::uint64_t samples_read = 0;  // terrain samples read (tiles' construction reports)
  std::uint64_t samples_in_store = 0;
  std::uint64_t nodata = 0, duplicates = 0, snapped = 0, lake_set = 0, lake_dropped = 0;
  std::vector<QaSkipped> skipped;         // from STORE/qa/input.json when present
  std::optional<std::uint64_t> outliers;  // known only from qa/input.json
  std::vector<QaSkippedFeature> features_skipped;
  bool input_json = false;            // STORE/qa/input.json was read
  std::vector<std::string> warnings;  // construction warnings (manifest + tiles), first 200
  std::uint64_t warnings_total = 0;
};

struct QaHydrology {
  std::uint64_t lake_links = 0, lake_regions = 0, lakes_not_flat = 0;
  // lake_water: regions with a lake sample tested against the whole shores, those near a
  // shore that does not close (untested), and those outside every lake's water.
  std::uint64_t water_tested = 0, water_undecided = 0, water_outside = 0;
  double lake_max_deviation = 0;
  std::uint64_t river_links = 0;
  std::uint64_t uphill_before = 0;          // found by construction (before the correction)
  std::vector<std::uint64_t> uphill_after;  // per level, steps found here in the store
  std::uint64_t uphill_links = 0;           // river links with an uphill step (finest level)
  double uphill_max_rise = 0;
  std::uint64_t corrections = 0;  // vertices changed by the monotone fix
  double correction_max_change = 0;
  std::string monotone_rule = "fix", flow = "auto";
  std::vector<QaBridge> bridges;  // first 10000
  std::uint64_t bridges_total = 0;
  std::uint64_t crossings_without_bridge = 0;
};

struct QaRender {
  std::string file;  // in the output directory
  std::string caption;
  int width = 0, height = 0;
};

struct QaReport {
  std::string store, job, crs;
  std::size_t tiles = 0;
  std::string status;  // "PASS" or "FAIL"
  std::optional<QaFinding> first_failure;
  std::vector<QaLevel> levels;  // index = level (0 coarsest)
  std::vector<QaNetwork> networks;
  std::vector<std::uint64_t> crossings, self_intersections, not_edge_paths;  // per level
  QaHydrology hydrology;
  bool tiled = false;
  std::vector<QaBorder> borders;
  QaInput input;
  QaFindings findings;
  std::vector<QaRender> renders;
  double seconds = 0;
  std::uint64_t peak_rss = 0;
};

// Sets status and first_failure from the findings.
void finish_status(QaReport& r);
// The status line: "PASS" or "FAIL: <check>: <message>".
std::string status_line(const QaReport& r);

// Keys in report order (ordered_json): "status" and "status_line" first.
nlohmann::ordered_json to_json(const QaFinding& f);
nlohmann::ordered_json to_json(const QaReport& r);

}  // namespace tnm
