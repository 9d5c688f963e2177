// report.html: one page an operator reads in a browser without network access. Inline
// CSS; the images are the PNG files beside the page. The only script is each image's
// onerror handler, which logs a missing picture to the console (the headless browser
// test fails on any console message).
#include <fmt/format.h>

#include <cmath>
#include <sstream>

#include "qa/run_qa.hpp"

namespace tnm {
namespace {

std::string esc(const std::string& s) {
  std::string o;
  o.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

std::string num(double v, int prec = 3) {
  if (std::isnan(v)) return "–";
  return fmt::format("{:.{}f}", v, prec);
}

std::string img(const std::string& file, int w, int h, const std::string& alt, int max_w = 0) {
  int dw = w, dh = h;
  if (max_w > 0 && w > max_w) {
    dw = max_w;
    dh = static_cast<int>(std::lround(static_cast<double>(h) * max_w / w));
  }
  return fmt::format(
      "<img src=\"{0}\" width=\"{1}\" height=\"{2}\" alt=\"{3}\" "
      "onerror=\"console.error('tnm qa: missing image ' + this.getAttribute('src'))\">",
      esc(file), dw, dh, esc(alt));
}

const char* kCss = R"(
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,Helvetica,Arial,sans-serif;margin:0;color:#1d2329;background:#f6f7f9}
main{max-width:1280px;margin:0 auto;padding:0 24px 48px}
header.status{padding:18px 24px;color:#fff}
header.pass{background:#1e7d3a} header.fail{background:#b3261e}
header h1{margin:0;font-size:34px;letter-spacing:.04em}
header p{margin:6px 0 0;font-size:16px}
.meta{color:#56606b;margin:14px 0}
h2{margin:32px 0 10px;padding-bottom:4px;border-bottom:2px solid #d6dbe1;font-size:22px}
h3{margin:18px 0 8px;font-size:17px}
table{border-collapse:collapse;background:#fff;margin:6px 0 12px;font-size:14px}
th,td{border:1px solid #d6dbe1;padding:4px 8px;text-align:right;vertical-align:top}
th{background:#eef1f4;text-align:center}
td.l,th.l{text-align:left}
.r-pass{color:#1e7d3a;font-weight:600} .r-fail{color:#b3261e;font-weight:700} .r-warn{color:#9a6700;font-weight:600}
tr.fail td{background:#fdecea} tr.warn td{background:#fff8e1}
figure{margin:12px 0 20px;background:#fff;padding:8px;border:1px solid #d6dbe1;display:inline-block;max-width:100%}
figure img{max-width:100%;height:auto;display:block}
figcaption{font-size:14px;color:#56606b;margin-top:6px;max-width:1200px}
.hist{display:flex;flex-wrap:wrap;gap:10px}
.hist figure{margin:0}
.legend span{display:inline-block;margin-right:14px}
.sw{display:inline-block;width:22px;height:6px;vertical-align:middle;margin-right:4px}
code{background:#eef1f4;padding:1px 4px;border-radius:3px}
)";

std::string result_cell(std::uint64_t fails, std::uint64_t warns) {
  if (fails) return "<td class=\"l r-fail\">FAIL</td>";
  if (warns) return "<td class=\"l r-warn\">warn</td>";
  return "<td class=\"l r-pass\">pass</td>";
}

}  // namespace

std::string report_html(const QaReport& r) {
  std::ostringstream o;
  const bool pass = r.status == "PASS";
  o << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
    << "<title>tnm QA " << esc(r.job) << ": " << r.status << "</title>\n<style>" << kCss
    << "</style>\n</head>\n<body>\n";
  o << "<header class=\"status " << (pass ? "pass" : "fail") << "\"><h1>" << r.status << "</h1>";
  if (r.first_failure)
    o << "<p>First failing check: <b>" << esc(r.first_failure->check) << "</b> — "
      << esc(r.first_failure->message) << "</p>";
  else
    o << "<p>Every check passed" << (r.findings.kept().empty() ? "" : " (with warnings below)") << ".</p>";
  o << "</header>\n<main>\n";
  o << "<p class=\"meta\">Job <b>" << esc(r.job) << "</b> · store <code>" << esc(r.store) << "</code> · "
    << esc(r.crs) << " · " << r.tiles << " tile(s) · " << r.levels.size() << " level(s) · checked in "
    << num(r.seconds, 2) << " s, peak memory " << num(r.peak_rss / 1048576.0, 1) << " MiB</p>\n";

  // Checks.
  o << "<h2>Checks</h2>\n<table><tr><th class=\"l\">check</th><th class=\"l\">section</th><th "
       "class=\"l\">result</th>"
       "<th>fail</th><th>warn</th><th class=\"l\">what a finding means</th></tr>\n";
  for (const QaCheck& c : kQaChecks) {
    const auto f = r.findings.count(c.name, QaSeverity::fail), w = r.findings.count(c.name, QaSeverity::warn);
    o << "<tr><td class=\"l\"><code>" << c.name << "</code></td><td class=\"l\">" << c.section << "</td>"
      << result_cell(f, w) << "<td>" << f << "</td><td>" << w << "</td><td class=\"l\">" << esc(c.what)
      << "</td></tr>\n";
  }
  o << "</table>\n";

  // Renders.
  if (!r.renders.empty()) {
    o << "<h2>Pictures</h2>\n<p class=\"legend\">"
      << "<span><i class=\"sw\" style=\"background:rgb(20,90,220)\"></i>water (rivers, lake shores)</span>"
      << "<span><i class=\"sw\" style=\"background:rgb(150,192,238)\"></i>lake</span>"
      << "<span><i class=\"sw\" style=\"background:#000\"></i>roads</span>"
      << "<span><i class=\"sw\" style=\"background:rgb(140,0,0)\"></i>rail</span>"
      << "<span><i class=\"sw\" style=\"background:rgb(0,200,220)\"></i>coast</span>"
      << "<span><i class=\"sw\" style=\"background:rgb(150,50,170)\"></i>other networks</span>"
      << "<span><i class=\"sw\" style=\"background:rgb(230,0,30)\"></i>bridges (squares)</span>"
      << "<span><i class=\"sw\" style=\"background:rgb(255,0,200)\"></i>marked place (cross)</span></p>\n";
    for (const QaRender& rd : r.renders)
      o << "<figure>" << img(rd.file, rd.width, rd.height, rd.caption, 1200) << "<figcaption>"
        << esc(rd.caption) << "</figcaption></figure><br>\n";
  }

  // Levels.
  o << "<h2>Levels</h2>\n<p>Errors are measured at every vertex of each tile's finest level (the samples the "
       "certificate covers: terrain samples kept by construction and network vertices); a level's own "
       "vertices "
       "have error 0 and are left out of its histogram.</p>\n";
  o << "<table><tr><th>level</th><th>tolerance ε (m)</th><th>certified (m)</th><th>max error "
       "(m)</th><th>RMSE (m)"
       "</th><th>manifest max / RMSE (m)</th><th>vertices</th><th>triangles</th><th>link vertices</th>"
       "<th>samples</th><th>outside</th><th class=\"l\">largest error at</th></tr>\n";
  for (auto it = r.levels.rbegin(); it != r.levels.rend(); ++it) {
    const QaLevel& L = *it;
    const bool bad = L.max_error > L.certified + 1e-6 * std::max(1.0, L.certified);
    o << "<tr" << (bad ? " class=\"fail\"" : "") << "><td>" << L.level << "</td><td>" << num(L.tolerance)
      << "</td><td>" << num(L.certified) << "</td><td>" << num(L.max_error) << "</td><td>" << num(L.rmse)
      << "</td><td>" << num(L.manifest_max_error) << " / " << num(L.manifest_rmse) << "</td><td>"
      << L.vertices << "</td><td>" << L.triangles << "</td><td>" << L.link_vertices << "</td><td>"
      << L.samples << "</td><td>" << L.outside << "</td><td class=\"l\">"
      << (std::isnan(L.worst_x) || L.max_error == 0
              ? std::string("–")
              : fmt::format("({:.1f}, {:.1f}) tile {}", L.worst_x, L.worst_y, esc(L.worst_tile)))
      << "</td></tr>\n";
  }
  o << "</table>\n<div class=\"hist\">\n";
  for (auto it = r.levels.rbegin(); it != r.levels.rend(); ++it)
    if (!it->histogram_png.empty())
      o << "<figure>" << img(it->histogram_png, 420, 160, fmt::format("errors of level {}", it->level))
        << "<figcaption>Level " << it->level << ": sample z − surface z over ±" << num(it->tolerance, 3)
        << " m</figcaption></figure>\n";
  o << "</div>\n";

  // Topology.
  o << "<h2>Topology</h2>\n<table><tr><th class=\"l\">network</th><th class=\"l\">class</th>";
  for (auto it = r.levels.rbegin(); it != r.levels.rend(); ++it)
    o << "<th>level " << it->level << "<br>nodes / links</th>";
  o << "<th class=\"l\">equal across levels</th></tr>\n";
  for (const QaNetwork& n : r.networks) {
    o << "<tr" << (n.equal_across_levels ? "" : " class=\"fail\"") << "><td class=\"l\">" << esc(n.name)
      << "</td><td class=\"l\">" << esc(n.cls) << "</td>";
    for (auto it = n.levels.rbegin(); it != n.levels.rend(); ++it) {
      o << "<td>" << it->nodes_present << " / " << it->links_present;
      if (it->nodes_present != it->nodes || it->links_present != it->links)
        o << " <small>(of " << it->nodes << " / " << it->links << ")</small>";
      o << "</td>";
    }
    o << "<td class=\"l\">" << (n.equal_across_levels ? "yes" : "<b>no</b>") << "</td></tr>\n";
  }
  o << "</table>\n<table><tr><th class=\"l\">per level</th>";
  for (auto it = r.levels.rbegin(); it != r.levels.rend(); ++it) o << "<th>level " << it->level << "</th>";
  o << "</tr>\n";
  auto per_level_row = [&](const char* name, const std::vector<std::uint64_t>& v) {
    o << "<tr><td class=\"l\">" << name << "</td>";
    for (auto it = r.levels.rbegin(); it != r.levels.rend(); ++it) {
      const std::size_t k = static_cast<std::size_t>(it->level);
      const std::uint64_t c = k < v.size() ? v[k] : 0;
      o << "<td" << (c ? " class=\"r-fail\"" : "") << ">" << c << "</td>";
    }
    o << "</tr>\n";
  };
  per_level_row("links that are not edge paths", r.not_edge_paths);
  per_level_row("crossings of links without a node", r.crossings);
  per_level_row("self-intersections", r.self_intersections);
  per_level_row("river steps running uphill", r.hydrology.uphill_after);
  o << "</table>\n";

  // Hydrology.
  const QaHydrology& hy = r.hydrology;
  o << "<h2>Hydrology</h2>\n<table>"
    << "<tr><td class=\"l\">lake links / interior regions checked</td><td>" << hy.lake_links << " / "
    << hy.lake_regions << "</td></tr>"
    << "<tr" << (hy.lakes_not_flat ? " class=\"fail\"" : "")
    << "><td class=\"l\">lakes not flat (max deviation)</td><td>" << hy.lakes_not_flat << " ("
    << num(hy.lake_max_deviation) << " m)</td></tr>"
    << "<tr><td class=\"l\">river links (rule <code>monotone: " << esc(hy.monotone_rule)
    << "</code>, flow <code>" << esc(hy.flow) << "</code>)</td><td>" << hy.river_links << "</td></tr>"
    << "<tr><td class=\"l\">uphill steps before correction (found by construction)</td><td>"
    << hy.uphill_before << "</td></tr>"
    << "<tr" << (hy.uphill_links ? " class=\"fail\"" : "")
    << "><td class=\"l\">uphill after correction, finest level: links (largest rise)</td><td>"
    << hy.uphill_links << " (" << num(hy.uphill_max_rise) << " m)</td></tr>"
    << "<tr><td class=\"l\">corrections applied: vertices changed (largest change)</td><td>" << hy.corrections
    << " (" << num(hy.correction_max_change) << " m)</td></tr>"
    << "<tr><td class=\"l\">bridges</td><td>" << hy.bridges_total << "</td></tr>"
    << "<tr" << (hy.crossings_without_bridge ? " class=\"fail\"" : "")
    << "><td class=\"l\">roads/rail meeting rivers without a bridge</td><td>" << hy.crossings_without_bridge
    << "</td></tr></table>\n";
  if (!hy.bridges.empty()) {
    o << "<h3>Bridges</h3>\n<table><tr><th class=\"l\">tile</th><th class=\"l\">over</th><th "
         "class=\"l\">under</th>"
         "<th>x</th><th>y</th><th>deck z (m)</th><th>water z (m)</th><th>clearance (m)</th></tr>\n";
    std::size_t shown = 0;
    for (const QaBridge& b : hy.bridges) {
      if (++shown > 500) break;
      o << "<tr" << (b.deck_z < b.water_z ? " class=\"fail\"" : "") << "><td class=\"l\">" << esc(b.tile)
        << "</td><td class=\"l\">" << esc(b.upper_network) << " node " << b.upper_node
        << "</td><td class=\"l\">" << esc(b.lower_network) << " node " << b.lower_node << "</td><td>"
        << num(b.x, 1) << "</td><td>" << num(b.y, 1) << "</td><td>" << num(b.deck_z) << "</td><td>"
        << num(b.water_z) << "</td><td>" << num(b.deck_z - b.water_z) << "</td></tr>\n";
    }
    o << "</table>\n";
    if (hy.bridges.size() > 500)
      o << "<p>First 500 of " << hy.bridges_total << " bridges; all are in report.json.</p>\n";
  }

  // Borders.
  o << "<h2>Borders</h2>\n";
  if (!r.tiled) {
    o << "<p>A single-tile store: no tile borders.</p>\n";
  } else {
    std::uint64_t compared = 0, bad = 0;
    for (const QaBorder& b : r.borders) {
      compared += b.compared;
      for (const QaBorderLevel& l : b.levels) bad += l.mismatches > 0;
      bad += b.file_mismatches > 0;
    }
    o << "<p>" << r.borders.size() << " borders, " << compared
      << " shared by two tiles and compared vertex for vertex at every level (x, y and z bit-identical); "
      << "mismatches expected 0.</p>\n<table><tr><th class=\"l\">border</th><th class=\"l\">tiles</th>";
    for (auto it = r.levels.rbegin(); it != r.levels.rend(); ++it) o << "<th>level " << it->level << "</th>";
    o << "<th>vs border file</th></tr>\n";
    for (const QaBorder& b : r.borders) {
      bool row_bad = b.file_mismatches > 0;
      for (const QaBorderLevel& l : b.levels) row_bad |= l.mismatches > 0;
      o << "<tr" << (row_bad ? " class=\"fail\"" : "") << "><td class=\"l\">" << esc(b.name)
        << "</td><td class=\"l\">";
      for (std::size_t i = 0; i < b.tiles.size(); ++i) o << (i ? ", " : "") << esc(b.tiles[i]);
      o << "</td>";
      if (!b.compared) {
        o << "<td class=\"l\" colspan=\"" << r.levels.size() << "\">" << esc(b.note) << "</td>";
      } else {
        for (auto it = b.levels.rbegin(); it != b.levels.rend(); ++it)
          o << "<td" << (it->mismatches ? " class=\"r-fail\"" : "") << ">" << it->mismatches << " <small>("
            << it->vertices_a << ")</small></td>";
        for (std::size_t k = b.levels.size(); k < r.levels.size(); ++k) o << "<td>–</td>";
      }
      o << "<td" << (b.file_mismatches ? " class=\"r-fail\"" : "") << ">" << b.file_mismatches
        << "</td></tr>\n";
    }
    o << "</table>\n<p><small>Cells: mismatching vertices (vertices on the line).</small></p>\n";
  }

  // Input.
  const QaInput& in = r.input;
  o << "<h2>Input</h2>\n<table>"
    << "<tr><td class=\"l\">raster cells over the domain</td><td>" << in.cells << "</td></tr>"
    << "<tr><td class=\"l\">terrain samples read</td><td>" << in.samples_read << "</td></tr>"
    << "<tr><td class=\"l\">points in the store (samples kept + network vertices)</td><td>"
    << in.samples_in_store << "</td></tr>"
    << "<tr><td class=\"l\">nodata skipped</td><td>" << in.nodata << "</td></tr>"
    << "<tr><td class=\"l\">duplicates dropped</td><td>" << in.duplicates << "</td></tr>"
    << "<tr><td class=\"l\">dropped near networks (snap)</td><td>" << in.snapped << "</td></tr>"
    << "<tr><td class=\"l\">set to a lake level / dropped inside lakes</td><td>" << in.lake_set << " / "
    << in.lake_dropped << "</td></tr>"
    << "<tr><td class=\"l\">outliers</td><td>"
    << (in.outliers ? std::to_string(*in.outliers) : "not recorded") << "</td></tr></table>\n";
  if (!in.input_json)
    o << "<p><small>No <code>qa/input.json</code> in the store: skipped samples and features are not "
         "recorded "
         "beyond the counts above.</small></p>\n";
  if (!in.skipped.empty()) {
    o << "<h3>Samples skipped</h3>\n<table><tr><th class=\"l\">reason</th><th>count</th><th>first "
         "at</th></tr>\n";
    for (const QaSkipped& s : in.skipped)
      o << "<tr><td class=\"l\">" << esc(s.reason) << "</td><td>" << s.count << "</td><td>"
        << (s.first ? fmt::format("({:.1f}, {:.1f})", s.first->first, s.first->second) : std::string("–"))
        << "</td></tr>\n";
    o << "</table>\n";
  }
  if (!in.features_skipped.empty()) {
    o << "<h3>Features skipped by the bad-data policy</h3>\n<table><tr><th class=\"l\">network</th><th "
         "class=\"l\">"
         "layer</th><th>feature</th><th class=\"l\">reason</th><th>x</th><th>y</th></tr>\n";
    for (const QaSkippedFeature& f : in.features_skipped)
      o << "<tr><td class=\"l\">" << esc(f.network) << "</td><td class=\"l\">" << esc(f.layer) << "</td><td>"
        << f.feature << "</td><td class=\"l\">" << esc(f.reason) << "</td><td>" << num(f.x, 1) << "</td><td>"
        << num(f.y, 1) << "</td></tr>\n";
    o << "</table>\n";
  }
  if (!in.warnings.empty()) {
    o << "<h3>Construction warnings (" << in.warnings_total << ")</h3>\n<table>";
    for (const std::string& w : in.warnings) o << "<tr><td class=\"l\">" << esc(w) << "</td></tr>";
    o << "</table>\n";
  }

  // Findings.
  const auto kept = r.findings.kept();
  o << "<h2>Findings</h2>\n";
  if (kept.empty()) {
    o << "<p>None.</p>\n";
  } else {
    o << "<table><tr><th class=\"l\">check</th><th class=\"l\">severity</th><th "
         "class=\"l\">tile</th><th>level</th>"
         "<th class=\"l\">network / link</th><th>x</th><th>y</th><th class=\"l\">finding</th></tr>\n";
    for (const QaFinding& f : kept) {
      const char* sev = to_string(f.severity);
      std::string where = esc(f.network);
      if (f.link >= 0) where += fmt::format(" link {}", f.link);
      if (f.feature >= 0) where += fmt::format(" (feature {})", f.feature);
      if (!f.border.empty()) where += fmt::format("{}border {}", where.empty() ? "" : " ", esc(f.border));
      o << "<tr class=\"" << sev << "\"><td class=\"l\"><code>" << esc(f.check)
        << "</code></td><td class=\"l\">" << sev << "</td><td class=\"l\">" << esc(f.tile) << "</td><td>"
        << (f.level >= 0 ? std::to_string(f.level) : "") << "</td><td class=\"l\">" << where << "</td><td>"
        << (f.has_xy() ? num(f.x, 1) : "") << "</td><td>" << (f.has_xy() ? num(f.y, 1) : "")
        << "</td><td class=\"l\">" << esc(f.message) << "</td></tr>\n";
    }
    o << "</table>\n";
    o << "<p><small>At most the first findings of each check are listed here and in report.json; the counts "
         "in the "
         "checks table are complete.</small></p>\n";
  }
  o << "</main>\n</body>\n</html>\n";
  return o.str();
}

}  // namespace tnm
