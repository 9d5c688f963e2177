#include "export/network_selection.hpp"

#include <algorithm>

#include "core/error.hpp"

namespace tnm {

std::vector<std::size_t> select_networks(const TNModel& model, const std::vector<std::string>& names) {
  std::vector<std::size_t> out;
  std::vector<std::string> unknown;
  for (const std::string& name : names) {
    const auto it = std::find_if(model.networks.begin(), model.networks.end(),
                                 [&](const CurveNetwork& n) { return n.name == name; });
    if (it == model.networks.end()) unknown.push_back(name);
  }
  if (!unknown.empty()) {
    std::string msg = "export: unknown network";
    msg += unknown.size() > 1 ? "s " : " ";
    for (std::size_t i = 0; i < unknown.size(); ++i) msg += (i ? ", '" : "'") + unknown[i] + "'";
    msg += " (available: ";
    for (std::size_t i = 0; i < model.networks.size(); ++i) msg += (i ? ", " : "") + model.networks[i].name;
    if (model.networks.empty()) msg += "none";
    throw ConfigError(msg + ")");
  }
  for (std::size_t i = 0; i < model.networks.size(); ++i)
    if (names.empty() || std::find(names.begin(), names.end(), model.networks[i].name) != names.end())
      out.push_back(i);
  return out;
}

}  // namespace tnm
