#pragma once
// `tnm render STORE --level K [--aoi ...] [--wireframe] [--size W] [--compare K1,K2] -o FILE.png`.
#include <CLI/CLI.hpp>

namespace tnm {

void register_render(CLI::App& app);
int run_render();

}  // namespace tnm
