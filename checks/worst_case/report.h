#pragma once
/// @file
/// One worst-case run end to end (`shoal worst-case`): the Ipopt search, the random search on
/// the same budget, the worst trajectory, its replay through Simulate, the sandwich against the
/// Prop. 4.2 certificate; and the files: worst.json, worst-scenario.yaml (the replay) and
/// figures. How to read the report: docs/worst-case.md.

#include <string>
#include <vector>

#include "checks/worst_case/sandwich.h"
#include "checks/worst_case/search.h"
#include "checks/worst_case/vehicle_problem.h"

namespace shoal::checks {

struct WorstCaseRequest {
  WorstCaseConfig config;
  SearchOptions search;
  bool compare_random{true};
  /// > 0: the random search draws exactly this many signals; 0: as many simulations as Ipopt
  /// ran (search.budget_s = 0, repeatable), or for the wall time Ipopt used (a time budget).
  long random_samples{0};
  bool sandwich{true};
  /// With config.certificate = kClosedLoop: the planner's options of the sandwich's certificate
  /// (planned before the search, so that a loop the certificate cannot cover is refused first).
  ClosedLoopPlanOptions closed_loop_plan;
};

struct WorstCaseReport {
  std::string scenario;
  WorstCaseRequest request;
  int num_parameters{0};
  int vehicle_index{0};
  SearchResult ipopt;
  SearchResult random;
  double objective{0.0};  ///< the reported objective of the worst signal (m, or m^2/s)
  double random_objective{0.0};
  double nominal_objective{0.0};  ///< with the zero signal
  WindowTrajectory worst;
  std::vector<Vector2<double>>
      worst_signal;  ///< one value per interval ({I}, m/s; zero without a signal)
  std::vector<Vector2<double>>
      worst_manoeuvre;  ///< [dV, dw] per interval (empty without a manoeuvre)
  std::string vehicle;
  std::string manoeuvre_vehicle;  ///< whose virtual target manoeuvres
  Scenario replay;                ///< replays the worst signal through Simulate
  double replay_objective{
      0.0};  ///< the objective read back from Simulate(replay); NaN for the margin
  SandwichResult sandwich;
};

/// @throws ParameterError for an invalid scenario, configuration or search options.
WorstCaseReport RunWorstCase(const Scenario& scenario, const WorstCaseRequest& request);

std::string FormatWorstCaseJson(const WorstCaseReport& report);

/// timing.json: the run's wall and CPU times (the search, each start, the screening, the random
/// search, the sandwich's certificate), kept out of worst.json so that worst.json repeats.
std::string FormatWorstCaseTimingJson(const WorstCaseReport& report);

/// The closed-loop sandwich's certificate (CertificateInputs::kClosedLoop), beside worst.json:
/// `shoal recheck` reads it.
inline constexpr const char* kClosedLoopCertificateFile = "closed-loop-certificate.json";

/// Writes worst.json, timing.json, worst-scenario.yaml, worst-disturbance.svg and
/// worst-response.svg into `dir` (created if missing), and with the closed-loop sandwich
/// kClosedLoopCertificateFile. Returns the paths.
std::vector<std::string> WriteWorstCaseOutputs(const WorstCaseReport& report,
                                               const std::string& dir);

}  // namespace shoal::checks
