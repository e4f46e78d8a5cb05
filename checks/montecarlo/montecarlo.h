#pragma once
/// @file
/// Monte Carlo over the seeded noise and loss draws of the Ch. 6 realism (S4-S6 and their
/// five-vehicle variants, docs/montecarlo.md): `runs` simulations of one scenario that differ only
/// in realism.seed, and per vehicle the statistics of its error metrics over the runs: mean,
/// standard deviation, a Student-t confidence interval of the mean, median and 5%/95% quantiles.
///
/// Run i uses realism.seed = RunSeed(base_seed, i). The runs are evaluated on `threads` threads
/// and, under an MPI launcher, sharded over the ranks (run i on rank i mod N,
/// checks/parallel/mpi_shard.h); every result lands in its run's slot, so the result does not
/// depend on the thread or rank count.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/comms/random.h"
#include "core/sim/scenario.h"
#include "core/sim/simulation.h"

namespace shoal::montecarlo {

// ---------------------------------------------------------------------------------------------
// Statistics

/// The quantile of Student's t distribution with `dof` degrees of freedom: t such that
/// P(T <= t) = p, in double precision (Boost.Math's students_t_distribution; p >= 1/2 as
/// -t(1 - p), which is exact there, so t(1 - p) = -t(p) and small p keep full precision).
/// Tested against a 40-digit table.
/// @throws ParameterError unless 0 < p < 1 and dof >= 1.
double StudentTQuantile(double p, double dof);

/// P(T <= t) for Student's t with `dof` degrees of freedom. @throws ParameterError unless dof >= 1.
double StudentTCdf(double t, double dof);

/// The p-quantile of `sorted` (ascending, non-empty) by linear interpolation between order
/// statistics (Hyndman and Fan type 7, R's default): h = (n - 1) p, x[floor h] + (h - floor h)
/// (x[floor h + 1] - x[floor h]). @throws ParameterError if `sorted` is empty or p is not in [0,
/// 1].
double Quantile(const std::vector<double>& sorted, double p);

/// Summary of one metric over the runs. Runs where the metric does not exist (NaN: a leader has
/// no estimate, no message was addressed to it) are left out: `count` says how many remain.
struct Statistics {
  int count{0};
  double mean{0.0};
  double stddev{0.0};  ///< sample standard deviation (n - 1); 0 for one sample
  /// Confidence interval of the MEAN: mean -+ t_{(1 + c)/2, n - 1} stddev / sqrt(n). With fewer
  /// than two samples it is undefined (has_interval false).
  bool has_interval{false};
  double ci_low{0.0};
  double ci_high{0.0};
  double median{0.0};
  double q05{0.0};
  double q95{0.0};
  double min{0.0};
  double max{0.0};
};

/// Mean, standard deviation, the `confidence` interval of the mean (Student t), median, 5% and
/// 95% quantiles, min and max of the finite values of `samples` (NaN = not available, skipped).
/// @throws ParameterError unless 0 < confidence < 1, or if a sample is infinite.
Statistics Summarise(const std::vector<double>& samples, double confidence = 0.95);

// ---------------------------------------------------------------------------------------------
// Runs

/// The seed of run i: shoal::RunSeed (core/comms/random.h), the rule soak shares.
using shoal::RunSeed;

struct MonteCarloOptions {
  int runs{50};  ///< >= 2 (a confidence interval needs two runs)
  std::uint64_t base_seed{1};
  /// Metrics from this time on (s): after the start-up transient (S4's GCV peaks at 2.9 m in its
  /// first 100 s, docs/realism.md). Must be below the run's duration.
  double transient{120.0};
  double confidence{0.95};
  int threads{1};  ///< 0 = the hardware's; the result does not depend on it
  /// Shortcuts applied to the scenario: realism.acoustic.loss_probability, and every vehicle's
  /// usbl_outlier_probability and range_outlier_probability. Unset: the scenario's.
  std::optional<double> loss;
  std::optional<double> outliers;
};

/// @throws ParameterError naming the option ("--runs", "--threads", "--transient", "--loss",
/// "--outliers", "--confidence"), its value and what is allowed.
void ValidateOptions(const MonteCarloOptions& options);

/// The scenario of the Monte Carlo: `scenario` with the shortcuts applied, validated.
/// @throws ParameterError if realism is off (field realism.enabled), if the transient is not
/// below the duration, or if the scenario fails ValidateScenario.
Scenario PrepareScenario(const Scenario& scenario, const MonteCarloOptions& options);

/// One vehicle in one run. The window of every metric: samples of the time series with
/// t >= transient whose target is on a line segment (the straights).
struct VehicleRun {
  double rms_e{0.0};   ///< RMS of the TRUE |e| (m)
  double peak_e{0.0};  ///< max of the true |e| (m)
  /// RMS error of the follower's estimate in the window while it tracks (mode 0): |Vc_hat - Vc|
  /// (relative position) or |d_hat - d|, d = pd_dot - Vc with pd_dot the central difference of
  /// the true target (ranges) (m/s). NaN for leaders.
  double estimate_rms{0.0};
  /// messages_lost / (messages_lost + messages_delivered) over the whole run; NaN if no message
  /// was addressed to the vehicle.
  double lost_fraction{0.0};
  long rejected{0};  ///< fixes rejected by the chi-square gate (whole run)
  long messages_lost{0};
  long messages_delivered{0};
  long outliers_injected{0};
  long reinitialisations{0};
  long samples{0};  ///< samples in the window
};

struct RunResult {
  std::uint64_t seed{0};
  bool diverged{false};
  double duration{0.0};
  std::vector<VehicleRun> vehicles;  ///< in scenario order
};

/// The metrics of one run from its simulation. @throws std::out_of_range if a column is missing.
RunResult MeasureRun(const Scenario& scenario, const SimulationResult& result, double transient);

/// Exact text form of a run (hex floats), for the exchange between MPI ranks, and its inverse.
std::string SerialiseRun(const RunResult& run);
/// @throws std::runtime_error if the text is not a SerialiseRun output for `vehicles` vehicles.
RunResult ParseRun(const std::string& text, std::size_t vehicles);

struct VehicleStatistics {
  std::string name;
  std::string role;
  Statistics rms_e;
  Statistics peak_e;
  Statistics estimate_rms;
  Statistics lost_fraction;
  Statistics rejected;
  /// The single-run bounds: every run's value lies in [min, max] of its Statistics.
};

struct MonteCarloResult {
  std::string scenario;  ///< its name
  MonteCarloOptions options;
  double duration{0.0};         ///< of one run (s)
  std::vector<RunResult> runs;  ///< in run order
  std::vector<VehicleStatistics> vehicles;
  int diverged_runs{0};
};

/// Called after each finished run on this process with the number done and the total of this
/// process (from the worker threads, one call at a time). If it throws, no new run starts and
/// RunMonteCarlo rethrows the exception once the runs in flight have ended.
using Progress = std::function<void(int done, int total)>;

/// Runs the Monte Carlo. Under MPI every rank must call it with the same arguments; every rank
/// returns the whole result.
/// @throws ParameterError as ValidateOptions and PrepareScenario.
MonteCarloResult RunMonteCarlo(const Scenario& scenario, const MonteCarloOptions& options,
                               const Progress& progress = {});

/// montecarlo.json: the options, the seeds, every run's metrics and the statistics. No wall
/// times: the same bytes for any thread and rank count.
std::string FormatJson(const MonteCarloResult& result);

/// montecarlo.md: a table per vehicle (mean, CI of the mean, sd, median, 5%, 95%).
std::string FormatMarkdown(const MonteCarloResult& result);

/// Writes montecarlo.json, montecarlo.md and the histograms <vehicle>_<metric>_hist.svg (rms_e,
/// peak_e and, for followers, estimate) into `dir`, each atomically; returns the paths written.
std::vector<std::string> WriteOutputs(const MonteCarloResult& result, const std::string& dir);

}  // namespace shoal::montecarlo
