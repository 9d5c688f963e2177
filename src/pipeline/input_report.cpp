#include "pipeline/input_report.hpp"

#include <algorithm>

#include "core/error.hpp"
#include "store/tile_file.hpp"

namespace tnm {
namespace {

using nlohmann::json;

// Canonical tile order: row-major from the south-west.
bool tile_before(const std::optional<TileKey>& a, const std::optional<TileKey>& b) {
  if (!a) return false;
  if (!b) return true;
  return std::pair{a->row, a->col} < std::pair{b->row, b->col};
}

json xy(const std::optional<Vec2>& p) {
  if (!p) return json{{"x", nullptr}, {"y", nullptr}};
  return json{{"x", p->x}, {"y", p->y}};
}

std::optional<Vec2> xy_from(const json& j) {
  if (!j.is_object() || !j.contains("x") || !j["x"].is_number()) return std::nullopt;
  return Vec2{j["x"].get<double>(), j["y"].get<double>()};
}

std::optional<TileKey> tile_from(const json& j) {
  if (!j.is_object() || !j.contains("tile") || !j["tile"].is_string()) return std::nullopt;
  TileKey k;
  if (std::sscanf(j["tile"].get<std::string>().c_str(), "%d_%d", &k.col, &k.row) != 2) return std::nullopt;
  return k;
}

}  // namespace

void InputReport::skip_sample(const std::string& input, const std::string& reason, std::optional<Vec2> at,
                              std::optional<TileKey> tile, std::uint64_t count) {
  auto it = std::find_if(samples_skipped.begin(), samples_skipped.end(),
                         [&](const SkippedSampleGroup& g) { return g.input == input && g.reason == reason; });
  if (it == samples_skipped.end()) {
    samples_skipped.push_back({input, reason, 0, at, tile});
    it = samples_skipped.end() - 1;
  }
  it->count += count;
}

void InputReport::merge_samples(const InputReport& other) {
  samples_read += other.samples_read;
  for (const SkippedSampleGroup& g : other.samples_skipped) {
    auto it = std::find_if(samples_skipped.begin(), samples_skipped.end(), [&](const SkippedSampleGroup& h) {
      return h.input == g.input && h.reason == g.reason;
    });
    if (it == samples_skipped.end()) {
      samples_skipped.push_back(g);
      continue;
    }
    it->count += g.count;
    if (tile_before(g.tile, it->tile)) {
      it->first = g.first;
      it->tile = g.tile;
    }
  }
  // Groups in the order of their first sample, so that merging shards in any order
  // gives the same list.
  std::stable_sort(
      samples_skipped.begin(), samples_skipped.end(),
      [](const SkippedSampleGroup& a, const SkippedSampleGroup& b) { return tile_before(a.tile, b.tile); });
}

std::uint64_t InputReport::skipped_count() const {
  std::uint64_t n = features.size();
  for (const auto& g : samples_skipped) n += g.count;
  return n;
}

json to_json(const InputReport& r) {
  json skipped = json::array();
  for (const auto& g : r.samples_skipped) {
    json first = xy(g.first);
    first["tile"] = g.tile ? json(g.tile->name()) : json(nullptr);
    skipped.push_back({{"input", g.input}, {"reason", g.reason}, {"count", g.count}, {"first", first}});
  }
  json features = json::array();
  for (const auto& f : r.features) {
    json e = {{"network", f.network}, {"layer", f.layer}, {"feature", f.feature}, {"reason", f.reason}};
    const json p = xy(f.at);
    e["x"] = p["x"];
    e["y"] = p["y"];
    features.push_back(e);
  }
  return json{{"samples", {{"read", r.samples_read}, {"skipped", skipped}}}, {"features", features}};
}

InputReport input_report_from_json(const json& j) {
  InputReport r;
  try {
    if (!j.is_object()) return r;
    if (j.contains("samples")) {
      const json& s = j.at("samples");
      r.samples_read = s.value("read", std::uint64_t{0});
      for (const json& g : s.value("skipped", json::array()))
        r.samples_skipped.push_back({g.value("input", std::string()), g.at("reason").get<std::string>(),
                                     g.at("count").get<std::uint64_t>(), xy_from(g.value("first", json())),
                                     tile_from(g.value("first", json()))});
    }
    for (const json& f : j.value("features", json::array()))
      r.features.push_back({f.at("network").get<std::string>(), f.at("layer").get<std::string>(),
                            f.at("feature").get<std::int64_t>(), f.at("reason").get<std::string>(),
                            xy_from(f)});
  } catch (const json::exception& e) {
    throw RuntimeError(std::string("qa input report: ") + e.what());
  }
  return r;
}

void write_input_report(const std::filesystem::path& store, const InputReport& r) {
  std::filesystem::create_directories(store / "qa");
  write_file_atomic(store / "qa" / "input.json", to_json(r).dump(2) + "\n");
}

}  // namespace tnm
