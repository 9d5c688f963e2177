#include "qa/inspect_store.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <optional>

#include "core/checksum.hpp"
#include "core/error.hpp"
#include "core/timer.hpp"
#include "partition/tile_key.hpp"
#include "qa/border_match.hpp"
#include "qa/river_courses.hpp"
#include "store/manifest.hpp"
#include "store/tile_file.hpp"

namespace tnm {
namespace fs = std::filesystem;
namespace {

std::uint64_t summary_count(const nlohmann::json& s, const char* key) {
  if (!s.is_object() || !s.contains(key) || !s[key].is_number()) return 0;
  return s[key].is_number_unsigned() ? s[key].get<std::uint64_t>()
                                     : static_cast<std::uint64_t>(std::max(0.0, s[key].get<double>()));
}
double summary_number(const nlohmann::json& s, const char* key) {
  if (!s.is_object() || !s.contains(key) || !s[key].is_number()) return 0;
  return s[key].get<double>();
}

void add_warning(QaInput& in, const std::string& w) {
  ++in.warnings_total;
  if (in.warnings.size() < 200) in.warnings.push_back(w);
}

// STORE/qa/input.json (store/README.md, "qa/"): what the readers skipped.
void read_input_json(const fs::path& file, QaReport& r) {
  std::error_code ec;
  if (!fs::exists(file, ec)) return;
  QaInput& in = r.input;
  nlohmann::json j;
  try {
    std::ifstream f(file);
    j = nlohmann::json::parse(f);
  } catch (const std::exception& e) {
    add_warning(in, fmt::format("{}: not readable JSON ({}); ignored", file.string(), e.what()));
    return;
  }
  in.input_json = true;
  auto num = [](const nlohmann::json& o, const char* k) -> std::optional<double> {
    if (o.is_object() && o.contains(k) && o[k].is_number()) return o[k].get<double>();
    return std::nullopt;
  };
  auto str = [](const nlohmann::json& o, const char* k) -> std::string {
    if (o.is_object() && o.contains(k) && o[k].is_string()) return o[k].get<std::string>();
    if (o.is_object() && o.contains(k) && !o[k].is_null()) return o[k].dump();
    return "";
  };
  if (j.contains("samples") && j["samples"].is_object()) {
    const auto& s = j["samples"];
    if (const auto n = num(s, "read")) in.samples_read = static_cast<std::uint64_t>(*n);
    if (s.contains("skipped") && s["skipped"].is_array())
      for (const auto& e : s["skipped"]) {
        QaSkipped q;
        q.reason = str(e, "reason");
        q.count = static_cast<std::uint64_t>(num(e, "count").value_or(0));
        if (e.contains("first") && e["first"].is_object()) {
          const auto x = num(e["first"], "x"), y = num(e["first"], "y");
          if (x && y) q.first = std::pair{*x, *y};
        }
        if (q.reason.find("outlier") != std::string::npos) in.outliers = in.outliers.value_or(0) + q.count;
        in.skipped.push_back(q);
      }
  }
  if (j.contains("features") && j["features"].is_array())
    for (const auto& e : j["features"]) {
      QaSkippedFeature f;
      f.network = str(e, "network");
      f.layer = str(e, "layer");
      f.reason = str(e, "reason");
      f.feature = static_cast<std::int64_t>(num(e, "feature").value_or(-1));
      f.x = num(e, "x").value_or(NAN);
      f.y = num(e, "y").value_or(NAN);
      in.features_skipped.push_back(f);
    }
}

}  // namespace

QaRules read_qa_rules(const fs::path& store) {
  QaRules rules;
  const fs::path file = store / "config.yaml";
  std::error_code ec;
  if (!fs::exists(file, ec)) return rules;
  try {
    const YAML::Node root = YAML::LoadFile(file.string());
    if (const auto rv = root["rules"]["rivers"]) {
      if (rv["monotone"]) rules.monotone = rv["monotone"].as<std::string>();
      if (rv["flow"]) rules.flow = rv["flow"].as<std::string>();
    }
    if (const auto t = root["levels"]["tolerances"]; t && t.IsSequence())
      for (const auto& v : t) rules.tolerances.push_back(v.as<double>());
  } catch (const std::exception& e) {
    spdlog::warn("{}: {} (using the default rules)", file.string(), e.what());
  }
  if (rules.flow == "auto_detect") rules.flow = "auto";
  return rules;
}

QaReport inspect_store(const fs::path& store, std::size_t keep_per_check, const TileVisitor& visit) {
  Timer timer;
  const Manifest man = read_manifest(store);
  QaReport r;
  r.findings = QaFindings(keep_per_check);
  r.store = store.string();
  r.job = man.job_name;
  r.crs = man.crs_name;
  r.tiles = man.tiles.size();
  const QaRules rules = read_qa_rules(store);
  r.levels.resize(man.levels.size());
  for (std::size_t k = 0; k < man.levels.size(); ++k) {
    r.levels[k].level = static_cast<int>(k);
    r.levels[k].manifest_max_error = man.levels[k].max_error;
    r.levels[k].manifest_rmse = man.levels[k].rmse;
  }
  for (const std::string& w : man.summary.value("warnings", std::vector<std::string>{}))
    add_warning(r.input, w);

  std::optional<BorderMatch> borders;
  if (man.tiling) borders.emplace(*man.tiling, man.borders);
  LakeState lakes;
  RiverCourses courses(rules);
  std::uint64_t tile_violations = 0, tile_fixed = 0;
  double tile_max_change = 0;
  for (const ManifestTile& t : man.tiles) {
    const std::string name = TileKey{t.col, t.row}.name();
    const fs::path file = store / t.file;
    TNModel model;
    try {
      const std::string bytes = read_file(file);
      if (bytes.size() != t.bytes || crc32(bytes.data(), bytes.size()) != t.crc32)
        r.findings.add(
            QaFinding::fail(
                "tile_checksum",
                fmt::format("tile {}: {} has {} bytes and CRC {:08x}, the manifest records {} bytes "
                            "and CRC {:08x} (changed since it was written)",
                            name, t.file, bytes.size(), crc32(bytes.data(), bytes.size()), t.bytes, t.crc32))
                .on_tile(name));
      model = decode_tile(bytes, file.string());
    } catch (const std::exception& e) {
      r.findings.add(
          QaFinding::fail("tile_readable", fmt::format("tile {}: {}", name, e.what())).on_tile(name));
      continue;
    }
    spdlog::debug("qa: tile {}: {} points, {} levels", name, model.points.size(), model.levels.size());
    check_level_errors(model, name, rules, r);
    check_link_topology(model, name, r);
    check_hydrology(model, name, rules, lakes, r);
    if (borders) borders->add_tile(model, t.col, t.row);
    courses.add_tile(model, name);
    const ConstructionReport& rep = model.report;
    QaInput& in = r.input;
    in.samples_read += rep.samples_read;
    in.samples_in_store += model.points.size();
    in.nodata += rep.samples_nodata;
    in.duplicates += rep.samples_duplicate;
    in.snapped += rep.samples_snapped;
    in.lake_set += rep.samples_lake_set;
    in.lake_dropped += rep.samples_lake_dropped;
    tile_violations += rep.river_violations;
    tile_fixed += rep.river_fixed;
    tile_max_change = std::max(tile_max_change, rep.river_max_change);
    for (const std::string& w : rep.warnings) add_warning(in, fmt::format("tile {}: {}", name, w));
    if (visit) visit(model, name);
  }
  if (borders) borders->finish(store, r);
  courses.finish(r);
  finish_lake_checks(lakes, r);

  // Levels: the manifest against what was measured here.
  for (QaLevel& L : r.levels) {
    const double tol_max = 1e-6 * std::max(1.0, L.max_error);
    if (std::abs(L.max_error - L.manifest_max_error) > tol_max ||
        std::abs(L.rmse - L.manifest_rmse) > 1e-6 * std::max(1.0, L.rmse))
      r.findings.add(
          QaFinding::warn(
              "manifest_stale",
              fmt::format("level {}: manifest.json says max error {:.6g} m, RMSE {:.6g} m; measured "
                          "{:.6g} m, {:.6g} m",
                          L.level, L.manifest_max_error, L.manifest_rmse, L.max_error, L.rmse))
              .on_level(L.level)
              .with_value(L.max_error));
  }

  // Hydrology: what construction found and corrected. A tiled store fixes rivers on
  // whole features before cutting (the manifest summary); each tile may add its own.
  QaHydrology& hy = r.hydrology;
  hy.monotone_rule = rules.monotone;
  hy.flow = rules.flow;
  hy.uphill_before = tile_violations;
  hy.corrections = tile_fixed;
  hy.correction_max_change = tile_max_change;
  if (man.tiling) {
    hy.uphill_before += summary_count(man.summary, "river_violations");
    hy.corrections += summary_count(man.summary, "river_fixed");
    hy.correction_max_change =
        std::max(hy.correction_max_change, summary_number(man.summary, "river_max_change"));
  }
  if (hy.uphill_after.size() < r.levels.size()) hy.uphill_after.resize(r.levels.size(), 0);

  // Input.
  QaInput& in = r.input;
  in.cells = summary_count(man.summary, "cells");
  read_input_json(store / "qa" / "input.json", r);
  for (const QaSkipped& s : in.skipped)
    if (s.count)
      r.findings.add(QaFinding::warn("samples_skipped",
                                     fmt::format("{} terrain sample(s) skipped: {}{}", s.count, s.reason,
                                                 s.first ? fmt::format(" (first at ({:.3f}, {:.3f}))",
                                                                       s.first->first, s.first->second)
                                                         : std::string()))
                         .at(s.first ? s.first->first : NAN, s.first ? s.first->second : NAN)
                         .with_value(static_cast<double>(s.count)));
  for (const QaSkippedFeature& f : in.features_skipped)
    r.findings.add(
        QaFinding::warn("features_skipped", fmt::format("network {} (layer {}) feature {} skipped: {}",
                                                        f.network, f.layer, f.feature, f.reason))
            .on_network(f.network)
            .on_feature(f.feature)
            .at(f.x, f.y));

  finish_status(r);
  r.seconds = timer.seconds();
  r.peak_rss = peak_rss_bytes();
  return r;
}

}  // namespace tnm
