#include "core/sim/simulation.h"

#include <cmath>
#include <stdexcept>

#include "core/sim/rk4.h"

namespace shoal {

namespace {

using State = VehicleState<double>;

// What a control law produced at one instant, kept for logging.
struct ControlOutput {
  Vector2<double> tau{0.0, 0.0};
  double u_d{0.0};
  double r_d{0.0};
  double psi_d{0.0};
  Vector2<double> e{0.0, 0.0};
  Vector2<double> pd{0.0, 0.0};
  int segment{0};
};

// One vehicle's closed loop: model, controllers and controller state.
class VehicleRunner {
 public:
  VehicleRunner(const VehicleConfig& config, const Mission& mission, const Vector2<double>& current,
                double dt)
      : config_(config),
        mission_(mission),
        current_(current),
        outer_(config.outer),
        inner_(config.model, config.inner),
        heading_(config.heading),
        pid_(config.model, config.pid),
        state_(config.initial),
        steps_per_control_(config.control_rate > 0.0
                               ? std::lround(1.0 / (config.control_rate * dt))
                               : 0) {}

  const State& state() const { return state_; }
  const ControlOutput& last_output() const { return last_; }

  // Computes the commands at t from the state at t (for a discrete controller, only at its
  // ticks; it holds them in between). Allocation-free.
  void CalcCommands(double t, double dt, long step_index) {
    if (steps_per_control_ == 0) {
      last_ = CalcContinuous(t, state_);
    } else if (step_index % steps_per_control_ == 0) {
      last_ = CalcDiscrete(t, state_, dt * steps_per_control_);
    }
  }

  // Advances the state from t to t + dt: a continuous controller is evaluated at every RK4
  // stage, a discrete one's torques are held (zero-order hold). Allocation-free.
  void Advance(double t, double dt) {
    if (steps_per_control_ == 0) {
      state_ = Rk4Step([this](double stage_t, const State& x) {
                 return CalcStateDerivative(config_.model, x, CalcContinuous(stage_t, x).tau, current_);
               }, t, state_, dt);
      return;
    }
    const Vector2<double> tau = last_.tau;
    state_ = Rk4Step([this, &tau](double, const State& x) {
               return CalcStateDerivative(config_.model, x, tau, current_);
             }, t, state_, dt);
  }

 private:
  Vector2<double> DisturbanceEstimate(const PathSample<double>& target) const {
    switch (config_.disturbance) {
      case DisturbanceSource::kExact: return target.pd_dot_I - current_;
      case DisturbanceSource::kTargetVelocity: return target.pd_dot_I;
      case DisturbanceSource::kZero: break;
    }
    return Vector2<double>::Zero();
  }

  ControlOutput CalcContinuous(double t, const State& x) const {
    const PathSample<double> target = mission_.Evaluate(t);
    const Vector2<double> p = x.head<2>();
    const OuterLoopCommand<double> cmd =
        config_.controller == ControllerKind::kFullInformation
            ? outer_.CalcFullInformationControl(p, x(2), target.pd_I, target.pd_dot_I - current_, x(4))
            : outer_.CalcControl(p, x(2), target.pd_I, DisturbanceEstimate(target));
    ControlOutput out;
    out.tau = inner_.CalcControl(x.tail<3>(), cmd.u_d, cmd.r_d);
    out.u_d = cmd.u_d;
    out.r_d = cmd.r_d;
    out.psi_d = x(2);
    out.e = cmd.error.e;
    out.pd = target.pd_I;
    out.segment = target.segment;
    return out;
  }

  ControlOutput CalcDiscrete(double t, const State& x, double period) {
    const PathSample<double> target = mission_.Evaluate(t);
    const double psi_d_before = heading_state_.psi_d;
    const bool had_reference = heading_state_.initialized;
    const HeadingSurgeCommand<double> cmd = heading_.CalcControl(
        x.head<2>(), x(2), target.pd_I, DisturbanceEstimate(target), period, &heading_state_);
    ControlOutput out;
    out.tau = pid_.CalcControl(x.tail<3>(), x(2), cmd.u_d, cmd.psi_d, period, &pid_state_);
    out.u_d = cmd.u_d;
    out.r_d = had_reference ? math::WrapToPi(cmd.psi_d - psi_d_before) / period : 0.0;
    out.psi_d = cmd.psi_d;
    out.e = cmd.e;
    out.pd = target.pd_I;
    out.segment = target.segment;
    return out;
  }

  const VehicleConfig& config_;
  const Mission& mission_;
  Vector2<double> current_;
  OuterLoopController<double> outer_;
  InnerLoopController<double> inner_;
  HeadingSurgeController<double> heading_;
  HeadingPidController<double> pid_;
  HeadingSurgeState<double> heading_state_;
  HeadingPidState<double> pid_state_;
  State state_;
  long steps_per_control_;
  ControlOutput last_;
};

// Running statistics of |e| per segment.
struct SegmentAccumulator {
  SegmentSummary summary;
  double sum_e2{0.0};
  long count{0};
};

}  // namespace

const std::vector<std::string>& VehicleSignalNames() {
  static const std::vector<std::string> kNames = {
      "x",   "y",   "psi", "u",     "v",     "r",       "u_d",     "r_d",   "psi_d",
      "e_x", "e_y", "e",   "pd_x",  "pd_y",  "u_tilde", "r_tilde", "tau_u", "tau_r", "segment"};
  return kNames;
}

int SimulationResult::FindColumn(std::string_view name) const {
  for (std::size_t i = 0; i < column_names.size(); ++i) {
    if (column_names[i] == name) return static_cast<int>(i);
  }
  return -1;
}

const std::vector<double>& SimulationResult::Column(std::string_view name) const {
  const int i = FindColumn(name);
  if (i < 0) throw std::out_of_range("no column \"" + std::string(name) + "\" in the result");
  return columns[static_cast<std::size_t>(i)];
}

SimulationResult Simulate(const Scenario& scenario) {
  ValidateScenario(scenario);
  const Mission mission(scenario.mission);
  const double dt = scenario.dt;
  const double duration = EffectiveDuration(scenario);
  const long steps = static_cast<long>(std::ceil(duration / dt - 1e-9));
  const long output_every = std::max(1L, std::lround(1.0 / (scenario.output_rate * dt)));

  SimulationResult result;
  result.scenario = scenario.name;
  result.dt = dt;
  result.duration = steps * dt;
  const std::vector<std::string>& signals = VehicleSignalNames();
  std::vector<VehicleRunner> runners;
  runners.reserve(scenario.vehicles.size());
  std::vector<std::vector<SegmentAccumulator>> stats(scenario.vehicles.size());
  for (std::size_t i = 0; i < scenario.vehicles.size(); ++i) {
    const VehicleConfig& v = scenario.vehicles[i];
    runners.emplace_back(v, mission, scenario.current_I, dt);
    for (const std::string& s : signals) result.column_names.push_back(v.name + "/" + s);
    result.vehicles.push_back({v.name, std::string(ToString(v.controller)), {}});
  }
  result.columns.assign(result.column_names.size(), {});
  const std::size_t rows = static_cast<std::size_t>(steps / output_every + 1);
  result.time.reserve(rows);
  for (auto& c : result.columns) c.reserve(rows);

  auto record = [&](double t) {
    result.time.push_back(t);
    std::size_t col = 0;
    for (const VehicleRunner& runner : runners) {
      const State& x = runner.state();
      const ControlOutput& c = runner.last_output();
      const double values[] = {x(0), x(1), x(2), x(3), x(4), x(5), c.u_d, c.r_d, c.psi_d,
                               c.e(0), c.e(1), c.e.norm(), c.pd(0), c.pd(1), x(3) - c.u_d,
                               x(5) - c.r_d, c.tau(0), c.tau(1), static_cast<double>(c.segment)};
      for (double value : values) result.columns[col++].push_back(value);
    }
  };

  auto accumulate = [&](std::size_t i, double t) {
    const ControlOutput& c = runners[i].last_output();
    const State& x = runners[i].state();
    std::vector<SegmentAccumulator>& acc = stats[i];
    if (acc.empty() || acc.back().summary.segment != c.segment) {
      SegmentAccumulator a;
      a.summary.segment = c.segment;
      a.summary.kind = mission.segments()[static_cast<std::size_t>(c.segment)].kind ==
                               SegmentSpec::Kind::kLine ? "line" : "arc";
      a.summary.t_start = t;
      acc.push_back(a);
    }
    SegmentAccumulator& a = acc.back();
    const double e = c.e.norm();
    a.summary.max_e = std::max(a.summary.max_e, e);
    a.summary.final_e = e;
    a.summary.t_end = t;
    a.summary.max_u_tilde = std::max(a.summary.max_u_tilde, std::abs(x(3) - c.u_d));
    a.summary.max_r_tilde = std::max(a.summary.max_r_tilde, std::abs(x(5) - c.r_d));
    a.sum_e2 += e * e;
    ++a.count;
  };

  for (long k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    for (std::size_t i = 0; i < runners.size(); ++i) {
      runners[i].CalcCommands(t, dt, k);
      accumulate(i, t);
    }
    if (k % output_every == 0) record(t);
    if (k == steps) break;
    for (VehicleRunner& runner : runners) runner.Advance(t, dt);
  }
  for (std::size_t i = 0; i < runners.size(); ++i) {
    for (SegmentAccumulator& a : stats[i]) {
      a.summary.rms_e = std::sqrt(a.sum_e2 / static_cast<double>(std::max(1L, a.count)));
      result.vehicles[i].segments.push_back(a.summary);
    }
  }
  return result;
}

}  // namespace shoal
