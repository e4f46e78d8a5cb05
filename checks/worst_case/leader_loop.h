#pragma once
// Internal to checks/worst_case: a leader's continuous closed loop ((4.11) + (4.22) +
// (3.11)-(3.13)) on one scalar, with the scheduled perturbations of PerturbationSchedule, in the
// order of operations Simulate's VehicleRunner uses, so that in double it reproduces Simulate.
//
// State z = [x (6); m (3)]: the vehicle and the manoeuvring target's deviation m
// (ApplyLeaderManoeuvre; m stays 0 without a manoeuvre). Input W = [s_x, s_y, dV, dw]: the
// signal (estimate error or current, {I}, m/s) and the manoeuvre (m/s, rad/s) over the step.

#include <type_traits>

#include <Eigen/Core>

#include "checks/worst_case/adjoint.h"
#include "core/control/closed_loop.h"
#include "core/guidance/formation_path.h"
#include "core/sim/rk4.h"
#include "core/sim/scenario.h"

namespace shoal::checks::internal {

template <typename S>
using Vector9 = Eigen::Matrix<S, 9, 1>;
template <typename S>
using Vector4 = Eigen::Matrix<S, 4, 1>;

template <typename S>
PathSample<S> CastSample(const PathSample<double>& in) {
  return {in.pd_I.cast<S>(), in.pd_dot_I.cast<S>(), S(in.chi), S(in.chi_dot), in.segment};
}

// The vehicle's law pair (core/control/vehicle_loop.h) and the model on one scalar (constants:
// no derivatives).
template <typename S>
struct Controllers {
  explicit Controllers(const VehicleConfig& v)
      : laws(MakeVehicleLoopParameters<S>(v)),
        model(v.model.template cast<S>()),
        K(v.outer.K.template cast<S>()),
        delta(v.outer.delta),
        n(v.outer.n) {}
  VehicleLoop<S> laws;
  VehicleModel<S> model;
  Matrix2<S> K;
  S delta;
  S n;
};

// The AutoDiff of a window without a manoeuvre: the vehicle's 6 states and the signal's 2
// components, the only partials that are not zero there (VehicleWindowProblem's gradient).
using ReducedAd = AutoDiffN<8>;

// One leader's loop for three scalars: double, the AutoDiff of the search (A) and ReducedAd.
template <typename A>
class LeaderLoop {
 public:
  LeaderLoop(const Scenario& s, const VehicleConfig& v, PerturbationSchedule::Kind signal,
             bool manoeuvre)
      : vehicle_(v),
        mission_(s.mission),
        current_(v.in_current ? s.current_I : Vector2<double>::Zero()),
        signal_(signal),
        manoeuvre_(manoeuvre),
        loop_d_(v),
        loop_a_(v),
        loop_r_(v) {}

  template <typename S>
  const Controllers<S>& loop() const {
    if constexpr (std::is_same_v<S, double>) {
      return loop_d_;
    } else if constexpr (std::is_same_v<S, ReducedAd>) {
      return loop_r_;
    } else {
      return loop_a_;
    }
  }

  const Mission& mission() const { return mission_; }
  const VehicleConfig& vehicle() const { return vehicle_; }
  PerturbationSchedule::Kind signal() const { return signal_; }
  bool manoeuvre() const { return manoeuvre_; }

  // The virtual target at t (manoeuvred when the schedule has a manoeuvre).
  template <typename S>
  PathSample<S> Target(double t, const Vector3<S>& m, const Vector4<S>& w) const {
    if (!manoeuvre_) return CastSample<S>(mission_.Evaluate(t));
    const Vector2<S> value = w.template tail<2>();
    return ApplyLeaderManoeuvre<S>(mission_.Evaluate(t), m, value);
  }

  // What VehicleRunner uses as d_hat before the perturbation.
  template <typename S>
  Vector2<S> NominalEstimate(const PathSample<S>& target) const {
    return CalcDisturbanceEstimate<S>(vehicle_.disturbance, target.pd_dot_I, current_.cast<S>());
  }

  template <typename S>
  Vector2<S> TrueCurrent(const Vector4<S>& w) const {
    const Vector2<S> c = current_.cast<S>();
    return signal_ == PerturbationSchedule::Kind::kCurrent ? Vector2<S>(c + w.template head<2>())
                                                           : c;
  }

  template <typename S>
  OuterLoopCommand<S> Command(double t, const Vector9<S>& z, const Vector4<S>& w) const {
    const Vector3<S> m = z.template tail<3>();
    const PathSample<S> target = Target<S>(t, m, w);
    const Vector2<S> d_hat0 = NominalEstimate<S>(target);
    const Vector2<S> d_hat = signal_ == PerturbationSchedule::Kind::kEstimateError
                                 ? Vector2<S>(d_hat0 - w.template head<2>())
                                 : d_hat0;
    const Vector2<S> p = z.template head<2>();
    const Vector3<S> nu = z.template segment<3>(3);
    return loop<S>().laws.CalcOuter(  // (4.11)
        MakeVehicleLoopInputs<S>(p, z(2), Rotation(z(2)), nu, target.pd_I, d_hat));
  }

  template <typename S>
  Vector9<S> Derivative(double t, const Vector9<S>& z, const Vector4<S>& w,
                        const Vector2<S>& true_current) const {
    const OuterLoopCommand<S> cmd = Command<S>(t, z, w);
    const Vector6<S> x = z.template head<6>();
    const Vector2<S> tau = loop<S>().laws.CalcInner(x.template tail<3>(), cmd.u_d, cmd.r_d);
    Vector9<S> out;
    out.template head<6>() = CalcStateDerivative(loop<S>().model, x, tau, true_current);
    if (manoeuvre_) {
      const Vector3<S> m = z.template tail<3>();
      const Vector2<S> value = w.template tail<2>();
      out.template tail<3>() = LeaderManoeuvreRate<S>(mission_.Evaluate(t), m, value);
    } else {
      out.template tail<3>().setZero();
    }
    return out;
  }

  template <typename S>
  Vector9<S> Step(double t, double dt, const Vector9<S>& z, const Vector4<S>& w) const {
    const Vector2<S> c = TrueCurrent<S>(w);
    return Rk4Step(
        [&](double stage_t, const Vector9<S>& zs) { return Derivative<S>(stage_t, zs, w, c); }, t,
        z, dt);
  }

  // e' (4.6) at t.
  template <typename S>
  Vector2<S> EPrime(double t, const Vector9<S>& z, const Vector4<S>& w) const {
    const Vector3<S> m = z.template tail<3>();
    const PathSample<S> target = Target<S>(t, m, w);
    const Vector2<S> p = z.template head<2>();
    return CalcTrackingError<S>(p, z(2), target.pd_I, loop<S>().delta).e_prime;
  }

  // The true d - d_hat ({I}, m/s).
  template <typename S>
  Vector2<S> DTilde(double t, const Vector9<S>& z, const Vector4<S>& w) const {
    const Vector3<S> m = z.template tail<3>();
    const PathSample<S> target = Target<S>(t, m, w);
    const Vector2<S> d = target.pd_dot_I - TrueCurrent<S>(w);
    const Vector2<S> d_hat0 = NominalEstimate<S>(target);
    const Vector2<S> d_hat = signal_ == PerturbationSchedule::Kind::kEstimateError
                                 ? Vector2<S>(d_hat0 - w.template head<2>())
                                 : d_hat0;
    return Vector2<S>(d - d_hat);
  }

  // The margin of the decrease Prop. 4.2 requires: -(V_dot + (1 - theta) e'^T K tanh(e'/n)),
  // with the exact V_dot = e'^T e'_dot of (4.7) for the true d = pd_dot - Vc.
  template <typename S>
  S LyapunovMargin(double t, const Vector9<S>& z, const Vector4<S>& w, double theta) const {
    const Vector3<S> m = z.template tail<3>();
    const PathSample<S> target = Target<S>(t, m, w);
    const Controllers<S>& l = loop<S>();
    const Vector2<S> e_prime = EPrime<S>(t, z, w);
    const Vector2<S> d_I = Vector2<S>(target.pd_dot_I - TrueCurrent<S>(w));
    const Vector2<S> d_B = Rotation(z(2)).transpose() * d_I;
    const Vector3<S> nu = z.template segment<3>(3);
    const Vector2<S> e_dot = CalcShiftedErrorRate(e_prime, nu, l.delta, d_B);
    const S v_dot = e_prime.dot(e_dot);
    const Vector2<S> scaled = e_prime / l.n;
    const Vector2<S> k_tanh = l.K * VectorTanh(scaled);
    const S required = e_prime.dot(k_tanh) * S(1.0 - theta);
    return S(-v_dot) - required;
  }

  // The broadcast (V_L, chi_L, w_L) of the target at t, as Simulate's network forms it.
  template <typename S>
  LeaderBroadcast<S> Broadcast(double t, const Vector9<S>& z, const Vector4<S>& w) const {
    using std::sqrt;
    const Vector3<S> m = z.template tail<3>();
    const PathSample<S> target = Target<S>(t, m, w);
    if constexpr (std::is_same_v<S, double>) {
      return {target.pd_dot_I.norm(), target.chi, target.chi_dot};
    } else {
      return {sqrt(target.pd_dot_I.squaredNorm()), target.chi, target.chi_dot};
    }
  }

 private:
  VehicleConfig vehicle_;
  Mission mission_;
  Vector2<double> current_;
  PerturbationSchedule::Kind signal_;
  bool manoeuvre_;
  Controllers<double> loop_d_;
  Controllers<A> loop_a_;
  Controllers<ReducedAd> loop_r_;
};

}  // namespace shoal::checks::internal
