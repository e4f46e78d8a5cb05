#pragma once
/// @file
/// The main job (`shoal report`, `make demo`): on the thesis's five-vehicle MORPH mission (S3)
/// it simulates, certifies, searches the worst case, checks the geometry and tunes, then runs the
/// same checks on the tuned scenario and writes `report.md` with a table per stage, every figure,
/// and the thesis's gains against the tuned gains side by side (docs/report.md).
///
/// Each stage is a library call of checks/commands (the one a `shoal` command makes: the same
/// code, the same files), with the command line a user would type for it; a StageRunner runs it
/// and writes the stage's files under the output folder and its printed output to a log. The report
/// is then read back from those files only (summary.json, certificates, worst.json, geometry.json,
/// tune.json), so every number in it can be traced to a file beside it. It contains no wall times
/// and no absolute paths beyond the ones given: for the same options and build it is the same
/// bytes.

#include <atomic>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "checks/commands/commands.h"

namespace shoal::report {

/// What the report runs. The defaults are the quick configuration of `make demo` (well under a
/// minute on 2 cores); WithFull() is `make demo FULL=1` / `shoal report --full`.
struct ReportOptions {
  std::string out{"out"};         ///< output folder; report.md is written here
  std::string scenario{"S3"};     ///< the mission (built-in id or a YAML file)
  std::string realism{"S4"};      ///< the Ch. 6 scenario, simulated when built in
  bool realism_available{false};  ///< whether `realism` is a built-in scenario of this build
  bool full{false};               ///< the heavier configuration (recorded in the report)
  int threads{1};                 ///< threads of the tune stage (the result does not depend on it)
  // The tune stage: a box of (k, n, delta) for the first vehicle (the leader of S3).
  tune::Range tune_k{0.6, 0.604};
  tune::Range tune_n{4.98, 5.02};
  tune::Range tune_delta{-0.0201, -0.0199};
  int tune_divisions{1};
  int tune_refinements{1};
  // The worst-case stage: Ipopt on the leader, |d_tilde| <= bound, iteration-limited (not
  // time-limited) so that it is repeatable; the time-budgeted random search is left out.
  int worst_starts{2};
  int worst_iterations{30};
  int worst_intervals{40};
  double worst_bound{0.02};
  bool worst_case{true};  ///< false: skip the worst-case stages (a line in the report says so)

  /// The `--full` configuration: a wider tune box with more refinement, 4 Ipopt starts of up to
  /// 100 iterations.
  static ReportOptions WithFull(ReportOptions base);
};

/// One stage: a library call, the `shoal` command line that makes the same call, and where its
/// log goes.
struct Stage {
  std::string name;   ///< e.g. "certify-S3"
  std::string title;  ///< one line for the progress output
  /// The request's CommandLine() (without the program name), e.g. {"certify", "S3", "--all",
  /// "--out", "out/S3/certificates"}: listed in the report, for a user to reproduce the stage.
  std::vector<std::string> args;
  std::string log;  ///< the stage's printed output (written by the runner)
  /// The call (commands::RunSimulate, RunCertify, ... on the stage's request); returns its exit
  /// code and may throw as the commands do.
  std::function<int(const commands::CommandIo&)> run;
};

/// Runs a stage and returns its exit code.
using StageRunner = std::function<int(const Stage& stage)>;

/// The default runner: the stage's call, with what it prints (summary and diagnostics) written to
/// stage.log and no progress line; what it throws becomes the tool's exit code and message in the
/// log (commands::RunGuarded). `interrupt` and `around_search` are passed to the call
/// (commands::CommandIo): the tool's Ctrl-C handling of the tune stage's search.
/// @throws StageError when the log cannot be written.
struct StageLogRunner {
  const std::atomic<bool>* interrupt{nullptr};
  std::function<void(bool searching)> around_search{};
  int operator()(const Stage& stage) const;
};
/// StageLogRunner{} (no interruption).
int RunStageToLog(const Stage& stage);

/// The exit code of a stage stopped by Ctrl-C (a tune search interrupted at a candidate boundary:
/// its folder holds the partial report).
inline constexpr int kInterruptedExitCode = 130;

/// A stage exited non-zero or a stage's output is missing or malformed: names the stage, its
/// command line, the exit code and the last lines of its log. exit_code() is what the tool
/// returns: kInterruptedExitCode when a stage was interrupted, else 1.
class StageError : public std::runtime_error {
 public:
  explicit StageError(const std::string& what, int exit_code = 1)
      : std::runtime_error(what), exit_code_(exit_code) {}
  [[nodiscard]] int exit_code() const { return exit_code_; }

 private:
  int exit_code_;
};

/// The stages in order, for these options.
std::vector<Stage> PlanStages(const ReportOptions& options);

struct ReportText {
  std::string markdown;  ///< report.md
  std::string json;      ///< report.json: the comparison in numbers (full precision)
};

/// Reads the stages' outputs under options.out and formats the report (deterministic).
/// @throws StageError naming the file when an output is missing or malformed.
ReportText FormatReport(const ReportOptions& options);

/// Runs every stage with `run`, stopping at the first that fails (StageError; a stage that exits
/// with kInterruptedExitCode stops the report with that code and a message saying so), then writes
/// out/report.md and out/report.json atomically. A report.md from an earlier run is removed first,
/// so a failed run never leaves a stale report. Returns the files written.
/// @throws StageError as above.
std::vector<std::string> RunReport(
    const ReportOptions& options, const StageRunner& run = RunStageToLog,
    const std::function<void(const Stage&, int index, int count)>& before = {});

}  // namespace shoal::report
