#include "qa/qa_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

namespace tnm {

const char* to_string(QaSeverity s) { return s == QaSeverity::fail ? "fail" : "warn"; }

const std::vector<QaCheck> kQaChecks = {
    {"tile_readable", "store", "a tile file listed in the manifest is missing or cannot be decoded"},
    {"tile_checksum", "store", "a tile file differs from the CRC-32 or size the manifest records"},
    {"mesh_valid", "levels", "a level's mesh breaks an invariant (twins, orientation, manifold, Euler)"},
    {"max_error", "levels", "a sample is farther from the level's surface than its certified tolerance"},
    {"samples_outside", "levels", "samples of the finest level lie outside a coarser level's mesh"},
    {"certificate_raised", "levels", "a tile certified a larger error than the configured tolerance"},
    {"manifest_stale", "levels", "manifest.json's max error or RMSE differs from the one measured here"},
    {"link_counts", "topology", "a network's nodes or links are not all present at every level"},
    {"link_edge_path", "topology",
     "a link's chain is not a path of constrained mesh edges between its nodes"},
    {"link_crossing", "topology", "two links cross (or overlap) where neither has a node"},
    {"link_self_intersection", "topology", "a link crosses, overlaps or revisits itself"},
    {"lake_flat", "hydrology", "a lake (shore or interior) is not at one level"},
    {"lake_water", "hydrology", "a region flagged as lake water lies outside every lake's shores"},
    {"river_uphill", "hydrology", "a river runs uphill downstream after the monotone correction"},
    {"crossing_without_bridge", "hydrology", "a road or railway crosses a river at water level (no bridge)"},
    {"bridge_heights", "hydrology",
     "a bridge's deck is below its water, or its heights disagree with the nodes"},
    {"border_match", "borders", "two tiles do not share a border's vertices exactly (a crack)"},
    {"border_file", "borders",
     "a tile's vertices on a border differ from the border file's keep-set of the level"},
    {"samples_skipped", "input", "terrain samples were skipped by the bad-data policy"},
    {"features_skipped", "input", "network features were skipped by the bad-data policy"},
};

std::size_t qa_check_index(const std::string& name) {
  for (std::size_t i = 0; i < kQaChecks.size(); ++i)
    if (name == kQaChecks[i].name) return i;
  throw std::out_of_range("unknown QA check " + name);
}

void QaFindings::add(QaFinding f) {
  PerCheck& pc = by_check_[qa_check_index(f.check)];
  (f.severity == QaSeverity::fail ? pc.fail : pc.warn)++;
  if (pc.kept.size() < keep_) pc.kept.push_back(std::move(f));
}

std::vector<QaFinding> QaFindings::kept() const {
  std::vector<QaFinding> out;
  for (const auto& [i, pc] : by_check_) out.insert(out.end(), pc.kept.begin(), pc.kept.end());
  return out;
}

std::uint64_t QaFindings::count(const std::string& check) const {
  const auto it = by_check_.find(qa_check_index(check));
  return it == by_check_.end() ? 0 : it->second.warn + it->second.fail;
}

std::uint64_t QaFindings::count(const std::string& check, QaSeverity s) const {
  const auto it = by_check_.find(qa_check_index(check));
  if (it == by_check_.end()) return 0;
  return s == QaSeverity::fail ? it->second.fail : it->second.warn;
}

bool QaFindings::any_fail() const {
  return std::any_of(by_check_.begin(), by_check_.end(), [](const auto& kv) { return kv.second.fail > 0; });
}

std::optional<QaFinding> QaFindings::first_fail() const {
  for (const auto& [i, pc] : by_check_)
    for (const QaFinding& f : pc.kept)
      if (f.severity == QaSeverity::fail) return f;
  return std::nullopt;
}

void QaHistogram::add(double e) {
  if (counts.empty()) return;
  if (e < lo) {
    ++below;
    return;
  }
  if (e > hi) {
    ++above;
    return;
  }
  const double w = hi - lo;
  std::size_t b = w > 0 ? static_cast<std::size_t>((e - lo) / w * counts.size()) : counts.size() / 2;
  counts[std::min(b, counts.size() - 1)]++;
}

void finish_status(QaReport& r) {
  r.first_failure = r.findings.first_fail();
  r.status = r.first_failure ? "FAIL" : "PASS";
}

std::string status_line(const QaReport& r) {
  if (!r.first_failure) return "PASS";
  return fmt::format("FAIL: {}: {}", r.first_failure->check, r.first_failure->message);
}

namespace {

nlohmann::ordered_json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

}  // namespace

nlohmann::ordered_json to_json(const QaFinding& f) {
  nlohmann::ordered_json j = {
      {"check", f.check}, {"severity", to_string(f.severity)}, {"message", f.message}};
  if (!f.tile.empty()) j["tile"] = f.tile;
  if (f.level >= 0) j["level"] = f.level;
  if (!f.network.empty()) j["network"] = f.network;
  if (f.link >= 0) j["link"] = f.link;
  if (f.feature >= 0) j["feature"] = f.feature;
  if (!f.border.empty()) j["border"] = f.border;
  if (f.has_xy()) {
    j["x"] = f.x;
    j["y"] = f.y;
  }
  if (!std::isnan(f.value)) j["value"] = number_or_null(f.value);
  return j;
}

nlohmann::ordered_json to_json(const QaReport& r) {
  using json = nlohmann::ordered_json;
  json j;
  j["status"] = r.status;
  j["status_line"] = status_line(r);
  j["first_failure"] = r.first_failure ? to_json(*r.first_failure) : json(nullptr);
  j["store"] = r.store;
  j["job"] = r.job;
  j["crs"] = r.crs;
  j["tiles"] = r.tiles;

  json checks = json::array();
  for (const QaCheck& c : kQaChecks) {
    const auto fails = r.findings.count(c.name, QaSeverity::fail),
               warns = r.findings.count(c.name, QaSeverity::warn);
    checks.push_back({{"name", c.name},
                      {"section", c.section},
                      {"what", c.what},
                      {"fail", fails},
                      {"warn", warns},
                      {"result", fails   ? "fail"
                                 : warns ? "warn"
                                         : "pass"}});
  }
  j["checks"] = checks;

  json levels = json::array();
  for (const QaLevel& l : r.levels) {
    json h = {{"lo", l.histogram.lo},       {"hi", l.histogram.hi},       {"counts", l.histogram.counts},
              {"below", l.histogram.below}, {"above", l.histogram.above}, {"png", l.histogram_png}};
    json worst = nullptr;
    if (!std::isnan(l.worst_x))
      worst = {{"x", l.worst_x},
               {"y", l.worst_y},
               {"z", l.worst_z},
               {"surface_z", l.worst_surface},
               {"tile", l.worst_tile}};
    levels.push_back({{"level", l.level},
                      {"tolerance", l.tolerance},
                      {"certified", l.certified},
                      {"decimator_max_error", l.decimator_max},
                      {"horizontal", l.horizontal},
                      {"vertices", l.vertices},
                      {"triangles", l.triangles},
                      {"link_vertices", l.link_vertices},
                      {"samples", l.samples},
                      {"outside", l.outside},
                      {"max_error", l.max_error},
                      {"rmse", l.rmse},
                      {"worst", worst},
                      {"manifest_max_error", l.manifest_max_error},
                      {"manifest_rmse", l.manifest_rmse},
                      {"histogram", h}});
  }
  j["levels"] = levels;

  json nets = json::array();
  for (const QaNetwork& n : r.networks) {
    json lv = json::array();
    for (const QaNetworkLevel& l : n.levels)
      lv.push_back({{"level", l.level},
                    {"nodes", l.nodes},
                    {"links", l.links},
                    {"nodes_present", l.nodes_present},
                    {"links_present", l.links_present},
                    {"link_vertices", l.link_vertices}});
    nets.push_back(
        {{"name", n.name}, {"class", n.cls}, {"equal_across_levels", n.equal_across_levels}, {"levels", lv}});
  }
  j["topology"] = {{"networks", nets},
                   {"not_edge_paths", r.not_edge_paths},
                   {"crossings", r.crossings},
                   {"self_intersections", r.self_intersections}};

  const QaHydrology& hy = r.hydrology;
  json bridges = json::array();
  for (const QaBridge& b : hy.bridges)
    bridges.push_back({{"tile", b.tile},
                       {"upper_network", b.upper_network},
                       {"upper_node", b.upper_node},
                       {"lower_network", b.lower_network},
                       {"lower_node", b.lower_node},
                       {"x", b.x},
                       {"y", b.y},
                       {"deck_z", b.deck_z},
                       {"water_z", b.water_z},
                       {"clearance", b.deck_z - b.water_z}});
  j["hydrology"] = {
      {"lakes",
       {{"links", hy.lake_links},
        {"regions", hy.lake_regions},
        {"not_flat", hy.lakes_not_flat},
        {"max_deviation", hy.lake_max_deviation},
        {"water_tested", hy.water_tested},
        {"water_undecided", hy.water_undecided},
        {"water_outside", hy.water_outside}}},
      {"rivers",
       {{"links", hy.river_links},
        {"monotone_rule", hy.monotone_rule},
        {"flow", hy.flow},
        {"uphill_before_correction", hy.uphill_before},
        {"uphill_after_correction", hy.uphill_after},
        {"uphill_links", hy.uphill_links},
        {"uphill_max_rise", hy.uphill_max_rise},
        {"corrections", {{"count", hy.corrections}, {"max_change", hy.correction_max_change}}}}},
      {"bridges", {{"count", hy.bridges_total}, {"list", bridges}}},
      {"crossings_without_bridge", hy.crossings_without_bridge}};

  json borders = json::array();
  for (const QaBorder& b : r.borders) {
    json lv = json::array();
    for (const QaBorderLevel& l : b.levels)
      lv.push_back({{"level", l.level},
                    {"vertices_a", l.vertices_a},
                    {"vertices_b", l.vertices_b},
                    {"mismatches", l.mismatches}});
    json e = {{"name", b.name},
              {"tiles", b.tiles},
              {"compared", b.compared},
              {"levels", lv},
              {"file_mismatches", b.file_mismatches}};
    if (!b.note.empty()) e["note"] = b.note;
    borders.push_back(e);
  }
  j["borders"] = {{"tiled", r.tiled}, {"list", borders}};

  const QaInput& in = r.input;
  json skipped = json::array();
  for (const QaSkipped& s : in.skipped) {
    json e = {{"reason", s.reason}, {"count", s.count}};
    if (s.first) e["first"] = {{"x", s.first->first}, {"y", s.first->second}};
    skipped.push_back(e);
  }
  json feats = json::array();
  for (const QaSkippedFeature& f : in.features_skipped) {
    json e = {{"network", f.network}, {"layer", f.layer}, {"feature", f.feature}, {"reason", f.reason}};
    if (!std::isnan(f.x)) {
      e["x"] = f.x;
      e["y"] = f.y;
    }
    feats.push_back(e);
  }
  j["input"] = {{"cells", in.cells},
                {"samples_read", in.samples_read},
                {"samples_in_store", in.samples_in_store},
                {"nodata", in.nodata},
                {"duplicates", in.duplicates},
                {"snapped", in.snapped},
                {"lake_set", in.lake_set},
                {"lake_dropped", in.lake_dropped},
                {"skipped", skipped},
                {"outliers", in.outliers ? json(*in.outliers) : json(nullptr)},
                {"features_skipped", feats},
                {"input_json", in.input_json},
                {"warnings", in.warnings},
                {"warnings_total", in.warnings_total}};

  json findings = json::array();
  for (const QaFinding& f : r.findings.kept()) findings.push_back(to_json(f));
  j["findings"] = findings;

  json renders = json::array();
  for (const QaRender& rd : r.renders)
    renders.push_back(
        {{"file", rd.file}, {"caption", rd.caption}, {"width", rd.width}, {"height", rd.height}});
  j["renders"] = renders;
  j["seconds"] = r.seconds;
  j["peak_rss_bytes"] = r.peak_rss;
  return j;
}

}  // namespace tnm
