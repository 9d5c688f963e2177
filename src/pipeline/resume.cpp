#include "pipeline/resume.hpp"

#include <fmt/format.h>
#include <signal.h>
#include <spdlog/spdlog.h>

#include <cerrno>
#include <cstring>

#include "core/checksum.hpp"
#include "core/error.hpp"
#include "store/tile_file.hpp"

namespace tnm {
namespace fs = std::filesystem;
namespace {

nlohmann::json entry_json(const ManifestTile& e) {
  return {{"col", e.col},     {"row", e.row},     {"file", e.file},
          {"crc32", e.crc32}, {"bytes", e.bytes}, {"input_hash", e.input_hash}};
}

std::string comm_of(const std::string& pid) {
  std::string s;
  try {
    s = read_file("/proc/" + pid + "/comm");
  } catch (const Error&) {
    return "";
  }
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s;
}

// Whether the process that wrote a temporary file may still be writing it: it runs and
// (where /proc tells) it is this program, not an unrelated process that reused the pid.
bool writer_alive(const std::string& pid_text) {
  const long pid = std::stol(pid_text);
  if (pid <= 0) return false;
  if (::kill(static_cast<pid_t>(pid), 0) != 0 && errno != EPERM) return false;
  const std::string self = comm_of("self"), other = comm_of(pid_text);
  return self.empty() || other.empty() || self == other;
}

}  // namespace

nlohmann::json to_json(const TileRecord& r) {
  nlohmann::json rounds = nlohmann::json::array();
  for (const TileEvaluation& e : r.rounds) {
    nlohmann::json v = nlohmann::json::array();
    for (const auto& [border, point] : e.vetoes) v.push_back({border, point});
    rounds.push_back({{"input_hash", e.input_hash}, {"vetoes", v}});
  }
  nlohmann::json j = entry_json(r.entry);
  j["rounds"] = rounds;
  j["content_hash"] = r.content_hash;
  return j;
}

std::optional<TileRecord> tile_record_from_json(const nlohmann::json& j) {
  try {
    TileRecord r;
    r.entry.col = j.at("col").get<int>();
    r.entry.row = j.at("row").get<int>();
    r.entry.file = j.at("file").get<std::string>();
    r.entry.crc32 = j.at("crc32").get<std::uint32_t>();
    r.entry.bytes = j.at("bytes").get<std::uint64_t>();
    r.entry.input_hash = j.at("input_hash").get<std::string>();
    r.content_hash = j.at("content_hash").get<std::string>();
    for (const auto& e : j.at("rounds")) {
      TileEvaluation ev;
      ev.input_hash = e.at("input_hash").get<std::string>();
      for (const auto& v : e.at("vetoes"))
        ev.vetoes.push_back({v.at(0).get<std::string>(), v.at(1).get<std::size_t>()});
      r.rounds.push_back(std::move(ev));
    }
    return r;
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;
  }
}

fs::path tile_record_path(const fs::path& store, const TileKey& key) {
  return store / "tiles" / (key.name() + ".json");
}

ResumeState::ResumeState(fs::path store, bool resume) : store_(std::move(store)) {
  if (!resume) return;
  std::error_code ec;
  // A finished run's entries are final evaluations: they vetoed nothing.
  if (fs::exists(store_ / "manifest.json", ec)) {
    try {
      for (const ManifestTile& t : read_manifest(store_).tiles)
        records_[{t.col, t.row}] = TileRecord{t, {TileEvaluation{t.input_hash, {}}}, ""};
    } catch (const Error& e) {
      spdlog::warn("--resume: {}; rebuilding every tile", e.what());
    }
  }
  // The records next to the tiles are at least as new: they win.
  if (!fs::is_directory(store_ / "tiles", ec)) return;
  for (const auto& f : fs::directory_iterator(store_ / "tiles", ec)) {
    if (f.path().extension() != ".json") continue;
    try {
      if (const auto rec = tile_record_from_json(nlohmann::json::parse(read_file(f.path()))))
        records_[{rec->entry.col, rec->entry.row}] = *rec;
    } catch (const std::exception& e) {
      spdlog::debug("--resume: ignoring {}: {}", f.path().string(), e.what());
    }
  }
}

std::string content_hash(const std::string& bytes) {
  Hash64 h;
  h.add(bytes);
  return h.hex();
}

std::optional<ManifestTile> ResumeState::reusable(const TileKey& key, const std::string& input_hash,
                                                  std::string* hash) const {
  const auto it = records_.find(key);
  if (it == records_.end() || input_hash.empty() || it->second.entry.input_hash != input_hash)
    return std::nullopt;
  const TileRecord& r = it->second;
  const ManifestTile& e = r.entry;
  if (e.file.empty()) {  // a tile without data: nothing to check
    if (hash) hash->clear();
    return e;
  }
  std::error_code ec;
  const fs::path path = store_ / e.file;
  if (fs::file_size(path, ec) != e.bytes || ec) return std::nullopt;
  try {
    const std::string bytes = read_file(path);
    if (bytes.size() != e.bytes || crc32(bytes.data(), bytes.size()) != e.crc32) return std::nullopt;
    const std::string h = content_hash(bytes);
    if (!r.content_hash.empty() && h != r.content_hash) return std::nullopt;
    if (hash) *hash = h;
  } catch (const Error&) {
    return std::nullopt;
  }
  return e;
}

std::optional<BorderVetoes> ResumeState::known_vetoes(const TileKey& key,
                                                      const std::string& input_hash) const {
  const auto it = records_.find(key);
  if (it == records_.end() || input_hash.empty()) return std::nullopt;
  for (const TileEvaluation& e : it->second.rounds)
    if (e.input_hash == input_hash) return e.vetoes;
  return std::nullopt;
}

void ResumeState::record(const TileKey& key, const TileRecord& r) const {
  // Made durable with the tiles before the manifest (sync_store_files); one lost or
  // torn in a crash is ignored or fails its tile's checksum, and the tile is built again.
  write_file_atomic(tile_record_path(store_, key), to_json(r).dump(1) + "\n", Durability::deferred);
}

const TileRecord* ResumeState::find(const TileKey& key) const {
  const auto it = records_.find(key);
  return it == records_.end() ? nullptr : &it->second;
}

std::size_t remove_stale_temporaries(const fs::path& store) {
  std::size_t removed = 0;
  for (const fs::path& dir : {store, store / "tiles", store / "borders", store / "qa"}) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) continue;
    for (const auto& f : fs::directory_iterator(dir, ec)) {
      const std::string name = f.path().filename().string();
      const auto pos = name.rfind(".tmp.");
      if (pos == std::string::npos) continue;
      const std::string pid_text = name.substr(pos + 5);
      if (pid_text.empty() || pid_text.find_first_not_of("0123456789") != std::string::npos) continue;
      if (writer_alive(pid_text)) continue;  // e.g. another shard on this machine
      std::error_code rm;
      if (fs::remove(f.path(), rm)) ++removed;
    }
  }
  return removed;
}

void ensure_directory(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw RuntimeError(fmt::format("{}: cannot create the directory ({})", dir.string(),
                                   ec ? ec.message() : std::string("a file of that name is in the way")));
}

}  // namespace tnm
