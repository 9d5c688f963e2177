// Plain delimited text point files parsed directly (csv_points.hpp).
#include "io/csv_points.hpp"

#include <fmt/format.h>
#include <gdal_priv.h>
#include <ogrsf_frmts.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string_view>
#include <vector>

#include "core/error.hpp"

namespace tnm::io_detail {
namespace {

// Splits a line (no newline, no trailing CR) into exactly n fields; false if it has
// another count or a quote (the driver's quoting rules are its own).
bool split(std::string_view line, char sep, int n, std::vector<std::string_view>& out) {
  out.clear();
  if (line.find('"') != std::string_view::npos) return false;
  std::size_t start = 0;
  for (;;) {
    const std::size_t end = line.find(sep, start);
    out.push_back(line.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start));
    if (static_cast<int>(out.size()) > n) return false;
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
  return static_cast<int>(out.size()) == n;
}

// A plain number: [0-9.eE+-] only, all of it read by from_chars, finite and in range.
bool number(std::string_view t, double* v) {
  if (t.empty() || t.front() == '+') return false;
  for (const char c : t)
    if (!((c >= '0' && c <= '9') || c == '.' || c == 'e' || c == 'E' || c == '-' || c == '+')) return false;
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), *v, std::chars_format::general);
  return ec == std::errc() && end == t.data() + t.size() && std::isfinite(*v);
}

bool matches(const std::string& name, std::string_view names) {
  std::size_t start = 0;
  for (;;) {
    const std::size_t end = names.find(',', start);
    const std::string_view n = names.substr(start, end == std::string_view::npos ? names.npos : end - start);
    if (n.size() == name.size() && std::equal(n.begin(), n.end(), name.begin(), [](char a, char b) {
          return std::tolower(a) == std::tolower(b);
        }))
      return true;
    if (end == std::string_view::npos) return false;
    start = end + 1;
  }
}

// Parses one line into p; false when it is not plain.
bool parse_line(std::string_view line, const PlainCsv& c, std::vector<std::string_view>& tok, CsvPoint* p) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  if (line.empty() || !split(line, c.sep, c.fields, tok)) return false;
  return number(tok[c.x], &p->x) && number(tok[c.y], &p->y) && number(tok[c.z], &p->z);
}

struct File {
  std::FILE* f = nullptr;
  ~File() {
    if (f) std::fclose(f);
  }
};

}  // namespace

std::optional<PlainCsv> plain_csv(GDALDataset& ds, OGRLayer& layer, int z_field, const std::string& path) {
  // TNM_TEST_NO_PLAIN_CSV=1: GDAL's driver reads every line (the tests compare).
  if (const char* off = std::getenv("TNM_TEST_NO_PLAIN_CSV"); off && std::string(off) == "1")
    return std::nullopt;
  if (!ds.GetDriver() || std::string(ds.GetDriver()->GetDescription()) != "CSV") return std::nullopt;
  if (z_field < 0 || layer.GetSpatialFilter() != nullptr) return std::nullopt;
  OGRFeatureDefn& defn = *layer.GetLayerDefn();
  if (defn.GetFieldDefn(z_field)->GetType() != OFTString || defn.GetGeomFieldCount() != 1)
    return std::nullopt;
  PlainCsv c;
  c.file = path.rfind("CSV:", 0) == 0 ? path.substr(4) : path;
  if (c.file.rfind("/vsi", 0) == 0) return std::nullopt;
  std::error_code ec;
  if (std::filesystem::exists(std::filesystem::path(c.file).replace_extension(".csvt"), ec))
    return std::nullopt;
  c.fields = defn.GetFieldCount();
  c.z = z_field;
  std::vector<std::string> names;
  for (int i = 0; i < c.fields; ++i) names.emplace_back(defn.GetFieldDefn(i)->GetNameRef());
  for (int i = 0; i < c.fields && c.x < 0; ++i)
    if (matches(names[i], kCsvXNames)) c.x = i;
  for (int i = 0; i < c.fields && c.y < 0; ++i)
    if (matches(names[i], kCsvYNames)) c.y = i;
  if (c.x < 0 || c.y < 0 || c.x == c.y || c.x == c.z || c.y == c.z) return std::nullopt;

  // The first lines, and the separator that splits the first into the layer's fields.
  File in{std::fopen(c.file.c_str(), "rb")};
  if (!in.f) return std::nullopt;
  std::string head(1 << 16, '\0');
  head.resize(std::fread(head.data(), 1, head.size(), in.f));
  std::size_t first_end = head.find('\n');
  if (first_end == std::string::npos) return std::nullopt;
  std::string_view first(head.data(), first_end);
  if (!first.empty() && first.back() == '\r') first.remove_suffix(1);
  bool headerless = true;
  for (int i = 0; i < c.fields; ++i) headerless = headerless && names[i] == fmt::format("field_{}", i + 1);
  std::vector<std::string_view> tok;
  int found = 0;
  for (const char sep : {',', ';', '\t', ' ', '|'}) {
    if (!split(first, sep, c.fields, tok)) continue;
    bool same = true;
    for (int i = 0; i < c.fields && same; ++i) same = tok[i] == names[i];
    double v;
    if (same || (headerless && number(tok[c.x], &v) && number(tok[c.y], &v) && number(tok[c.z], &v))) {
      c.sep = sep;
      c.data_offset = same ? first_end + 1 : 0;
      ++found;
    }
  }
  if (found != 1) return std::nullopt;

  // The driver's first features must be these lines, read the same way.
  layer.ResetReading();
  std::size_t at = c.data_offset;
  for (GIntBig fid = 1; fid <= 16; ++fid) {
    const std::size_t end = head.find('\n', at);
    std::unique_ptr<OGRFeature> f(layer.GetNextFeature());
    if (end == std::string::npos) break;  // (a last line without newline is checked by parsing)
    CsvPoint p;
    const std::string_view line(head.data() + at, end - at);
    if (!parse_line(line, c, tok, &p)) break;  // parsing stops there too
    if (!f || f->GetFID() != fid) {
      layer.ResetReading();
      return std::nullopt;
    }
    const OGRGeometry* g = f->GetGeometryRef();
    if (!g || wkbFlatten(g->getGeometryType()) != wkbPoint || g->toPoint()->getX() != p.x ||
        g->toPoint()->getY() != p.y || std::string_view(f->GetFieldAsString(c.z)) != tok[c.z]) {
      layer.ResetReading();
      return std::nullopt;
    }
    at = end + 1;
  }
  layer.ResetReading();
  return c;
}

PlainCsvRead read_plain_csv(const PlainCsv& c,
                            const std::function<void(std::span<const CsvPoint>, std::uint64_t)>& emit) {
  File in{std::fopen(c.file.c_str(), "rb")};
  if (!in.f || std::fseek(in.f, static_cast<long>(c.data_offset), SEEK_SET) != 0)
    throw RuntimeError(fmt::format("{}: cannot read: {}", c.file, std::strerror(errno)));
  constexpr std::size_t kBlock = std::size_t{16} << 20;  // bytes read at once
  constexpr std::size_t kPiece = std::size_t{1} << 20;   // bytes parsed by one task
  std::vector<char> buf(kBlock);
  std::size_t kept = 0;  // bytes of an unfinished line carried to the next block
  PlainCsvRead out;
  struct Piece {
    std::size_t begin = 0, end = 0;
    std::vector<CsvPoint> points;
    bool plain = true;  // every line of it
  };
  std::vector<Piece> pieces;
  for (bool eof = false; !eof;) {
    const std::size_t got = std::fread(buf.data() + kept, 1, buf.size() - kept, in.f);
    if (std::ferror(in.f))
      throw RuntimeError(fmt::format("{}: read error: {}", c.file, std::strerror(errno)));
    eof = got < buf.size() - kept || std::feof(in.f);
    std::size_t size = kept + got;
    // Whole lines only (at the end of the file, the last one without its newline).
    std::size_t lines_end = size;
    if (!eof) {
      const char* nl = static_cast<const char*>(memrchr(buf.data(), '\n', size));
      if (!nl) return out;  // a line longer than a block: not plain
      lines_end = static_cast<std::size_t>(nl - buf.data()) + 1;
    }
    // (The pieces' buffers are kept from block to block: fresh ones would be fresh pages.)
    std::size_t n = 0;
    for (std::size_t b = 0; b < lines_end; ++n) {
      std::size_t e = std::min(lines_end, b + kPiece);
      if (e < lines_end) {
        const void* nl = std::memchr(buf.data() + e, '\n', lines_end - e);
        e = nl ? static_cast<std::size_t>(static_cast<const char*>(nl) - buf.data()) + 1 : lines_end;
      }
      if (n == pieces.size()) pieces.emplace_back();
      pieces[n].begin = b;
      pieces[n].end = e;
      pieces[n].points.clear();
      pieces[n].plain = true;
      b = e;
    }
    pieces.resize(n);
    tbb::parallel_for(std::size_t{0}, pieces.size(), [&](std::size_t i) {
      Piece& p = pieces[i];
      std::vector<std::string_view> tok;
      for (std::size_t at = p.begin; at < p.end;) {
        const void* nl = std::memchr(buf.data() + at, '\n', p.end - at);
        const std::size_t end =
            nl ? static_cast<std::size_t>(static_cast<const char*>(nl) - buf.data()) : p.end;
        CsvPoint q;
        if (!parse_line(std::string_view(buf.data() + at, end - at), c, tok, &q)) {
          p.plain = false;
          return;
        }
        p.points.push_back(q);
        at = end + 1;
      }
    });
    for (const Piece& p : pieces) {
      if (!p.points.empty()) emit(p.points, out.rows + 1);
      out.rows += p.points.size();
      if (!p.plain) return out;
    }
    kept = size - lines_end;
    std::memmove(buf.data(), buf.data() + lines_end, kept);
    if (eof && kept > 0) return out;  // (cannot happen: at the end every byte is in a line)
  }
  out.complete = true;
  return out;
}

}  // namespace tnm::io_detail
