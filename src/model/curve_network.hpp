#pragma once
// CurveNetwork: one feature class of curves forced into the terrain (DESIGN.md s. 2).
// Nodes are the ends of links, junctions, crossings, bridges and border points; each is
// tied to one vertex and may carry its own z (a bridge deck). Links are chains of
// vertices between two nodes; the chain of each level lives in Level, because it gets
// shorter with every coarser level while node and link ids stay the same.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/ids.hpp"

namespace tnm {

enum class NetworkClass : std::uint8_t { river, lake, road, rail, coast, other };

// "river", "lake", ... ; parse returns nullopt for an unknown name.
const char* to_string(NetworkClass c);
std::optional<NetworkClass> parse_network_class(const std::string& s);
// The edge flag bit (model/mesh.hpp) of a class.
std::uint8_t edge_flag(NetworkClass c);

enum class NodeKind : std::uint8_t {
  end,       // start or end of a single link
  junction,  // where links of one network meet
  crossing,  // where links of two networks cross without a bridge rule
  bridge,    // a crossing with a bridge rule: the upper network keeps its own z
  border,    // where a link leaves the tile or domain
  aoi,       // where an export's area of interest cuts a link (exports only, never in a tile)
};
const char* to_string(NodeKind k);

struct Node {
  NodeId id = kNone;
  VertexId vertex = kNone;
  NodeKind kind = NodeKind::end;
  bool has_own_z = false;  // true if z differs from the vertex's (e.g. a bridge deck)
  double own_z = 0;
  friend bool operator==(const Node&, const Node&) = default;
};

struct Link {
  LinkId id = kNone;
  NodeId from = kNone;       // first vertex of every chain
  NodeId to = kNone;         // last vertex of every chain (== from for a closed ring)
  std::int64_t feature = -1; // input feature id (OGR FID)
  std::uint32_t part = 0;    // which piece of the feature (split at nodes, multi-parts)
  std::vector<std::string> values;  // attribute values, in CurveNetwork::fields order
  friend bool operator==(const Link&, const Link&) = default;
};

struct Field {
  enum class Type : std::uint8_t { integer, real, string };
  std::string name;
  Type type = Type::string;
  friend bool operator==(const Field&, const Field&) = default;
};

struct CurveNetwork {
  std::string name;                 // as in the config ("rivers")
  NetworkClass cls = NetworkClass::other;
  std::vector<Field> fields;        // attribute schema of the input layer
  std::vector<Node> nodes;          // nodes[i].id == i
  std::vector<Link> links;          // links[i].id == i
  friend bool operator==(const CurveNetwork&, const CurveNetwork&) = default;
};

}  // namespace tnm
