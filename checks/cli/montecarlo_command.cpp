// `shoal montecarlo`: seeded Monte Carlo over the Ch. 6 realism (checks/montecarlo/montecarlo.h,
// docs/montecarlo.md).
#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>

#include "checks/cli/commands.h"
#include "checks/cli/parse.h"
#include "checks/commands/progress.h"
#include "checks/montecarlo/montecarlo.h"
#include "checks/parallel/mpi_shard.h"
#include "core/common/validate.h"
#include "core/io/atomic_file.h"
#include "core/io/output_folder.h"
#include "core/io/scenario_yaml.h"

namespace shoal::cli {

namespace {

// A decimal integer, all of the text.

}  // namespace

Action AddMonteCarloCommand(CLI::App& app) {
  struct Options {
    std::string scenario, out, seed = "1";
    std::vector<std::string> overrides;
    int runs = 50, threads = 0;
    double transient = 120.0, confidence = 0.95, loss = NAN, outliers = NAN;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "montecarlo",
      "Monte Carlo over the seeded noise and loss draws of a sea-trial scenario (S4-S6)");
  cmd->add_option("scenario", o->scenario,
                  "Built-in id or name with realism (S4, S5, S6, S4-morph, ...), or a YAML file")
      ->required();
  cmd->add_option("--runs", o->runs, "Number of runs (>= 2; default 50)");
  cmd->add_option("--seed", o->seed,
                  "Base seed, in [0, 2^53]: run i uses realism.seed = RunSeed(BASE, i)");
  cmd->add_option("--transient", o->transient, "Metrics from this time on (s; default 120)");
  cmd->add_option("--confidence", o->confidence,
                  "Confidence level of the intervals of the mean (default 0.95)");
  cmd->add_option("--loss", o->loss, "Shortcut: realism.acoustic.loss_probability, in [0, 1]");
  cmd->add_option("--outliers", o->outliers,
                  "Shortcut: every vehicle's USBL and range outlier probability, in [0, 1]");
  cmd->add_option("--threads", o->threads,
                  "Threads per process (0: the hardware's; the result does not depend on it)");
  cmd->add_option("--out", o->out, "Output folder (default: out/<scenario name>/montecarlo)");
  cmd->add_option("--set", o->overrides,
                  "Override a scenario field, e.g. --set duration=200 (repeatable)");
  return [o] {
    montecarlo::MonteCarloOptions options;
    options.runs = o->runs;
    options.base_seed = ParseSeed("--seed", o->seed);
    options.transient = o->transient;
    options.confidence = o->confidence;
    options.threads = o->threads;
    if (!std::isnan(o->loss)) options.loss = o->loss;
    if (!std::isnan(o->outliers)) options.outliers = o->outliers;
    montecarlo::ValidateOptions(options);
    const Scenario scenario =
        montecarlo::PrepareScenario(io::LoadScenario(o->scenario, o->overrides), options);

    const bool root = parallel::IsRoot();
    const std::string dir = o->out.empty() ? "out/" + scenario.name + "/montecarlo" : o->out;
    std::optional<io::OutputFolder> folder;  // rank 0 writes: locked and staged before the runs
    std::string folder_error;
    if (root) {
      try {
        folder.emplace(dir, "montecarlo");
      } catch (const std::exception& e) {  // any error: every rank must hear of it
        folder_error = e.what();
      }
    }
    // Every rank stops when rank 0 cannot write (a collective call: no rank waits for the others).
    if (parallel::AnyRank(!folder_error.empty())) {
      if (root) throw io::FileError(folder_error);
      return 2;
    }
    if (root && parallel::Size() > 1) {
      std::cout << "montecarlo: " << parallel::Size() << " MPI ranks x " << options.threads
                << " thread(s)\n";
    }
    const auto start = std::chrono::steady_clock::now();
    commands::ProgressLine bar("montecarlo");
    const montecarlo::MonteCarloResult result =
        montecarlo::RunMonteCarlo(scenario, options, [&](int done, int total) {
          if (root) bar.Count(done, total, parallel::Size() > 1 ? "runs on rank 0" : "runs");
        });
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!root) return 0;
    const std::vector<std::string> files = montecarlo::WriteOutputs(result, folder->staging());
    folder->Commit();
    std::cout << scenario.name << ": " << options.runs << " runs of " << result.duration << " s in "
              << std::setprecision(3) << seconds << " s (" << result.diverged_runs
              << " diverged)\n";
    for (const montecarlo::VehicleStatistics& v : result.vehicles) {
      const montecarlo::Statistics& s = v.rms_e;
      if (s.count == 0) continue;
      std::cout << std::fixed << std::setprecision(3) << "  " << v.name << ": RMS |e| on straights "
                << s.mean << " m [" << s.ci_low << ", " << s.ci_high << "], peak |e| "
                << v.peak_e.mean << " m (max " << v.peak_e.max << ")\n";
      std::cout.unsetf(std::ios::fixed);
    }
    std::cout << "wrote " << files.size() << " files to " << dir << "/\n";
    return result.diverged_runs > 0 ? 1 : 0;
  };
}

}  // namespace shoal::cli
