#include "store/tile_file.hpp"

#include <array>
#include <cstring>
#include <optional>

#include "core/checksum.hpp"
#include "core/error.hpp"
#include "store/byte_codec.hpp"
#include "store/framed_file.hpp"

// Tile file encoding and decoding. The byte layout, the rules for versions and what a
// reader refuses are in store/README.md; keep the two in step.

namespace tnm {
namespace {

using store_detail::ByteReader;
using store_detail::ByteWriter;
using store_detail::read_enum;

// Section tags: the four that come once, in the order they are written, then one
// PNTS and one LEVL section per level, coarsest first (store/README.md).
constexpr std::array<const char*, 6> kTags = {"HEAD", "NETW", "BRDG", "REPT", "PNTS", "LEVL"};
constexpr std::size_t kSingles = 4;
constexpr store_detail::FileKind kTileKind{
    "tile", {'T', 'N', 'M', 'T', 'I', 'L', 'E', '\0'}, kTileFormatVersion, kTags};

// Minimum encoded sizes of variable records, used to bound counts before allocating.
constexpr std::size_t kMinField = 8 + 1;
constexpr std::size_t kNodeBytes = 4 + 4 + 1 + 1 + 8;
constexpr std::size_t kMinLink = 4 + 4 + 4 + 8 + 4 + 8;
constexpr std::size_t kMinNetwork = 8 + 1 + 8 + 8 + 8;
constexpr std::size_t kMinChains = 8 + 8;
constexpr std::size_t kBridgeBytes = 5 * 4 + 2 * 8;
constexpr std::size_t kLevelSummaryBytes = 4 * 8 + 3 * 8;

// Everything a reader relies on to index safely: array lengths agree and every stored
// index is in range (or kNone where "none" is allowed). Returns the first problem.
std::optional<std::string> structural_problem(const TNModel& m) {
  const std::size_t np = m.points.size();
  const auto& ls = m.points.level_sizes();
  // Each level's points are stored with it (format 4): one size per level, the finest
  // holding every point.
  if (ls.size() != m.levels.size())
    return std::to_string(ls.size()) + " level sizes for " + std::to_string(m.levels.size()) + " levels";
  if (!ls.empty() && ls.back() != np)
    return "the finest level has " + std::to_string(ls.back()) + " of the " + std::to_string(np) + " points";
  if (ls.empty() && np) return std::to_string(np) + " points and no level";
  for (std::size_t k = 0; k < ls.size(); ++k) {
    if (ls[k] > np)
      return "level_sizes[" + std::to_string(k) + "] = " + std::to_string(ls[k]) + " > " +
             std::to_string(np) + " points";
    if (k && ls[k] < ls[k - 1]) return "level_sizes decrease at " + std::to_string(k);
  }
  // The point sets are nested: level k uses the first level_sizes[k] points, and the
  // nodes (bridges included), which every level has, are among the coarsest level's. A
  // read of the levels up to k then holds every point they use.
  const std::size_t coarsest = ls.empty() ? 0 : ls[0];
  const auto in_points = [coarsest](VertexId v) { return v < coarsest; };
  for (std::size_t n = 0; n < m.networks.size(); ++n) {
    const CurveNetwork& net = m.networks[n];
    for (std::size_t i = 0; i < net.nodes.size(); ++i)
      if (net.nodes[i].vertex != kNone && !in_points(net.nodes[i].vertex))
        return "network " + net.name + " node " + std::to_string(i) + ": vertex " +
               std::to_string(net.nodes[i].vertex) + " out of range (level 0 has " +
               std::to_string(coarsest) + " points)";
    for (std::size_t i = 0; i < net.links.size(); ++i) {
      const Link& l = net.links[i];
      if ((l.from != kNone && l.from >= net.nodes.size()) || (l.to != kNone && l.to >= net.nodes.size()))
        return "network " + net.name + " link " + std::to_string(i) + ": node out of range";
    }
  }
  for (std::size_t k = 0; k < m.levels.size(); ++k) {
    const Level& lv = m.levels[k];
    const std::string where = "level " + std::to_string(k);
    const auto in_points = [n = ls[k]](VertexId v) { return v < n; };
    const std::size_t nh = lv.mesh.num_half_edges();
    if (nh % 3 || lv.mesh.twins().size() != nh || lv.mesh.all_flags().size() != nh)
      return where + ": mesh arrays have inconsistent lengths";
    for (HalfEdgeId h = 0; h < nh; ++h) {
      if (!in_points(lv.mesh.origin(h)))
        return where + ": half-edge " + std::to_string(h) + " origin " + std::to_string(lv.mesh.origin(h)) +
               " out of range";
      const HalfEdgeId t = lv.mesh.twin(h);
      if (t != kNone && t >= nh) return where + ": half-edge " + std::to_string(h) + " twin out of range";
      if (t != kNone && (t == h || lv.mesh.twin(t) != h))
        return where + ": half-edge " + std::to_string(h) + "'s twin " + std::to_string(t) +
               " is not its pair";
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
        (b.vertex != kNone && !in_points(b.vertex)))  // a node's: in level 0
      return "bridge " + std::to_string(i) + ": network, node or vertex out of range";
  }
  return std::nullopt;
}

// ---- encoding ---------------------------------------------------------------------

void encode_head(ByteWriter& w, const TNModel& m) {
  const TileSummary t = summarize_tile(m);
  w.str(m.crs_wkt);
  w.u64(t.points);
  w.u64(t.networks);
  w.u64(t.levels.size());
  w.u64(t.bridges);
  w.u64(t.nodes);
  w.u64(t.links);
  w.u64(t.samples_snapped);
  for (const TileLevelSummary& l : t.levels) {
    w.f64(l.tolerance);
    w.f64(l.horizontal);
    w.f64(l.max_error);
    w.f64(l.rmse);
    w.u64(l.vertices);
    w.u64(l.triangles);
    w.u64(l.link_vertices);
  }
}

// With an owner (the encode_tile that takes the model), what is written is freed
// there: the model and its encoding are then never both whole in memory.
template <class T>
void release(std::vector<T>* a) {
  if (a) std::vector<T>().swap(*a);
}

// The points level k adds to the coarser ones: [level_sizes[k - 1], level_sizes[k]).
void encode_points(ByteWriter& w, const PointStore& p, std::size_t k) {
  static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles");
  const auto& ls = p.level_sizes();
  const std::size_t begin = k ? ls[k - 1] : 0, n = ls[k] - begin;
  const std::span<const Vec3> xyz = p.points().subspan(begin, n);
  w.array(std::span<const double>(reinterpret_cast<const double*>(xyz.data()), 3 * xyz.size()));
  w.array(p.all_flags().subspan(begin, n));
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

// A level's half-edges, packed (README.md, "Packed mesh"): LEB128 varints of the
// origins as zigzag deltas from the same corner of the triangle before (neighbouring
// triangles share vertices: 8 B per raster cell, against 10 from the previous origin);
// of the twins, one entry per pair or boundary half-edge in half-edge order (0 =
// boundary, else the distance up to the twin); the flags as runs (u8 value, varint
// length). A raster tile's meshes take about 12 B per cell instead of 54. Requires
// symmetric twins (structural_problem).
void put_varint(std::string& out, std::uint64_t v) {
  while (v >= 0x80) {
    out.push_back(static_cast<char>((v & 0x7F) | 0x80));
    v >>= 7;
  }
  out.push_back(static_cast<char>(v));
}

std::string pack_mesh(const Mesh& m) {
  const auto org = m.origins();
  const auto twin = m.twins();
  const auto flags = m.all_flags();
  const std::size_t nh = org.size();
  std::string out;
  out.reserve(nh * 2 + 16);
  for (std::size_t h = 0; h < nh; ++h) {
    const std::int64_t d =
        static_cast<std::int64_t>(org[h]) - (h >= 3 ? static_cast<std::int64_t>(org[h - 3]) : 0);
    put_varint(out, (static_cast<std::uint64_t>(d) << 1) ^ static_cast<std::uint64_t>(d >> 63));
  }
  for (HalfEdgeId h = 0; h < nh; ++h) {
    if (twin[h] == kNone)
      put_varint(out, 0);
    else if (twin[h] > h)
      put_varint(out, twin[h] - h);
  }
  for (std::size_t i = 0; i < nh;) {
    std::size_t j = i + 1;
    while (j < nh && flags[j] == flags[i]) ++j;
    out.push_back(static_cast<char>(flags[i]));
    put_varint(out, j - i);
    i = j;
  }
  return out;
}

// The inverse of pack_mesh over exactly `packed`; nh half-edges. Refuses what no
// pack_mesh writes: a varint too long or out of range, a twin beyond the mesh or
// already paired, runs that do not cover the flags, bytes left over.
void unpack_mesh(std::string_view packed, std::size_t base, std::size_t nh, Mesh& m, const ByteReader& r) {
  const auto* p = reinterpret_cast<const unsigned char*>(packed.data());
  const auto* const end = p + packed.size();
  auto fail = [&](const std::string& what) {
    r.fail("packed mesh: " + what + " at byte " +
           std::to_string(base + (p - reinterpret_cast<const unsigned char*>(packed.data()))));
  };
  auto varint = [&]() -> std::uint64_t {
    std::uint64_t v = 0;
    for (int shift = 0; shift < 64; shift += 7) {
      if (p == end) fail("truncated");
      const unsigned char b = *p++;
      v |= static_cast<std::uint64_t>(b & 0x7F) << shift;
      if (!(b & 0x80)) return v;
    }
    fail("varint longer than 10 bytes");
    return 0;
  };
  std::vector<VertexId>& org = m.origin_array();
  std::vector<HalfEdgeId>& twin = m.twin_array();
  std::vector<std::uint8_t>& flags = m.flag_array();
  org.resize(nh);
  for (std::size_t h = 0; h < nh; ++h) {
    std::uint64_t z;
    if (p != end && *p < 0x80)  // one byte: most deltas
      z = *p++;
    else
      z = varint();
    const std::int64_t v = (h >= 3 ? static_cast<std::int64_t>(org[h - 3]) : 0) +
                           (static_cast<std::int64_t>(z >> 1) ^ -static_cast<std::int64_t>(z & 1));
    if (v < 0 || v > std::int64_t{0xFFFFFFFF}) fail("origin out of range");
    org[h] = static_cast<VertexId>(v);
  }
  constexpr HalfEdgeId kUnset = kNone - 1;  // never a valid twin: nh <= kUnset
  twin.assign(nh, kUnset);
  for (std::size_t h = 0; h < nh; ++h) {
    if (twin[h] != kUnset) continue;  // paired with an earlier half-edge
    const std::uint64_t d = varint();
    if (d == 0) {
      twin[h] = kNone;
      continue;
    }
    if (d >= nh - h || twin[h + d] != kUnset)
      fail("twin of half-edge " + std::to_string(h) + " is not a free half-edge");
    twin[h] = static_cast<HalfEdgeId>(h + d);
    twin[h + d] = static_cast<HalfEdgeId>(h);
  }
  flags.resize(nh);
  for (std::size_t i = 0; i < nh;) {
    if (p == end) fail("truncated");
    const std::uint8_t f = *p++;
    const std::uint64_t n = varint();
    if (n == 0 || n > nh - i) fail("flag run beyond the half-edges");
    std::fill_n(flags.begin() + static_cast<std::ptrdiff_t>(i), n, f);
    i += n;
  }
  if (p != end) fail(std::to_string(end - p) + " bytes left over");
}

// One level. packed: its pack_mesh when already made (write_tile packs once for both of
// its passes); null to pack here. own: the mesh to free once written, or null.
void encode_level(ByteWriter& w, const Level& lv, Mesh* own, const std::string* packed) {
  w.f64(lv.tolerance);
  w.f64(lv.horizontal);
  w.f64(lv.max_error);
  w.f64(lv.rmse);
  w.u64(lv.mesh.num_half_edges());
  if (packed)
    w.str(*packed);
  else
    w.str(pack_mesh(lv.mesh));
  if (own) *own = Mesh{};
  w.u64(lv.chains.size());
  for (const LinkChains& c : lv.chains) {
    w.array(std::span<const std::uint32_t>(c.offsets));
    w.array(std::span<const VertexId>(c.vertices));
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

TileSummary decode_head(ByteReader& r, std::string* crs_wkt) {
  std::string wkt = r.str();
  if (crs_wkt) *crs_wkt = std::move(wkt);
  TileSummary h;
  h.points = r.u64();
  h.networks = r.u64();
  const std::uint64_t levels = r.u64();
  h.bridges = r.u64();
  h.nodes = r.u64();
  h.links = r.u64();
  h.samples_snapped = r.u64();
  // Checked before anything is allocated for them (a corrupt count sizes nothing).
  if (levels > r.remaining() / kLevelSummaryBytes)
    r.fail("declares " + std::to_string(levels) + " levels, " + std::to_string(r.remaining()) +
           " bytes remain");
  h.levels.resize(levels);
  for (TileLevelSummary& l : h.levels) {
    l.tolerance = r.f64();
    l.horizontal = r.f64();
    l.max_error = r.f64();
    l.rmse = r.f64();
    l.vertices = r.u64();
    l.triangles = r.u64();
    l.link_vertices = r.u64();
  }
  return h;
}

// Where HEAD's summary and the tile's content (`found`, summarize_tile's) disagree, in
// the words of the section that holds the other figure.
std::optional<std::string> summary_mismatch(const TileSummary& head, const TileSummary& found) {
  const auto count = [](const char* name, std::uint64_t declared, std::uint64_t holds,
                        const char* tag) -> std::optional<std::string> {
    if (declared == holds) return std::nullopt;
    return "section HEAD declares " + std::to_string(declared) + " " + name + ", section " + tag + " holds " +
           std::to_string(holds);
  };
  for (auto p :
       {count("points", head.points, found.points, "PNTS"),
        count("networks", head.networks, found.networks, "NETW"),
        count("levels", head.levels.size(), found.levels.size(), "LEVL"),
        count("bridges", head.bridges, found.bridges, "BRDG"),
        count("nodes", head.nodes, found.nodes, "NETW"), count("links", head.links, found.links, "NETW"),
        count("snapped samples", head.samples_snapped, found.samples_snapped, "REPT")})
    if (p) return p;
  const auto same = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  for (std::size_t k = 0; k < head.levels.size(); ++k) {
    const TileLevelSummary &h = head.levels[k], &f = found.levels[k];
    const std::string lk = "level " + std::to_string(k) + " ";
    for (auto p : {count((lk + "vertices").c_str(), h.vertices, f.vertices, "PNTS"),
                   count((lk + "triangles").c_str(), h.triangles, f.triangles, "LEVL"),
                   count((lk + "link vertices").c_str(), h.link_vertices, f.link_vertices, "LEVL")})
      if (p) return p;
    if (!same(h.tolerance, f.tolerance) || !same(h.horizontal, f.horizontal) ||
        !same(h.max_error, f.max_error) || !same(h.rmse, f.rmse))
      return "section HEAD's " + lk + "tolerances or errors differ from section LEVL's";
  }
  return std::nullopt;
}

// Appends one level's points (encode_points) to p; *level_sizes gets the new size.
void decode_points(ByteReader& r, PointStore& p, std::vector<std::uint32_t>* level_sizes) {
  std::vector<double> xyz;
  r.array(xyz);
  if (xyz.size() % 3) r.fail("coordinate count " + std::to_string(xyz.size()) + " is not a multiple of 3");
  std::vector<std::uint8_t> flags;
  r.array(flags);
  if (flags.size() * 3 != xyz.size())
    r.fail(std::to_string(flags.size()) + " point flags for " + std::to_string(xyz.size() / 3) + " points");
  if (flags.size() > 0xFFFFFFFFull - p.size()) r.fail("more than 2^32 - 1 points");
  for (std::size_t i = 0; i < flags.size(); ++i)
    p.add({xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]}, flags[i]);
  level_sizes->push_back(static_cast<std::uint32_t>(p.size()));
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

// unpack = false: the mesh stays empty (its bytes checked by the section's checksum
// but not decoded), for an export of another level.
void decode_level(ByteReader& r, Level& lv, bool unpack) {
  lv.tolerance = r.f64();
  lv.horizontal = r.f64();
  lv.max_error = r.f64();
  lv.rmse = r.f64();
  // Every half-edge takes at least a byte (its origin).
  const std::uint64_t nh = r.count(1);
  if (nh % 3) r.fail("packed mesh: " + std::to_string(nh) + " half-edges, not a multiple of 3");
  const std::size_t at = r.offset() + 8;
  const std::string_view packed = r.bytes(r.count(1));
  if (unpack) unpack_mesh(packed, at, nh, lv.mesh, r);
  lv.chains.resize(r.count(kMinChains));
  for (LinkChains& c : lv.chains) {
    r.array(c.offsets);
    r.array(c.vertices);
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

}  // namespace

namespace {

std::uint32_t section_count(const TNModel& m) {
  return static_cast<std::uint32_t>(kSingles + 2 * m.levels.size());
}

// owner: m itself, to be freed while it is written (the rvalue encode_tile), or null.
// Calls section(tag, encoder) for each section of the tile file, in file order; the
// encoder is fn(ByteWriter&). With an owner, the encoders free what they have written
// (a level's mesh after its LEVL, the points after the last PNTS).
// packed: the levels' packed meshes when made already (see encode_level).
template <class Section>
void for_each_section(const TNModel& m, TNModel* owner, Section&& section,
                      const std::vector<std::string>* packed = nullptr) {
  section("HEAD", [&](ByteWriter& s) { encode_head(s, m); });
  section("NETW", [&](ByteWriter& s) { encode_networks(s, m.networks); });
  section("BRDG", [&](ByteWriter& s) { encode_bridges(s, m.bridges); });
  section("REPT", [&](ByteWriter& s) { encode_report(s, m.report); });
  const std::size_t nl = m.levels.size();
  for (std::size_t k = 0; k < nl; ++k) {
    section("PNTS", [&](ByteWriter& s) {
      encode_points(s, m.points, k);
      if (owner && k + 1 == nl) owner->points = PointStore{};
    });
    section("LEVL", [&](ByteWriter& s) {
      encode_level(s, m.levels[k], owner ? &owner->levels[k].mesh : nullptr,
                   packed ? &(*packed)[k] : nullptr);
    });
  }
}

std::string encode_tile_from(const TNModel& m, TNModel* owner) {
  if (auto problem = structural_problem(m)) throw RuntimeError("encode_tile: invalid model: " + *problem);
  // Reserve at least the file's size: a string that outgrows its reservation doubles,
  // which for a large tile is a second copy of the file at the run's peak memory. The
  // networks' fixed-size records are bounded by 64 bytes each.
  std::size_t estimate = 4096 + m.points.size() * 25;
  for (const Level& lv : m.levels) {
    estimate += 64 + lv.mesh.num_half_edges() * 4;
    for (const LinkChains& c : lv.chains) estimate += 16 + 4 * (c.offsets.size() + c.vertices.size());
  }
  for (const CurveNetwork& n : m.networks) {
    estimate += 4096 + 64 * (n.nodes.size() + n.links.size());
    for (const Link& l : n.links)
      for (const std::string& v : l.values) estimate += 8 + v.size();
  }
  estimate += estimate / 64 + 65536;
  store_detail::FramedWriter w(kTileKind, estimate, section_count(m));
  for_each_section(m, owner, [&](const char* tag, auto&& encode) { w.section(tag, encode); });
  return w.finish();
}

}  // namespace

std::string encode_tile(const TNModel& m) { return encode_tile_from(m, nullptr); }

std::string encode_tile(TNModel&& m) {
  std::string bytes = encode_tile_from(m, &m);
  m = TNModel{};
  return bytes;
}

namespace {

// The sections of a tile file in the order the format has them, from the known ones
// found (all of a file, or its first ones up to a level's LEVL).
struct TileSections {
  std::array<const store_detail::SectionView*, kSingles> single{};  // HEAD, NETW, BRDG, REPT
  std::vector<std::pair<const store_detail::SectionView*, const store_detail::SectionView*>>
      levels;  // PNTS, LEVL
};

TileSections arrange(const std::vector<store_detail::FoundSection>& found, const std::string& what) {
  TileSections t;
  bool want_levl = false;
  for (const store_detail::FoundSection& f : found) {
    const std::string at = " at byte " + std::to_string(f.header);
    std::size_t i = 0;
    while (f.tag != kTags[i]) ++i;
    if (i < kSingles) {
      if (t.single[i])
        throw RuntimeError(what + ": section " + kTags[i] + " appears twice (again" + at + ")");
      if (!t.levels.empty())
        throw RuntimeError(what + ": section " + kTags[i] + at + " after the level sections");
      t.single[i] = &f.view;
      continue;
    }
    const bool pnts = f.tag == std::string_view("PNTS");
    if (pnts == want_levl)
      throw RuntimeError(what + ": section " + std::string(f.tag) + at + " where " +
                         (want_levl ? "LEVL" : "PNTS") + " of level " +
                         std::to_string(t.levels.size() - want_levl) + " was expected");
    if (pnts) {
      for (std::size_t j = 0; j < kSingles; ++j)
        if (!t.single[j]) throw RuntimeError(what + ": missing section " + kTags[j] + " (before the levels)");
      t.levels.push_back({&f.view, nullptr});
    } else {
      t.levels.back().second = &f.view;
    }
    want_levl = pnts;
  }
  for (std::size_t j = 0; j < kSingles; ++j)
    if (!t.single[j]) throw RuntimeError(what + ": missing section " + kTags[j]);
  if (want_levl)
    throw RuntimeError(what + ": missing section LEVL of level " + std::to_string(t.levels.size() - 1));
  return t;
}

// Decodes the sections found. only_level: only that level's mesh is unpacked, and the
// model ends at that level (the points of the finer levels and their sections are not
// read); whole: `found` is the whole file (else its first sections, up to that level).
TNModel decode_found(const std::vector<store_detail::FoundSection>& found, const std::string& what,
                     std::optional<std::size_t> only_level, bool whole) {
  const TileSections t = arrange(found, what);
  TNModel m;
  TileSummary head;
  const auto decode = [&](const store_detail::SectionView& v, const char* tag, auto&& fn) {
    store_detail::decode_section(v, what, tag, fn);
  };
  decode(*t.single[0], "HEAD", [&](ByteReader& r) { head = decode_head(r, &m.crs_wkt); });
  const std::size_t nl = head.levels.size();
  const std::size_t take = only_level && *only_level < nl ? *only_level + 1 : nl;
  if (whole ? t.levels.size() != nl : t.levels.size() != take)
    throw RuntimeError(what + ": section HEAD declares " + std::to_string(nl) + " levels, the file has " +
                       (whole ? "" : "at least ") + std::to_string(t.levels.size()) +
                       " (PNTS and LEVL sections)");
  decode(*t.single[1], "NETW", [&](ByteReader& r) { decode_networks(r, m.networks); });
  decode(*t.single[2], "BRDG", [&](ByteReader& r) { decode_bridges(r, m.bridges); });
  decode(*t.single[3], "REPT", [&](ByteReader& r) { decode_report(r, m.report); });
  std::vector<std::uint32_t> sizes;
  m.levels.resize(take);
  for (std::size_t k = 0; k < take; ++k) {
    decode(*t.levels[k].first, "PNTS", [&](ByteReader& r) { decode_points(r, m.points, &sizes); });
    decode(*t.levels[k].second, "LEVL",
           [&](ByteReader& r) { decode_level(r, m.levels[k], !only_level || *only_level == k); });
  }
  m.points.set_level_sizes(std::move(sizes));

  // The structure first: summarize_tile indexes level_sizes by level.
  if (auto problem = structural_problem(m)) throw RuntimeError(what + ": inconsistent tile: " + *problem);
  TileSummary found_summary = summarize_tile(m);
  if (only_level)  // the levels not unpacked have the triangles the head says
    for (std::size_t k = 0; k < found_summary.levels.size(); ++k)
      if (k != *only_level) found_summary.levels[k].triangles = head.levels[k].triangles;
  if (take < nl) {  // the figures of the levels read
    head.levels.resize(take);
    head.points = take ? head.levels.back().vertices : 0;
  }
  if (auto problem = summary_mismatch(head, found_summary)) throw RuntimeError(what + ": " + *problem);
  return m;
}

}  // namespace

TNModel decode_tile(const std::string& bytes, const std::string& what,
                    std::optional<std::size_t> only_level) {
  // Pass 1 (frame_sections): frame every section and check its checksum; pass 2 decodes.
  return decode_found(store_detail::frame_sections(bytes, what, kTileKind), what, only_level, true);
}

void write_tile(const std::filesystem::path& path, const TNModel& model) {
  write_file_atomic(path, encode_tile(model));
}

WrittenFile write_tile(const std::filesystem::path& path, TNModel&& m, Durability durability) {
  if (auto problem = structural_problem(m)) throw RuntimeError("encode_tile: invalid model: " + *problem);
  // The meshes are packed once, for the counting pass and the writing pass.
  std::vector<std::string> packed;
  for (const Level& lv : m.levels) packed.push_back(pack_mesh(lv.mesh));
  std::vector<std::uint64_t> sizes;  // measured without the owner: nothing freed yet
  for_each_section(
      m, nullptr,
      [&](const char*, auto&& encode) {
        ByteWriter c = ByteWriter::counter();
        encode(c);
        sizes.push_back(c.size());
      },
      &packed);
  WrittenFile info;
  info.bytes = store_detail::FramedStream::file_size(kTileKind, sizes);
  const std::uint32_t count = section_count(m);
  Hash64 h;  // as content_hash(bytes) hashes a string: its length, then its bytes
  h.add_u64(info.bytes);
  write_file_atomic(
      path,
      [&](const FileOut& out) {
        store_detail::FramedStream f(
            kTileKind,
            [&](std::string_view b) {
              h.add(b.data(), b.size());
              out(b);
            },
            count);
        std::size_t i = 0;
        for_each_section(
            m, &m, [&](const char* tag, auto&& encode) { f.section(tag, sizes[i++], encode); }, &packed);
        info.crc32 = f.finish();
      },
      durability);
  info.content_hash = h.hex();
  m = TNModel{};
  return info;
}

TNModel read_tile(const std::filesystem::path& path, std::optional<std::size_t> only_level) {
  if (!only_level) return decode_tile(read_file(path), path.string());
  // The sections up to the level's LEVL: an export of a coarse level reads a small
  // prefix of the file (a raster tile's finest level is nearly all of it).
  std::size_t levl = 0;
  const store_detail::SectionPrefix prefix = store_detail::read_section_prefix(
      path, path.string(), kTileKind,
      [&](std::string_view tag) { return tag == "LEVL" && levl++ == *only_level; });
  return decode_found(prefix.found, path.string(), only_level, prefix.whole);
}

TileSummary summarize_tile(const TNModel& m) {
  TileSummary t;
  t.points = m.points.size();
  t.networks = m.networks.size();
  t.bridges = m.bridges.size();
  for (const CurveNetwork& n : m.networks) {
    t.nodes += n.nodes.size();
    t.links += n.links.size();
  }
  t.samples_snapped = m.report.samples_snapped;
  const auto& sizes = m.points.level_sizes();
  for (std::size_t k = 0; k < m.levels.size(); ++k) {
    const Level& lv = m.levels[k];
    TileLevelSummary l;
    l.tolerance = lv.tolerance;
    l.horizontal = lv.horizontal;
    l.max_error = lv.max_error;
    l.rmse = lv.rmse;
    l.vertices = k < sizes.size() ? sizes[k] : 0;
    l.triangles = lv.mesh.num_triangles();
    for (const LinkChains& c : lv.chains) l.link_vertices += c.vertices.size();
    t.levels.push_back(l);
  }
  return t;
}

TileSummary read_tile_summary(const std::filesystem::path& path, std::uint64_t* file_size) {
  const std::string what = path.string();
  const std::string payload = store_detail::read_leading_section(path, what, kTileKind, file_size);
  // the payload follows the magic, version, section count, tag and length
  const store_detail::SectionView view{payload, kTileKind.magic.size() + 4 + 4 + 4 + 8, true};
  TileSummary t;
  store_detail::decode_section(view, what, kTags[0], [&](ByteReader& r) { t = decode_head(r, nullptr); });
  return t;
}

}  // namespace tnm
