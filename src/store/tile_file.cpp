#include "store/tile_file.hpp"

#include <array>
#include <cstdio>
#include <cstring>
#include <optional>

#include "core/checksum.hpp"
#include "core/error.hpp"
#include "store/byte_codec.hpp"

// Tile file encoding and decoding. The byte layout, the rules for versions and what a
// reader refuses are in store/README.md; keep the two in step.

namespace tnm {
namespace {

using store_detail::ByteReader;
using store_detail::ByteWriter;

constexpr char kMagic[8] = {'T', 'N', 'M', 'T', 'I', 'L', 'E', '\0'};
constexpr char kTrailer[8] = {'T', 'N', 'M', 'E', 'N', 'D', '\0', '\0'};
constexpr std::size_t kSectionOverhead = 4 + 8 + 4;  // tag, payload length, crc32

// Section tags in the order they are written.
constexpr std::array<const char*, 6> kTags = {"HEAD", "PNTS", "NETW", "LEVL", "BRDG", "REPT"};

// Minimum encoded sizes of variable records, used to bound counts before allocating.
constexpr std::size_t kMinField = 8 + 1;
constexpr std::size_t kNodeBytes = 4 + 4 + 1 + 1 + 8;
constexpr std::size_t kMinLink = 4 + 4 + 4 + 8 + 4 + 8;
constexpr std::size_t kMinNetwork = 8 + 1 + 8 + 8 + 8;
constexpr std::size_t kMinChains = 8 + 8;
constexpr std::size_t kMinLevel = 3 * 8 + 4 * 8;
constexpr std::size_t kBridgeBytes = 5 * 4 + 2 * 8;

std::string printable_tag(std::string_view tag) {
  std::string s;
  for (unsigned char c : tag) {
    if (c >= 0x20 && c < 0x7F) {
      s += static_cast<char>(c);
    } else {
      char b[5];
      std::snprintf(b, sizeof b, "\\x%02X", c);
      s += b;
    }
  }
  return s;
}

// Everything a reader relies on to index safely: array lengths agree and every stored
// index is in range (or kNone where "none" is allowed). Returns the first problem.
std::optional<std::string> structural_problem(const TNModel& m) {
  const std::size_t np = m.points.size();
  const auto& ls = m.points.level_sizes();
  for (std::size_t k = 0; k < ls.size(); ++k) {
    if (ls[k] > np)
      return "level_sizes[" + std::to_string(k) + "] = " + std::to_string(ls[k]) + " > " +
             std::to_string(np) + " points";
    if (k && ls[k] < ls[k - 1]) return "level_sizes decrease at " + std::to_string(k);
  }
  const auto in_points = [np](VertexId v) { return v < np; };
  for (std::size_t n = 0; n < m.networks.size(); ++n) {
    const CurveNetwork& net = m.networks[n];
    for (std::size_t i = 0; i < net.nodes.size(); ++i)
      if (net.nodes[i].vertex != kNone && !in_points(net.nodes[i].vertex))
        return "network " + net.name + " node " + std::to_string(i) + ": vertex " +
               std::to_string(net.nodes[i].vertex) + " out of range";
    for (std::size_t i = 0; i < net.links.size(); ++i) {
      const Link& l = net.links[i];
      if ((l.from != kNone && l.from >= net.nodes.size()) || (l.to != kNone && l.to >= net.nodes.size()))
        return "network " + net.name + " link " + std::to_string(i) + ": node out of range";
    }
  }
  for (std::size_t k = 0; k < m.levels.size(); ++k) {
    const Level& lv = m.levels[k];
    const std::string where = "level " + std::to_string(k);
    const std::size_t nh = lv.mesh.num_half_edges();
    if (nh % 3 || lv.mesh.twins().size() != nh || lv.mesh.all_flags().size() != nh)
      return where + ": mesh arrays have inconsistent lengths";
    for (HalfEdgeId h = 0; h < nh; ++h) {
      if (!in_points(lv.mesh.origin(h)))
        return where + ": half-edge " + std::to_string(h) + " origin " + std::to_string(lv.mesh.origin(h)) +
               " out of range";
      if (lv.mesh.twin(h) != kNone && lv.mesh.twin(h) >= nh)
        return where + ": half-edge " + std::to_string(h) + " twin out of range";
    }
    if (lv.chains.size() != m.networks.size())
      return where + ": " + std::to_string(lv.chains.size()) + " chain sets for " +
             std::to_string(m.networks.size()) + " networks";
    for (std::size_t n = 0; n < lv.chains.size(); ++n) {
      const LinkChains& c = lv.chains[n];
      const std::string wn = where + " network " + m.networks[n].name;
      if (c.offsets.empty() || c.offsets.front() != 0 || c.offsets.back() != c.vertices.size())
        return wn + ": chain offsets do not span the chain vertices";
      for (std::size_t i = 1; i < c.offsets.size(); ++i)
        if (c.offsets[i] < c.offsets[i - 1]) return wn + ": chain offsets decrease at " + std::to_string(i);
      if (c.num_links() != m.networks[n].links.size())
        return wn + ": " + std::to_string(c.num_links()) + " chains for " +
               std::to_string(m.networks[n].links.size()) + " links";
      for (VertexId v : c.vertices)
        if (!in_points(v)) return wn + ": chain vertex " + std::to_string(v) + " out of range";
    }
  }
  for (std::size_t i = 0; i < m.bridges.size(); ++i) {
    const Bridge& b = m.bridges[i];
    const auto node_ok = [&](std::uint32_t net, NodeId node) {
      if (net == kNone) return node == kNone;
      return net < m.networks.size() && (node == kNone || node < m.networks[net].nodes.size());
    };
    if (!node_ok(b.upper_network, b.upper_node) || !node_ok(b.lower_network, b.lower_node) ||
        (b.vertex != kNone && !in_points(b.vertex)))
      return "bridge " + std::to_string(i) + ": network, node or vertex out of range";
  }
  return std::nullopt;
}

// ---- encoding ---------------------------------------------------------------------

template <class Fn>
void write_section(ByteWriter& w, const char* tag, Fn&& payload) {
  w.bytes(tag, 4);
  const std::size_t len_at = w.size();
  w.u64(0);
  const std::size_t start = w.size();
  payload(w);
  const std::size_t len = w.size() - start;
  w.patch_u64(len_at, len);
  w.u32(crc32(w.data() + start, len));
}

void encode_head(ByteWriter& w, const TNModel& m) {
  w.str(m.crs_wkt);
  w.u64(m.points.size());
  w.u64(m.networks.size());
  w.u64(m.levels.size());
  w.u64(m.bridges.size());
}

void encode_points(ByteWriter& w, const PointStore& p) {
  static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles");
  const std::span<const Vec3> xyz = p.points();
  w.array(std::span<const double>(reinterpret_cast<const double*>(xyz.data()), 3 * xyz.size()));
  w.array(p.all_flags());
  w.array(std::span<const std::uint32_t>(p.level_sizes()));
}

void encode_networks(ByteWriter& w, const std::vector<CurveNetwork>& nets) {
  w.u64(nets.size());
  for (const CurveNetwork& net : nets) {
    w.str(net.name);
    w.u8(static_cast<std::uint8_t>(net.cls));
    w.u64(net.fields.size());
    for (const Field& f : net.fields) {
      w.str(f.name);
      w.u8(static_cast<std::uint8_t>(f.type));
    }
    w.u64(net.nodes.size());
    for (const Node& n : net.nodes) {
      w.u32(n.id);
      w.u32(n.vertex);
      w.u8(static_cast<std::uint8_t>(n.kind));
      w.u8(n.has_own_z ? 1 : 0);
      w.f64(n.own_z);
    }
    w.u64(net.links.size());
    for (const Link& l : net.links) {
      w.u32(l.id);
      w.u32(l.from);
      w.u32(l.to);
      w.i64(l.feature);
      w.u32(l.part);
      w.u64(l.values.size());
      for (const std::string& v : l.values) w.str(v);
    }
  }
}

void encode_levels(ByteWriter& w, const std::vector<Level>& levels) {
  w.u64(levels.size());
  for (const Level& lv : levels) {
    w.f64(lv.tolerance);
    w.f64(lv.horizontal);
    w.f64(lv.max_error);
    w.array(lv.mesh.origins());
    w.array(lv.mesh.twins());
    w.array(lv.mesh.all_flags());
    w.u64(lv.chains.size());
    for (const LinkChains& c : lv.chains) {
      w.array(std::span<const std::uint32_t>(c.offsets));
      w.array(std::span<const VertexId>(c.vertices));
    }
  }
}

void encode_bridges(ByteWriter& w, const std::vector<Bridge>& bridges) {
  w.u64(bridges.size());
  for (const Bridge& b : bridges) {
    w.u32(b.upper_network);
    w.u32(b.upper_node);
    w.u32(b.lower_network);
    w.u32(b.lower_node);
    w.u32(b.vertex);
    w.f64(b.deck_z);
    w.f64(b.water_z);
  }
}

void encode_report(ByteWriter& w, const ConstructionReport& r) {
  for (std::uint64_t v : {r.samples_read, r.samples_nodata, r.samples_snapped, r.samples_lake_set,
                          r.samples_lake_dropped, r.samples_duplicate, r.river_violations, r.river_fixed})
    w.u64(v);
  w.f64(r.river_max_change);
  w.u64(r.crossings);
  w.u64(r.junctions);
  w.u64(r.warnings.size());
  for (const std::string& s : r.warnings) w.str(s);
}

// ---- decoding ---------------------------------------------------------------------

struct Head {
  std::uint64_t points = 0, networks = 0, levels = 0, bridges = 0;
};

template <class E>
E read_enum(ByteReader& r, std::uint8_t max, const char* what) {
  const std::size_t at = r.offset();
  const std::uint8_t v = r.u8();
  if (v > max)
    r.fail("unknown " + std::string(what) + " " + std::to_string(v) + " at byte " + std::to_string(at));
  return static_cast<E>(v);
}

Head decode_head(ByteReader& r, TNModel& m) {
  m.crs_wkt = r.str();
  Head h;
  h.points = r.u64();
  h.networks = r.u64();
  h.levels = r.u64();
  h.bridges = r.u64();
  return h;
}

void decode_points(ByteReader& r, PointStore& p) {
  std::vector<double> xyz;
  r.array(xyz);
  if (xyz.size() % 3) r.fail("coordinate count " + std::to_string(xyz.size()) + " is not a multiple of 3");
  std::vector<std::uint8_t> flags;
  r.array(flags);
  if (flags.size() * 3 != xyz.size())
    r.fail(std::to_string(flags.size()) + " point flags for " + std::to_string(xyz.size() / 3) + " points");
  std::vector<std::uint32_t> level_sizes;
  r.array(level_sizes);
  p.reserve(flags.size());
  for (std::size_t i = 0; i < flags.size(); ++i)
    p.add({xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]}, flags[i]);
  p.set_level_sizes(std::move(level_sizes));
}

void decode_networks(ByteReader& r, std::vector<CurveNetwork>& nets) {
  nets.resize(r.count(kMinNetwork));
  for (CurveNetwork& net : nets) {
    net.name = r.str();
    net.cls = read_enum<NetworkClass>(r, static_cast<std::uint8_t>(NetworkClass::other), "network class");
    net.fields.resize(r.count(kMinField));
    for (Field& f : net.fields) {
      f.name = r.str();
      f.type = read_enum<Field::Type>(r, static_cast<std::uint8_t>(Field::Type::string), "field type");
    }
    net.nodes.resize(r.count(kNodeBytes));
    for (Node& n : net.nodes) {
      n.id = r.u32();
      n.vertex = r.u32();
      n.kind = read_enum<NodeKind>(r, static_cast<std::uint8_t>(NodeKind::border), "node kind");
      n.has_own_z = read_enum<std::uint8_t>(r, 1, "has_own_z value") != 0;
      n.own_z = r.f64();
    }
    net.links.resize(r.count(kMinLink));
    for (Link& l : net.links) {
      l.id = r.u32();
      l.from = r.u32();
      l.to = r.u32();
      l.feature = r.i64();
      l.part = r.u32();
      l.values.resize(r.count(8));
      for (std::string& v : l.values) v = r.str();
    }
  }
}

void decode_levels(ByteReader& r, std::vector<Level>& levels) {
  levels.resize(r.count(kMinLevel));
  for (Level& lv : levels) {
    lv.tolerance = r.f64();
    lv.horizontal = r.f64();
    lv.max_error = r.f64();
    r.array(lv.mesh.origin_array());
    r.array(lv.mesh.twin_array());
    r.array(lv.mesh.flag_array());
    lv.chains.resize(r.count(kMinChains));
    for (LinkChains& c : lv.chains) {
      r.array(c.offsets);
      r.array(c.vertices);
    }
  }
}

void decode_bridges(ByteReader& r, std::vector<Bridge>& bridges) {
  bridges.resize(r.count(kBridgeBytes));
  for (Bridge& b : bridges) {
    b.upper_network = r.u32();
    b.upper_node = r.u32();
    b.lower_network = r.u32();
    b.lower_node = r.u32();
    b.vertex = r.u32();
    b.deck_z = r.f64();
    b.water_z = r.f64();
  }
}

void decode_report(ByteReader& r, ConstructionReport& rep) {
  for (std::uint64_t* v :
       {&rep.samples_read, &rep.samples_nodata, &rep.samples_snapped, &rep.samples_lake_set,
        &rep.samples_lake_dropped, &rep.samples_duplicate, &rep.river_violations, &rep.river_fixed})
    *v = r.u64();
  rep.river_max_change = r.f64();
  rep.crossings = r.u64();
  rep.junctions = r.u64();
  rep.warnings.resize(r.count(8));
  for (std::string& s : rep.warnings) s = r.str();
}

struct SectionView {
  std::string_view payload;
  std::size_t offset = 0;  // absolute offset of the payload
  bool present = false;
};

}  // namespace

std::string encode_tile(const TNModel& m) {
  if (auto problem = structural_problem(m)) throw RuntimeError("encode_tile: invalid model: " + *problem);
  ByteWriter w;
  std::size_t estimate = 4096 + m.points.size() * 25;
  for (const Level& lv : m.levels) estimate += lv.mesh.num_half_edges() * 9;
  w.reserve(estimate);
  w.bytes(kMagic, sizeof kMagic);
  w.u32(kTileFormatVersion);
  w.u32(static_cast<std::uint32_t>(kTags.size()));
  write_section(w, "HEAD", [&](ByteWriter& s) { encode_head(s, m); });
  write_section(w, "PNTS", [&](ByteWriter& s) { encode_points(s, m.points); });
  write_section(w, "NETW", [&](ByteWriter& s) { encode_networks(s, m.networks); });
  write_section(w, "LEVL", [&](ByteWriter& s) { encode_levels(s, m.levels); });
  write_section(w, "BRDG", [&](ByteWriter& s) { encode_bridges(s, m.bridges); });
  write_section(w, "REPT", [&](ByteWriter& s) { encode_report(s, m.report); });
  const std::uint32_t file_crc = crc32(w.data(), w.size());
  w.bytes(kTrailer, sizeof kTrailer);
  w.u32(file_crc);
  return w.take();
}

TNModel decode_tile(const std::string& bytes, const std::string& what) {
  const std::string_view all(bytes);
  // Every proper prefix of a tile file (an empty file included) reports "truncated".
  if (all.size() < sizeof kMagic) {
    if (std::memcmp(all.data(), kMagic, all.size()) != 0)
      throw RuntimeError(what + ": not a tnm tile file (bad magic)");
    throw RuntimeError(what + ": truncated at byte " + std::to_string(all.size()));
  }
  if (std::memcmp(all.data(), kMagic, sizeof kMagic) != 0)
    throw RuntimeError(what + ": not a tnm tile file (bad magic)");

  ByteReader top(all, 0, what);
  top.bytes(sizeof kMagic);
  const std::uint32_t version = top.u32();
  if (version != kTileFormatVersion)
    throw RuntimeError(what + ": format version " + std::to_string(version) + ", this tnm reads " +
                       std::to_string(kTileFormatVersion));
  const std::size_t count_at = top.offset();
  const std::uint32_t num_sections = top.u32();
  // A truncated file and a corrupt count look alike here; either way nothing is read.
  if (num_sections > top.remaining() / kSectionOverhead)
    top.fail("truncated at byte " + std::to_string(all.size()) + " (the header at byte " +
             std::to_string(count_at) + " declares " + std::to_string(num_sections) + " sections, " +
             std::to_string(top.remaining()) + " bytes remain)");

  // Pass 1: frame every section and check its checksum before decoding anything.
  std::array<SectionView, kTags.size()> sections{};
  for (std::uint32_t i = 0; i < num_sections; ++i) {
    const std::size_t at = top.offset();
    const std::string_view tag = top.bytes(4);
    const std::uint64_t len = top.u64();
    if (len > top.remaining() || top.remaining() - len < 4)
      throw RuntimeError(what + ": truncated at byte " + std::to_string(all.size()) + " (section " +
                         printable_tag(tag) + " at byte " + std::to_string(at) + " declares " +
                         std::to_string(len) + " payload bytes, " + std::to_string(top.remaining()) +
                         " remain)");
    const std::size_t payload_at = top.offset();
    const std::string_view payload = top.bytes(len);
    const std::uint32_t stored = top.u32();
    if (crc32(payload.data(), payload.size()) != stored)
      throw RuntimeError(what + ": section " + printable_tag(tag) + " checksum mismatch (at byte " +
                         std::to_string(at) + ")");
    std::size_t t = 0;
    while (t < kTags.size() && tag != kTags[t]) ++t;
    if (t == kTags.size()) continue;  // an optional section this version does not know: skipped
    if (sections[t].present)
      throw RuntimeError(what + ": section " + std::string(tag) + " appears twice (again at byte " +
                         std::to_string(at) + ")");
    sections[t] = {payload, payload_at, true};
  }
  const std::size_t trailer_at = top.offset();
  if (top.bytes(sizeof kTrailer) != std::string_view(kTrailer, sizeof kTrailer))
    throw RuntimeError(what + ": expected the trailer at byte " + std::to_string(trailer_at) +
                       " (section count or a section length is corrupt)");
  if (top.u32() != crc32(all.data(), trailer_at))
    throw RuntimeError(what + ": file checksum mismatch (trailer)");
  if (top.remaining())
    throw RuntimeError(what + ": " + std::to_string(top.remaining()) +
                       " bytes of trailing garbage after the trailer at byte " +
                       std::to_string(top.offset()));
  for (std::size_t t = 0; t < kTags.size(); ++t)
    if (!sections[t].present) throw RuntimeError(what + ": missing section " + kTags[t]);

  // Pass 2: decode each section; each must be consumed exactly.
  TNModel m;
  Head head;
  const auto decode = [&](std::size_t t, auto&& fn) {
    ByteReader r(sections[t].payload, sections[t].offset, what + ": section " + kTags[t]);
    fn(r);
    if (r.remaining())
      r.fail(std::to_string(r.remaining()) + " unexpected bytes at the end of the payload (byte " +
             std::to_string(r.offset()) + ")");
  };
  decode(0, [&](ByteReader& r) { head = decode_head(r, m); });
  decode(1, [&](ByteReader& r) { decode_points(r, m.points); });
  decode(2, [&](ByteReader& r) { decode_networks(r, m.networks); });
  decode(3, [&](ByteReader& r) { decode_levels(r, m.levels); });
  decode(4, [&](ByteReader& r) { decode_bridges(r, m.bridges); });
  decode(5, [&](ByteReader& r) { decode_report(r, m.report); });

  const auto check_count = [&](const char* name, std::uint64_t declared, std::size_t found, const char* tag) {
    if (declared != found)
      throw RuntimeError(what + ": section HEAD declares " + std::to_string(declared) + " " + name +
                         ", section " + tag + " holds " + std::to_string(found));
  };
  check_count("points", head.points, m.points.size(), "PNTS");
  check_count("networks", head.networks, m.networks.size(), "NETW");
  check_count("levels", head.levels, m.levels.size(), "LEVL");
  check_count("bridges", head.bridges, m.bridges.size(), "BRDG");
  if (auto problem = structural_problem(m)) throw RuntimeError(what + ": inconsistent tile: " + *problem);
  return m;
}

void write_tile(const std::filesystem::path& path, const TNModel& model) {
  write_file_atomic(path, encode_tile(model));
}

TNModel read_tile(const std::filesystem::path& path) { return decode_tile(read_file(path), path.string()); }

}  // namespace tnm
