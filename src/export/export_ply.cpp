// export_ply and write_ply: PLY 1.0, binary little endian.
#include <bit>
#include <cstring>

#include "export/exporters.hpp"
#include "export/level_surface.hpp"
#include "export/merge_level.hpp"
#include "export/network_selection.hpp"
#include "export/output_file.hpp"

namespace tnm {
namespace {

template <class U>
void put_le(char*& p, U v) {
  for (std::size_t i = 0; i < sizeof(U); ++i) *p++ = static_cast<char>((v >> (8 * i)) & 0xFF);
}

}  // namespace

void write_ply(const LevelSurface& s, const std::filesystem::path& out) {
  OutputFile f(out);
  f.write("ply\nformat binary_little_endian 1.0\ncomment tnm level " + std::to_string(s.level) +
          "\nelement vertex " + std::to_string(s.vertices.size()) +
          "\nproperty double x\nproperty double y\nproperty double z\nelement face " +
          std::to_string(s.triangles.size()) + "\nproperty list uchar uint vertex_indices\nend_header\n");
  // Records are assembled in a small buffer so the byte order is explicit (the file is
  // little endian whatever the host is).
  char rec[24];
  for (const Vec3& v : s.vertices) {
    char* p = rec;
    put_le(p, std::bit_cast<std::uint64_t>(v.x));
    put_le(p, std::bit_cast<std::uint64_t>(v.y));
    put_le(p, std::bit_cast<std::uint64_t>(v.z));
    f.write(rec, 24);
  }
  for (const auto& t : s.triangles) {
    char* p = rec;
    *p++ = 3;
    for (std::uint32_t i : t) put_le(p, i);
    f.write(rec, 13);
  }
  f.commit();
}

void export_ply(const TNModel& model, const ExportOptions& opt, const std::filesystem::path& out) {
  select_networks(model, opt.networks);  // validates the names; PLY holds the terrain only
  write_ply(level_surface(model, opt.level), out);
}

void export_ply(const ExportTiles& tiles, const ExportOptions& opt, const std::filesystem::path& out) {
  write_ply(merge_level(tiles, opt), out);
}

void export_ply(const std::vector<std::filesystem::path>& tile_files, const ExportOptions& opt,
                const std::filesystem::path& out) {
  export_ply(tiles_from_files(tile_files, opt.level), opt, out);
}

void export_ply(const std::vector<const TNModel*>& tiles, const ExportOptions& opt,
                const std::filesystem::path& out) {
  export_ply(tiles_from_models(tiles), opt, out);
}

}  // namespace tnm
