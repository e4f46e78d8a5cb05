#pragma once
/// @file
/// The worst-case problem for one vehicle of a scenario over a time window: a piecewise-constant
/// disturbance (the error of the d estimate, or a time-varying current), a manoeuvre of the
/// leader's virtual target (speed and course-rate deviations), optionally an initial condition
/// in a box, and the objective (peak or final |e'|, or the smallest Lyapunov margin).
/// Followers: follower_problem.h.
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
  kPeak,            ///< max over the window of |e'|
  kFinal,           ///< |e'| at the end of the window
  kLyapunovMargin,  ///< min over the window of the decrease margin of Prop. 4.2 (minimised)
};
enum class BoundKind {
  kNorm,  ///< |value_j| <= bound on every interval
  kBox,   ///< |value_j,x| <= bound and |value_j,y| <= bound
};

std::string_view ToString(WorstCaseObjective objective);
std::string_view ToString(BoundKind kind);

/// Bounds of a leader manoeuvre (PerturbationSchedule::manoeuvre): the virtual target's speed
/// and course rate deviate from the mission's by |dV| <= speed and |dw| <= rate on every
/// interval. Both 0: no manoeuvre.
struct ManoeuvreBounds {
  double speed{0.0};  ///< m/s, >= 0 and < the mission speed
  double rate{0.0};   ///< rad/s, >= 0
  bool enabled() const { return speed > 0.0 || rate > 0.0; }
};

/// Where the sandwich's certificate takes its input bounds from.
enum class CertificateInputs {
  kMeasured,  ///< along the worst trajectory: a valid certificate for the signal found
  kNominal,   ///< along the zero-signal run, as `shoal certify` measures them: the search may break
              ///< it
  /// A leader's whole closed loop (proofs/closed_loop.h, issue 15): no measured bound at all, the
  /// signal's bound as its exogenous input (a proved certificate, not a conditional one)
  kClosedLoop,
};

std::string_view ToString(CertificateInputs inputs);
/// The inverse of ToString. @throws ParameterError "<field> = <text>: must be one of closed-loop,
/// measured, nominal".
CertificateInputs ParseCertificateInputs(const std::string& text, const std::string& field);

struct WorstCaseConfig {
  /// A leader with the continuous outer-inner controller, or a relative-position follower (any
  /// strategy, Sec. 5.1) with its own USBL (no relay); empty = the first vehicle.
  std::string vehicle;
  /// The signal on the vehicle: kEstimateError (leaders), kCurrent, or kNone with a manoeuvre.
  PerturbationSchedule::Kind signal{PerturbationSchedule::Kind::kEstimateError};
  double start{60.0};    ///< window start (s), a multiple of dt
  double horizon{60.0};  ///< window length (s), a multiple of intervals * dt
  int intervals{40};     ///< pieces of the signal; 2 parameters each (and 2 for a manoeuvre)
  BoundKind bound_kind{BoundKind::kNorm};
  double bound{0.02};  ///< m/s, > 0 (unused when signal = kNone)
  /// The manoeuvre of the vehicle's own target (a leader) or of its leader's (a follower).
  ManoeuvreBounds manoeuvre;
  /// Half-widths of a box of initial states around the scenario's [x, y, psi, u, v, r] (m, rad,
  /// m/s, rad/s); every nonzero entry adds a parameter. Needs start = 0 (the replay sets
  /// `initial`). Leaders only.
  std::array<double, 6> initial_box{0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  WorstCaseObjective objective{WorstCaseObjective::kPeak};
  double theta{
      0.5};  ///< 0 < theta < 1: the split of (4.16)-(4.17), for the margin and the sandwich
  CertificateInputs certificate{CertificateInputs::kMeasured};
};

/// @throws ParameterError naming the field ("worst_case.horizon", ...), the value and what is
/// allowed: an empty horizon, non-positive bounds, a vehicle that does not exist or is neither
/// a leader with the continuous outer-inner controller nor a relative-position follower with
/// its own USBL, a window past the scenario's end, ...
void ValidateWorstCaseConfig(const Scenario& scenario, const WorstCaseConfig& config);

/// The window's trajectory for one parameter vector, at every integration step.
struct WindowTrajectory {
  std::vector<double> t;                     ///< absolute time (s)
  std::vector<Vector6<double>> x;            ///< the searched vehicle's [x, y, psi, u, v, r]
  std::vector<Vector2<double>> disturbance;  ///< the signal's value held over step k ({I}, m/s)
  std::vector<Vector2<double>> manoeuvre;    ///< the manoeuvre's [dV, dw] held over step k
  std::vector<Vector2<double>> e_prime;      ///< (4.6)
  std::vector<Vector2<double>> u_tilde;      ///< [u - u_d, r - r_d]
  std::vector<Vector2<double>> d_tilde;      ///< the true d - d_hat ({I}, m/s)
  std::vector<Vector2<double>> w;            ///< the ISS input (4.12) with the true d_tilde
  std::vector<double> e_prime_norm;
  std::vector<double>
      lyapunov_margin;  ///< -(V_dot + (1 - theta) e'^T K tanh(e'/n)); NaN for followers
  /// Followers: |Vc_hat - Vc| (the observer's error, what `shoal certify` measures as d_tilde).
  std::vector<double> observer_error;
};

/// A worst-case problem over one vehicle's window: the parametrisation (signal, manoeuvre,
/// initial box), the trajectory of a parameter vector and its replay through Simulate.
/// Parameters: [signal: 2 per interval][manoeuvre: [dV / speed, dw / rate] per interval, in
/// [-1, 1]][initial box].
class WindowProblem : public SampledProblem {
 public:
  WindowProblem(const Scenario& scenario, const WorstCaseConfig& config);
  ~WindowProblem() override;

  const ParameterSpace& space() const override { return space_; }
  double sample_period() const override { return scenario_.dt; }

  /// The search's objective form: kFinal for kFinal, else kPeak (the margin is searched as the
  /// peak of its negative).
  ObjectiveForm form() const;
  /// The reported objective from the search's value: |e'| (m), or the margin (its sign flipped
  /// back).
  double ReportedObjective(double search_value) const;

  virtual WindowTrajectory Trajectory(const Eigen::VectorXd& p) const = 0;
  /// The signal's values, one per interval (zero without a signal).
  std::vector<Vector2<double>> SignalValues(const Eigen::VectorXd& p) const;
  /// The manoeuvre's [dV, dw], one per interval (zero without a manoeuvre).
  std::vector<Vector2<double>> ManoeuvreValues(const Eigen::VectorXd& p) const;
  /// The initial-state offsets p holds (zero where the box is empty).
  Vector6<double> InitialOffset(const Eigen::VectorXd& p) const;
  /// The scenario that replays p through Simulate: the vehicle's perturbation schedule, the
  /// manoeuvring leader's `manoeuvre`, the initial state (with a box), duration = start +
  /// horizon, output_rate = 1 / dt.
  Scenario ReplayScenario(const Eigen::VectorXd& p) const;
  /// The objective read back from a Simulate run of ReplayScenario(p) (kPeak and kFinal: from
  /// the e_x, e_y columns; kLyapunovMargin: not available, NaN).
  double ObjectiveFromSimulation(const SimulationResult& result) const;

  const Scenario& scenario() const { return scenario_; }
  const WorstCaseConfig& config() const { return config_; }
  const VehicleConfig& vehicle() const;
  int vehicle_index() const { return vehicle_index_; }
  /// The vehicle whose target manoeuvres: the searched vehicle (a leader) or its leader.
  int manoeuvre_index() const { return manoeuvre_index_; }
  bool is_follower() const;
  int num_steps() const { return steps_; }
  /// Absolute time of window step k: the expression Simulate uses, t = k dt.
  double Time(long k) const { return static_cast<double>(first_step_ + k) * scenario_.dt; }
  /// The interval of step k, as PerturbationSchedule::ValueAt chooses it, or -1.
  int Block(int k) const;

 protected:
  /// Per interval [s_x, s_y, dV, dw].
  std::vector<Eigen::Matrix<double, 4, 1>> Inputs(const Eigen::VectorXd& p) const;
  int signal_offset() const { return 0; }
  int manoeuvre_offset() const;

  Scenario scenario_;
  WorstCaseConfig config_;
  int vehicle_index_{0};
  int manoeuvre_index_{0};
  ParameterSpace space_;
  std::vector<int> initial_components_;
  long first_step_{0};
  int steps_{0};
};

/// A leader with the continuous outer-inner controller ((4.11) + (4.22)): a compact integrator
/// on the core templates with the exact discrete adjoint (adjoint.h).
class VehicleWindowProblem : public WindowProblem {
 public:
  /// @throws ParameterError as ValidateScenario and ValidateWorstCaseConfig, or for a follower.
  VehicleWindowProblem(const Scenario& scenario, const WorstCaseConfig& config);
  ~VehicleWindowProblem() override;

  void Samples(const Eigen::VectorXd& p, std::vector<double>* g) const override;
  Eigen::VectorXd WeightedGradient(const Eigen::VectorXd& p, const SampleWeights& c) const override;
  WindowTrajectory Trajectory(const Eigen::VectorXd& p) const override;

  /// The state at the window's start, from the nominal run before it.
  const Vector6<double>& start_state() const { return start_state_; }

  struct Impl;

 private:
  Vector6<double> start_state_;
  std::unique_ptr<Impl> impl_;
};

/// The problem for the configured vehicle: VehicleWindowProblem for a leader,
/// FollowerWindowProblem (follower_problem.h) for a relative-position follower.
/// @throws ParameterError as ValidateWorstCaseConfig.
std::unique_ptr<WindowProblem> MakeWindowProblem(const Scenario& scenario,
                                                 const WorstCaseConfig& config);

}  // namespace shoal::checks
