#pragma once
/// @file
/// A simulation scenario as plain data, the built-in thesis scenarios, and their validation.
/// Scenario files (YAML) map one to one onto these fields (core/io/scenario_yaml.h).

#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/comms/acoustic.h"
#include "core/control/heading_surge.h"
#include "core/control/inner_loop.h"
#include "core/control/outer_loop.h"
#include "core/control/vehicle_loop.h"
#include "core/guidance/formation_strategy.h"
#include "core/guidance/mission.h"
#include "core/model/medusa_model.h"
#include "core/model/thrusters.h"
#include "core/sensors/sensors.h"

namespace shoal {

/// A vehicle's place in the formation graph (Sec. 5.1, 5.2).
enum class VehicleRole {
  kLeader,            ///< tracks the mission; broadcasts (V_L, chi_L, w_L) (Sec. 5.1.4)
  kRelativePosition,  ///< follows one vehicle by USBL relative position (Sec. 5.1)
  kRanges,            ///< follows two vehicles by ranges only (Sec. 5.2)
};

std::string_view ToString(ControllerKind kind);
std::string_view ToString(DisturbanceSource source);
std::string_view ToString(VehicleRole role);
std::string_view ToString(PathStrategy strategy);

/// Observer design: two pole pairs of the given damping at natural frequencies w1 and w2
/// (thesis Sec. 7.2: damping 0.7 at 0.7 and 1.4 rad/s).
struct ObserverConfig {
  double damping{0.7};
  double w1{0.7};  ///< rad/s
  double w2{1.4};  ///< rad/s
};

/// How a follower follows (ignored for leaders).
struct FollowerConfig {
  /// Relative position: the one vehicle followed. Ranges: leader 1 and leader 2, in that order
  /// ({M} has xM from leader 2 to leader 1).
  std::vector<std::string> follows;
  PathStrategy strategy{PathStrategy::kStrategy3};
  double dx{10.0};  ///< along the leader's path, behind it (m), > 0
  double dy{0.0};   ///< to the right of the leader's path (m)
  /// Sec. 5.1.2 segment-change handling: off (the raw (5.11)/(5.14), jumps at segment changes, as
  /// the trials flew), or on with `discontinuity_method`.
  bool avoid_discontinuities{true};
  /// kRecordedPath: shoal's generator along the recorded path of the leader
  /// (Strategy3PathGenerator); kThesis: the thesis's threshold-and-case algorithm
  /// (ThesisDiscontinuityAvoidance). In a scenario file both are one key:
  /// `avoid_discontinuities: off | recorded-path | thesis` (false / true also read).
  DiscontinuityMethod discontinuity_method{DiscontinuityMethod::kRecordedPath};
  Vector2<double> target_M{0.0, 0.0};  ///< ranges: Mpd, the target in {M} (m)
  double min_baseline{0.5};            ///< ranges: leaders closer than this are degenerate (m)
  ObserverConfig observer;
  /// Vehicle whose USBL measures this follower's relative position, or whose messages give
  /// psi_M, the baseline and the disambiguation bit (MORPH: the GCV). Empty: the follower's own
  /// sensors (relative position) or the first leader (ranges).
  std::string relay;
};

/// A piecewise-constant perturbation of one vehicle, outside or inside the thesis's
/// assumptions: what a worst-case search (checks/worst_case, docs/worst-case.md) varies and what
/// `shoal simulate` replays. values[j] (in {I}, m/s) is held over every integration step whose
/// start t_k = k dt lies in [start + j interval, start + (j + 1) interval); zero elsewhere.
/// kCurrent also applies to a relative-position follower (its true current); a leader's
/// `manoeuvre` (with any kind, or kNone) makes its virtual target, and its broadcast, manoeuvre.
struct PerturbationSchedule {
  enum class Kind {
    kNone,
    kEstimateError,  ///< d_tilde = d - d_hat: the vehicle uses d_hat = d - value in (4.11)
    kCurrent,        ///< the current is Vc + value (unknown to the vehicle's d_hat)
  };
  Kind kind{Kind::kNone};
  double start{0.0};     ///< s, >= 0, a whole multiple of dt
  double interval{1.0};  ///< s, > 0, a whole multiple of dt
  std::vector<Vector2<double>> values;

  /// The value held over the step that starts at t = k dt.
  Vector2<double> ValueAt(double t) const {
    if (kind == Kind::kNone || values.empty() || t < start - 1e-9 * interval)
      return Vector2<double>::Zero();
    const double j = std::floor((t - start) / interval + 1e-9);
    if (j < 0.0 || j >= static_cast<double>(values.size())) return Vector2<double>::Zero();
    return values[static_cast<std::size_t>(j)];
  }

  /// A manoeuvre of a leader's virtual target on the same intervals (docs/worst-case.md):
  /// manoeuvre[j] = [dV, dw] (m/s, rad/s), the target's speed V + dV and course rate w + dw
  /// instead of the mission's (LeaderManoeuvreRate). Empty: the target follows the mission.
  std::vector<Vector2<double>> manoeuvre;

  /// The manoeuvre held over the step that starts at t = k dt (the indexing of ValueAt).
  Vector2<double> ManoeuvreAt(double t) const {
    if (manoeuvre.empty() || t < start - 1e-9 * interval) return Vector2<double>::Zero();
    const double j = std::floor((t - start) / interval + 1e-9);
    if (j < 0.0 || j >= static_cast<double>(manoeuvre.size())) return Vector2<double>::Zero();
    return manoeuvre[static_cast<std::size_t>(j)];
  }
};

/// The manoeuvring target's deviation state m = [o_x, o_y, dchi]: pd = pd_mission + o (m, {I}),
/// chi = chi_mission + dchi (rad); m = 0 where the manoeuvre starts. The target under m and the
/// manoeuvre value [dV, dw]: pd_dot = R(dchi) pd_dot_mission + dV [cos chi, sin chi],
/// chi_dot = chi_dot_mission + dw. With m = 0 and a zero value it is the mission's, exactly.
template <typename S>
PathSample<S> ApplyLeaderManoeuvre(const PathSample<double>& nominal, const Vector3<S>& m,
                                   const Vector2<S>& value) {
  using std::cos;
  using std::sin;
  const S c = cos(m(2));
  const S s = sin(m(2));
  const S chi = S(nominal.chi) + m(2);
  const Vector2<S> tangent(cos(chi), sin(chi));
  const Vector2<S> rotated(c * S(nominal.pd_dot_I(0)) - s * S(nominal.pd_dot_I(1)),
                           s * S(nominal.pd_dot_I(0)) + c * S(nominal.pd_dot_I(1)));
  PathSample<S> out;
  out.pd_I = Vector2<S>(S(nominal.pd_I(0)) + m(0), S(nominal.pd_I(1)) + m(1));
  out.pd_dot_I = Vector2<S>(rotated(0) + value(0) * tangent(0), rotated(1) + value(0) * tangent(1));
  out.chi = chi;
  out.chi_dot = S(nominal.chi_dot) + value(1);
  out.segment = nominal.segment;
  return out;
}

/// m_dot of the manoeuvring target: [pd_dot - pd_dot_mission, dw].
template <typename S>
Vector3<S> LeaderManoeuvreRate(const PathSample<double>& nominal, const Vector3<S>& m,
                               const Vector2<S>& value) {
  const PathSample<S> target = ApplyLeaderManoeuvre(nominal, m, value);
  return Vector3<S>(target.pd_dot_I(0) - S(nominal.pd_dot_I(0)),
                    target.pd_dot_I(1) - S(nominal.pd_dot_I(1)), value(1));
}

std::string_view ToString(PerturbationSchedule::Kind kind);

struct VehicleConfig {
  std::string name{"medusa"};
  VehicleRole role{VehicleRole::kLeader};
  FollowerConfig follower;
  /// Whether the current acts on this vehicle (S2's leader is "unaffected by the current").
  bool in_current{true};
  VehicleModel<double>
      model;  ///< the vehicle model (core/model/vehicle_model.h), MEDUSA by default
  /// The two thrusters between the laws' tau and the plant (Sec. 3.5): each saturates at its
  /// limit. Off by default (the unsaturated model of the thesis's analysis and simulations); on
  /// for the sea trials' MEDUSAs (S4-S6).
  ThrusterConfig thrusters;
  VehicleState<double> initial{VehicleState<double>::Zero()};  ///< [x, y, psi, u, v, r]
  ControllerKind controller{ControllerKind::kOuterInner};
  DisturbanceSource disturbance{DisturbanceSource::kExact};
  OuterLoopGains<double> outer;
  InnerLoopGains<double> inner;
  HeadingSurgeGains<double> heading;
  HeadingPidGains<double> pid;
  /// Leaders: the outer law's rate (Hz). 0 evaluates the laws continuously (at every
  /// integrator stage). > 0: kOuterInner / kFullInformation sample (4.11) / (4.8) at that rate
  /// and hold u_d, r_d (zero-order hold), the inner loop (4.22) runs at `inner_rate`;
  /// kHeadingSurge runs (6.2)-(6.5) and its PID at that rate and needs one.
  double control_rate{0.0};
  /// Leaders with a sampled outer-inner or full-information law: the inner loop (4.22)'s rate
  /// (Hz), its torques held in between. 0 = continuous (evaluated at every integrator stage on
  /// the held u_d, r_d). > 0 needs control_rate > 0 and a period that divides the outer one.
  double inner_rate{0.0};
  /// Leaders with an outer-inner controller (continuous or sampled) and relative-position
  /// followers (a current or an estimate error) only (ValidateScenario).
  PerturbationSchedule perturbation;
  /// The vehicle's sensors; used only when the scenario's realism is enabled (Ch. 6).
  SensorConfig sensors;
};

/// What the leader broadcasts as (V_L, chi_L, w_L) under the Ch. 6 realism.
enum class BroadcastSource {
  kNominal,  ///< its mission's nominal values, as in the trials (Sec. 6.3.1)
  kEkf,      ///< the estimates of its EKF (6.16)-(6.19) from GPS
};

std::string_view ToString(BroadcastSource source);

/// Tuning of the Kalman filters of Sec. 6.3 (core/estimation/kalman.h). Process noises are
/// spectral densities of the random walks (units per sqrt(s)); docs/realism.md gives the
/// defaults and their source.
struct FilterTuning {
  /// Relative position/current KF: position (m/s/sqrt(Hz)). It carries the errors of the
  /// filter's input z: u from RPM, the unmeasured sway and pL_dot from the broadcast.
  double q_position{0.2};
  double q_current{0.002};  ///< its current random walk, upper segment (m/s^2/sqrt(Hz))
  /// The lower segment's d = pd_dot - Vc random walk (m/s^2/sqrt(Hz)): d turns with the
  /// formation, at |pd_dot| w_L ~ 0.01 m/s^2 in the trials' turns.
  double q_disturbance{0.01};
  double q_speed{0.002};  ///< path-parameter KF and leader EKF: V_L (m/s^2/sqrt(Hz))
  double q_course{0.01};  ///< chi_L (rad/s/sqrt(Hz))
  double q_rate{0.002};   ///< w_L (rad/s^2/sqrt(Hz))
  bool gate{true};  ///< chi-square gate on every fix (USBL, ranges, GPS, DVL; not on broadcasts nor
                    ///< relayed currents)
  double gate_probability{0.9973};  ///< its acceptance probability
  /// A relay (the GCV) forwards its own current estimate Vc_hat with the leader's broadcast, and
  /// a relayed relative-position follower (the LSV) fuses it as a measurement of its current
  /// (beyond Sec. 6.2, whose messages carry no current; docs/realism.md "The relayed current").
  bool relay_current{true};
  /// The noise of that measurement on top of the relay's own covariance (m/s, per axis): the
  /// current's difference between the two vehicles and their different surge-model errors.
  double relay_current_sigma{0.01};
};

/// Faults injected into a run under the Ch. 6 realism (the soak runs of docs/reliability.md);
/// the network's losses and bursts are in AcousticConfig, sensor faults in SensorConfig.
struct FaultConfig {
  double current_step_time{0.0};  ///< s: from then on the current is current + current_step
  Vector2<double> current_step{0.0, 0.0};  ///< m/s in {I}; zero = no step
  double leader_stop_time{0.0};            ///< s: the leader's virtual target halts then ...
  double leader_stop_duration{0.0};        ///< ... for this long, then continues; 0 = no stop
};

/// The implementation of Ch. 6: discrete control at a fixed rate with a zero-order hold on
/// the plant, an acoustic TDMA network, noisy sensors and the Kalman filters of Sec. 6.3.
/// Off by default (the continuous, noise-free simulations the thesis analysed).
struct RealismConfig {
  bool enabled{false};
  std::uint64_t seed{1};     ///< every random draw of the run derives from it
  double control_rate{5.0};  ///< controllers and filters (Hz), thesis Sec. 6
  AcousticConfig acoustic;
  FilterTuning filters;
  BroadcastSource broadcast{BroadcastSource::kNominal};
  FaultConfig faults;
};

struct Scenario {
  std::string name{"custom"};
  std::string title;
  std::string description;
  MissionSpec mission{MakeLawnmowerSpec()};
  Vector2<double> current_I{0.0, 0.0};  ///< constant current Vc in {I} (m/s)
  double dt{0.01};                      ///< integration step (s)
  double duration{0.0};                 ///< simulated time (s); 0 = the mission's duration
  double output_rate{10.0};             ///< rate of timeseries.csv rows (Hz)
  /// The most integration steps a run may take (duration / dt): a cap on the work, not part of
  /// the scenario file; `shoal simulate --max-steps` raises it.
  long max_steps{100000000};
  std::vector<VehicleConfig> vehicles;
  RealismConfig realism;  ///< Ch. 6 implementation realism (off by default)
};

/// Checks every field; messages use the scenario-file path, e.g. "vehicles[0].controller.n".
/// @throws ParameterError.
void ValidateScenario(const Scenario& scenario);

/// How a vehicle's laws are timed, for summary.json and the printed tables: e.g.
/// {"(4.11) sampled at 10 Hz, zero-order hold", "(4.22) continuous"}.
struct ControllerTiming {
  std::string outer;
  std::string inner;
};

/// The smallest integration step and the longest run a scenario may ask for (s).
inline constexpr double kMinDt = 1e-5;
inline constexpr double kMaxDuration = 1e6;
/// The fastest mission (m/s) and the farthest formation offset (m) a scenario may ask for.
inline constexpr double kMaxMissionSpeed = 5.0;
inline constexpr double kMaxFormationOffset = 1000.0;

/// The timing of vehicle `v`'s laws in `scenario` (a follower steps once per dt; under the
/// Ch. 6 realism every loop runs at realism.control_rate).
ControllerTiming DescribeControllerTiming(const Scenario& scenario, const VehicleConfig& v);

/// The formation graph alone: every follower's leaders exist, relative-position followers
/// follow a mission leader, ranges followers two distinct vehicles, and the graph is acyclic
/// (a cycle is reported with its vehicles, "a -> b -> a"). @throws ParameterError.
void ValidateFormationGraph(const Scenario& scenario);

/// Index of the vehicle with this name, or -1.
int FindVehicle(const Scenario& scenario, std::string_view name);

/// The path generator of a relative-position follower (core/guidance/formation_strategy.h).
inline FormationStrategyConfig MakeFormationStrategyConfig(const FollowerConfig& f) {
  return {f.strategy, f.dx, f.dy, f.avoid_discontinuities, f.discontinuity_method};
}

/// The parameters of the vehicle's control loop (core/control/vehicle_loop.h): its controller
/// kind, model and gains, on the scalar T.
template <typename T = double>
VehicleLoopParameters<T> MakeVehicleLoopParameters(const VehicleConfig& v) {
  VehicleLoopParameters<T> p;
  p.kind = v.controller;
  p.model = v.model.template cast<T>();
  p.outer = v.outer.template cast<T>();
  p.inner = v.inner.template cast<T>();
  p.heading = v.heading.template cast<T>();
  p.pid = v.pid.template cast<T>();
  return p;
}

/// The mission duration (plus a leader stop under realism) when `duration` is 0, else `duration`.
double EffectiveDuration(const Scenario& scenario);

struct BuiltinScenarioInfo {
  std::string id;     ///< "S1"
  std::string name;   ///< "tt-lawnmower"
  std::string title;  ///< one line
};

std::vector<BuiltinScenarioInfo> ListBuiltinScenarios();

/// True if `key` is the id or the name of a built-in scenario.
bool IsBuiltinScenario(std::string_view key);

/// The built-in scenario by id ("S1") or name ("tt-lawnmower").
/// @throws ParameterError for an unknown key, listing the known ones.
Scenario MakeBuiltinScenario(std::string_view key);

}  // namespace shoal
