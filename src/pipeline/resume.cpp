#include "pipeline/resume.hpp"

#include <signal.h>

#include <cerrno>
#include <cstring>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "core/checksum.hpp"
#include "core/error.hpp"
#include "store/tile_file.hpp"

namespace tnm {
namespace fs = std::filesystem;
namespace {

nlohmann::json record_json(const ManifestTile& e) {
  return {{"col", e.col}, {"row", e.row}, {"file", e.file}, {"crc32", e.crc32},
          {"bytes", e.bytes}, {"input_hash", e.input_hash}};
}

std::optional<ManifestTile> record_from(const nlohmann::json& j) {
  try {
    ManifestTile e;
    e.col = j.at("col").get<int>();
    e.row = j.at("row").get<int>();
    e.file = j.at("file").get<std::string>();
    e.crc32 = j.at("crc32").get<std::uint32_t>();
    e.bytes = j.at("bytes").get<std::uint64_t>();
    e.input_hash = j.at("input_hash").get<std::string>();
    return e;
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;
  }
}

fs::path progress_dir(const fs::path& store) { return store / "progress"; }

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

ResumeState::ResumeState(fs::path store, bool resume) : store_(std::move(store)) {
  if (!resume) return;
  std::error_code ec;
  if (fs::exists(store_ / "manifest.json", ec)) {
    try {
      for (const ManifestTile& t : read_manifest(store_).tiles) records_[{t.col, t.row}] = t;
    } catch (const Error& e) {
      spdlog::warn("--resume: {}; rebuilding every tile", e.what());
    }
  }
  // Progress records are newer than the manifest: they win.
  if (!fs::is_directory(progress_dir(store_), ec)) return;
  for (const auto& f : fs::directory_iterator(progress_dir(store_), ec)) {
    if (f.path().extension() != ".json") continue;
    try {
      const auto rec = record_from(nlohmann::json::parse(read_file(f.path())));
      if (rec) records_[{rec->col, rec->row}] = *rec;
    } catch (const std::exception& e) {
      spdlog::debug("--resume: ignoring {}: {}", f.path().string(), e.what());
    }
  }
}

std::optional<ManifestTile> ResumeState::reusable(const TileKey& key, const std::string& input_hash) const {
  const auto it = records_.find(key);
  if (it == records_.end() || it->second.input_hash != input_hash || input_hash.empty()) return std::nullopt;
  const ManifestTile& e = it->second;
  if (e.file.empty()) return e;  // a tile without data: nothing to check
  std::error_code ec;
  const fs::path path = store_ / e.file;
  if (fs::file_size(path, ec) != e.bytes || ec) return std::nullopt;
  try {
    const std::string bytes = read_file(path);
    if (bytes.size() != e.bytes || crc32(bytes.data(), bytes.size()) != e.crc32) return std::nullopt;
  } catch (const Error&) {
    return std::nullopt;
  }
  return e;
}

void ResumeState::record(const ManifestTile& entry) const {
  const TileKey key{entry.col, entry.row};
  write_file_atomic(progress_dir(store_) / (key.name() + ".json"), record_json(entry).dump() + "\n");
}

void ResumeState::clear() const {
  std::error_code ec;
  fs::remove_all(progress_dir(store_), ec);
  if (ec) spdlog::warn("{}: cannot remove ({})", progress_dir(store_).string(), ec.message());
}

std::size_t remove_stale_temporaries(const fs::path& store) {
  std::size_t removed = 0;
  for (const fs::path dir : {store, store / "tiles", store / "borders", store / "progress", store / "qa"}) {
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
