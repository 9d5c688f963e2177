#include "app/cmd_qa.hpp"

#include <fmt/format.h>

#include <iostream>

#include "core/timer.hpp"
#include "qa/run_qa.hpp"

namespace tnm {
namespace {

struct QaArgs {
  std::string store;
  std::string output;
  bool no_render = false;
  int size = 1200;
  std::size_t max_findings = 200;
};
QaArgs qa_args;

}  // namespace

void register_qa(CLI::App& app) {
  auto* qa =
      app.add_subcommand("qa", "Check a store's consistency: report.json, report.html and PNG renders");
  qa->add_option("store", qa_args.store, "store directory")->required();
  qa->add_option("-o,--output", qa_args.output, "output directory (created)")->required();
  qa->add_flag("--no-render", qa_args.no_render, "skip the renders (checks and histograms only)");
  qa->add_option("--size", qa_args.size, "width of the whole-domain renders (pixels)")
      ->check(CLI::Range(64, 8192));
  qa->add_option("--max-findings", qa_args.max_findings, "findings listed per check (all are counted)");
}

int run_qa() {
  Timer t;
  QaOptions opt;
  opt.store = qa_args.store;
  opt.out = qa_args.output;
  opt.renders = !qa_args.no_render;
  opt.render_width = qa_args.size;
  opt.keep_per_check = qa_args.max_findings;
  const QaReport r = run_qa(opt);
  std::cout << status_line(r) << "\n";
  for (const QaCheck& c : kQaChecks) {
    const auto fails = r.findings.count(c.name, QaSeverity::fail),
               warns = r.findings.count(c.name, QaSeverity::warn);
    if (fails || warns) std::cout << fmt::format("  {:<24} {} fail, {} warn\n", c.name, fails, warns);
  }
  std::cout << fmt::format(
      "tnm qa: {} tile(s), {} level(s) checked in {:.2f} s, peak memory {:.1f} MiB; report in {}\n", r.tiles,
      r.levels.size(), t.seconds(), peak_rss_bytes() / 1048576.0,
      (std::filesystem::path(qa_args.output) / "report.html").string());
  return r.status == "PASS" ? 0 : 1;
}

}  // namespace tnm
