#include "checks/worst_case/vehicle_problem.h"

#include <cmath>
#include <limits>
#include <string>

#include "checks/closed_loop/plan.h"
#include "checks/worst_case/adjoint.h"
#include "checks/worst_case/follower_problem.h"
#include "checks/worst_case/leader_loop.h"
#include "core/common/attributes.h"
#include "core/common/validate.h"
#include "core/control/closed_loop.h"
#include "core/sim/rk4.h"

namespace shoal::checks {

std::string_view ToString(WorstCaseObjective objective) {
  switch (objective) {
    case WorstCaseObjective::kPeak:
      return "peak";
    case WorstCaseObjective::kFinal:
      return "final";
    case WorstCaseObjective::kLyapunovMargin:
      return "lyapunov-margin";
  }
  return "?";
}

std::string_view ToString(BoundKind kind) {
  switch (kind) {
    case BoundKind::kNorm:
      return "norm";
    case BoundKind::kBox:
      return "box";
  }
  return "?";
}

std::string_view ToString(CertificateInputs inputs) {
  switch (inputs) {
    case CertificateInputs::kMeasured:
      return "measured";
    case CertificateInputs::kNominal:
      return "nominal";
    case CertificateInputs::kClosedLoop:
      return "closed-loop";
  }
  return "?";
}

namespace {

bool IsMultiple(double value, double step) {
  const double n = value / step;
  return std::abs(n - std::round(n)) <= 1e-6;
}

long Steps(double value, double dt) { return std::lround(value / dt); }

using Ad = AutoDiffN<13>;
using Loop = internal::LeaderLoop<Ad>;
template <typename S>
using Z = internal::Vector9<S>;
template <typename S>
using W = internal::Vector4<S>;

}  // namespace

// The single-vehicle closed loop over the window: a System for AdjointTrajectory<9, 4>.
struct VehicleWindowProblem::Impl {
  Impl(const WindowProblem& p, const Scenario& s, const VehicleConfig& v, const WorstCaseConfig& c)
      : problem(p), config(c), loop(s, v, c.signal, c.manoeuvre.enabled()), dt(s.dt) {}

  int num_steps() const { return problem.num_steps(); }
  int Block(int k) const { return problem.Block(k); }

  // flatten: every call inside is inlined (the core's laws and model, RK4 and Eigen's fixed-size
  // kernels); on AutoDiffScalar<8> the out-of-line copies of its derivative vectors took about a
  // fifth of a worst-case search before. Inlining keeps every double's value (SSE2, no
  // contraction): the same bits.
  template <typename S>
  SHOAL_FLATTEN Z<S> Step(int k, const Z<S>& z, const W<S>& w) const {
    return loop.Step<S>(problem.Time(k), dt, z, w);
  }

  template <typename S>
  S Sample(int k, const Z<S>& z, const W<S>& w) const {
    using std::sqrt;
    if (config.objective == WorstCaseObjective::kLyapunovMargin) {
      return S(-loop.LyapunovMargin<S>(problem.Time(k), z, w, config.theta));
    }
    const Vector2<S> e_prime = loop.EPrime<S>(problem.Time(k), z, w);
    return sqrt(e_prime.squaredNorm());
  }

  const WindowProblem& problem;
  WorstCaseConfig config;
  Loop loop;
  double dt;
};

namespace {

// The window without a manoeuvre as a System for AdjointTrajectory<6, 2>: the manoeuvre's
// states stay 0 and its inputs are 0 there, so the vehicle's 6 states and the signal's 2
// components carry every nonzero partial. The same values and partials as the full system's,
// with 8 AutoDiff directions instead of 13.
struct ReducedSystem {
  template <typename S>
  static Z<S> Full(const Vector6<S>& x) {
    Z<S> z;
    z.template head<6>() = x;
    for (int i = 6; i < 9; ++i) z(i) = S(0.0);
    return z;
  }
  template <typename S>
  static W<S> Full(const Vector2<S>& w) {
    W<S> out;
    out.template head<2>() = w;
    out(2) = S(0.0);
    out(3) = S(0.0);
    return out;
  }

  int num_steps() const { return impl.num_steps(); }
  int Block(int k) const { return impl.Block(k); }
  template <typename S>
  SHOAL_FLATTEN Vector6<S> Step(int k, const Vector6<S>& x, const Vector2<S>& w) const {
    return impl.Step<S>(k, Full<S>(x), Full<S>(w)).template head<6>();
  }
  template <typename S>
  S Sample(int k, const Vector6<S>& x, const Vector2<S>& w) const {
    return impl.Sample<S>(k, Full<S>(x), Full<S>(w));
  }

  const VehicleWindowProblem::Impl& impl;
};

}  // namespace

CertificateInputs ParseCertificateInputs(const std::string& text, const std::string& field) {
  for (const CertificateInputs c : {CertificateInputs::kMeasured, CertificateInputs::kNominal,
                                    CertificateInputs::kClosedLoop}) {
    if (text == ToString(c)) return c;
  }
  ThrowParameterError(field, text, "must be one of closed-loop, measured, nominal");
}

void ValidateWorstCaseConfig(const Scenario& scenario, const WorstCaseConfig& c) {
  ValidateScenario(scenario);
  const std::string p = "worst_case.";
  const int index = c.vehicle.empty() ? 0 : FindVehicle(scenario, c.vehicle);
  if (index < 0) {
    std::string names;
    for (const VehicleConfig& v : scenario.vehicles) names += (names.empty() ? "" : ", ") + v.name;
    ThrowParameterError(p + "vehicle", "\"" + c.vehicle + "\"",
                        "no such vehicle; the scenario has: " + names);
  }
  const VehicleConfig& v = scenario.vehicles[static_cast<std::size_t>(index)];
  const auto continuous_leader = [](const VehicleConfig& x) {
    return x.role == VehicleRole::kLeader && x.controller == ControllerKind::kOuterInner &&
           x.control_rate == 0.0;
  };
  const bool follower = v.role == VehicleRole::kRelativePosition;
  if (follower) {
    if (!v.follower.relay.empty()) {
      ThrowParameterError(p + "vehicle", "\"" + v.name + "\"",
                          "a follower in the search uses its own USBL (no relay)");
    }
    const int leader =
        FindVehicle(scenario, v.follower.follows.empty() ? "" : v.follower.follows[0]);
    if (leader < 0 || !continuous_leader(scenario.vehicles[static_cast<std::size_t>(leader)])) {
      ThrowParameterError(
          p + "vehicle", "\"" + v.name + "\"",
          "its leader must be a mission leader with the continuous outer-inner controller");
    }
  } else if (!continuous_leader(v)) {
    ThrowParameterError(
        p + "vehicle", "\"" + v.name + "\"",
        "the search needs a leader with the continuous outer-inner controller (4.11)+(4.22) "
        "(controller.rate = 0; its model has no sample-and-hold) or a relative-position "
        "follower");
  }
  // The windows integrate the model (3.12)-(3.13) on the laws' tau: no thruster limits.
  for (std::size_t i = 0; i < scenario.vehicles.size(); ++i) {
    if (scenario.vehicles[i].thrusters.enabled) {
      ThrowParameterError("vehicles[" + std::to_string(i) + "].thrusters.enabled", "true",
                          "the worst-case windows model the unsaturated plant; set it false");
    }
  }
  const bool manoeuvre = c.manoeuvre.enabled();
  if (c.signal == PerturbationSchedule::Kind::kNone && !manoeuvre) {
    ThrowParameterError(p + "signal", "none",
                        "must be estimate-error or current, or none with a leader manoeuvre");
  }
  RequireNonNegative(p + "start", c.start);
  RequirePositive(p + "horizon", c.horizon);
  if (c.intervals < 1)
    ThrowParameterError(p + "intervals", std::to_string(c.intervals), "must be >= 1");
  if (c.signal != PerturbationSchedule::Kind::kNone) RequirePositive(p + "bound", c.bound);
  RequireNonNegative(p + "manoeuvre.speed", c.manoeuvre.speed);
  RequireNonNegative(p + "manoeuvre.rate", c.manoeuvre.rate);
  if (manoeuvre) {
    if (!(c.manoeuvre.speed > 0.0 && c.manoeuvre.rate > 0.0)) {
      ThrowParameterError(
          p + "manoeuvre",
          "[" + FormatValue(c.manoeuvre.speed) + ", " + FormatValue(c.manoeuvre.rate) + "]",
          "give both bounds > 0: |dV| (m/s) and |dw| (rad/s)");
    }
    if (!(c.manoeuvre.speed < scenario.mission.speed)) {
      ThrowParameterError(p + "manoeuvre.speed", FormatValue(c.manoeuvre.speed),
                          "must be below the mission speed " + FormatValue(scenario.mission.speed) +
                              " m/s (the target keeps moving forward)");
    }
    if (c.objective == WorstCaseObjective::kLyapunovMargin && follower) {
      ThrowParameterError(p + "objective", "lyapunov-margin", "followers: peak or final");
    }
  }
  if (follower && c.objective == WorstCaseObjective::kLyapunovMargin) {
    ThrowParameterError(p + "objective", "lyapunov-margin", "followers: peak or final");
  }
  if (!(c.theta > 0.0 && c.theta < 1.0))
    ThrowParameterError(p + "theta", FormatValue(c.theta), "must be in (0, 1)");
  const double dt = scenario.dt;
  if (!IsMultiple(c.start, dt)) {
    ThrowParameterError(p + "start", FormatValue(c.start),
                        "must be a whole multiple of dt = " + FormatValue(dt) + " s");
  }
  const double interval = c.horizon / c.intervals;
  if (!IsMultiple(interval, dt) || interval < dt * (1.0 - 1e-9)) {
    ThrowParameterError(p + "horizon", FormatValue(c.horizon),
                        "horizon / intervals = " + FormatValue(interval) +
                            " s must be a whole multiple of dt = " + FormatValue(dt) + " s");
  }
  const double end = EffectiveDuration(scenario);
  if (c.start + c.horizon > end + 1e-9) {
    ThrowParameterError(p + "horizon", FormatValue(c.horizon),
                        "start + horizon = " + FormatValue(c.start + c.horizon) +
                            " s is past the scenario's end, " + FormatValue(end) + " s");
  }
  bool any_box = false;
  for (int i = 0; i < 6; ++i) {
    RequireNonNegative(p + "initial_box[" + std::to_string(i) + "]",
                       c.initial_box[static_cast<std::size_t>(i)]);
    any_box = any_box || c.initial_box[static_cast<std::size_t>(i)] > 0.0;
  }
  if (any_box && c.start != 0.0) {
    ThrowParameterError(
        p + "start", FormatValue(c.start),
        "an initial-condition box needs start = 0 (the replay sets the initial state)");
  }
  if (any_box && follower) {
    ThrowParameterError(p + "initial_box", "nonzero",
                        "leaders only (a follower's observer starts from its first fix)");
  }
  if (c.certificate == CertificateInputs::kClosedLoop) {
    // The closed-loop certificate (proofs/closed_loop.h) covers a mission leader's loop from a
    // state in its sets, under a current and an estimate error: not a follower, a manoeuvre of the
    // target, an initial box (its states need not be in the sets) or the Prop. 4.2 margin.
    const auto refuse = [&](const std::string& field, const std::string& value,
                            const std::string& why) {
      ThrowParameterError(field, value,
                          why + " with certificate = closed-loop (the whole loop's certificate)");
    };
    if (follower) refuse(p + "vehicle", "\"" + v.name + "\"", "must be a mission leader");
    if (manoeuvre) refuse(p + "manoeuvre", "enabled", "is not covered");
    if (any_box) refuse(p + "initial_box", "nonzero", "is not covered");
    if (c.objective == WorstCaseObjective::kLyapunovMargin) {
      refuse(p + "objective", "lyapunov-margin", "must be peak or final (it bounds |e'|)");
    }
    ValidateClosedLoopVehicle(scenario, static_cast<std::size_t>(index));
  }
}

WindowProblem::WindowProblem(const Scenario& scenario, const WorstCaseConfig& config)
    : scenario_(scenario), config_(config) {
  ValidateWorstCaseConfig(scenario, config);
  vehicle_index_ = config.vehicle.empty() ? 0 : FindVehicle(scenario, config.vehicle);
  manoeuvre_index_ =
      is_follower() ? FindVehicle(scenario, vehicle().follower.follows[0]) : vehicle_index_;
  first_step_ = Steps(config.start, scenario.dt);
  steps_ = static_cast<int>(Steps(config.horizon, scenario.dt));
  const bool signal = config.signal != PerturbationSchedule::Kind::kNone;
  const int n_signal = signal ? 2 * config.intervals : 0;
  const int n_manoeuvre = config.manoeuvre.enabled() ? 2 * config.intervals : 0;
  for (int i = 0; i < 6; ++i) {
    if (config.initial_box[static_cast<std::size_t>(i)] > 0.0) initial_components_.push_back(i);
  }
  const int n = n_signal + n_manoeuvre + static_cast<int>(initial_components_.size());
  space_.lower = Eigen::VectorXd::Constant(n, -config.bound);
  space_.upper = Eigen::VectorXd::Constant(n, config.bound);
  // The manoeuvre's parameters are in units of their bounds (|dV| and |dw| differ by an order of
  // magnitude, and so do their gradients): p in [-1, 1], [dV, dw] = p * [speed, rate].
  for (int j = 0; j < n_manoeuvre; ++j) {
    space_.lower(n_signal + j) = -1.0;
    space_.upper(n_signal + j) = 1.0;
  }
  for (std::size_t i = 0; i < initial_components_.size(); ++i) {
    const double h = config.initial_box[static_cast<std::size_t>(initial_components_[i])];
    space_.lower(n_signal + n_manoeuvre + static_cast<int>(i)) = -h;
    space_.upper(n_signal + n_manoeuvre + static_cast<int>(i)) = h;
  }
  if (signal && config.bound_kind == BoundKind::kNorm) {
    for (int j = 0; j < config.intervals; ++j) space_.norm_pairs.push_back(2 * j);
    space_.norm_bound = config.bound;
  }
}

WindowProblem::~WindowProblem() = default;

const VehicleConfig& WindowProblem::vehicle() const {
  return scenario_.vehicles[static_cast<std::size_t>(vehicle_index_)];
}

bool WindowProblem::is_follower() const { return vehicle().role == VehicleRole::kRelativePosition; }

int WindowProblem::manoeuvre_offset() const {
  return config_.signal != PerturbationSchedule::Kind::kNone ? 2 * config_.intervals : 0;
}

int WindowProblem::Block(int k) const {
  const double interval = config_.horizon / config_.intervals;
  const double j = std::floor((Time(k) - config_.start) / interval + 1e-9);
  return j < 0.0 || j >= static_cast<double>(config_.intervals) ? -1 : static_cast<int>(j);
}

ObjectiveForm WindowProblem::form() const {
  return config_.objective == WorstCaseObjective::kFinal ? ObjectiveForm::kFinal
                                                         : ObjectiveForm::kPeak;
}

double WindowProblem::ReportedObjective(double search_value) const {
  return config_.objective == WorstCaseObjective::kLyapunovMargin ? -search_value : search_value;
}

std::vector<Vector2<double>> WindowProblem::SignalValues(const Eigen::VectorXd& p) const {
  std::vector<Vector2<double>> w(static_cast<std::size_t>(config_.intervals),
                                 Vector2<double>::Zero());
  if (config_.signal == PerturbationSchedule::Kind::kNone) return w;
  for (int j = 0; j < config_.intervals; ++j)
    w[static_cast<std::size_t>(j)] = Vector2<double>(p(2 * j), p(2 * j + 1));
  return w;
}

std::vector<Vector2<double>> WindowProblem::ManoeuvreValues(const Eigen::VectorXd& p) const {
  std::vector<Vector2<double>> w(static_cast<std::size_t>(config_.intervals),
                                 Vector2<double>::Zero());
  if (!config_.manoeuvre.enabled()) return w;
  const int o = manoeuvre_offset();
  for (int j = 0; j < config_.intervals; ++j) {
    w[static_cast<std::size_t>(j)] = Vector2<double>(p(o + 2 * j) * config_.manoeuvre.speed,
                                                     p(o + 2 * j + 1) * config_.manoeuvre.rate);
  }
  return w;
}

std::vector<Eigen::Matrix<double, 4, 1>> WindowProblem::Inputs(const Eigen::VectorXd& p) const {
  const std::vector<Vector2<double>> s = SignalValues(p);
  const std::vector<Vector2<double>> m = ManoeuvreValues(p);
  std::vector<Eigen::Matrix<double, 4, 1>> out(s.size());
  for (std::size_t j = 0; j < s.size(); ++j) out[j] << s[j], m[j];
  return out;
}

Vector6<double> WindowProblem::InitialOffset(const Eigen::VectorXd& p) const {
  Vector6<double> offset = Vector6<double>::Zero();
  const int o = manoeuvre_offset() + (config_.manoeuvre.enabled() ? 2 * config_.intervals : 0);
  for (std::size_t i = 0; i < initial_components_.size(); ++i) {
    offset(initial_components_[i]) = p(o + static_cast<int>(i));
  }
  return offset;
}

Scenario WindowProblem::ReplayScenario(const Eigen::VectorXd& p) const {
  Scenario s = scenario_;
  s.name = scenario_.name + "-worst";
  const double interval = config_.horizon / config_.intervals;
  VehicleConfig& v = s.vehicles[static_cast<std::size_t>(vehicle_index_)];
  if (config_.signal != PerturbationSchedule::Kind::kNone) {
    v.perturbation.kind = config_.signal;
    v.perturbation.start = config_.start;
    v.perturbation.interval = interval;
    v.perturbation.values = SignalValues(p);
  }
  if (config_.manoeuvre.enabled()) {
    PerturbationSchedule& m = s.vehicles[static_cast<std::size_t>(manoeuvre_index_)].perturbation;
    m.start = config_.start;
    m.interval = interval;
    m.manoeuvre = ManoeuvreValues(p);
  }
  v.initial += InitialOffset(p);
  s.duration = config_.start + config_.horizon;
  s.output_rate = 1.0 / s.dt;
  return s;
}

double WindowProblem::ObjectiveFromSimulation(const SimulationResult& result) const {
  if (config_.objective == WorstCaseObjective::kLyapunovMargin)
    return std::numeric_limits<double>::quiet_NaN();
  const std::string& name = vehicle().name;
  const std::vector<double>& ex = result.Series(name, Signal::kEX);
  const std::vector<double>& ey = result.Series(name, Signal::kEY);
  const double delta = vehicle().outer.delta;
  double peak = -std::numeric_limits<double>::infinity();
  double last = std::numeric_limits<double>::quiet_NaN();
  const double half = 0.5 * scenario_.dt;
  for (std::size_t k = 0; k < result.time.size(); ++k) {
    if (result.time[k] < config_.start - half ||
        result.time[k] > config_.start + config_.horizon + half)
      continue;
    last = std::hypot(ex[k] - delta, ey[k]);
    peak = std::max(peak, last);
  }
  return config_.objective == WorstCaseObjective::kPeak ? peak : last;
}

VehicleWindowProblem::VehicleWindowProblem(const Scenario& scenario, const WorstCaseConfig& config)
    : WindowProblem(scenario, config) {
  if (is_follower()) {
    ThrowParameterError("worst_case.vehicle", "\"" + vehicle().name + "\"",
                        "a leader (followers: FollowerWindowProblem)");
  }
  impl_ = std::make_unique<Impl>(*this, scenario_, vehicle(), config_);
  // The nominal run up to the window: the signal is zero there, as in Simulate.
  Z<double> z = Z<double>::Zero();
  z.head<6>() = vehicle().initial;
  const Impl& m = *impl_;
  const W<double> zero = W<double>::Zero();
  for (long k = 0; k < first_step_; ++k)
    z = m.loop.Step<double>(static_cast<double>(k) * m.dt, m.dt, z, zero);
  start_state_ = z.head<6>();
}

VehicleWindowProblem::~VehicleWindowProblem() = default;

void VehicleWindowProblem::Samples(const Eigen::VectorXd& p, std::vector<double>* g) const {
  std::vector<Z<double>> states;
  Z<double> z0 = Z<double>::Zero();
  z0.head<6>() = start_state_ + InitialOffset(p);
  AdjointTrajectory<9, 4>::Forward(*impl_, z0, Inputs(p), &states, g);
}

Eigen::VectorXd VehicleWindowProblem::WeightedGradient(const Eigen::VectorXd& p,
                                                       const SampleWeights& c) const {
  std::vector<W<double>> grad_w;
  Z<double> grad_z0;
  Z<double> z0 = Z<double>::Zero();
  z0.head<6>() = start_state_ + InitialOffset(p);
  if (config_.manoeuvre.enabled()) {
    AdjointTrajectory<9, 4>::Gradient(*impl_, z0, Inputs(p), c, &grad_w, &grad_z0, threads());
  } else {
    const std::vector<W<double>> inputs = Inputs(p);
    std::vector<Vector2<double>> signal(inputs.size());
    for (std::size_t j = 0; j < inputs.size(); ++j) signal[j] = inputs[j].head<2>();
    std::vector<Vector2<double>> grad_signal;
    Vector6<double> grad_x0;
    AdjointTrajectory<6, 2>::Gradient(ReducedSystem{*impl_}, Vector6<double>(z0.head<6>()), signal,
                                      c, &grad_signal, &grad_x0, threads());
    grad_w.assign(inputs.size(), W<double>::Zero());
    for (std::size_t j = 0; j < inputs.size(); ++j) grad_w[j].head<2>() = grad_signal[j];
    grad_z0.setZero();
    grad_z0.head<6>() = grad_x0;
  }
  Eigen::VectorXd out(p.size());
  const bool signal = config_.signal != PerturbationSchedule::Kind::kNone;
  const int mo = manoeuvre_offset();
  for (int j = 0; j < config_.intervals; ++j) {
    const W<double>& g = grad_w[static_cast<std::size_t>(j)];
    if (signal) out.segment<2>(2 * j) = g.head<2>();
    if (config_.manoeuvre.enabled()) {
      out(mo + 2 * j) = g(2) * config_.manoeuvre.speed;
      out(mo + 2 * j + 1) = g(3) * config_.manoeuvre.rate;
    }
  }
  const int io = mo + (config_.manoeuvre.enabled() ? 2 * config_.intervals : 0);
  for (std::size_t i = 0; i < initial_components_.size(); ++i) {
    out(io + static_cast<int>(i)) = grad_z0(initial_components_[i]);
  }
  return out;
}

WindowTrajectory VehicleWindowProblem::Trajectory(const Eigen::VectorXd& p) const {
  const Impl& m = *impl_;
  const std::vector<W<double>> values = Inputs(p);
  WindowTrajectory out;
  Z<double> z = Z<double>::Zero();
  z.head<6>() = start_state_ + InitialOffset(p);
  for (int k = 0; k <= steps_; ++k) {
    const int j = Block(k);
    const W<double> w = j < 0 ? W<double>(W<double>::Zero()) : values[static_cast<std::size_t>(j)];
    const double t = Time(k);
    const OuterLoopCommand<double> cmd = m.loop.Command<double>(t, z, w);
    const Vector2<double> u_tilde(z(3) - cmd.u_d, z(5) - cmd.r_d);
    // (4.12): w = Gamma u_tilde + [0, v] - R^T d_tilde.
    const Vector2<double> d_tilde = m.loop.DTilde<double>(t, z, w);
    const Vector2<double> gamma_u(u_tilde(0), -vehicle().outer.delta * u_tilde(1));
    const Vector2<double> iss =
        gamma_u + Vector2<double>(0.0, z(4)) - Rotation(z(2)).transpose() * d_tilde;
    out.t.push_back(t);
    out.x.push_back(z.head<6>());
    out.disturbance.push_back(w.head<2>());
    out.manoeuvre.push_back(w.tail<2>());
    out.e_prime.push_back(m.loop.EPrime<double>(t, z, w));
    out.e_prime_norm.push_back(out.e_prime.back().norm());
    out.u_tilde.push_back(u_tilde);
    out.d_tilde.push_back(d_tilde);
    out.w.push_back(iss);
    out.lyapunov_margin.push_back(m.loop.LyapunovMargin<double>(t, z, w, config_.theta));
    if (k < steps_) z = m.loop.Step<double>(t, m.dt, z, w);
  }
  return out;
}

}  // namespace shoal::checks
