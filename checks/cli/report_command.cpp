// `shoal report`: the main job (checks/report/report.h, docs/report.md). Each stage is a call of
// checks/commands, its output written to out/logs/<stage>.log.
#include <chrono>
#include <iomanip>
#include <iostream>
#include <thread>
#include <tuple>

#include "checks/cli/commands.h"
#include "checks/cli/interrupt.h"
#include "checks/cli/parse.h"
#include "checks/report/report.h"
#include "core/common/validate.h"
#include "core/io/output_folder.h"
#include "core/sim/scenario.h"

namespace shoal::cli {

Action AddReportCommand(CLI::App& app) {
  struct Options {
    report::ReportOptions report;
    bool full = false, no_worst_case = false;
    int threads = 0;
    std::string tune_k, tune_n, tune_delta;  // LO,HI; not given: ReportOptions's
  };
  auto o = std::make_shared<Options>();
  report::ReportOptions& r = o->report;
  CLI::App* cmd = app.add_subcommand("report",
                                     "The main job: simulate, certify, worst case, geometry and "
                                     "tune S3, then compare the thesis's gains "
                                     "with the tuned gains in OUT/report.md");
  cmd->add_option("--out", r.out, "Output folder (report.md, report.json and every stage's files)");
  cmd->add_flag("--full", o->full,
                "The heavier configuration: a wider tune box, more refinement, 4 Ipopt starts");
  cmd->add_option("--scenario", r.scenario, "The mission (built-in id or YAML file)");
  cmd->add_option("--realism", r.realism, "The Ch. 6 scenario, simulated when it is built in");
  cmd->add_option(
      "--threads", o->threads,
      "Threads of the tune stage (0: the hardware's; the result does not depend on it)");
  auto range = [](const tune::Range& x) { return FormatValue(x.lo) + "," + FormatValue(x.hi); };
  cmd->add_option("--tune-k", o->tune_k, "Tune box: range of k, LO,HI")
      ->default_str(range(r.tune_k));
  cmd->add_option("--tune-n", o->tune_n, "Tune box: range of n, LO,HI")
      ->default_str(range(r.tune_n));
  cmd->add_option("--tune-delta", o->tune_delta, "Tune box: range of delta, LO,HI")
      ->default_str(range(r.tune_delta));
  cmd->add_option("--tune-divisions", r.tune_divisions,
                  "Tune: boxes per dimension of the coarse grid");
  cmd->add_option("--tune-refinements", r.tune_refinements, "Tune: refinement rounds");
  cmd->add_option("--worst-starts", r.worst_starts, "Worst case: Ipopt starts");
  cmd->add_option("--worst-iterations", r.worst_iterations,
                  "Worst case: Ipopt iterations per start");
  cmd->add_option("--worst-intervals", r.worst_intervals, "Worst case: pieces of the signal");
  cmd->add_flag("--no-worst-case", o->no_worst_case, "Skip the worst-case stages");
  return [o, cmd] {
    report::ReportOptions options = o->report;
    for (auto [text, option, target] :
         {std::tuple{&o->tune_k, "--tune-k", &options.tune_k},
          std::tuple{&o->tune_n, "--tune-n", &options.tune_n},
          std::tuple{&o->tune_delta, "--tune-delta", &options.tune_delta}}) {
      if (text->empty()) continue;
      const auto [lo, hi] = ParsePair(option, *text, "LO,HI");
      *target = {lo, hi};
    }
    if (o->full) {
      // --full sets the heavier box and search; options given explicitly still win.
      report::ReportOptions full = report::ReportOptions::WithFull(options);
      auto keep = [&](const char* flag, auto member) {
        if (cmd->count(flag) > 0) full.*member = options.*member;
      };
      keep("--tune-k", &report::ReportOptions::tune_k);
      keep("--tune-n", &report::ReportOptions::tune_n);
      keep("--tune-delta", &report::ReportOptions::tune_delta);
      keep("--tune-divisions", &report::ReportOptions::tune_divisions);
      keep("--tune-refinements", &report::ReportOptions::tune_refinements);
      keep("--worst-starts", &report::ReportOptions::worst_starts);
      keep("--worst-iterations", &report::ReportOptions::worst_iterations);
      options = full;
    }
    options.worst_case = !o->no_worst_case;
    if (o->threads < 0)
      ThrowParameterError("--threads", std::to_string(o->threads),
                          "must be >= 1 (0: the hardware's)");
    options.threads = o->threads > 0
                          ? o->threads
                          : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    if (options.out.empty()) ThrowParameterError("--out", "\"\"", "must name a folder");
    // One report at a time per folder. Each stage is a command whose folder is replaced as a
    // whole; report.md and report.json are removed first and written last, so they always
    // describe the stage folders beside them.
    const io::FolderLock lock(options.out, "--out");
    for (const BuiltinScenarioInfo& info : ListBuiltinScenarios()) {
      if (info.id == options.realism || info.name == options.realism)
        options.realism_available = true;
    }
    const auto start = std::chrono::steady_clock::now();
    auto seconds = [&] {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    };
    std::vector<std::string> files;
    try {
      files = report::RunReport(
          options, report::StageLogRunner{SearchInterruptFlag(), InterruptDuringSearch},
          [&](const report::Stage& s, int i, int n) {
            std::cerr << std::fixed << std::setprecision(1) << "report: [" << seconds() << " s] "
                      << (i + 1) << "/" << n << " " << s.title << "\n";
            std::cerr.unsetf(std::ios::fixed);
          });
    } catch (const report::StageError& e) {
      std::cerr << e.what() << "\n";
      return e.exit_code();
    }
    if (!options.realism_available) {
      std::cout << "report: " << options.realism
                << " is not a built-in scenario of this build: skipped (said in the report)\n";
    }
    std::cout << "report: wrote " << files[0] << " and " << files[1] << " in "
              << std::setprecision(3) << seconds() << " s\n";
    return 0;
  };
}

}  // namespace shoal::cli
