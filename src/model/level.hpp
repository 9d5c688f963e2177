#pragma once
// Level: one terrain surface of the hierarchy with its networks' link chains.
// Levels are numbered as in the paper: 0 is the coarsest, N the finest (ε_N = 0).
#include <span>
#include <vector>

#include "core/ids.hpp"
#include "model/mesh.hpp"

namespace tnm {

// The vertex chains of all links of one network at one level, in one flat array:
// chain of link i is vertices[offsets[i], offsets[i+1]).
struct LinkChains {
  std::vector<std::uint32_t> offsets{0};
  std::vector<VertexId> vertices;

  std::size_t num_links() const { return offsets.size() - 1; }
  std::span<const VertexId> chain(LinkId i) const {
    return {vertices.data() + offsets[i], vertices.data() + offsets[i + 1]};
  }
  void add_chain(std::span<const VertexId> c) {
    vertices.insert(vertices.end(), c.begin(), c.end());
    offsets.push_back(static_cast<std::uint32_t>(vertices.size()));
  }
  friend bool operator==(const LinkChains&, const LinkChains&) = default;
};

struct Level {
  Mesh mesh;
  double tolerance = 0;     // certified vertical tolerance ε_k (metres)
  double horizontal = 0;    // horizontal link tolerance δ_k (metres)
  double max_error = 0;     // measured max vertical error against the tile's samples
  double rmse = 0;          // root mean square of it over every sample (finest vertex)
  std::vector<LinkChains> chains;  // one per network, indexed like TNModel::networks
  friend bool operator==(const Level&, const Level&) = default;
};

}  // namespace tnm
