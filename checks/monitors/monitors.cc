#include "checks/monitors/monitors.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <nlohmann/json.hpp>

#include "checks/bounds/input_bounds.h"
#include "core/common/validate.h"
#include "core/control/closed_loop.h"
#include "core/estimation/observer.h"
#include "core/io/atomic_file.h"
#include "core/io/svg_plot.h"
#include "proofs/certificate.h"
#include "proofs/prop42.h"
#include "proofs/recheck.h"
#include "core/io/json_number.h"

namespace shoal::checks {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// m/s between two samples: a jump of d or d_hat, not motion (a 0.5 m/s target in a 10 m turn
// turns its velocity by 0.0025 m/s in 0.1 s).
constexpr double kInputJump = 0.02;

// Collects runs of consecutive violating samples of one check into events.
class EventRecorder {
 public:
  EventRecorder(std::string check, std::size_t max_events, std::vector<MonitorEvent>* out)
      : check_(std::move(check)), max_events_(max_events), out_(out) {}

  // `excess` > 0 ranks how bad the sample is.
  void Violation(double t, double value, double limit, double excess,
                 const Vector6<double>& state) {
    ++count_;
    if (!open_) {
      open_ = true;
      current_ = MonitorEvent{check_, t, t, t, value, limit, state};
      worst_excess_ = excess;
    }
    current_.t_end = t;
    if (excess > worst_excess_) {
      worst_excess_ = excess;
      current_.t_worst = t;
      current_.value = value;
      current_.limit = limit;
      current_.state = state;
    }
  }
  void Ok() { Close(); }
  long Finish() {
    Close();
    return count_;
  }

 private:
  void Close() {
    if (open_ && emitted_ < max_events_) {
      out_->push_back(current_);
      ++emitted_;
    }
    open_ = false;
  }
  std::string check_;
  std::size_t max_events_;
  std::vector<MonitorEvent>* out_;
  MonitorEvent current_;
  double worst_excess_{0.0};
  bool open_{false};
  std::size_t emitted_{0};
  long count_{0};
};

double LambdaMin(const Matrix2<double>& K) {
  return Eigen::SelfAdjointEigenSolver<Matrix2<double>>(K).eigenvalues().minCoeff();
}

std::size_t VehicleIndex(const Scenario& scenario, const std::string& name) {
  for (std::size_t i = 0; i < scenario.vehicles.size(); ++i) {
    if (scenario.vehicles[i].name == name) return i;
  }
  return 0;  // ValidateScenario guarantees the name exists
}

// |b| of the upper-segment observer (5.20) of relative-position follower `index` at the rows:
// with e_U = p - pL, e_U_dot = z + Vc + b, z = R(psi) [u, 0] - R(chi_L) [V_L, 0] from the
// broadcast, so b = R(psi) [0, v] + R(chi_L) [V_L, 0] - pL_dot. The thesis's b is the sway
// alone (the leader moving exactly as it broadcasts); here the leader's true velocity (its
// logged surge and sway, plus the current if it is in it) enters too, so a leader lagging its
// manoeuvring target is an input the bound accounts for, not a violation.
std::vector<double> ObserverInputNorms(const Scenario& scenario, const SimulationResult& r,
                                       std::size_t index,
                                       const std::vector<PathSample<double>>& leader_targets) {
  const VehicleConfig& v = scenario.vehicles[index];
  const VehicleConfig& leader = scenario.vehicles[VehicleIndex(scenario, v.follower.follows[0])];
  const std::string& p = v.name;
  const std::string& lp = leader.name;
  const std::vector<double>& leader_psi = r.Series(lp, Signal::kPsi);
  const std::vector<double>& leader_u = r.Series(lp, Signal::kU);
  const std::vector<double>& leader_v = r.Series(lp, Signal::kV);
  const std::vector<double>& psi = r.Series(p, Signal::kPsi);
  const std::vector<double>& sway = r.Series(p, Signal::kV);
  const Vector2<double> leader_current =
      leader.in_current ? scenario.current_I : Vector2<double>::Zero();
  std::vector<double> out(r.time.size());
  for (std::size_t k = 0; k < r.time.size(); ++k) {
    const PathSample<double>& target = leader_targets[k];
    const Vector2<double> leader_velocity =
        Rotation(leader_psi[k]) * Vector2<double>(leader_u[k], leader_v[k]) + leader_current;
    const Vector2<double> b = Rotation(psi[k]) * Vector2<double>(0.0, sway[k]) +
                              Rotation(target.chi) * Vector2<double>(target.pd_dot_I.norm(), 0.0) -
                              leader_velocity;
    out[k] = b.norm();
  }
  return out;
}

// Whether a piecewise-constant schedule f (held over [t, t + dt)) changes within the sample
// interval [t0, t1] (a step at t1 included).
template <typename F>
bool StepsWithin(F f, double t0, double t1, double dt) {
  for (double t = t0 + dt; t < t1 - 0.5 * dt; t += dt) {
    if (f(t) != f(t0)) return true;
  }
  return f(t1) != f(t1 - dt);
}

// The observer's ultimate bound of (5.27) ([beyond]: times sqrt(lambda_max(P)/lambda_min(P))).
double ObserverUltimateBound(const ObserverConfig& o, double theta, double b_norm) {
  const ObserverDesign design =
      PlaceObserverPoles(ObserverKind::kUpperCurrent, MakeDampedPoles(o.damping, o.w1, o.w2));
  return CalcObserverBound(design.L, Eigen::Matrix4d::Identity(), theta, b_norm).ultimate_radius;
}

// (5.24)-(5.27) along the run: the upper-segment observer (5.20) replayed from the logged rows
// (it needs a row at every step: the estimate must match the logged Vc_hat), x_tilde =
// [e_U - e_hat, Vc - Vc_hat] with e_U = p - pL the exact measurement, V = x_tilde^T P x_tilde
// with L^T P + P L + I = 0, and where |x_tilde| >= 2 lambda_max(P) |v| / theta (|b| = |v|,
// Q = I) V must fall by (1 - decrease_tolerance) of the trapezoid of (1 - theta) |x_tilde|^2.
void MonitorObserverLyapunov(const Scenario& scenario, const SimulationResult& r, std::size_t index,
                             const MonitorOptions& options, VehicleMonitor* m) {
  const VehicleConfig& v = scenario.vehicles[index];
  const std::size_t samples = r.time.size();
  if (std::abs(scenario.output_rate * scenario.dt - 1.0) > 1e-9 || samples < 2) {
    m->observer_lyapunov_reason =
        "needs a row at every step (output_rate = 1/dt) to replay the observer";
    return;
  }
  const std::string& p = v.name;
  const std::string& lp = v.follower.follows[0];
  const std::vector<double>& x = r.Series(p, Signal::kX);
  const std::vector<double>& y_col = r.Series(p, Signal::kY);
  const std::vector<double>& psi_col = r.Series(p, Signal::kPsi);
  const std::vector<double>& u = r.Series(p, Signal::kU);
  const std::vector<double>& sway = r.Series(p, Signal::kV);
  const std::vector<double>& yaw = r.Series(p, Signal::kR);
  const std::vector<double>& vc_hat_x = r.Series(p, Signal::kVcHatX);
  const std::vector<double>& vc_hat_y = r.Series(p, Signal::kVcHatY);
  const std::vector<double>& leader_x = r.Series(lp, Signal::kX);
  const std::vector<double>& leader_y = r.Series(lp, Signal::kY);
  const ObserverConfig& o = v.follower.observer;
  const ObserverDesign design =
      PlaceObserverPoles(ObserverKind::kUpperCurrent, MakeDampedPoles(o.damping, o.w1, o.w2));
  DiscreteObserver observer(design, scenario.dt);
  const ObserverBound bound =
      CalcObserverBound(design.L, Eigen::Matrix4d::Identity(), options.theta, 0.0);
  // The leader's broadcast (V_L, chi_L): its virtual target's, manoeuvre included.
  const std::vector<PathSample<double>> leader_targets =
      LeaderTargets(scenario, VehicleIndex(scenario, v.follower.follows[0]), r);
  const std::vector<double> input = ObserverInputNorms(scenario, r, index, leader_targets);
  const Vector2<double> current = v.in_current ? scenario.current_I : Vector2<double>::Zero();
  std::vector<double> V(samples), x_sq(samples), radius(samples), b_norm(samples);
  std::vector<Vector2<double>> ys(samples), zs(samples);
  const double Ko_norm = design.Ko.jacobiSvd().singularValues()(0);
  double replay_error = 0.0;
  for (std::size_t k = 0; k < samples; ++k) {
    const Vector2<double> y(x[k] - leader_x[k], y_col[k] - leader_y[k]);  // e_U (5.15)
    if (k == 0) {
      Eigen::Matrix<double, 4, 1> x0;
      x0 << y, 0.0, 0.0;
      observer.Reset(x0);
    }
    const Eigen::Matrix<double, 4, 1> x_hat = observer.state();
    replay_error = std::max(replay_error,
                            (x_hat.tail<2>() - Vector2<double>(vc_hat_x[k], vc_hat_y[k])).norm());
    Eigen::Matrix<double, 4, 1> x_tilde;
    x_tilde << y - x_hat.head<2>(), current - x_hat.tail<2>();
    V[k] = x_tilde.dot(bound.P * x_tilde);
    x_sq[k] = x_tilde.squaredNorm();
    ys[k] = y;
    const PathSample<double>& target = leader_targets[k];  // the broadcast (V_L, chi_L)
    const double psi = psi_col[k];
    const Vector2<double> z = Rotation(psi) * Vector2<double>(u[k], 0.0) -
                              Rotation(target.chi) * Vector2<double>(target.pd_dot_I.norm(), 0.0);
    zs[k] = z;
    observer.Step(z, y);
  }
  // (5.27) with |b| (ObserverInputNorms) plus what the sampled observer adds: z and y are held
  // over each step (DiscreteObserver), which is the continuous observer (5.20) with the extra
  // input B (z_k - z(t)) + Ko (y_k - y(t)), bounded by |dz| + |Ko| |dy| over the step.
  for (std::size_t k = 0; k < samples; ++k) {
    const std::size_t next = std::min(samples - 1, k + 1);
    b_norm[k] = input[k] + (zs[next] - zs[k]).norm() + Ko_norm * (ys[next] - ys[k]).norm();
    radius[k] = 2.0 * bound.lambda_max_P * b_norm[k] / (options.theta * bound.lambda_min_Q);
  }
  m->observer_replay_error = replay_error;
  if (replay_error > 1e-9) {
    m->observer_lyapunov_reason = "the replayed observer does not match the logged Vc_hat (" +
                                  FormatValue(replay_error) + " m/s)";
    return;
  }
  m->observer_lyapunov_checked = true;
  EventRecorder events("observer_decrease_5_27", options.max_events, &m->events);
  for (std::size_t k = 0; k + 1 < samples; ++k) {
    const double floor = options.observer_floor;
    const bool required = std::sqrt(x_sq[k]) >= std::max(radius[k], floor) &&
                          std::sqrt(x_sq[k + 1]) >= std::max(radius[k + 1], floor);
    if (!required) {
      events.Ok();
      continue;
    }
    ++m->observer_decrease_checked;
    const double h = r.time[k + 1] - r.time[k];
    const double allowed = -(1.0 - options.decrease_tolerance) * (1.0 - options.theta) * h * 0.5 *
                           (x_sq[k] + x_sq[k + 1]);
    const double dV = V[k + 1] - V[k];
    if (dV > allowed) {
      Vector6<double> state;
      state << x[k + 1], y_col[k + 1], psi_col[k + 1], u[k + 1], sway[k + 1], yaw[k + 1];
      events.Violation(r.time[k + 1], dV / h, allowed / h, dV - allowed, state);
    } else {
      events.Ok();
    }
  }
  m->observer_decrease_violations = events.Finish();
}

VehicleMonitor MonitorVehicle(const Scenario& scenario, const SimulationResult& r,
                              std::size_t index, const MonitorOptions& options) {
  const VehicleConfig& v = scenario.vehicles[index];
  VehicleMonitor m;
  m.vehicle = v.name;
  const bool leader = v.role == VehicleRole::kLeader;
  if (v.controller == ControllerKind::kHeadingSurge) {
    m.reason = "the monitors need the outer loop (4.11) or (4.8) with the inner loop (4.22)";
    return m;
  }
  m.applicable = true;
  // A sampled outer law (leaders, controller.rate > 0): u_tilde of (4.12) is taken against the
  // law at the sample's own state, so the hold's error u_bar_d(held) - u_bar_d(now) is part of w.
  const bool sampled = leader && v.control_rate > 0.0;
  m.sampled_outer_rate = sampled ? v.control_rate : 0.0;
  auto col = [&](Signal s) -> const std::vector<double>& { return r.Series(v.name, s); };
  const std::vector<double>& x = col(Signal::kX);
  const std::vector<double>& y = col(Signal::kY);
  const std::vector<double>& psi = col(Signal::kPsi);
  const std::vector<double>& u = col(Signal::kU);
  const std::vector<double>& sway = col(Signal::kV);
  const std::vector<double>& yaw = col(Signal::kR);
  const std::vector<double>& u_d = col(Signal::kUD);
  const std::vector<double>& r_d = col(Signal::kRD);
  const std::vector<double>& e_x = col(Signal::kEX);
  const std::vector<double>& e_y = col(Signal::kEY);
  const Mission mission(scenario.mission);
  const Vector2<double> current = v.in_current ? scenario.current_I : Vector2<double>::Zero();
  const double delta = v.outer.delta;
  const double n = v.outer.n;
  const Matrix2<double>& K = v.outer.K;
  const double theta = options.theta;
  m.lambda_min_K = LambdaMin(K);
  const double limit = theta * m.lambda_min_K;
  const std::size_t samples = r.time.size();

  auto state = [&](std::size_t k) {
    Vector6<double> s;
    s << x[k], y[k], psi[k], u[k], sway[k], yaw[k];
    return s;
  };
  // The true d = pd_dot - Vc, the vehicle's d_hat, u_tilde and w (4.12) at each sample: the
  // signals of the one input-bound policy (checks/bounds/input_bounds.h).
  const LoopSignals signals = CalcLoopSignals(scenario, r, index);

  std::vector<double> psi_req(samples, 0.0);  // (1 - theta) e'^T K tanh(e'/n)
  std::vector<Vector2<double>> e_prime(samples);
  std::vector<double> u_tilde_norm(samples), d_tilde_norm(samples);
  std::vector<Vector2<double>> d_true(samples), d_used(samples);
  long restriction_held = 0;
  EventRecorder restriction_events("input_restriction_4_16", options.max_events, &m.events);
  for (std::size_t k = 0; k < samples; ++k) {
    const Vector2<double>& d = signals.d[k];
    d_true[k] = d;
    d_used[k] = signals.d_hat[k];
    e_prime[k] = Vector2<double>(e_x[k] - delta, e_y[k]);  // (4.6)
    const Matrix2<double> R = Rotation(psi[k]);
    const Vector3<double> nu(u[k], sway[k], yaw[k]);
    const Vector2<double> e_dot =
        CalcShiftedErrorRate(e_prime[k], nu, delta, Vector2<double>(R.transpose() * d));
    // The logged u_tilde is against the law at this sample's state (Simulate); u - u_d is against
    // the command the inner loop tracks: they differ by a sampled law's hold.
    const Vector2<double>& u_tilde = signals.u_tilde[k];
    if (sampled) {
      const Vector2<double> hold(u[k] - u_d[k] - u_tilde(0), yaw[k] - r_d[k] - u_tilde(1));
      m.max_hold_error =
          std::max(m.max_hold_error, Vector2<double>(hold(0), -delta * hold(1)).norm());
    }
    const double w_norm = signals.w[k].norm();
    const bool restriction = w_norm < limit;                                 // (4.16)
    const double rho = restriction ? n * std::atanh(w_norm / limit) : kInf;  // (4.17)
    m.t.push_back(r.time[k]);
    m.V.push_back(0.5 * e_prime[k].squaredNorm());
    m.V_dot_analytic.push_back(e_prime[k].dot(e_dot));
    m.w_norm.push_back(w_norm);
    m.radius.push_back(rho);
    m.decrease_required.push_back(restriction && e_prime[k].norm() >= rho);
    psi_req[k] = (1.0 - theta) *
                 e_prime[k].dot(Vector2<double>(K * VectorTanh(Vector2<double>(e_prime[k] / n))));
    // The certificate's u_tilde bounds |Gamma u_tilde| / |Gamma|: (4.12) uses only Gamma u_tilde.
    u_tilde_norm[k] = signals.GammaUTildeNorm(k);
    d_tilde_norm[k] = (d - signals.d_hat[k]).norm();
    if (restriction) {
      ++restriction_held;
      restriction_events.Ok();
    } else {
      restriction_events.Violation(r.time[k], w_norm, limit, w_norm - limit, state(k));
    }
  }
  m.input_restriction_violations = restriction_events.Finish();
  m.input_restriction_fraction =
      samples == 0 ? 0.0 : static_cast<double>(restriction_held) / static_cast<double>(samples);

  // V_dot from the trajectory: central differences (one-sided at the ends).
  for (std::size_t k = 0; k < samples; ++k) {
    const std::size_t a = k == 0 ? 0 : k - 1;
    const std::size_t b = std::min(samples - 1, k + 1);
    m.V_dot_trajectory.push_back(b > a ? (m.V[b] - m.V[a]) / (r.time[b] - r.time[a]) : 0.0);
  }

  // Over each sample interval: the decrease Prop. 4.2 requires, and the consistency of the
  // trajectory with the model (the trapezoid of the analytic V_dot). Intervals across a known
  // discontinuity of the inputs (a segment change, the mission's end, a step of a scheduled
  // estimate error) are not checked for consistency.
  EventRecorder decrease_events("decrease", options.max_events, &m.events);
  EventRecorder model_events("model", options.max_events, &m.events);
  const double end = mission.duration();
  for (std::size_t k = 0; k + 1 < samples; ++k) {
    const double h = r.time[k + 1] - r.time[k];
    const double dV = m.V[k + 1] - m.V[k];
    if (m.decrease_required[k] && m.decrease_required[k + 1]) {
      ++m.decrease_checked;
      const double required = h * 0.5 * (psi_req[k] + psi_req[k + 1]);
      const double allowed = -(1.0 - options.decrease_tolerance) * required;
      if (dV > allowed) {
        decrease_events.Violation(r.time[k + 1], dV / h, allowed / h, dV - allowed, state(k + 1));
      } else {
        decrease_events.Ok();
      }
    } else {
      decrease_events.Ok();
    }
    const double t0 = r.time[k];
    const double t1 = r.time[k + 1];
    bool jump = (t0 <= end) != (t1 <= end) || mission.FindSegment(t0 * mission.speed()) !=
                                                  mission.FindSegment(t1 * mission.speed());
    // ValueAt(t0) and ManoeuvreAt(t0) are held over [t0, t0 + dt): a change anywhere after t0
    // within the interval.
    if (v.perturbation.kind == PerturbationSchedule::Kind::kEstimateError) {
      jump = jump ||
             StepsWithin([&](double t) { return v.perturbation.ValueAt(t); }, t0, t1, scenario.dt);
    }
    if (leader && !v.perturbation.manoeuvre.empty()) {
      jump = jump || StepsWithin([&](double t) { return v.perturbation.ManoeuvreAt(t); }, t0, t1,
                                 scenario.dt);
    }
    if (!leader && k == 0) jump = true;  // the observers start at the first sample
    // A step of the known inputs between the samples (a follower's target changing segment,
    // Sec. 5.1.2; an observer's correction): faster than any smooth motion of the target.
    jump = jump || (d_true[k + 1] - d_true[k]).norm() > kInputJump ||
           (d_used[k + 1] - d_used[k]).norm() > kInputJump;
    const double analytic = 0.5 * (m.V_dot_analytic[k] + m.V_dot_analytic[k + 1]);
    const double mismatch = std::abs(dV / h - analytic);
    const double tolerance =
        options.model_abs_tolerance + options.model_rel_tolerance * std::abs(analytic);
    if (!jump) m.max_model_mismatch = std::max(m.max_model_mismatch, mismatch);
    if (!jump && mismatch > tolerance) {
      model_events.Violation(t1, dV / h, analytic, mismatch - tolerance, state(k + 1));
    } else {
      model_events.Ok();
    }
  }
  m.decrease_violations = decrease_events.Finish();
  m.model_violations = model_events.Finish();

  if (options.has_certificate) {
    const CertifiedBounds& c = options.certificate;
    m.certificate_checked = true;
    EventRecorder hyp_u("certificate_u_tilde", options.max_events, &m.events);
    EventRecorder hyp_v("certificate_v", options.max_events, &m.events);
    EventRecorder hyp_d("certificate_d_tilde", options.max_events, &m.events);
    EventRecorder concl("certificate_e_prime", options.max_events, &m.events);
    double e0 = -1.0;
    for (std::size_t k = 0; k < samples; ++k) {
      if (r.time[k] < c.from_time) continue;
      if (e0 < 0.0) e0 = e_prime[k].norm();
      const Vector6<double> s = state(k);
      auto check = [&](EventRecorder& rec, double value, double bound) {
        if (value > bound) {
          rec.Violation(r.time[k], value, bound, value - bound, s);
        } else {
          rec.Ok();
        }
      };
      check(hyp_u, u_tilde_norm[k], c.u_tilde);
      check(hyp_v, std::abs(sway[k]), c.v);
      check(hyp_d, d_tilde_norm[k], c.d_tilde);
      check(concl, e_prime[k].norm(), std::max(e0, c.e_prime_bound));
    }
    m.certificate_violations = hyp_u.Finish() + hyp_v.Finish() + hyp_d.Finish() + concl.Finish();
  }

  if (v.role == VehicleRole::kRelativePosition) {
    m.has_observer = true;
    const std::vector<double> input = ObserverInputNorms(
        scenario, r, index,
        LeaderTargets(scenario, VehicleIndex(scenario, v.follower.follows[0]), r));
    // The checked window: from the settle time (which lets the start-up transients of both
    // vehicles decay) to the mission's end (after it the leader's broadcast says it stopped
    // while it still moves). The bound is for the largest |b| in that window.
    const auto checked = [&](std::size_t k) {
      return r.time[k] >= options.observer_settle_time && r.time[k] <= end;
    };
    double b_max = 0.0;
    for (std::size_t k = 0; k < samples; ++k) {
      if (checked(k)) b_max = std::max(b_max, input[k]);
    }
    m.observer_ultimate_bound = ObserverUltimateBound(v.follower.observer, theta, b_max);
    EventRecorder obs("observer_5_27", options.max_events, &m.events);
    const std::vector<double>& vc_hat_x = col(Signal::kVcHatX);
    const std::vector<double>& vc_hat_y = col(Signal::kVcHatY);
    for (std::size_t k = 0; k < samples; ++k) {
      if (!checked(k)) continue;
      const double error = (current - Vector2<double>(vc_hat_x[k], vc_hat_y[k])).norm();
      m.observer_max_error = std::max(m.observer_max_error, error);
      if (error > m.observer_ultimate_bound) {
        obs.Violation(r.time[k], error, m.observer_ultimate_bound,
                      error - m.observer_ultimate_bound, state(k));
      } else {
        obs.Ok();
      }
    }
    m.observer_violations = obs.Finish();
    MonitorObserverLyapunov(scenario, r, index, options, &m);
  }
  std::stable_sort(
      m.events.begin(), m.events.end(),
      [](const MonitorEvent& a, const MonitorEvent& b) { return a.t_start < b.t_start; });
  return m;
}

}  // namespace

CertifiedBounds LoadCertifiedBounds(const std::string& path, double from_time) {
  RequireNonNegative("--certificate-from", from_time);
  const proofs::Certificate cert = proofs::ReadRecheckedCertificate(
      io::ReadFileLimited(path, "certificate of --certificate"), path);
  if (cert.proposition != proofs::Proposition::kProp42) {
    ThrowParameterError("--certificate", path,
                        "is for proposition " + std::string(proofs::ToString(cert.proposition)) +
                            "; the monitors need a 4.2 certificate");
  }
  const std::optional<proofs::Prop42Conclusions> bound = proofs::Prop42ConclusionsOf(cert);
  if (!bound) {
    ThrowParameterError("--certificate", path,
                        "did not pass: it certifies nothing to check against");
  }
  const proofs::Prop42Inputs in42 = proofs::Prop42InputsFromCertificate(cert, path);
  CertifiedBounds b;
  b.from_time = from_time;
  b.u_tilde = in42.u_tilde;
  b.v = in42.v;
  b.d_tilde = in42.d_tilde;
  b.e_prime_bound = bound->ultimate_bound_e_prime.hi;
  return b;
}

void ValidateMonitorOptions(const MonitorOptions& o) {
  if (!(o.theta > 0.0 && o.theta < 1.0))
    ThrowParameterError("monitors.theta", FormatValue(o.theta), "must be in (0, 1)");
  RequireNonNegative("monitors.decrease_tolerance", o.decrease_tolerance);
  if (o.decrease_tolerance >= 1.0) {
    ThrowParameterError("monitors.decrease_tolerance", FormatValue(o.decrease_tolerance),
                        "must be < 1");
  }
  RequireNonNegative("monitors.model_abs_tolerance", o.model_abs_tolerance);
  RequireNonNegative("monitors.model_rel_tolerance", o.model_rel_tolerance);
  RequireNonNegative("monitors.observer_settle_time", o.observer_settle_time);
  RequireNonNegative("monitors.observer_floor", o.observer_floor);
  if (o.has_certificate) {
    RequireNonNegative("monitors.certificate.u_tilde", o.certificate.u_tilde);
    RequireNonNegative("monitors.certificate.v", o.certificate.v);
    RequireNonNegative("monitors.certificate.d_tilde", o.certificate.d_tilde);
    RequireNonNegative("monitors.certificate.e_prime_bound", o.certificate.e_prime_bound);
  }
}

bool MonitorReport::violated() const {
  return std::any_of(vehicles.begin(), vehicles.end(),
                     [](const VehicleMonitor& v) { return v.violated(); });
}

MonitorReport RunMonitors(const Scenario& scenario, const SimulationResult& result,
                          const MonitorOptions& options) {
  ValidateMonitorOptions(options);
  MonitorReport report;
  report.options = options;
  for (std::size_t i = 0; i < scenario.vehicles.size(); ++i) {
    report.vehicles.push_back(MonitorVehicle(scenario, result, i, options));
  }
  return report;
}

std::string FormatMonitorsJson(const MonitorReport& report) {
  nlohmann::json j;
  j["theta"] = report.options.theta;
  j["violated"] = report.violated();
  j["assumptions"] = {
      "constant current Vc = scenario.current (a scheduled current change is outside it)",
      "V_dot from the trajectory is checked at the logged samples (output_rate)"};
  j["vehicles"] = nlohmann::json::array();
  for (const VehicleMonitor& m : report.vehicles) {
    nlohmann::json v;
    v["name"] = m.vehicle;
    v["applicable"] = m.applicable;
    if (!m.applicable) {
      v["reason"] = m.reason;
      j["vehicles"].push_back(v);
      continue;
    }
    v["violated"] = m.violated();
    v["lambda_min_K"] = m.lambda_min_K;
    v["input_restriction_4_16_fraction"] = m.input_restriction_fraction;
    v["input_restriction_4_16_failures"] = m.input_restriction_violations;
    v["decrease_checked_intervals"] = m.decrease_checked;
    v["decrease_violations"] = m.decrease_violations;
    v["model_violations"] = m.model_violations;
    v["max_model_mismatch"] = m.max_model_mismatch;
    v["max_w"] = m.w_norm.empty() ? 0.0 : *std::max_element(m.w_norm.begin(), m.w_norm.end());
    if (m.sampled_outer_rate > 0.0) {
      v["sampled_outer_rate"] = m.sampled_outer_rate;
      v["max_hold_error"] = m.max_hold_error;
    }
    if (m.certificate_checked) v["certificate_violations"] = m.certificate_violations;
    if (m.has_observer) {
      v["observer_ultimate_bound_5_27"] = m.observer_ultimate_bound;
      v["observer_max_error"] = m.observer_max_error;
      v["observer_violations"] = m.observer_violations;
      v["observer_lyapunov_checked"] = m.observer_lyapunov_checked;
      if (m.observer_lyapunov_checked) {
        v["observer_decrease_checked_intervals"] = m.observer_decrease_checked;
        v["observer_decrease_violations"] = m.observer_decrease_violations;
      } else {
        v["observer_lyapunov_reason"] = m.observer_lyapunov_reason;
      }
    }
    v["events"] = nlohmann::json::array();
    for (const MonitorEvent& e : m.events) {
      v["events"].push_back(
          {{"check", e.check},
           {"t_start", e.t_start},
           {"t_end", e.t_end},
           {"t_worst", e.t_worst},
           {"value", io::JsonNumber(e.value)},
           {"limit", io::JsonNumber(e.limit)},
           {"state", {e.state(0), e.state(1), e.state(2), e.state(3), e.state(4), e.state(5)}}});
    }
    j["vehicles"].push_back(v);
  }
  return j.dump(2);
}

std::string WriteMonitorFigure(const MonitorReport& report, const std::string& dir) {
  std::vector<io::Panel> panels;
  for (const VehicleMonitor& m : report.vehicles) {
    if (!m.applicable) continue;
    io::Panel pv;
    pv.title = m.vehicle + ": V = |e'|^2 / 2 (4.6); dots: decrease required by Prop. 4.2";
    pv.x_label = "Time (s)";
    pv.y_label = "V (m^2)";
    // The vectors are the report's, which outlives the rendering: drawn in place, not copied.
    io::Series V{"V", {}, {}, "", false, false, &m.t, &m.V};
    io::Series req{"decrease required", {}, {}, "#d55e00", false, true};
    for (std::size_t k = 0; k < m.t.size(); k += std::max<std::size_t>(1, m.t.size() / 400)) {
      if (m.decrease_required[k]) {
        req.x.push_back(m.t[k]);
        req.y.push_back(m.V[k]);
      }
    }
    pv.series = {V, req};
    io::Panel pw;
    pw.title = m.vehicle + ": |w| (4.12) against theta lambda_min(K) (4.16)";
    pw.x_label = "Time (s)";
    pw.y_label = "|w| (m/s)";
    const double limit = report.options.theta * m.lambda_min_K;
    pw.series = {io::Series{"|w|", {}, {}, "", false, false, &m.t, &m.w_norm},
                 io::Series{"theta lambda_min(K)",
                            {m.t.front(), m.t.back()},
                            {limit, limit},
                            "#000000",
                            true,
                            false}};
    panels.push_back(pv);
    panels.push_back(pw);
  }
  std::string path = dir + "/monitors-V.svg";
  if (panels.empty()) return "";
  io::FigureOptions options;
  options.columns = 2;
  io::WriteSvgFigure(path, panels, options);
  return path;
}

}  // namespace shoal::checks
