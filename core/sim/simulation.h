#pragma once
/// @file
/// Runs a scenario: every vehicle's closed loop integrated with RK4 at the scenario's dt,
/// sampled into a time series, and summarised per vehicle and mission segment.

#include <array>
#include <functional>
#include <initializer_list>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/sim/scenario.h"
#include "core/sim/signals.h"

namespace shoal {

/// Tracking statistics of one vehicle over one mission segment (the segment the vehicle's
/// target is on), computed at every integration step.
struct SegmentSummary {
  int segment{0};
  std::string kind;         ///< "line" or "arc"
  double t_start{0.0};      ///< first instant the target is on the segment (s)
  double t_end{0.0};        ///< last instant (s)
  double max_e{0.0};        ///< max |e| (m)
  double rms_e{0.0};        ///< RMS |e| (m)
  double final_e{0.0};      ///< |e| at t_end (m)
  double max_u_tilde{0.0};  ///< max |u - u_d| (m/s)
  double max_r_tilde{0.0};  ///< max |r - r_d| (rad/s)
  /// Followers: error of the observer's estimate (Vc_hat, or d_hat against d = pd_dot - Vc).
  bool has_estimate{false};
  double max_estimate_error{0.0};    ///< (m/s)
  double final_estimate_error{0.0};  ///< (m/s)
};

/// Under the Ch. 6 realism: what one vehicle's filters and the acoustic network did over the
/// run (docs/realism.md). `fused` etc. add the relative-position/current KF and the
/// path-parameter KF (followers) or the EKF (leaders).
struct TrialSummary {
  bool present{false};
  long fused{0};
  long rejected_outlier{0};
  long too_old{0};
  long from_future{0};
  long not_finite{0};
  long localisation_skipped{0};  ///< ranges: no frame yet, or degenerate/invalid geometry
  long invalid_commands{0};      ///< non-finite commands replaced by zero thrust (should be 0)
  long waiting_ticks{0};         ///< ticks before the first usable fix (zero thrust)
  long reinitialisations{0};     ///< relative KF re-initialised after repeated gated fixes
  long sensor_faults{0};         ///< non-finite own-sensor readings held or dropped
  long messages_delivered{0};    ///< acoustic messages that reached the vehicle
  long messages_lost{0};         ///< lost to the loss draws or the burst
  long outliers_injected{0};     ///< fixes or ranges the sensors replaced by outliers
};

struct VehicleSummary {
  std::string name;
  std::string role;
  std::string controller;
  std::string outer_loop;  ///< how the outer law is timed (DescribeControllerTiming)
  std::string inner_loop;  ///< how the inner loop is timed
  std::vector<SegmentSummary> segments;
  TrialSummary trial;
};

/// A run's time series and summary. The columns are "t" then "<vehicle>/<signal>" (the names of
/// timeseries.csv; docs/user-guide.md lists the signals). Code reads a vehicle's series typed,
/// `Series(vehicle, Signal::kE)`; the names are for files, Python and a user's own columns.
struct SimulationResult {
  std::string scenario;
  std::vector<std::string> column_names;  ///< without "t"
  std::vector<double> time;
  std::vector<std::vector<double>> columns;  ///< columns[i][k] is column i at time[k]
  std::vector<VehicleSummary> vehicles;
  /// signal_columns[i][s]: the column of vehicle i's signal s, or -1 if it does not log it.
  /// Filled by AddVehicleColumns, kept in step by DropSignals.
  std::vector<std::array<int, kSignalCount>> signal_columns;
  std::vector<std::string> information_flow;  ///< the links messages and fixes travel along
  /// The run stopped early because a vehicle's state left the finite, physical range
  /// (|state| > kDivergenceLimit or non-finite): the numbers up to diverged_time are kept.
  bool diverged{false};
  std::string diverged_vehicle;
  double diverged_time{0.0};
  double dt{0.0};
  double duration{0.0};

  /// Appends the columns "<vehicle>/<name>" of each group's signals, in order, as the next
  /// vehicle's (vehicle i of signal_columns is the i-th call; the simulations call it once per
  /// vehicle in the scenario's order, as they fill `vehicles`).
  void AddVehicleColumns(std::string_view vehicle,
                         std::initializer_list<std::span<const Signal>> groups);

  /// Index of the column, or -1.
  int FindColumn(std::string_view name) const;
  /// @throws std::out_of_range naming the column if it does not exist.
  const std::vector<double>& Column(std::string_view name) const;

  /// Index of the vehicle of that name in `vehicles`, or -1.
  int FindVehicle(std::string_view name) const;
  /// Whether vehicle i logs signal s (and it was not dropped).
  bool HasSeries(std::size_t vehicle, Signal s) const;
  /// Vehicle i's series of signal s, one value per `time`.
  /// @throws std::out_of_range naming the vehicle and the signal if it does not log it.
  const std::vector<double>& Series(std::size_t vehicle, Signal s) const;
  /// The same by the vehicle's name. @throws std::out_of_range if there is no such vehicle.
  const std::vector<double>& Series(std::string_view vehicle, Signal s) const;
};

/// Removes every vehicle's column of each signal in `signals` (names and data), and frees its
/// memory: for a caller that has written timeseries.csv and keeps only what it reads
/// afterwards (`shoal simulate` on a 1000-vehicle formation). Reading a removed series then
/// throws instead of finding an empty one.
void DropSignals(SimulationResult* result, std::span<const Signal> signals);

/// A state component beyond this (m, rad, m/s, rad/s) means the closed loop has diverged.
inline constexpr double kDivergenceLimit = 1e6;

/// Called now and then during a run with the simulated time reached and the run's duration
/// (s): every kProgressSteps integration steps, from the integration loop's thread. It must
/// not throw; it cannot change the run.
using SimulationProgress = std::function<void(double t, double duration)>;
inline constexpr long kProgressSteps = 1L << 16;

/// Runs the scenario. A run whose state diverges stops at the last finite step, with
/// `diverged` set (no NaN or infinity ever reaches the result). `progress`, when given, is
/// called every kProgressSteps steps (`shoal simulate` prints from it on long runs).
/// @throws ParameterError if it fails ValidateScenario.
SimulationResult Simulate(const Scenario& scenario, const SimulationProgress& progress = {});

}  // namespace shoal
