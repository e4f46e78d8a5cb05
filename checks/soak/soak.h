#pragma once
/// @file
/// The fault-injection soak of issue 9 (docs/soak.md): seeded runs of the sea-trial formations
/// under the Ch. 6 implementation (core/sim/sea_trial.h), each with one fault at one level:
/// acoustic message loss, USBL outliers, a dropout (burst) of the whole network, a compass bias
/// step on every follower, a sudden change of the current, a leader that stops and restarts,
/// and the combined case of the acceptance (20% loss, 5% outliers and a 60 s dropout).
///
/// Per (formation, fault, level) it reports the peak and RMS of the followers' TRUE |e| on
/// straight segments after the start-up transient, the recovery time after a time-bounded
/// fault, NaN and divergence, and the filters' counters (lost, rejected, re-initialised). A
/// soak is a falsifier: it can show the acceptance failing, never prove it (a lower bound).
///
/// Every run's seed is RunSeed(base_seed, j) for seed index j (core/comms/random.h, the rule
/// Monte Carlo uses), the same for every fault and level of
/// a formation (common random numbers): the differences between levels are the fault's, not the
/// noise's. The results do not depend on the number of threads: a soak is bit-for-bit
/// repeatable for a base seed.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/sim/scenario.h"
#include "core/sim/simulation.h"

namespace shoal::soak {

enum class FaultKind {
  kBaseline,     ///< no fault: the reference of the thresholds
  kLoss,         ///< each acoustic message lost with probability `level`
  kOutliers,     ///< each USBL fix of every vehicle an outlier with probability `level`
  kDropout,      ///< every message lost for `level` seconds from the formation's fault time
  kCompassBias,  ///< every follower's compass bias steps by `level` degrees at the fault time
  kCurrentStep,  ///< the current steps by `level` m/s towards North at the fault time
  kLeaderStop,   ///< the leader's virtual target halts for `level` seconds at the fault time
  kCombined,     ///< 20% loss and 5% outliers throughout, plus a dropout of `level` seconds
};

/// "baseline", "loss", "outliers", "dropout", "compass-bias", "current-step", "leader-stop",
/// "combined".
std::string_view ToString(FaultKind kind);

/// The unit of a kind's level: "probability", "s", "deg", "m/s" ("-" for the baseline).
std::string_view LevelUnit(FaultKind kind);

/// The kind named `text` (as ToString). @throws ParameterError naming `option`, the value and
/// the names allowed.
FaultKind ParseFaultKind(std::string_view text, std::string_view option);

/// Whether the fault ends (dropout, leader stop, combined) or steps (bias, current): those
/// have a recovery time.
bool HasRecovery(FaultKind kind);

struct FaultLevel {
  FaultKind kind{FaultKind::kBaseline};
  double level{0.0};  ///< in LevelUnit(kind)
};

/// A formation of the soak: its fault-free scenario and where the faults go.
struct SoakFormation {
  std::string key;    ///< "S4", "S4-morph", "S3"; S4 and S4-morph run their -improved variants
  Scenario scenario;  ///< fault-free, realism on
  double transient{120.0};  ///< metrics from this time on (s): after the start-up transient
  double fault_time{0.0};   ///< dropouts, steps and stops start here (s), on a straight
};

/// The formations the soak knows: "S4" and "S4-morph" (built in), and "S3" under the Ch. 6
/// implementation (S3 with realism on, dt 0.02 s, 5 Hz output, every vehicle on the
/// heading/surge law at the realism's rate, v2 with a DVL as the GCV).
/// @throws ParameterError for another key, listing the known ones.
SoakFormation MakeSoakFormation(std::string_view key);

/// The keys MakeSoakFormation accepts, in order.
const std::vector<std::string>& SoakFormationKeys();

/// The scenario of one run: the formation's scenario with the fault applied, realism.seed =
/// `seed`, and `duration` (> 0: truncated to that many seconds; 0: the whole mission).
/// @throws ParameterError for a level outside the kind's range (ValidateFaultLevel).
Scenario MakeSoakScenario(const SoakFormation& formation, const FaultLevel& fault,
                          std::uint64_t seed, double duration);

/// @throws ParameterError naming `option` unless the level is finite and in its kind's range:
/// probabilities in [0, 1], durations > 0 s, bias steps in [-180, 180] deg, current steps with
/// |level| <= 2 m/s.
void ValidateFaultLevel(const FaultLevel& fault, std::string_view option);

/// The acceptance of issue 9, applied to the formations listed (S4 by default; docs/soak.md says
/// why not S3): for loss up to `max_loss`, outliers up to `max_outliers` and the combined case,
/// the peak |e| on straights is below `peak_limit`; after a dropout of `dropout` seconds (alone
/// or combined) every follower has recovered within `recovery_cycles` TDMA cycles; and no run of
/// any formation has a NaN or diverges.
struct AcceptanceCriteria {
  std::vector<std::string> formations{"S4"};
  double max_loss{0.2};
  double max_outliers{0.05};
  double peak_limit{2.0};  ///< m
  double dropout{60.0};    ///< s
  double recovery_cycles{2.0};
};

struct SoakOptions {
  std::vector<std::string> formations;  ///< keys of MakeSoakFormation
  /// Faults other than the baseline, which always runs first (it sets the thresholds).
  std::vector<FaultLevel> faults;
  int seeds{3};  ///< runs per level: seeds RunSeed(base_seed, 0 .. seeds - 1)
  std::uint64_t base_seed{1};
  double duration{0.0};  ///< > 0 truncates every run to this many seconds; 0 = the whole mission
  int threads{0};        ///< 0 = the hardware's; the results do not depend on it
  /// Recovery threshold of each follower: max(threshold_floor, threshold_factor x its peak |e|
  /// after the transient in the baseline run of the same seed).
  double threshold_floor{1.0};  ///< m
  double threshold_factor{1.5};
  double recovery_hold_cycles{
      1.0};  ///< the error must stay under the threshold this long (TDMA cycles)
  AcceptanceCriteria acceptance;
};

/// The slow default: S4, S4-morph and S3, every kind at every level (loss 0.1-0.5, outliers
/// 0.02-0.1, dropouts 10-120 s, bias 2-10 deg, current 0.1-0.2 m/s, stops 30-60 s, combined),
/// 10 seeds, whole missions.
SoakOptions FullSoakOptions();

/// `--short`: S4 only, one seed, runs truncated to 300 s, the acceptance levels plus one level
/// of every other kind: a few seconds.
SoakOptions ShortSoakOptions();

/// @throws ParameterError naming the option ("--seeds", "--threads", ...), the value and what is
/// allowed: unknown formations, seeds < 1 or > 1000, threads < 0, negative or non-finite
/// duration and thresholds, bad fault levels.
void ValidateSoakOptions(const SoakOptions& options);

/// One follower in one run.
struct FollowerMetrics {
  std::string name;
  std::string role;       ///< "relative-position" or "ranges"
  double peak_e{0.0};     ///< max true |e| on straights after the transient (m)
  double rms_e{0.0};      ///< its RMS (m)
  double threshold{0.0};  ///< recovery threshold (m)
};

/// One run: one formation, one fault level, one seed.
struct RunMetrics {
  std::uint64_t seed{0};
  double peak_e{0.0};  ///< max over the followers (m)
  double rms_e{0.0};   ///< RMS over every follower's samples on straights after the transient (m)
  std::vector<FollowerMetrics> followers;
  bool has_recovery{false};
  double t_ref{0.0};  ///< the fault's end (dropout, stop) or onset (steps) (s)
  bool recovered{false};
  double recovery_time{0.0};  ///< s after t_ref (valid when recovered)
  bool nan{false};            ///< a non-finite number in any column (must never happen)
  bool diverged{false};       ///< SimulationResult::diverged
  double duration{0.0};       ///< simulated (s)
  long messages_lost{0};      ///< summed over the vehicles (TrialSummary)
  long rejected_outlier{0};
  long reinitialisations{0};
  long outliers_injected{0};
  long invalid_commands{0};
};

/// One (formation, fault, level) over its seeds.
struct LevelResult {
  std::string formation;
  FaultLevel fault;
  std::vector<RunMetrics> runs;  ///< by seed index
  double peak_e{0.0};            ///< max over the seeds
  double median_peak_e{0.0};     ///< the median of the seeds' peaks
  int runs_over_limit{0};        ///< seeds whose peak reaches acceptance.peak_limit
  double rms_e{0.0};             ///< sqrt of the mean of the runs' mean squares
  std::vector<FollowerMetrics>
      followers;  ///< per follower: max peak, RMS, min threshold over seeds
  bool has_recovery{false};
  bool recovered{false};      ///< in every run
  double recovery_time{0.0};  ///< the worst run's (valid when recovered)
  bool nan{false};
  bool diverged{false};
  long messages_lost{0};  ///< summed over the seeds
  long rejected_outlier{0};
  long reinitialisations{0};
};

struct AcceptanceResult {
  bool passed{false};
  std::vector<std::string> checked;   ///< every condition evaluated, with its numbers
  std::vector<std::string> failures;  ///< the ones that failed
};

struct SoakReport {
  SoakOptions options;
  std::vector<LevelResult> levels;  ///< per formation: the baseline, then the faults in order
  AcceptanceResult acceptance;
  long runs{0};
};

/// Runs the soak. @throws ParameterError if the options fail ValidateSoakOptions.
SoakReport RunSoak(const SoakOptions& options);

/// The metrics of one run from its result; `baseline_peaks` are the thresholds' reference, one
/// per follower in vehicle order (empty: this is a baseline run, thresholds from its own peaks).
RunMetrics MeasureRun(const SoakFormation& formation, const FaultLevel& fault,
                      const Scenario& scenario, const SimulationResult& result,
                      const std::vector<double>& baseline_peaks, const SoakOptions& options);

/// Evaluates the acceptance over the report's levels.
AcceptanceResult EvaluateAcceptance(const std::vector<LevelResult>& levels,
                                    const SoakOptions& options);

/// soak.json: the options, every level with its runs, the acceptance. Deterministic (no times).
std::string FormatSoakJson(const SoakReport& report);

/// soak.md: the table of docs/soak.md, one row per (formation, fault, level), and the acceptance.
std::string FormatSoakMarkdown(const SoakReport& report);

/// soak.svg: peak |e| against the fault level, one panel per kind, upper (relative-position)
/// and lower (ranges) segments apart, the acceptance limit dashed.
std::string RenderSoakSvg(const SoakReport& report);

/// Writes soak.json, soak.md and soak.svg into `dir` (created if missing), each atomically.
/// Returns the paths. @throws std::runtime_error if a file cannot be written.
std::vector<std::string> WriteSoakOutputs(const SoakReport& report, const std::string& dir);

}  // namespace shoal::soak
