#pragma once
// 1D decimation of a border's height profile into nested keep-sets, one per level
// (DESIGN.md section 1, border pre-pass). Input: the border's finest vertices in order
// along the border (position s, height z) and which are locked (ends, corners, link
// crossings). For each tolerance ε_k (fine to coarse) the vertices of level k are a
// subset of level k+1's, and every finest vertex lies within ε_k vertically of the
// linear interpolation between the kept vertices around it. The result depends on
// the profile alone, so both tiles of a border decimate it identically.
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

namespace tnm {

// Returns, per vertex, the coarsest level that keeps it: 0 = kept at every level,
// N = tolerances.size() = only in the finest level. Greedy removal in order of the
// error each removal causes (smallest first, ties by index); deterministic.
//
// max_first_chord: the longest chord (in s) the first, finest-but-one level may have.
// A tile removes a border vertex of that level while the rows of posts beside the
// border are all still there, so a long chord needs triangles too thin to make: the
// removal would be vetoed, usually by one tile only, and the other tile built again.
//
// near: samples beside the border line as (position along it, distance from it),
// ascending in position. A first-level chord of length L is not made over one (its
// position strictly between the chord's ends) closer than sliver * L to the line: the
// tile's triangle on that chord could take it as its apex, and a triangle with
// 2 area < 1e-3 (longest edge)^2 fails the decimator's shape bound, so the removal would
// be vetoed. Scattered points lie at any distance from a border, down to millimetres.
struct NearSample {
  double s, d;
};
std::vector<std::uint8_t> decimate_profile(std::span<const double> s, std::span<const double> z,
                                           std::span<const std::uint8_t> locked,
                                           std::span<const double> tolerances_fine_to_coarse,
                                           double max_first_chord = std::numeric_limits<double>::infinity(),
                                           std::span<const NearSample> near = {}, double sliver = 0);

}  // namespace tnm
