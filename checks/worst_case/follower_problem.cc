#include "checks/worst_case/follower_problem.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "checks/parallel/thread_pool.h"
#include "checks/worst_case/leader_loop.h"
#include "core/common/attributes.h"
#include "core/common/validate.h"
#include "core/estimation/observer.h"
#include "core/sim/follower.h"
#include "core/sim/rk4.h"

namespace shoal::checks {

namespace {

constexpr int kChunk = 16;
using Ad = AutoDiffN<kChunk>;
template <typename S>
using Z = internal::Vector9<S>;
template <typename S>
using W = internal::Vector4<S>;
template <typename S>
using Vector4 = Eigen::Matrix<S, 4, 1>;

// The follower's on-board state on one scalar: vehicle, observer, its own formation strategy
// (core/guidance/formation_strategy.h: strategy 1, 2 or 3, with either discontinuity avoidance).
template <typename S>
struct FollowerState {
  Vector6<S> x;
  Vector4<S> x_hat;
  bool initialized{false};
  BasicFormationStrategy<S> path;
};

template <typename S>
struct FollowerStepOutput {
  Vector2<S> tau;
  Vector2<S> e;
  S u_d;
  S r_d;
};

}  // namespace

struct FollowerWindowProblem::Impl {
  Impl(const Scenario& s, const VehicleConfig& f, const VehicleConfig& leader_config,
       const WorstCaseConfig& c)
      : config(c),
        follower(f),
        leader(s, leader_config, PerturbationSchedule::Kind::kNone, c.manoeuvre.enabled()),
        current(follower.in_current ? s.current_I : Vector2<double>::Zero()),
        dt(s.dt),
        observer(ObserverKind::kUpperCurrent,
                 PlaceObserverPoles(ObserverKind::kUpperCurrent,
                                    MakeDampedPoles(f.follower.observer.damping,
                                                    f.follower.observer.w1, f.follower.observer.w2))
                     .Ko,
                 s.dt),
        loop_d(MakeVehicleLoopParameters<double>(f)),
        model_d(f.model),
        loop_a(MakeVehicleLoopParameters<Ad>(f)),
        model_a(f.model.template cast<Ad>()) {}

  // The follower's law pair (core/control/vehicle_loop.h), as FollowerController's.
  template <typename S>
  const VehicleLoop<S>& loop() const {
    if constexpr (std::is_same_v<S, double>) {
      return loop_d;
    } else {
      return loop_a;
    }
  }
  template <typename S>
  const VehicleModel<S>& model() const {
    if constexpr (std::is_same_v<S, double>) {
      return model_d;
    } else {
      return model_a;
    }
  }

  template <typename S>
  Vector2<S> TrueCurrent(const W<S>& w) const {
    const Vector2<S> c = current.cast<S>();
    return config.signal == PerturbationSchedule::Kind::kCurrent
               ? Vector2<S>(c + w.template head<2>())
               : c;
  }
  // The scheduled error of the follower's d estimate (FollowerInputs::estimate_error).
  template <typename S>
  Vector2<S> EstimateError(const W<S>& w) const {
    return config.signal == PerturbationSchedule::Kind::kEstimateError
               ? Vector2<S>(w.template head<2>())
               : Vector2<S>(S(0.0), S(0.0));
  }

  // FollowerController::StepRelativePosition on a scalar (every fix is finite here). flatten, as
  // VehicleWindowProblem's step (vehicle_problem.cc): every call inside is inlined, the same bits.
  template <typename S>
  SHOAL_FLATTEN FollowerStepOutput<S> Step(double t, FollowerState<S>* f,
                                           const LeaderBroadcast<S>& b, const Vector2<S>& usbl_B,
                                           const Vector2<S>& estimate_error) const {
    const S psi = f->x(2);
    const Matrix2<S> R = Rotation(psi);
    if (!f->initialized) {
      const Vector2<S> e0 = -(R * usbl_B);
      f->x_hat << e0, S(0.0), S(0.0);
      f->initialized = true;
    }
    const FormationTarget<S> target = f->path.Step(t, b, usbl_B, psi);  // (5.4)-(5.14)
    const Vector2<S> y = -(R * usbl_B);
    const Vector2<S> estimate = f->x_hat.template tail<2>();
    const Vector2<S> d_hat = target.pd_dot_I - estimate - estimate_error;
    const Vector3<S> nu = f->x.template tail<3>();
    const StepReport<S> step =
        loop<S>().CalcStep(MakeVehicleLoopInputsFromError<S>(target.e, psi, R, nu, d_hat), nullptr);
    FollowerStepOutput<S> out;
    out.e = target.e;
    out.u_d = step.u_d;
    out.r_d = step.r_d;
    out.tau = step.tau;
    const Vector2<S> pL_dot = Rotation(b.chi_L) * Vector2<S>(b.V_L, S(0.0));
    const Vector2<S> z = R * Vector2<S>(f->x(3), S(0.0)) - pL_dot;
    const Vector4<S> next = observer.Phi().template cast<S>() * f->x_hat +
                            observer.Gz().template cast<S>() * z +
                            observer.Gy().template cast<S>() * y;
    f->x_hat = next;
    return out;
  }

  template <typename S>
  SHOAL_FLATTEN Vector6<S> Advance(double t, const Vector6<S>& x, const Vector2<S>& tau,
                                   const Vector2<S>& c) const {
    return Rk4Step(
        [&](double, const Vector6<S>& xs) { return CalcStateDerivative(model<S>(), xs, tau, c); },
        t, x, dt);
  }

  template <typename S>
  static Vector2<S> Usbl(const Z<S>& leader_z, const Vector6<S>& x) {
    const Vector2<S> rel = leader_z.template head<2>() - x.template head<2>();
    return Rotation(x(2)).transpose() * rel;
  }

  WorstCaseConfig config;
  VehicleConfig follower;
  internal::LeaderLoop<Ad> leader;
  Vector2<double> current;
  double dt;
  DiscreteObserver observer;
  VehicleLoop<double> loop_d;
  VehicleModel<double> model_d;
  VehicleLoop<Ad> loop_a;
  VehicleModel<Ad> model_a;
  // At the window's start (from the nominal run before it).
  Z<double> leader_start;
  Vector6<double> follower_start;
  std::unique_ptr<FollowerController> controller_start;
  std::unique_ptr<FollowerState<double>> mirror_start;
  // Without a manoeuvre the leader does not depend on p: its window, once.
  std::vector<Z<double>> leader_window;
};

namespace {

// One double run of the window with FollowerController (as Simulate): fills what is asked.
struct DoubleRun {
  std::vector<double> samples;
  WindowTrajectory trajectory;
  std::vector<Vector2<double>> mirror_e;  // the scalar-generic loop's e (MirrorDifference)
};

}  // namespace

FollowerWindowProblem::FollowerWindowProblem(const Scenario& scenario,
                                             const WorstCaseConfig& config)
    : WindowProblem(scenario, config) {
  if (!is_follower()) {
    ThrowParameterError("worst_case.vehicle", "\"" + vehicle().name + "\"",
                        "a relative-position follower");
  }
  const VehicleConfig& leader_config =
      scenario_.vehicles[static_cast<std::size_t>(manoeuvre_index_)];
  impl_ = std::make_unique<Impl>(scenario_, vehicle(), leader_config, config_);
  Impl& m = *impl_;
  // The nominal run before the window: the leader, FollowerController and the mirror side by side.
  Z<double> z = Z<double>::Zero();
  z.head<6>() = leader_config.initial;
  Vector6<double> x = vehicle().initial;
  FollowerController controller(vehicle(), m.dt);
  FollowerState<double> mirror{x, Vector4<double>::Zero(), false,
                               FormationStrategy(MakeFormationStrategyConfig(vehicle().follower))};
  const W<double> zero = W<double>::Zero();
  for (long k = 0; k < first_step_; ++k) {
    const double t = static_cast<double>(k) * m.dt;
    FollowerInputs in;
    in.psi = x(2);
    in.nu = x.tail<3>();
    in.broadcast = m.leader.Broadcast<double>(t, z, zero);
    in.usbl_B = Impl::Usbl<double>(z, x);
    const FollowerOutput out = controller.Step(t, in);
    mirror.x = x;
    m.Step<double>(t, &mirror, in.broadcast, in.usbl_B, Vector2<double>::Zero());
    z = m.leader.Step<double>(t, m.dt, z, zero);
    x = m.Advance<double>(t, x, out.tau, m.TrueCurrent<double>(zero));
  }
  m.leader_start = z;
  m.follower_start = x;
  m.controller_start = std::make_unique<FollowerController>(controller);
  mirror.x = x;
  m.mirror_start = std::make_unique<FollowerState<double>>(mirror);
  if (!config_.manoeuvre.enabled()) {
    for (int k = 0; k <= steps_; ++k) {
      m.leader_window.push_back(z);
      if (k < steps_) z = m.leader.Step<double>(Time(k), m.dt, z, zero);
    }
  }
}

FollowerWindowProblem::~FollowerWindowProblem() = default;

namespace {

// The window in double: FollowerController for the values, optionally the mirror next to it.
void RunDouble(const FollowerWindowProblem& problem, const FollowerWindowProblem::Impl& m,
               const std::vector<W<double>>& inputs, bool trajectory, bool mirror, DoubleRun* run);

}  // namespace

void FollowerWindowProblem::Samples(const Eigen::VectorXd& p, std::vector<double>* g) const {
  DoubleRun run;
  RunDouble(*this, *impl_, Inputs(p), false, false, &run);
  *g = std::move(run.samples);
}

WindowTrajectory FollowerWindowProblem::Trajectory(const Eigen::VectorXd& p) const {
  DoubleRun run;
  RunDouble(*this, *impl_, Inputs(p), true, false, &run);
  return run.trajectory;
}

double FollowerWindowProblem::MirrorDifference(const Eigen::VectorXd& p) const {
  DoubleRun run;
  RunDouble(*this, *impl_, Inputs(p), true, true, &run);
  double out = 0.0;
  for (std::size_t k = 0; k < run.mirror_e.size(); ++k) {
    const Vector2<double> e =
        run.trajectory.e_prime[k] + Vector2<double>(vehicle().outer.delta, 0.0);
    out = std::max(out, (run.mirror_e[k] - e).cwiseAbs().maxCoeff());
  }
  return out;
}

namespace {

void RunDouble(const FollowerWindowProblem& problem, const FollowerWindowProblem::Impl& m,
               const std::vector<W<double>>& inputs, bool trajectory, bool mirror, DoubleRun* run) {
  const int steps = problem.num_steps();
  const double delta = problem.vehicle().outer.delta;
  const bool manoeuvre = problem.config().manoeuvre.enabled();
  Z<double> z = m.leader_start;
  Vector6<double> x = m.follower_start;
  FollowerController controller(*m.controller_start);
  FollowerState<double> twin = *m.mirror_start;
  run->samples.resize(static_cast<std::size_t>(steps) + 1);
  WindowTrajectory& out = run->trajectory;
  std::vector<Vector2<double>> pd;
  for (int k = 0; k <= steps; ++k) {
    const int j = problem.Block(k);
    const W<double> w = j < 0 ? W<double>(W<double>::Zero()) : inputs[static_cast<std::size_t>(j)];
    const double t = problem.Time(k);
    if (!manoeuvre) z = m.leader_window[static_cast<std::size_t>(k)];
    FollowerInputs in;
    in.psi = x(2);
    in.nu = x.tail<3>();
    in.broadcast = m.leader.Broadcast<double>(t, z, w);
    in.usbl_B = FollowerWindowProblem::Impl::Usbl<double>(z, x);
    in.estimate_error = m.EstimateError<double>(w);
    const FollowerOutput f = controller.Step(t, in);
    const Vector2<double> e_prime = f.e - Vector2<double>(delta, 0.0);
    run->samples[static_cast<std::size_t>(k)] = e_prime.norm();
    const Vector2<double> current = m.TrueCurrent<double>(w);
    if (mirror) {
      twin.x = x;
      run->mirror_e.push_back(
          m.Step<double>(t, &twin, in.broadcast, in.usbl_B, in.estimate_error).e);
    }
    if (trajectory) {
      const Vector2<double> u_tilde(x(3) - f.u_d, x(5) - f.r_d);
      out.t.push_back(t);
      out.x.push_back(x);
      out.disturbance.push_back(w.head<2>());
      out.manoeuvre.push_back(w.tail<2>());
      out.e_prime.push_back(e_prime);
      out.e_prime_norm.push_back(e_prime.norm());
      out.u_tilde.push_back(u_tilde);
      out.lyapunov_margin.push_back(std::numeric_limits<double>::quiet_NaN());
      out.observer_error.push_back((f.estimate - current).norm());
      pd.push_back(x.head<2>() - Rotation(x(2)) * f.e);
      // d_hat = the strategy's pd_dot ((5.14) for strategy 3) - Vc_hat - the scheduled estimate
      // error; the true d uses the target's motion (below).
      out.d_tilde.push_back(-(f.pd_dot_I - f.estimate - in.estimate_error) - current);
    }
    if (k == steps) break;
    if (manoeuvre) z = m.leader.Step<double>(t, m.dt, z, w);
    x = m.Advance<double>(t, x, f.tau, current);
  }
  if (!trajectory) return;
  // d = pd_dot - Vc with pd_dot of the target's actual motion (central differences of the
  // target at the steps, one-sided at the ends): what (4.7) sees, the strategy's error in its
  // pd_dot included (a target that jumps gives a spike of jump / (2 dt)). Then w (4.12) = Gamma
  // u_tilde + [0, v] - R^T d_tilde.
  const double h = m.dt;
  for (std::size_t k = 0; k < pd.size(); ++k) {
    const std::size_t a = k == 0 ? 0 : k - 1;
    const std::size_t b = std::min(pd.size() - 1, k + 1);
    const Vector2<double> pd_dot = (pd[b] - pd[a]) / (static_cast<double>(b - a) * h);
    out.d_tilde[k] += pd_dot;
    const Vector2<double>& u = out.u_tilde[k];
    const Vector2<double> gamma_u(u(0), -delta * u(1));
    out.w.push_back(gamma_u + Vector2<double>(0.0, out.x[k](4)) -
                    Rotation(out.x[k](2)).transpose() * out.d_tilde[k]);
  }
}

}  // namespace

Eigen::VectorXd FollowerWindowProblem::WeightedGradient(const Eigen::VectorXd& p,
                                                        const SampleWeights& c) const {
  const Impl& m = *impl_;
  const int n = num_parameters();
  Eigen::VectorXd grad = Eigen::VectorXd::Zero(n);
  int last = -1;
  for (const auto& [k, weight] : c) {
    if (weight != 0.0) last = std::max(last, k);
  }
  if (last < 0 || n == 0) return grad;
  const std::vector<W<double>> inputs = Inputs(p);
  const bool signal = config_.signal != PerturbationSchedule::Kind::kNone;
  const bool manoeuvre = config_.manoeuvre.enabled();
  const int mo = manoeuvre_offset();
  const double delta = vehicle().outer.delta;
  std::vector<double> weight(static_cast<std::size_t>(last) + 1, 0.0);
  for (const auto& [k, value] : c) {
    if (k <= last) weight[static_cast<std::size_t>(k)] += value;
  }
  // One AutoDiff pass per chunk of kChunk parameters; the passes are independent (each writes
  // its own segment of grad), so they run on the problem's threads.
  const auto pass = [&](std::size_t chunk) {
    const int first = static_cast<int>(chunk) * kChunk;
    // The inputs on the AutoDiff scalar with this chunk's parameters seeded.
    std::vector<W<Ad>> w_ad(inputs.size());
    for (std::size_t j = 0; j < inputs.size(); ++j) {
      for (int i = 0; i < 4; ++i) w_ad[j](i) = Ad(inputs[j](i));
      const int jj = static_cast<int>(j);
      const int index[4] = {signal ? 2 * jj : -1, signal ? 2 * jj + 1 : -1,
                            manoeuvre ? mo + 2 * jj : -1, manoeuvre ? mo + 2 * jj + 1 : -1};
      for (int i = 0; i < 4; ++i) {
        // d value / d p: 1 for the signal, the bound for the manoeuvre (in units of its bounds).
        const double unit = i < 2 ? 1.0 : i == 2 ? config_.manoeuvre.speed : config_.manoeuvre.rate;
        if (index[i] >= first && index[i] < first + kChunk)
          w_ad[j](i).derivatives()(index[i] - first) = unit;
      }
    }
    Z<Ad> z;
    for (int i = 0; i < 9; ++i) z(i) = Ad(m.leader_start(i));
    FollowerState<Ad> f{m.follower_start.cast<Ad>(), m.mirror_start->x_hat.cast<Ad>(),
                        m.mirror_start->initialized,
                        BasicFormationStrategy<Ad>::CastFrom(m.mirror_start->path)};
    for (int i = 0; i < 6; ++i) f.x(i) = Ad(m.follower_start(i));
    for (int i = 0; i < 4; ++i) f.x_hat(i) = Ad(m.mirror_start->x_hat(i));
    const W<Ad> zero_w = W<Ad>::Constant(Ad(0.0));
    for (int k = 0; k <= last; ++k) {
      const int j = Block(k);
      const W<Ad>& w = j < 0 ? zero_w : w_ad[static_cast<std::size_t>(j)];
      const double t = Time(k);
      if (!manoeuvre) {
        for (int i = 0; i < 9; ++i) z(i) = Ad(m.leader_window[static_cast<std::size_t>(k)](i));
      }
      const LeaderBroadcast<Ad> b = m.leader.Broadcast<Ad>(t, z, w);
      const Vector2<Ad> usbl = Impl::Usbl<Ad>(z, f.x);
      const FollowerStepOutput<Ad> out = m.Step<Ad>(t, &f, b, usbl, m.EstimateError<Ad>(w));
      if (weight[static_cast<std::size_t>(k)] != 0.0) {
        using std::sqrt;
        const Vector2<Ad> e_prime(out.e(0) - Ad(delta), out.e(1));
        const Ad g = sqrt(e_prime.squaredNorm());
        const int width = std::min(kChunk, n - first);
        grad.segment(first, width) +=
            weight[static_cast<std::size_t>(k)] * g.derivatives().head(width);
      }
      if (k == last) break;
      if (manoeuvre) z = m.leader.Step<Ad>(t, m.dt, z, w);
      f.x = m.Advance<Ad>(t, f.x, out.tau, m.TrueCurrent<Ad>(w));
    }
  };
  const auto chunks = static_cast<std::size_t>((n + kChunk - 1) / kChunk);
  parallel::ForEachIndex(chunks, threads(), pass);
  return grad;
}

std::unique_ptr<WindowProblem> MakeWindowProblem(const Scenario& scenario,
                                                 const WorstCaseConfig& config) {
  ValidateWorstCaseConfig(scenario, config);
  const int index = config.vehicle.empty() ? 0 : FindVehicle(scenario, config.vehicle);
  if (scenario.vehicles[static_cast<std::size_t>(index)].role == VehicleRole::kRelativePosition) {
    return std::make_unique<FollowerWindowProblem>(scenario, config);
  }
  return std::make_unique<VehicleWindowProblem>(scenario, config);
}

}  // namespace shoal::checks
