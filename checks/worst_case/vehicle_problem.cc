#include "checks/worst_case/vehicle_problem.h"

#include <cmath>
#include <limits>
#include <string>

#include "checks/worst_case/adjoint.h"
#include "core/common/validate.h"
#include "core/control/closed_loop.h"
#include "core/sim/rk4.h"

namespace shoal::checks {

std::string_view ToString(WorstCaseObjective objective) {
  switch (objective) {
    case WorstCaseObjective::kPeak: return "peak";
    case WorstCaseObjective::kFinal: return "final";
    case WorstCaseObjective::kLyapunovMargin: return "lyapunov-margin";
  }
  return "?";
}

std::string_view ToString(BoundKind kind) {
  switch (kind) {
    case BoundKind::kNorm: return "norm";
    case BoundKind::kBox: return "box";
  }
  return "?";
}

namespace {

bool IsMultiple(double value, double step) {
  const double n = value / step;
  return std::abs(n - std::round(n)) <= 1e-6;
}

long Steps(double value, double dt) { return std::lround(value / dt); }

using Ad = AutoDiffN<8>;

// The controllers and the model on one scalar (constants: no derivatives).
template <typename S>
struct Loop {
  explicit Loop(const VehicleConfig& v)
      : outer(v.outer.template cast<S>()),
        inner(v.model.template cast<S>(), v.inner.template cast<S>()),
        model(v.model.template cast<S>()),
        K(v.outer.K.template cast<S>()),
        delta(v.outer.delta),
        n(v.outer.n) {}
  OuterLoopController<S> outer;
  InnerLoopController<S> inner;
  MedusaParameters<S> model;
  Matrix2<S> K;
  S delta;
  S n;
};

}  // namespace

// The single-vehicle closed loop over the window, templated on the scalar; a System for
// AdjointTrajectory<6, 2>.
struct VehicleWindowProblem::Impl {
  Impl(const Scenario& s, const VehicleConfig& v, const WorstCaseConfig& c)
      : config(c),
        vehicle(v),
        mission(s.mission),
        current(v.in_current ? s.current_I : Vector2<double>::Zero()),
        dt(s.dt),
        first_step(Steps(c.start, s.dt)),
        steps(static_cast<int>(Steps(c.horizon, s.dt))),
        interval(c.horizon / c.intervals),
        loop_d(v),
        loop_ad(v) {}

  template <typename S>
  const Loop<S>& loop() const {
    if constexpr (std::is_same_v<S, double>) {
      return loop_d;
    } else {
      return loop_ad;
    }
  }

  // Absolute time of step k of the window: the expression Simulate uses, t = k dt.
  double Time(long k) const { return static_cast<double>(first_step + k) * dt; }

  int num_steps() const { return steps; }

  // The interval of step k, as PerturbationSchedule::ValueAt chooses it.
  int Block(int k) const {
    const double j = std::floor((Time(k) - config.start) / interval + 1e-9);
    return j < 0.0 || j >= static_cast<double>(config.intervals) ? -1 : static_cast<int>(j);
  }

  // What Simulate's VehicleRunner uses as d_hat before the perturbation.
  Vector2<double> NominalEstimate(const PathSample<double>& target) const {
    switch (vehicle.disturbance) {
      case DisturbanceSource::kExact: return target.pd_dot_I - current;
      case DisturbanceSource::kTargetVelocity: return target.pd_dot_I;
      case DisturbanceSource::kZero: break;
    }
    return Vector2<double>::Zero();
  }

  template <typename S>
  Vector2<S> TrueCurrent(const Vector2<S>& w) const {
    const Vector2<S> c = current.cast<S>();
    return config.signal == PerturbationSchedule::Kind::kCurrent ? Vector2<S>(c + w) : c;
  }

  template <typename S>
  OuterLoopCommand<S> Command(double t, const Vector6<S>& x, const Vector2<S>& w) const {
    const PathSample<double> target = mission.Evaluate(t);
    const Vector2<double> d_hat0 = NominalEstimate(target);
    const Vector2<S> d_hat = config.signal == PerturbationSchedule::Kind::kEstimateError
                                 ? Vector2<S>(d_hat0.cast<S>() - w)
                                 : Vector2<S>(d_hat0.cast<S>());
    const Vector2<S> p = x.template head<2>();
    return loop<S>().outer.CalcControl(p, x(2), target.pd_I.cast<S>(), d_hat);  // (4.11)
  }

  // (3.11)-(3.13) closed with (4.11) and (4.22), as VehicleRunner::CalcContinuous.
  template <typename S>
  Vector6<S> Derivative(double t, const Vector6<S>& x, const Vector2<S>& w, const Vector2<S>& true_current) const {
    const OuterLoopCommand<S> cmd = Command(t, x, w);
    const Vector2<S> tau = loop<S>().inner.CalcControl(x.template tail<3>(), cmd.u_d, cmd.r_d);
    return CalcStateDerivative(loop<S>().model, x, tau, true_current);
  }

  template <typename S>
  Vector6<S> Step(int k, const Vector6<S>& x, const Vector2<S>& w) const {
    const Vector2<S> c = TrueCurrent(w);
    return Rk4Step([&](double stage_t, const Vector6<S>& xs) { return Derivative<S>(stage_t, xs, w, c); },
                   Time(k), x, dt);
  }

  // e' (4.6) at step k.
  template <typename S>
  Vector2<S> EPrime(int k, const Vector6<S>& x) const {
    const PathSample<double> target = mission.Evaluate(Time(k));
    const Vector2<S> p = x.template head<2>();
    return CalcTrackingError<S>(p, x(2), target.pd_I.cast<S>(), loop<S>().delta).e_prime;
  }

  // The margin of the decrease Prop. 4.2 requires: -(V_dot + (1 - theta) e'^T K tanh(e'/n)),
  // with the exact V_dot = e'^T e'_dot of (4.7) for the true d = pd_dot - Vc.
  template <typename S>
  S LyapunovMargin(int k, const Vector6<S>& x, const Vector2<S>& w) const {
    const PathSample<double> target = mission.Evaluate(Time(k));
    const Loop<S>& l = loop<S>();
    const Vector2<S> e_prime = EPrime(k, x);
    const Vector2<S> d_I = Vector2<S>(target.pd_dot_I.cast<S>() - TrueCurrent(w));
    const Vector2<S> d_B = Rotation(x(2)).transpose() * d_I;
    const Vector3<S> nu = x.template tail<3>();
    const Vector2<S> e_dot = CalcShiftedErrorRate(e_prime, nu, l.delta, d_B);
    const S v_dot = e_prime.dot(e_dot);
    const Vector2<S> scaled = e_prime / l.n;
    const Vector2<S> k_tanh = l.K * VectorTanh(scaled);
    const S required = e_prime.dot(k_tanh) * S(1.0 - config.theta);
    return S(-v_dot) - required;
  }

  template <typename S>
  S Sample(int k, const Vector6<S>& x, const Vector2<S>& w) const {
    using std::sqrt;
    if (config.objective == WorstCaseObjective::kLyapunovMargin) return S(-LyapunovMargin(k, x, w));
    const Vector2<S> e_prime = EPrime(k, x);
    return sqrt(e_prime.squaredNorm());
  }

  WorstCaseConfig config;
  VehicleConfig vehicle;
  Mission mission;
  Vector2<double> current;
  double dt;
  long first_step;
  int steps;
  double interval;
  Loop<double> loop_d;
  Loop<Ad> loop_ad;
};

void ValidateWorstCaseConfig(const Scenario& scenario, const WorstCaseConfig& c) {
  ValidateScenario(scenario);
  const std::string p = "worst_case.";
  const int index = c.vehicle.empty() ? 0 : FindVehicle(scenario, c.vehicle);
  if (index < 0) {
    std::string names;
    for (const VehicleConfig& v : scenario.vehicles) names += (names.empty() ? "" : ", ") + v.name;
    ThrowParameterError(p + "vehicle", "\"" + c.vehicle + "\"", "no such vehicle; the scenario has: " + names);
  }
  const VehicleConfig& v = scenario.vehicles[static_cast<std::size_t>(index)];
  if (v.role != VehicleRole::kLeader || v.controller != ControllerKind::kOuterInner || v.control_rate != 0.0) {
    ThrowParameterError(p + "vehicle", "\"" + v.name + "\"",
                        "the search needs a leader with the continuous outer-inner controller (4.11)+(4.22)");
  }
  if (c.signal == PerturbationSchedule::Kind::kNone) {
    ThrowParameterError(p + "signal", "none", "must be estimate-error or current");
  }
  RequireNonNegative(p + "start", c.start);
  RequirePositive(p + "horizon", c.horizon);
  if (c.intervals < 1) ThrowParameterError(p + "intervals", std::to_string(c.intervals), "must be >= 1");
  RequirePositive(p + "bound", c.bound);
  if (!(c.theta > 0.0 && c.theta < 1.0)) ThrowParameterError(p + "theta", FormatValue(c.theta), "must be in (0, 1)");
  const double dt = scenario.dt;
  if (!IsMultiple(c.start, dt)) {
    ThrowParameterError(p + "start", FormatValue(c.start), "must be a whole multiple of dt = " + FormatValue(dt) + " s");
  }
  const double interval = c.horizon / c.intervals;
  if (!IsMultiple(interval, dt) || interval < dt * (1.0 - 1e-9)) {
    ThrowParameterError(p + "horizon", FormatValue(c.horizon),
                        "horizon / intervals = " + FormatValue(interval) + " s must be a whole multiple of dt = " +
                            FormatValue(dt) + " s");
  }
  const double end = EffectiveDuration(scenario);
  if (c.start + c.horizon > end + 1e-9) {
    ThrowParameterError(p + "horizon", FormatValue(c.horizon),
                        "start + horizon = " + FormatValue(c.start + c.horizon) +
                            " s is past the scenario's end, " + FormatValue(end) + " s");
  }
  bool any_box = false;
  for (int i = 0; i < 6; ++i) {
    RequireNonNegative(p + "initial_box[" + std::to_string(i) + "]", c.initial_box[static_cast<std::size_t>(i)]);
    any_box = any_box || c.initial_box[static_cast<std::size_t>(i)] > 0.0;
  }
  if (any_box && c.start != 0.0) {
    ThrowParameterError(p + "start", FormatValue(c.start),
                        "an initial-condition box needs start = 0 (the replay sets the initial state)");
  }
}

VehicleWindowProblem::VehicleWindowProblem(const Scenario& scenario, const WorstCaseConfig& config)
    : scenario_(scenario), config_(config) {
  ValidateWorstCaseConfig(scenario, config);
  vehicle_index_ = config.vehicle.empty() ? 0 : FindVehicle(scenario, config.vehicle);
  impl_ = std::make_unique<Impl>(scenario_, vehicle(), config_);
  const int n_signal = 2 * config.intervals;
  for (int i = 0; i < 6; ++i) {
    if (config.initial_box[static_cast<std::size_t>(i)] > 0.0) initial_components_.push_back(i);
  }
  const int n = n_signal + static_cast<int>(initial_components_.size());
  space_.lower = Eigen::VectorXd::Constant(n, -config.bound);
  space_.upper = Eigen::VectorXd::Constant(n, config.bound);
  for (std::size_t i = 0; i < initial_components_.size(); ++i) {
    const double h = config.initial_box[static_cast<std::size_t>(initial_components_[i])];
    space_.lower(n_signal + static_cast<int>(i)) = -h;
    space_.upper(n_signal + static_cast<int>(i)) = h;
  }
  if (config.bound_kind == BoundKind::kNorm) {
    for (int j = 0; j < config.intervals; ++j) space_.norm_pairs.push_back(2 * j);
    space_.norm_bound = config.bound;
  }
  // The nominal run up to the window: the signal is zero there, as in Simulate.
  Vector6<double> x = vehicle().initial;
  const Impl& m = *impl_;
  for (long k = 0; k < m.first_step; ++k) {
    const Vector2<double> zero = Vector2<double>::Zero();
    const Vector2<double> c = m.TrueCurrent(zero);
    x = Rk4Step([&](double stage_t, const Vector6<double>& xs) { return m.Derivative<double>(stage_t, xs, zero, c); },
                static_cast<double>(k) * m.dt, x, m.dt);
  }
  start_state_ = x;
}

VehicleWindowProblem::~VehicleWindowProblem() = default;

const VehicleConfig& VehicleWindowProblem::vehicle() const {
  return scenario_.vehicles[static_cast<std::size_t>(vehicle_index_)];
}

int VehicleWindowProblem::num_steps() const { return impl_->steps; }

ObjectiveForm VehicleWindowProblem::form() const {
  return config_.objective == WorstCaseObjective::kFinal ? ObjectiveForm::kFinal : ObjectiveForm::kPeak;
}

double VehicleWindowProblem::ReportedObjective(double search_value) const {
  return config_.objective == WorstCaseObjective::kLyapunovMargin ? -search_value : search_value;
}

std::vector<Vector2<double>> VehicleWindowProblem::SignalValues(const Eigen::VectorXd& p) const {
  std::vector<Vector2<double>> w(static_cast<std::size_t>(config_.intervals));
  for (int j = 0; j < config_.intervals; ++j) w[static_cast<std::size_t>(j)] = Vector2<double>(p(2 * j), p(2 * j + 1));
  return w;
}

Vector6<double> VehicleWindowProblem::InitialOffset(const Eigen::VectorXd& p) const {
  Vector6<double> offset = Vector6<double>::Zero();
  for (std::size_t i = 0; i < initial_components_.size(); ++i) {
    offset(initial_components_[i]) = p(2 * config_.intervals + static_cast<int>(i));
  }
  return offset;
}

void VehicleWindowProblem::Samples(const Eigen::VectorXd& p, std::vector<double>* g) const {
  std::vector<Vector6<double>> states;
  AdjointTrajectory<6, 2>::Forward(*impl_, Vector6<double>(start_state_ + InitialOffset(p)), SignalValues(p), &states, g);
}

Eigen::VectorXd VehicleWindowProblem::WeightedGradient(const Eigen::VectorXd& p, const SampleWeights& c) const {
  std::vector<Vector2<double>> grad_w;
  Vector6<double> grad_x0;
  AdjointTrajectory<6, 2>::Gradient(*impl_, Vector6<double>(start_state_ + InitialOffset(p)), SignalValues(p), c,
                                    &grad_w, &grad_x0);
  Eigen::VectorXd out(p.size());
  for (int j = 0; j < config_.intervals; ++j) out.segment<2>(2 * j) = grad_w[static_cast<std::size_t>(j)];
  for (std::size_t i = 0; i < initial_components_.size(); ++i) {
    out(2 * config_.intervals + static_cast<int>(i)) = grad_x0(initial_components_[i]);
  }
  return out;
}

WindowTrajectory VehicleWindowProblem::Trajectory(const Eigen::VectorXd& p) const {
  const Impl& m = *impl_;
  const std::vector<Vector2<double>> values = SignalValues(p);
  WindowTrajectory out;
  Vector6<double> x = start_state_ + InitialOffset(p);
  for (int k = 0; k <= m.steps; ++k) {
    const int j = m.Block(k);
    const Vector2<double> w = j < 0 ? Vector2<double>::Zero() : values[static_cast<std::size_t>(j)];
    const OuterLoopCommand<double> cmd = m.Command(m.Time(k), x, w);
    const Vector2<double> u_tilde(x(3) - cmd.u_d, x(5) - cmd.r_d);
    // (4.12): w = Gamma u_tilde + [0, v] - R^T d_tilde, d_tilde = w (estimate error) or -w (current).
    const Vector2<double> d_tilde = config_.signal == PerturbationSchedule::Kind::kEstimateError ? w : Vector2<double>(-w);
    const Vector2<double> gamma_u(u_tilde(0), -vehicle().outer.delta * u_tilde(1));
    const Vector2<double> iss = gamma_u + Vector2<double>(0.0, x(4)) - Rotation(x(2)).transpose() * d_tilde;
    out.t.push_back(m.Time(k));
    out.x.push_back(x);
    out.disturbance.push_back(w);
    out.e_prime.push_back(m.EPrime(k, x));
    out.e_prime_norm.push_back(out.e_prime.back().norm());
    out.u_tilde.push_back(u_tilde);
    out.w.push_back(iss);
    out.lyapunov_margin.push_back(m.LyapunovMargin(k, x, w));
    if (k < m.steps) x = m.Step<double>(k, x, w);
  }
  return out;
}

Scenario VehicleWindowProblem::ReplayScenario(const Eigen::VectorXd& p) const {
  Scenario s = scenario_;
  s.name = scenario_.name + "-worst";
  VehicleConfig& v = s.vehicles[static_cast<std::size_t>(vehicle_index_)];
  v.perturbation.kind = config_.signal;
  v.perturbation.start = config_.start;
  v.perturbation.interval = config_.horizon / config_.intervals;
  v.perturbation.values = SignalValues(p);
  v.initial += InitialOffset(p);
  s.duration = config_.start + config_.horizon;
  s.output_rate = 1.0 / s.dt;
  return s;
}

double VehicleWindowProblem::ObjectiveFromSimulation(const SimulationResult& result) const {
  if (config_.objective == WorstCaseObjective::kLyapunovMargin) return std::numeric_limits<double>::quiet_NaN();
  const std::string& name = vehicle().name;
  const std::vector<double>& ex = result.Column(name + "/e_x");
  const std::vector<double>& ey = result.Column(name + "/e_y");
  const double delta = vehicle().outer.delta;
  double peak = -std::numeric_limits<double>::infinity();
  double last = std::numeric_limits<double>::quiet_NaN();
  const double half = 0.5 * scenario_.dt;
  for (std::size_t k = 0; k < result.time.size(); ++k) {
    if (result.time[k] < config_.start - half || result.time[k] > config_.start + config_.horizon + half) continue;
    last = std::hypot(ex[k] - delta, ey[k]);
    peak = std::max(peak, last);
  }
  return config_.objective == WorstCaseObjective::kPeak ? peak : last;
}

}  // namespace shoal::checks
