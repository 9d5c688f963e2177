#pragma once
// `tnm qa STORE -o DIR`: the QA report of a store (report.json, report.html, PNGs).
#include <CLI/CLI.hpp>

namespace tnm {

void register_qa(CLI::App& app);
// Exit code: 0 PASS, 1 FAIL (so a nightly job can alert on it).
int run_qa();

}  // namespace tnm
