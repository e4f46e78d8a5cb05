#pragma once
/// @file
/// What each long `shoal` command does, as a library call (issue 17, part 5): load the scenario,
/// run the work, write the command's files into its output folder (staged and replaced as a
/// whole, checks/io/output_folder.h), print its summary, and return its exit code. The CLI
/// (checks/cli) parses options into one of these requests and calls the function; `shoal report`
/// (checks/report) builds the requests itself and calls the same functions, so the report and
/// a user typing the commands run the same code, and a library user can do what either does.
///
/// Each request holds what the command's options hold, typed, its defaults the tool's;
/// `CommandLine()` gives the `shoal` command line that makes the same request (the report lists
/// them; a per-vehicle geometry bound left NaN, to fall back, is an empty item of
/// `--vehicle-bounds`, and geometry reads no InputBounds::w). A call leaves the format of `io.out`
/// and `io.err` as it found it.
///
/// Exit codes as the tool's: 0 success, 1 a check or run failed. Bad input throws ParameterError
/// (the tool's exit 2), a file that cannot be written io::FileError; `RunGuarded` maps both to the
/// tool's codes and messages.

#include <atomic>
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "checks/certify/certify.h"
#include "checks/geometry/analysis.h"
#include "checks/tune/scenario_tune.h"
#include "checks/worst_case/report.h"
#include "core/io/outputs.h"
#include "core/sim/scenario.h"

namespace shoal::commands {

/// Where a command writes and what may stop it.
struct CommandIo {
  std::ostream* out{nullptr};  ///< the summary (the tool's standard output); required
  std::ostream* err{nullptr};  ///< diagnostics and the progress line (standard error); required
  /// Draw the progress line of the long commands on `err` (checks/commands/progress.h).
  bool progress{true};
  /// Set asynchronously (Ctrl-C) to stop a tune search at a candidate boundary; may be null.
  const std::atomic<bool>* interrupt{nullptr};
  /// Called with true just before a tune search and with false just after it (also when it
  /// throws), after the output folder exists: the tool installs its Ctrl-C handler there, so that
  /// the handler it replaces is the folder's clean-up. May be empty.
  std::function<void(bool searching)> around_search{};
};

/// The scenario a command works on, and where its files go.
struct ScenarioSource {
  std::string scenario;                ///< a built-in id or name, or a YAML file
  std::vector<std::string> overrides;  ///< `--set key=value`, in order
  std::string out;                     ///< the output (folder or file); empty: the default
};

/// `shoal simulate`.
struct SimulateRequest : ScenarioSource {
  double theta{0.5};        ///< theta of (4.16)-(4.17) for the monitors
  std::string certificate;  ///< a Prop. 4.2 certificate the monitors check the run against
  double certificate_from{0.0};
  bool monitors{true};
  long max_steps{Scenario{}.max_steps};
  std::optional<io::FigureSet> figures;  ///< empty: io::DefaultFigureSet
  bool print_scenario{false};            ///< write the complete scenario as YAML and stop
  [[nodiscard]] std::vector<std::string> CommandLine() const;
};
/// Simulates, writes timeseries.csv, summary.json, the figures and the monitors' files.
/// 1 when the run diverged or a range-only follower's localisation was degenerate too often.
int RunSimulate(const SimulateRequest& request, const CommandIo& io);

/// `shoal certify`.
struct CertifyCommandRequest : ScenarioSource {
  /// The tool's default threads: 0, the hardware's (CertifyRequest's own default is 1).
  CertifyCommandRequest() { certify.threads = 0; }
  checks::CertifyRequest certify;
  [[nodiscard]] std::vector<std::string> CommandLine() const;
};
/// Certifies, writes one certificate file (or, with `all`, a folder of them) and prints each.
/// 1 when a certificate does not pass.
int RunCertify(const CertifyCommandRequest& request, const CommandIo& io);

/// `shoal worst-case`. The window and the signal default by the vehicle's role
/// (ResolveWorstCaseDefaults).
struct WorstCaseCommandRequest : ScenarioSource {
  /// The tool's defaults: no time limit (budget_s 0), 256 screened signals, the hardware's
  /// threads.
  WorstCaseCommandRequest();
  checks::WorstCaseRequest search;  ///< config.start/horizon/intervals/signal: see below
  /// Not given: 60 s from t = 60 s in 40 pieces for a leader, 30 s from 70 s in 10 for a follower
  /// (its gradients cost one AutoDiff pass per 16 parameters).
  std::optional<double> start, horizon;
  std::optional<int> intervals;
  /// Not given: estimate-error for a leader, current for a follower, none for a follower with a
  /// manoeuvre.
  std::optional<PerturbationSchedule::Kind> signal;
  [[nodiscard]] std::vector<std::string> CommandLine() const;
};
/// The request's config with the defaults above resolved for `scenario`.
checks::WorstCaseConfig ResolveWorstCaseDefaults(const Scenario& scenario,
                                                 const WorstCaseCommandRequest& request);
/// Searches, writes worst.json and its files, prints the search and the sandwich. 1 when the worst
/// signal found breaks the certificate (a counterexample).
int RunWorstCase(const WorstCaseCommandRequest& request, const CommandIo& io);

/// `shoal geometry`.
struct GeometryCommandRequest : ScenarioSource {
  geometry::GeometryOptions options;
  [[nodiscard]] std::vector<std::string> CommandLine() const;
};
/// Simulates, analyses, writes geometry.json and its figures, prints the report.
int RunGeometry(const GeometryCommandRequest& request, const CommandIo& io);

/// `shoal tune`.
struct TuneCommandRequest : ScenarioSource {
  tune::ScenarioTuneOptions options;  ///< threads: in [1, 256]
  [[nodiscard]] std::vector<std::string> CommandLine() const;
};
/// Tunes, writes tune.json and, when a box is chosen, certificate.json and tuned-scenario.yaml.
/// Under MPI, rank 0 alone writes. Returns ScenarioTuneResult::code.
int RunTune(const TuneCommandRequest& request, const CommandIo& io);

/// Runs `command` and maps what it throws to the tool's exit codes, printing the tool's message
/// on `err`: ParameterError (bad input) "shoal: error: ...", exit 2; any other exception
/// "shoal: internal error: ...", exit 3.
int RunGuarded(const std::function<int()>& command, std::ostream& err);

}  // namespace shoal::commands
