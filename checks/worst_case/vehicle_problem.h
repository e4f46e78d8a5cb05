#pragma once
/// @file
/// The worst-case problem for one vehicle of a scenario over a time window: a piecewise-constant
/// disturbance (the error of the d estimate, or a time-varying current), optionally an initial
/// condition in a box, and the objective (peak or final |e'|, or the smallest Lyapunov margin).
///
/// The closed loop is a compact single-vehicle integrator that uses the core templates
/// (OuterLoopController (4.11), InnerLoopController (4.22), CalcStateDerivative (3.11)-(3.13),
/// Mission) with the same fixed-step RK4 and the same order of operations as Simulate, so in
/// double it reproduces Simulate (tests/checks/worst_case_test.cpp) and a replay through
/// `shoal simulate` gives the same objective. Gradients: the discrete adjoint of
/// checks/worst_case/adjoint.h, with the step Jacobians from fixed-size AutoDiff.

#include <array>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "checks/worst_case/search.h"
#include "core/sim/scenario.h"
#include "core/sim/simulation.h"

namespace shoal::checks {

enum class WorstCaseObjective {
  kPeak,             ///< max over the window of |e'|
  kFinal,            ///< |e'| at the end of the window
  kLyapunovMargin,   ///< min over the window of the decrease margin of Prop. 4.2 (minimised)
};
enum class BoundKind {
  kNorm,  ///< |value_j| <= bound on every interval
  kBox,   ///< |value_j,x| <= bound and |value_j,y| <= bound
};

std::string_view ToString(WorstCaseObjective objective);
std::string_view ToString(BoundKind kind);

struct WorstCaseConfig {
  std::string vehicle;  ///< a leader's name; empty = the first vehicle
  PerturbationSchedule::Kind signal{PerturbationSchedule::Kind::kEstimateError};
  double start{60.0};    ///< window start (s), a multiple of dt
  double horizon{60.0};  ///< window length (s), a multiple of intervals * dt
  int intervals{40};     ///< pieces of the signal; 2 parameters each
  BoundKind bound_kind{BoundKind::kNorm};
  double bound{0.02};    ///< m/s, > 0
  /// Half-widths of a box of initial states around the scenario's [x, y, psi, u, v, r] (m, rad,
  /// m/s, rad/s); every nonzero entry adds a parameter. Needs start = 0 (the replay sets
  /// `initial`).
  std::array<double, 6> initial_box{0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  WorstCaseObjective objective{WorstCaseObjective::kPeak};
  double theta{0.5};     ///< 0 < theta < 1: the split of (4.16)-(4.17), for the margin and the sandwich
};

/// @throws ParameterError naming the field ("worst_case.horizon", ...), the value and what is
/// allowed: an empty horizon, non-positive bounds, a vehicle that does not exist or is not a
/// leader with the continuous outer-inner controller, a window past the scenario's end, ...
void ValidateWorstCaseConfig(const Scenario& scenario, const WorstCaseConfig& config);

/// The window's trajectory for one parameter vector, at every integration step.
struct WindowTrajectory {
  std::vector<double> t;                        ///< absolute time (s)
  std::vector<Vector6<double>> x;               ///< [x, y, psi, u, v, r]
  std::vector<Vector2<double>> disturbance;     ///< the signal's value held over step k ({I}, m/s)
  std::vector<Vector2<double>> e_prime;         ///< (4.6)
  std::vector<Vector2<double>> u_tilde;         ///< [u - u_d, r - r_d]
  std::vector<Vector2<double>> w;               ///< the ISS input (4.12)
  std::vector<double> e_prime_norm;
  std::vector<double> lyapunov_margin;          ///< -(V_dot + (1 - theta) e'^T K tanh(e'/n))
};

class VehicleWindowProblem : public SampledProblem {
 public:
  /// @throws ParameterError as ValidateScenario and ValidateWorstCaseConfig.
  VehicleWindowProblem(const Scenario& scenario, const WorstCaseConfig& config);
  ~VehicleWindowProblem() override;

  const ParameterSpace& space() const override { return space_; }
  double sample_period() const override { return scenario_.dt; }
  void Samples(const Eigen::VectorXd& p, std::vector<double>* g) const override;
  Eigen::VectorXd WeightedGradient(const Eigen::VectorXd& p, const SampleWeights& c) const override;

  /// The search's objective form: kFinal for kFinal, else kPeak (the margin is searched as the
  /// peak of its negative).
  ObjectiveForm form() const;
  /// The reported objective from the search's value: |e'| (m), or the margin (its sign flipped back).
  double ReportedObjective(double search_value) const;

  WindowTrajectory Trajectory(const Eigen::VectorXd& p) const;
  /// The signal's values, one per interval.
  std::vector<Vector2<double>> SignalValues(const Eigen::VectorXd& p) const;
  /// The initial-state offsets p holds (zero where the box is empty).
  Vector6<double> InitialOffset(const Eigen::VectorXd& p) const;
  /// The scenario that replays p through Simulate: the vehicle's perturbation schedule, the
  /// initial state (with a box), duration = start + horizon, output_rate = 1 / dt.
  Scenario ReplayScenario(const Eigen::VectorXd& p) const;
  /// The objective read back from a Simulate run of ReplayScenario(p) (kPeak and kFinal: from
  /// the e_x, e_y columns; kLyapunovMargin: not available, NaN).
  double ObjectiveFromSimulation(const SimulationResult& result) const;

  const Scenario& scenario() const { return scenario_; }
  const WorstCaseConfig& config() const { return config_; }
  const VehicleConfig& vehicle() const;
  int vehicle_index() const { return vehicle_index_; }
  int num_steps() const;
  /// The state at the window's start, from the nominal run before it.
  const Vector6<double>& start_state() const { return start_state_; }

  struct Impl;

 private:
  Scenario scenario_;
  WorstCaseConfig config_;
  int vehicle_index_{0};
  ParameterSpace space_;
  std::vector<int> initial_components_;
  Vector6<double> start_state_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace shoal::checks
