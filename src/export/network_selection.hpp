#pragma once
// Which networks an export writes (ExportOptions::networks).
#include <string>
#include <vector>

#include "model/tn_model.hpp"

namespace tnm {

// Indices into model.networks, in model order, of the networks named in `names`
// (all networks when `names` is empty). Throws ConfigError for a name the model does
// not have, listing the ones it has.
std::vector<std::size_t> select_networks(const TNModel& model, const std::vector<std::string>& names);

}  // namespace tnm
