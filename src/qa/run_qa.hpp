#pragma once
// run_qa: `tnm qa STORE -o DIR`. Runs every check (qa/inspect_store.hpp), draws the
// error histograms and the renders, and writes into DIR:
//   report.json       the report (qa/qa_report.hpp to_json), status first
//   report.html       one self-contained page (inline CSS, no scripts to fetch, no network;
//                     images are the PNG files beside it)
//   hist_level_K.png  vertical errors of level K
//   render_finest.png, render_coarsest.png   the whole domain, hillshade + networks
//   render_worst.png  close-up of the largest error: finest and that level, with edges
//   render_failure.png  close-up of the first failing finding (when it has a place)
// The tiles are read once for the checks and the whole-domain renders together, and once
// more only where the close-ups are.
#include <filesystem>
#include <string>

#include "qa/qa_report.hpp"

namespace tnm {

struct QaOptions {
  std::filesystem::path store;
  std::filesystem::path out;  // created if missing
  bool renders = true;        // false: no render PNGs (histograms still drawn)
  int render_width = 1200;    // pixels of the whole-domain renders
  std::size_t keep_per_check = 200;
};

QaReport run_qa(const QaOptions& opt);

// The HTML page of a report (image files named in the report, relative to the page).
std::string report_html(const QaReport& r);

}  // namespace tnm
