// `shoal soak`: the fault-injection soak of issue 9 (checks/soak/soak.h, docs/soak.md).
#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "checks/cli/commands.h"
#include "checks/cli/parse.h"
#include "checks/soak/soak.h"
#include "core/common/validate.h"
#include "core/io/output_folder.h"

namespace shoal::cli {

namespace {

std::vector<std::string> SplitList(const std::string& text) {
  std::vector<std::string> out;
  std::size_t begin = 0;
  while (begin <= text.size()) {
    const std::size_t comma = text.find(',', begin);
    const std::size_t end = comma == std::string::npos ? text.size() : comma;
    out.push_back(text.substr(begin, end - begin));
    if (comma == std::string::npos) break;
    begin = comma + 1;
  }
  return out;
}

// "KIND=L1,L2,..." -> one fault level per number.
std::vector<soak::FaultLevel> ParseFault(const std::string& text) {
  const std::string form = "KIND=LEVEL[,LEVEL...], e.g. loss=0.1,0.2 or dropout=60";
  const auto [name, list] = ParseAssignment("--fault", text, form);
  const soak::FaultKind kind = soak::ParseFaultKind(name, "--fault");
  std::vector<soak::FaultLevel> out;
  for (const double x : ParseList("--fault", text, list, form)) {
    const soak::FaultLevel level{kind, x};
    soak::ValidateFaultLevel(level, "--fault");
    out.push_back(level);
  }
  return out;
}

}  // namespace

Action AddSoakCommand(CLI::App& app) {
  struct Options {
    std::string out{"out/soak"};
    bool short_run = false;
    int seeds = 0;
    std::string base_seed = "1";
    int threads = 0;
    double duration = NAN;
    double threshold_floor = NAN, threshold_factor = NAN, hold_cycles = NAN;
    std::vector<std::string> formations, faults;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("soak",
                                     "Fault-injection soak: S4, S4-morph and S3 under loss, "
                                     "outliers, dropouts, bias and current steps and a "
                                     "leader stop (docs/soak.md)");
  cmd->add_option("--out", o->out,
                  "Output folder for soak.json, soak.md, soak.svg (default out/soak)");
  cmd->add_flag("--short", o->short_run,
                "S4 only, one seed, 300 s runs, fewer levels: a few seconds");
  CLI::Option* seeds =
      cmd->add_option("--seeds", o->seeds, "Runs per fault level (default 10; --short 1)");
  CLI::Option* base_seed = cmd->add_option(
      "--seed", o->base_seed,
      "Base seed, in [0, 2^53]: run j uses realism.seed = RunSeed(SEED, j), listed in soak.json");
  cmd->add_option("--threads", o->threads,
                  "Threads (0: the hardware's; the result does not depend on it)");
  cmd->add_option("--formation", o->formations,
                  "S4, S4-morph or S3 (repeatable or comma-separated; default all)");
  cmd->add_option("--fault", o->faults,
                  "KIND=LEVEL[,LEVEL...] replacing the default levels (repeatable); kinds: loss, "
                  "outliers, dropout, "
                  "compass-bias, current-step, leader-stop, combined");
  cmd->add_option("--duration", o->duration,
                  "Truncate every run to this many seconds (0 = the whole mission)");
  cmd->add_option("--threshold-floor", o->threshold_floor,
                  "Recovery threshold floor (m; default 1)");
  cmd->add_option("--threshold-factor", o->threshold_factor,
                  "Recovery threshold: factor on the baseline peak (default 1.5)");
  cmd->add_option("--hold-cycles", o->hold_cycles,
                  "Recovered once under the threshold this many TDMA cycles (default 1)");
  return [o, seeds, base_seed] {
    soak::SoakOptions options = o->short_run ? soak::ShortSoakOptions() : soak::FullSoakOptions();
    if (seeds->count() > 0) options.seeds = o->seeds;
    if (base_seed->count() > 0) {
      options.base_seed = ParseSeed("--seed", o->base_seed);
    }
    options.threads = o->threads;
    if (!std::isnan(o->duration)) options.duration = o->duration;
    if (!std::isnan(o->threshold_floor)) options.threshold_floor = o->threshold_floor;
    if (!std::isnan(o->threshold_factor)) options.threshold_factor = o->threshold_factor;
    if (!std::isnan(o->hold_cycles)) options.recovery_hold_cycles = o->hold_cycles;
    if (!o->formations.empty()) {
      options.formations.clear();
      for (const std::string& item : o->formations) {
        for (const std::string& key : SplitList(item)) options.formations.push_back(key);
      }
    }
    if (!o->faults.empty()) {
      options.faults.clear();
      for (const std::string& text : o->faults) {
        for (const soak::FaultLevel& level : ParseFault(text)) options.faults.push_back(level);
      }
    }
    soak::ValidateSoakOptions(options);
    io::OutputFolder folder(
        o->out, "soak");  // locked and staged before the runs; replaced as a whole below
    const auto start = std::chrono::steady_clock::now();
    const soak::SoakReport report = soak::RunSoak(options);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::vector<std::string> files = soak::WriteSoakOutputs(report, folder.staging());
    folder.Commit();
    for (std::string& f : files) f = folder.Final(f);
    std::cout << soak::FormatSoakMarkdown(report) << "\n"
              << report.runs << " runs in " << seconds << " s\n";
    for (const std::string& f : files) std::cout << "wrote " << f << "\n";
    return report.acceptance.passed ? 0 : 1;
  };
}

}  // namespace shoal::cli
