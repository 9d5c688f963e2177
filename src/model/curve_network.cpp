#include "model/curve_network.hpp"

#include "model/mesh.hpp"

namespace tnm {

const char* to_string(NetworkClass c) {
  switch (c) {
    case NetworkClass::river: return "river";
    case NetworkClass::lake: return "lake";
    case NetworkClass::road: return "road";
    case NetworkClass::rail: return "rail";
    case NetworkClass::coast: return "coast";
    case NetworkClass::other: return "other";
  }
  return "other";
}

std::optional<NetworkClass> parse_network_class(const std::string& s) {
  for (auto c : {NetworkClass::river, NetworkClass::lake, NetworkClass::road, NetworkClass::rail,
                 NetworkClass::coast, NetworkClass::other})
    if (s == to_string(c)) return c;
  return std::nullopt;
}

std::uint8_t edge_flag(NetworkClass c) {
  switch (c) {
    case NetworkClass::river: return kEdgeRiver;
    case NetworkClass::lake: return kEdgeLake;
    case NetworkClass::road: return kEdgeRoad;
    case NetworkClass::rail: return kEdgeRail;
    case NetworkClass::coast: return kEdgeCoast;
    case NetworkClass::other: return kEdgeOther;
  }
  return kEdgeOther;
}

const char* to_string(NodeKind k) {
  switch (k) {
    case NodeKind::end: return "end";
    case NodeKind::junction: return "junction";
    case NodeKind::crossing: return "crossing";
    case NodeKind::bridge: return "bridge";
    case NodeKind::border: return "border";
    case NodeKind::aoi: return "aoi";
  }
  return "end";
}

}  // namespace tnm
