#pragma once
// Network feature checks that need the job's rules (DESIGN.md section 7); the reader
// (io/read_network) already rejects empty geometries, zero-length and self-intersecting
// links, unclosed lakes and non-finite heights.
#include <string>
#include <vector>

#include "config/job_config.hpp"
#include "construct/build_finest_level.hpp"
#include "pipeline/input_report.hpp"

namespace tnm {

// A part that the domain outline did not cut and that is shorter (a ring: its
// perimeter) than rules.snap, and a height from the data (z: geometry or attribute)
// outside rules.outliers, are bad features: InputError with on_bad_feature: fail
// (naming file, layer, fid), else the part (short link) or the feature (height) is
// dropped, listed in net.layer.skipped and warned about.
void check_network_features(NetworkData& net, const RulesSection& rules, std::vector<std::string>* warnings);

// Every skipped feature of the networks (VectorLayer::skipped), in network, fid order.
std::vector<SkippedFeatureItem> skipped_features(const std::vector<NetworkData>& nets);

}  // namespace tnm
