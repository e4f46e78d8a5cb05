#include "core/sim/simulation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string_view>
#include <utility>

#include "core/common/attributes.h"
#include "core/sim/follower.h"
#include "core/sim/rk4.h"
#include "core/sim/sea_trial.h"
#include "core/sim/segment_stats.h"

namespace shoal {

namespace {

using State = VehicleState<double>;

// What a control law produced at one instant, kept for logging.
struct ControlOutput {
  Vector2<double> tau{0.0, 0.0};
  double u_d{0.0};
  double r_d{0.0};
  // The outer law's [u_d, r_d] at this instant's own state, against which u_tilde (4.12) is
  // taken: [u_d, r_d] itself except under a sampled outer law, whose u_d, r_d are held.
  Vector2<double> law{0.0, 0.0};
  double psi_d{0.0};
  Vector2<double> e{0.0, 0.0};
  Vector2<double> pd{0.0, 0.0};
  int segment{0};
  // Followers only.
  Vector2<double> estimate{0.0, 0.0};  // Vc_hat or d_hat
  Vector2<double> pd_dot{0.0, 0.0};    // relative position: (5.14)
  Vector2<double> Mp{0.0, 0.0};        // ranges: localisation in {M}
  LocalisationStatus status{LocalisationStatus::kOk};
};

// One vehicle's closed loop: model, controllers and controller state.
class VehicleRunner {
 public:
  VehicleRunner(const VehicleConfig& config, const Mission& mission, const Vector2<double>& current,
                double dt)
      : config_(config),
        mission_(mission),
        current_(config.in_current ? current : Vector2<double>::Zero()),
        loop_(MakeVehicleLoopParameters(config)),
        state_(config.initial),
        steps_per_control_(config.control_rate > 0.0 ? std::lround(1.0 / (config.control_rate * dt))
                                                     : 0),
        steps_per_inner_(config.inner_rate > 0.0 ? std::lround(1.0 / (config.inner_rate * dt))
                                                 : 0) {}

  const State& state() const { return state_; }
  const ControlOutput& last_output() const { return last_; }
  const VehicleConfig& config() const { return config_; }
  const Vector2<double>& current() const { return current_; }
  bool is_follower() const { return follower_.has_value(); }
  // A law gave a non-finite command (VehicleLoop replaced it by zero thrust): the run has
  // diverged, as a non-finite state has.
  bool invalid_command() const { return invalid_command_; }

  // Builds the on-board follower loop (followers only).
  void MakeFollower(double dt) { follower_.emplace(config_, dt); }

  // A follower's commands at t from what reached it; held over the step. `ranges_pd` is a
  // ranges follower's target in {I} from the true geometry, for logging and statistics only;
  // a relative-position follower's target is p - R(psi) e, from its own error (5.11).
  void CalcFollowerCommands(double t, const FollowerInputs& in, const Vector2<double>& ranges_pd) {
    const FollowerOutput f = follower_->Step(t, in);
    if (f.status_command == StepStatus::kInvalidCommand) invalid_command_ = true;
    last_.tau = f.tau;
    last_.u_d = f.u_d;
    last_.r_d = f.r_d;
    last_.law = Vector2<double>(f.u_d, f.r_d);
    last_.psi_d = state_(2);
    last_.e = f.e;
    last_.pd = config_.role == VehicleRole::kRanges
                   ? ranges_pd
                   : Vector2<double>(state_.head<2>() - Rotation(state_(2)) * f.e);
    last_.segment = mission_.Evaluate(t).segment;
    last_.estimate = f.estimate;
    last_.pd_dot = f.pd_dot_I;
    last_.Mp = f.Mp;
    last_.status = f.status;
  }

  // Computes the commands at t from the state at t (for a discrete controller, only at its
  // ticks; it holds them in between). Allocation-free. flatten (here and in Advance): every call
  // inside is inlined, the laws, the model, RK4 and Eigen's kernels; the same bits (SSE2, no
  // contraction), about 10 % off BM_SimulateS1.
  SHOAL_FLATTEN void CalcCommands(double t, double dt, long step_index) {
    perturbation_ = config_.perturbation.ValueAt(t);
    manoeuvre_value_ = config_.perturbation.ManoeuvreAt(t);
    if (steps_per_control_ == 0) {
      // R(psi) at (t, state_) is kept for the RK4 step's first stage (Advance).
      rotation_ = Rotation(state_(2));
      last_ = CalcContinuous(t, state_, manoeuvre_, rotation_);
    } else if (config_.controller == ControllerKind::kHeadingSurge) {
      if (step_index % steps_per_control_ == 0)
        last_ = CalcDiscrete(t, state_, dt * steps_per_control_);
    } else {
      CalcSampled(t, step_index);
    }
  }

  // Advances the state from t to t + dt: a continuous law is evaluated at every RK4 stage
  // (for a sampled outer law, StageTorque); a heading-surge law's and a follower's torques are
  // held (zero-order hold). A leader's manoeuvre state is integrated with it either way.
  SHOAL_FLATTEN void Advance(double t, double dt) {
    if (!follower_ && config_.controller != ControllerKind::kHeadingSurge) {
      // A scheduled perturbation is held over the step (PerturbationSchedule).
      perturbation_ = config_.perturbation.ValueAt(t);
      const Vector2<double> current =
          config_.perturbation.kind == PerturbationSchedule::Kind::kCurrent
              ? Vector2<double>(current_ + perturbation_)
              : current_;
      if (has_manoeuvre()) {
        // The manoeuvring target's deviation m is integrated with the vehicle (one RK4 on [x; m]).
        manoeuvre_value_ = config_.perturbation.ManoeuvreAt(t);
        using Joint = Eigen::Matrix<double, 9, 1>;
        Joint z;
        z << state_, manoeuvre_;
        z = Rk4Step(
            [this, &current](double stage_t, const Joint& zs) {
              const State x = zs.head<6>();
              const Vector3<double> m = zs.tail<3>();
              Joint dz;
              dz << CalcStateDerivative(config_.model, x,
                                        ThrusterTau(config_.thrusters, StageTorque(stage_t, x, m)),
                                        current),
                  LeaderManoeuvreRate<double>(mission_.Evaluate(stage_t), m, manoeuvre_value_);
              return dz;
            },
            t, z, dt);
        state_ = z.head<6>();
        manoeuvre_ = z.tail<3>();
        return;
      }
      // One rotation R(psi) per stage, for the law and the kinematics.
      const auto field = [this, &current](double stage_t, const State& x) {
        const Matrix2<double> R = Rotation(x(2));
        return CalcStateDerivative(
            config_.model, x,
            ThrusterTau(config_.thrusters, StageTorque(stage_t, x, manoeuvre_, R)), current, R);
      };
      if (steps_per_control_ == 0) {
        // The continuous law's torque at (t, state_) is last_.tau: CalcCommands evaluated it at
        // this t and state (the same inputs, so the same bits), so k1 needs only the model, with
        // the rotation CalcCommands computed there.
        const State k1 = CalcStateDerivative(
            config_.model, state_, ThrusterTau(config_.thrusters, last_.tau), current, rotation_);
        state_ = Rk4StepFrom(field, t, state_, k1, dt);
      } else {
        state_ = Rk4Step(field, t, state_, dt);
      }
      return;
    }
    // The thrusters' forces from the held command (Sec. 3.5).
    const Vector2<double> tau = ThrusterTau(config_.thrusters, last_.tau);
    // A relative-position follower's scheduled time-varying current (PerturbationSchedule).
    const Vector2<double> current =
        config_.perturbation.kind == PerturbationSchedule::Kind::kCurrent
            ? Vector2<double>(current_ + config_.perturbation.ValueAt(t))
            : current_;
    state_ = Rk4Step(
        [this, &tau, &current](double, const State& x) {
          return CalcStateDerivative(config_.model, x, tau, current);
        },
        t, state_, dt);
  }

  bool has_manoeuvre() const { return !config_.perturbation.manoeuvre.empty(); }

  // The broadcast (V_L, chi_L, w_L) of a manoeuvring leader: its virtual target's, as
  // Network::Broadcast gives the mission's.
  LeaderBroadcast<double> ManoeuvredBroadcast(double t) const {
    const PathSample<double> target = ApplyLeaderManoeuvre<double>(
        mission_.Evaluate(t), manoeuvre_, config_.perturbation.ManoeuvreAt(t));
    return {target.pd_dot_I.norm(), target.chi, target.chi_dot};
  }

 private:
  Vector2<double> DisturbanceEstimate(const PathSample<double>& target) const {
    Vector2<double> d_hat = CalcDisturbanceEstimate(config_.disturbance, target.pd_dot_I, current_);
    // A scheduled estimate error d_tilde = d - d_hat (PerturbationSchedule).
    if (config_.perturbation.kind == PerturbationSchedule::Kind::kEstimateError)
      d_hat -= perturbation_;
    return d_hat;
  }

  // The target at t under the manoeuvre state m (the mission's without a manoeuvre). The
  // mission's target at the last time asked is kept: RK4's second and third stages are at the
  // same t + dt/2 (a pure function of t, so the same bits).
  PathSample<double> TargetAt(double t, const Vector3<double>& m) const {
    if (t != target_time_) {
      target_time_ = t;
      target_ = mission_.Evaluate(t);
    }
    return has_manoeuvre() ? ApplyLeaderManoeuvre<double>(target_, m, manoeuvre_value_) : target_;
  }

  // What a step of the loop logs against the target; a non-finite command marks the run.
  ControlOutput Output(const StepReport<double>& step, const PathSample<double>& target) const {
    if (step.status == StepStatus::kInvalidCommand) invalid_command_ = true;
    ControlOutput out;
    out.tau = step.tau;
    out.u_d = step.u_d;
    out.r_d = step.r_d;
    out.law = Vector2<double>(step.u_d, step.r_d);
    out.psi_d = step.psi_d;
    out.e = step.e;
    out.pd = target.pd_I;
    out.segment = target.segment;
    return out;
  }

  // The loop's inputs at the state x against the target; R = R(psi) of x(2), computed once by
  // the caller. The feedforward: the true d = pd_dot - Vc for the full-information law (4.8),
  // else the vehicle's d_hat.
  VehicleLoopInputs<double> LoopInputs(const PathSample<double>& target, const State& x,
                                       const Matrix2<double>& R) const {
    const Vector2<double> d = config_.controller == ControllerKind::kFullInformation
                                  ? Vector2<double>(target.pd_dot_I - current_)
                                  : DisturbanceEstimate(target);
    return MakeVehicleLoopInputs<double>(x.head<2>(), x(2), R, x.tail<3>(), target.pd_I, d);
  }

  ControlOutput CalcContinuous(double t, const State& x, const Vector3<double>& m) const {
    return CalcContinuous(t, x, m, Rotation(x(2)));
  }
  ControlOutput CalcContinuous(double t, const State& x, const Vector3<double>& m,
                               const Matrix2<double>& R) const {
    const PathSample<double> target = TargetAt(t, m);
    return Output(loop_.CalcStep(LoopInputs(target, x, R), nullptr), target);
  }

  // The torque at an RK4 stage: the continuous law's; under a sampled outer law the continuous
  // inner loop (4.22) on the held u_d, r_d, or a sampled inner loop's held torque.
  Vector2<double> StageTorque(double t, const State& x, const Vector3<double>& m) const {
    return StageTorque(t, x, m, Rotation(x(2)));
  }
  Vector2<double> StageTorque(double t, const State& x, const Vector3<double>& m,
                              const Matrix2<double>& R) const {
    if (steps_per_control_ == 0) return CalcContinuous(t, x, m, R).tau;
    if (steps_per_inner_ > 0) return last_.tau;
    return loop_.CalcInner(x.tail<3>(), last_.u_d, last_.r_d);
  }

  // A sampled outer law: (4.11) (or (4.8)) at its ticks, u_d and r_d held in between; the inner
  // loop (4.22) at its own ticks (torques held), or continuously (StageTorque). The logged error
  // and target are the true ones at t, between the samples too.
  void CalcSampled(double t, long step_index) {
    const PathSample<double> target = TargetAt(t, manoeuvre_);
    const OuterLoopCommand<double> now =
        loop_.CalcOuter(LoopInputs(target, state_, Rotation(state_(2))));
    if (step_index % steps_per_control_ == 0) {
      last_.u_d = now.u_d;
      last_.r_d = now.r_d;
    }
    if (steps_per_inner_ == 0 || step_index % steps_per_inner_ == 0) {
      last_.tau = loop_.CalcInner(state_.tail<3>(), last_.u_d, last_.r_d);
    }
    last_.law = Vector2<double>(now.u_d, now.r_d);
    if (!std::isfinite(last_.u_d) || !std::isfinite(last_.r_d) || !last_.tau.allFinite() ||
        !last_.law.allFinite()) {
      // As VehicleLoop::CalcStep: zero thrust for a non-finite command, and the run stops as
      // diverged after this step (invalid_command).
      last_.u_d = 0.0;
      last_.r_d = 0.0;
      last_.tau.setZero();
      last_.law.setZero();
      invalid_command_ = true;
    }
    last_.psi_d = state_(2);
    last_.e = now.error.e;
    last_.pd = target.pd_I;
    last_.segment = target.segment;
  }

  ControlOutput CalcDiscrete(double t, const State& x, double period) {
    const PathSample<double> target = mission_.Evaluate(t);
    VehicleLoopInputs<double> in = MakeVehicleLoopInputs<double>(
        x.head<2>(), x(2), Rotation(x(2)), x.tail<3>(), target.pd_I, DisturbanceEstimate(target));
    in.period = period;
    return Output(loop_.CalcStep(in, &loop_state_), target);  // (6.2)-(6.5) + PID
  }

  const VehicleConfig& config_;
  const Mission& mission_;
  Vector2<double> current_;
  Vector2<double> perturbation_{0.0, 0.0};     // the schedule's value over the current step
  Vector3<double> manoeuvre_{0.0, 0.0, 0.0};   // a manoeuvring target's deviation state m
  Vector2<double> manoeuvre_value_{0.0, 0.0};  // its [dV, dw] over the current step
  VehicleLoop<double> loop_;
  VehicleLoopState<double> loop_state_;
  State state_;
  long steps_per_control_;
  long steps_per_inner_;  // 0: the inner loop is continuous
  ControlOutput last_;
  std::optional<FollowerController> follower_;
  // Set by a step whose command was not finite, RK4 stages included (hence mutable: a stage's
  // law is evaluated in a const method); read by the divergence check after each step.
  mutable bool invalid_command_{false};
  Matrix2<double> rotation_{Matrix2<double>::Identity()};  // R(psi) of state_ at CalcCommands
  // The mission's target at target_time_ (TargetAt's cache; NaN: none yet).
  mutable double target_time_{std::numeric_limits<double>::quiet_NaN()};
  mutable PathSample<double> target_{};
};

}  // namespace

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

void SimulationResult::AddVehicleColumns(std::string_view vehicle,
                                         std::initializer_list<std::span<const Signal>> groups) {
  std::array<int, kSignalCount>& index = signal_columns.emplace_back();
  index.fill(-1);
  for (const std::span<const Signal> signals : groups) {
    for (const Signal sig : signals) {
      index[static_cast<std::size_t>(sig)] = static_cast<int>(column_names.size());
      std::string name(vehicle);
      name += '/';
      name += SignalName(sig);
      column_names.push_back(std::move(name));
    }
  }
}

int SimulationResult::FindVehicle(std::string_view name) const {
  for (std::size_t i = 0; i < vehicles.size(); ++i) {
    if (vehicles[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

bool SimulationResult::HasSeries(std::size_t vehicle, Signal s) const {
  return vehicle < signal_columns.size() &&
         signal_columns[vehicle][static_cast<std::size_t>(s)] >= 0;
}

const std::vector<double>& SimulationResult::Series(std::size_t vehicle, Signal s) const {
  if (!HasSeries(vehicle, s)) {
    const std::string who = vehicle < vehicles.size() ? "vehicle \"" + vehicles[vehicle].name + "\""
                                                      : "vehicle " + std::to_string(vehicle);
    throw std::out_of_range(who + " has no series \"" + std::string(SignalName(s)) +
                            "\" in the result");
  }
  return columns[static_cast<std::size_t>(signal_columns[vehicle][static_cast<std::size_t>(s)])];
}

const std::vector<double>& SimulationResult::Series(std::string_view vehicle, Signal s) const {
  const int i = FindVehicle(vehicle);
  if (i < 0) throw std::out_of_range("no vehicle \"" + std::string(vehicle) + "\" in the result");
  return Series(static_cast<std::size_t>(i), s);
}

void DropSignals(SimulationResult* result, std::span<const Signal> signals) {
  std::vector<bool> drop(result->column_names.size(), false);
  for (std::array<int, kSignalCount>& index : result->signal_columns) {
    for (const Signal sig : signals) {
      int& column = index[static_cast<std::size_t>(sig)];
      if (column >= 0) drop[static_cast<std::size_t>(column)] = true;
      column = -1;
    }
  }
  // The new index of each kept column.
  std::vector<int> moved_to(result->column_names.size(), -1);
  std::size_t kept = 0;
  for (std::size_t i = 0; i < result->column_names.size(); ++i) {
    if (drop[i]) continue;
    moved_to[i] = static_cast<int>(kept);
    if (kept != i) {
      result->column_names[kept] = std::move(result->column_names[i]);
      result->columns[kept] = std::move(result->columns[i]);
    }
    ++kept;
  }
  result->column_names.resize(kept);
  result->columns.resize(kept);  // the moved-from and dropped vectors are destroyed here
  for (std::array<int, kSignalCount>& index : result->signal_columns) {
    for (int& column : index) {
      if (column >= 0) column = moved_to[static_cast<std::size_t>(column)];
    }
  }
}

namespace {

// The MORPH network of Sec. 5.1.4 and 5.2.4: builds what reaches follower i from the true
// states, along its links only. The follower's loop never sees these states.
class Network {
 public:
  Network(const Scenario& scenario, const Mission& mission)
      : scenario_(scenario), mission_(mission) {
    for (const VehicleConfig& v : scenario.vehicles) {
      std::vector<int> leaders;
      for (const std::string& name : v.follower.follows)
        leaders.push_back(FindVehicle(scenario, name));
      leaders_.push_back(leaders);
      relays_.push_back(v.follower.relay.empty() ? -1 : FindVehicle(scenario, v.follower.relay));
    }
  }

  // The leader's broadcast (V_L, chi_L, w_L): the nominal values of its mission at t, as in the
  // trials (Sec. 6.3.1); zero speed and rate once the mission is over.
  LeaderBroadcast<double> Broadcast(double t) const {
    const PathSample<double> target = mission_.Evaluate(t);
    return {target.pd_dot_I.norm(), target.chi, target.chi_dot};
  }

  // `ranges_pd`: a ranges follower's true target in {I} (for logging only).
  FollowerInputs Inputs(std::size_t i, double t, const std::vector<VehicleRunner>& runners,
                        Vector2<double>* ranges_pd) const {
    const State& own = runners[i].state();
    const VehicleConfig& v = scenario_.vehicles[i];
    FollowerInputs in;
    in.psi = own(2);
    in.nu = own.tail<3>();
    const Vector2<double> p = own.head<2>();
    const std::vector<int>& leaders = leaders_[i];
    if (v.role == VehicleRole::kRelativePosition) {
      const Vector2<double> pL = runners[static_cast<std::size_t>(leaders[0])].state().head<2>();
      const VehicleRunner& leader = runners[static_cast<std::size_t>(leaders[0])];
      in.broadcast = leader.has_manoeuvre() ? leader.ManoeuvredBroadcast(t)
                                            : Broadcast(t);  // via the GCV (5.1.4)
      // The USBL fix: the follower's own, or the relay's fixes of leader and follower combined.
      const int g = relays_[i];
      const Vector2<double> rel_I =
          g < 0 ? Vector2<double>(pL - p)
                : Vector2<double>((pL - runners[static_cast<std::size_t>(g)].state().head<2>()) -
                                  (p - runners[static_cast<std::size_t>(g)].state().head<2>()));
      in.usbl_B = Rotation(in.psi).transpose() * rel_I;
      if (v.perturbation.kind == PerturbationSchedule::Kind::kEstimateError)
        in.estimate_error = v.perturbation.ValueAt(t);
    } else {
      const Vector2<double> p1 = runners[static_cast<std::size_t>(leaders[0])].state().head<2>();
      const Vector2<double> p2 = runners[static_cast<std::size_t>(leaders[1])].state().head<2>();
      in.range1 = (p - p1).norm();
      in.range2 = (p - p2).norm();
      const Vector2<double> baseline = p1 - p2;
      in.baseline = baseline.norm();
      in.psi_M = std::atan2(baseline(1), baseline(0));
      in.side = CalcDisambiguationSide(p1, p2, p);
      *ranges_pd = 0.5 * (p1 + p2) + Rotation(in.psi_M) * v.follower.target_M;
    }
    return in;
  }

  // One line per link, for summary.json.
  std::vector<std::string> Links() const {
    std::vector<std::string> out;
    for (std::size_t i = 0; i < scenario_.vehicles.size(); ++i) {
      const VehicleConfig& v = scenario_.vehicles[i];
      if (v.role == VehicleRole::kLeader) continue;
      const std::string relay = v.follower.relay.empty() ? "" : v.follower.relay;
      if (v.role == VehicleRole::kRelativePosition) {
        const std::string& leader = v.follower.follows[0];
        out.push_back(leader + " -> " + (relay.empty() ? v.name : relay + " -> " + v.name) +
                      ": broadcast (V_L, chi_L, w_L)");
        out.push_back((relay.empty() ? v.name : relay) + " USBL -> " + v.name + ": position of " +
                      leader + " relative to " + v.name);
      } else {
        const std::string source = relay.empty() ? v.follower.follows[0] : relay;
        out.push_back(v.follower.follows[0] + ", " + v.follower.follows[1] + " pingers -> " +
                      v.name + ": ranges d1, d2");
        out.push_back(source + " -> " + v.name + ": psi_M, baseline d, disambiguation bit");
      }
    }
    return out;
  }

 private:
  const Scenario& scenario_;
  const Mission& mission_;
  std::vector<std::vector<int>> leaders_;
  std::vector<int> relays_;
};

}  // namespace

SimulationResult Simulate(const Scenario& scenario, const SimulationProgress& progress) {
  ValidateScenario(scenario);
  if (scenario.realism.enabled) return SimulateSeaTrial(scenario, progress);
  const Mission mission(scenario.mission);
  const Network network(scenario, mission);
  const double dt = scenario.dt;
  const double duration = EffectiveDuration(scenario);
  const long steps = static_cast<long>(std::ceil(duration / dt - 1e-9));
  const long output_every = std::max(1L, std::lround(1.0 / (scenario.output_rate * dt)));

  SimulationResult result;
  result.scenario = scenario.name;
  result.dt = dt;
  result.duration = static_cast<double>(steps) * dt;
  result.information_flow = network.Links();
  std::vector<VehicleRunner> runners;
  runners.reserve(scenario.vehicles.size());
  std::vector<SegmentStats> stats(scenario.vehicles.size());
  for (std::size_t i = 0; i < scenario.vehicles.size(); ++i) {
    const VehicleConfig& v = scenario.vehicles[i];
    runners.emplace_back(v, mission, scenario.current_I, dt);
    if (v.role != VehicleRole::kLeader) runners.back().MakeFollower(dt);
    result.AddVehicleColumns(v.name, {VehicleSignals(), FollowerSignals(v.role)});
    ControllerTiming timing = DescribeControllerTiming(scenario, v);
    result.vehicles.push_back({v.name,
                               std::string(ToString(v.role)),
                               std::string(ToString(v.controller)),
                               std::move(timing.outer),
                               std::move(timing.inner),
                               {},
                               {}});
  }
  result.columns.assign(result.column_names.size(), {});
  // Every output_every-th step and the last one: a run whose steps are not a whole number of
  // rows has one more (S3: 36,567 steps, 3,658 rows). Reserving one row short made every column
  // reallocate to twice its size at the last row (1.5 GB for 1000 vehicles).
  const std::size_t rows =
      static_cast<std::size_t>(steps / output_every + 1 + (steps % output_every != 0 ? 1 : 0));
  result.time.reserve(rows);
  for (auto& c : result.columns) c.reserve(rows);

  auto record = [&](double t) {
    result.time.push_back(t);
    std::size_t col = 0;
    for (const VehicleRunner& runner : runners) {
      const State& x = runner.state();
      const ControlOutput& c = runner.last_output();
      const ThrusterOutput thrust = ApplyThrusters(runner.config().thrusters, c.tau);
      const auto values =
          VehicleSignalValues(x, c.u_d, c.r_d, c.psi_d, c.e, c.pd, c.law, c.tau, c.segment, thrust);
      for (double value : values) result.columns[col++].push_back(value);
      switch (runner.config().role) {
        case VehicleRole::kLeader:
          break;
        case VehicleRole::kRelativePosition:
          for (double value : {c.estimate(0), c.estimate(1), c.pd_dot(0), c.pd_dot(1)}) {
            result.columns[col++].push_back(value);
          }
          break;
        case VehicleRole::kRanges:
          for (double value :
               {c.estimate(0), c.estimate(1), c.Mp(0), c.Mp(1), static_cast<double>(c.status)}) {
            result.columns[col++].push_back(value);
          }
          break;
      }
    }
  };

  // The estimate's truth: Vc for the upper segment; d = pd_dot - Vc for the lower one, with
  // pd_dot from the true target's motion over the last step.
  std::vector<Vector2<double>> previous_pd(runners.size(), Vector2<double>::Zero());
  auto estimate_error = [&](std::size_t i, long k) -> double {
    const VehicleRunner& runner = runners[i];
    const ControlOutput& c = runner.last_output();
    if (runner.config().role == VehicleRole::kRelativePosition)
      return (c.estimate - runner.current()).norm();
    if (k == 0) return -1.0;
    const Vector2<double> d_true = (c.pd - previous_pd[i]) / dt - runner.current();
    return (c.estimate - d_true).norm();
  };

  auto accumulate = [&](std::size_t i, double t, long k) {
    const ControlOutput& c = runners[i].last_output();
    const State& x = runners[i].state();
    const double err = runners[i].is_follower() ? estimate_error(i, k) : -1.0;
    stats[i].Add(mission, c.segment, t, c.e.norm(), x(3) - c.law(0), x(5) - c.law(1), err);
    if (runners[i].is_follower()) previous_pd[i] = c.pd;
  };

  for (long k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    if (progress && k % kProgressSteps == 0 && k > 0) progress(t, duration);
    for (std::size_t i = 0; i < runners.size(); ++i) {
      if (runners[i].is_follower()) {
        Vector2<double> ranges_pd = Vector2<double>::Zero();
        const FollowerInputs in = network.Inputs(i, t, runners, &ranges_pd);
        runners[i].CalcFollowerCommands(t, in, ranges_pd);
      } else {
        runners[i].CalcCommands(t, dt, k);
      }
      accumulate(i, t, k);
    }
    if (k % output_every == 0 || k == steps) record(t);  // the end of the run is always a row
    if (k == steps) break;
    for (VehicleRunner& runner : runners) runner.Advance(t, dt);
    for (const VehicleRunner& runner : runners) {
      const State& x = runner.state();
      if (runner.invalid_command() || !x.allFinite() ||
          x.cwiseAbs().maxCoeff() > kDivergenceLimit) {
        result.diverged = true;
        result.diverged_vehicle = runner.config().name;
        result.diverged_time = t + dt;
        break;
      }
    }
    if (result.diverged) {
      // Close every series at the last finite instant, t.
      if (result.time.empty() || result.time.back() != t) record(t);
      break;
    }
  }
  if (result.diverged) result.duration = result.time.back();
  for (std::size_t i = 0; i < runners.size(); ++i) result.vehicles[i].segments = stats[i].Finish();
  return result;
}

}  // namespace shoal
