#pragma once
// Inputs shared by shoal's benchmarks: realistic states taken from the S1 trajectory, the
// S1 controllers for each scalar, and the AutoDiff seeding.
//
// Benchmarks cycle through kNumSamples precomputed samples so that the compiler cannot hoist
// the step out of the loop and the branch predictor sees both tanh branches (large errors in
// the initial transient, centimetres once converged) and both mission segment kinds.
//
// AutoDiff inputs carry kNumPartials = 6 partials, the derivatives with respect to the
// vehicle state [x, y, psi, u, v, r], as when a Jacobian of the closed loop is taken; the
// outputs of one stage (u_d, r_d, tau) carry the partials the previous stage produced.
// Constants (gains, model, time, target, current) carry kNumPartials zero partials, not an
// empty derivative vector: Eigen 3.4's AutoDiffScalar resizes an empty derivative vector only
// when it is a plain operand, not inside an expression (e.g. `-p.X_u - p.X_uu * abs(u)` in
// CalcDrag), so mixing empty and seeded partials there reads out of bounds.

#include <cstddef>
#include <string>
#include <vector>

#include "core/control/heading_surge.h"
#include "core/control/inner_loop.h"
#include "core/control/outer_loop.h"
#include "core/guidance/mission.h"
#include "core/model/medusa_model.h"
#include "core/sim/scenario.h"
#include "core/sim/simulation.h"

namespace shoal::bench {

inline constexpr std::size_t kNumSamples = 256;  // a power of two: Next() is a mask
inline constexpr int kNumPartials = 6;

// The index after i, cycling through the samples.
inline std::size_t Next(std::size_t i) { return (i + 1) & (kNumSamples - 1); }

// A value with one partial set: d(value)/d(z_index) = 1 among kNumPartials (double: the value).
template <typename T>
T Seed(double value, int index) {
  if constexpr (math::IsAutoDiff<T>::value) {
    return T(value, Eigen::VectorXd::Unit(kNumPartials, index));
  } else {
    return value;
  }
}

// A constant: kNumPartials zero partials (double: the value).
template <typename T>
T Constant(double value) {
  if constexpr (math::IsAutoDiff<T>::value) {
    return T(value, Eigen::VectorXd::Zero(kNumPartials));
  } else {
    return value;
  }
}

template <typename T>
Vector2<T> Constant(const Vector2<double>& v) {
  return Vector2<T>(Constant<T>(v(0)), Constant<T>(v(1)));
}

template <typename T>
Matrix2<T> Constant(const Matrix2<double>& m) {
  Matrix2<T> out;
  for (int k = 0; k < 4; ++k) out(k) = Constant<T>(m(k));
  return out;
}

// Parameters and gains in scalar T, as constants.
template <typename T>
MedusaParameters<T> ToScalar(const MedusaParameters<double>& p) {
  auto c = [](double value) { return Constant<T>(value); };
  return {c(p.m),   c(p.Iz),  c(p.X_udot), c(p.Y_vdot), c(p.N_rdot), c(p.X_u),
          c(p.Y_v), c(p.N_r), c(p.X_uu),   c(p.Y_vv),   c(p.N_rr)};
}
template <typename T>
OuterLoopGains<T> ToScalar(const OuterLoopGains<double>& g) {
  return {Constant<T>(g.K), Constant<T>(g.n), Constant<T>(g.delta)};
}
template <typename T>
InnerLoopGains<T> ToScalar(const InnerLoopGains<double>& g) {
  return {Constant<T>(g.k_u), Constant<T>(g.k_r)};
}
template <typename T>
HeadingSurgeGains<T> ToScalar(const HeadingSurgeGains<double>& g) {
  return {Constant<T>(g.K), Constant<T>(g.n), Constant<T>(g.hold_enter), Constant<T>(g.hold_exit),
          Constant<T>(g.max_heading_rate)};
}
template <typename T>
HeadingPidGains<T> ToScalar(const HeadingPidGains<double>& g) {
  auto c = [](double value) { return Constant<T>(value); };
  return {c(g.kp_psi), c(g.ki_psi), c(g.kd_psi), c(g.kp_u), c(g.ki_u), c(g.integral_limit)};
}

// The S1 scenario, its vehicle and its mission, built once.
inline const Scenario& S1() {
  static const Scenario scenario = MakeBuiltinScenario("S1");
  return scenario;
}
inline const VehicleConfig& S1Vehicle() { return S1().vehicles.front(); }
inline const Mission& S1Mission() {
  static const Mission mission(S1().mission);
  return mission;
}

// kNumSamples (t, x) pairs evenly spread over a simulated S1 run, transient included.
struct TrajectoryPoint {
  double t;
  VehicleState<double> x;
};
inline const std::vector<TrajectoryPoint>& S1Trajectory() {
  static const std::vector<TrajectoryPoint> points = [] {
    const SimulationResult result = Simulate(S1());
    const std::string& name = S1Vehicle().name;
    const Signal signals[] = {Signal::kX, Signal::kY, Signal::kPsi,
                              Signal::kU, Signal::kV, Signal::kR};
    std::vector<TrajectoryPoint> out;
    out.reserve(kNumSamples);
    const std::size_t rows = result.time.size();
    for (std::size_t k = 0; k < kNumSamples; ++k) {
      const std::size_t row = k * (rows - 1) / (kNumSamples - 1);
      TrajectoryPoint p{result.time[row], VehicleState<double>::Zero()};
      for (int i = 0; i < 6; ++i) p.x(i) = result.Series(name, signals[i])[row];
      out.push_back(p);
    }
    return out;
  }();
  return points;
}

// The S1 vehicle's controllers and model in scalar T.
template <typename T>
struct S1Controllers {
  MedusaParameters<T> model{ToScalar<T>(*S1Vehicle().model.medusa())};
  OuterLoopController<T> outer{ToScalar<T>(S1Vehicle().outer)};
  InnerLoopController<T> inner{ToScalar<T>(*S1Vehicle().model.medusa()),
                               ToScalar<T>(S1Vehicle().inner)};
  Vector2<T> current_I{Constant<T>(S1().current_I)};
};

// Everything one control or model step takes, at one point of the S1 trajectory.
template <typename T>
struct Sample {
  T t;
  VehicleState<T> x;   // seeded: partials with respect to the state itself
  Vector2<T> pd_I;     // the target
  Vector2<T> d_hat_I;  // d = pd_dot - Vc (exact, as in S1)
  T u_d;               // outer-loop output (4.11) at this sample
  T r_d;
  Vector2<T> tau;  // inner-loop output (4.22) at this sample
};

template <typename T>
const std::vector<Sample<T>>& S1Samples() {
  static const std::vector<Sample<T>> samples = [] {
    const S1Controllers<T> c;
    std::vector<Sample<T>> out;
    out.reserve(kNumSamples);
    for (const TrajectoryPoint& p : S1Trajectory()) {
      Sample<T> s;
      s.t = Constant<T>(p.t);
      for (int i = 0; i < 6; ++i) s.x(i) = Seed<T>(p.x(i), i);
      const PathSample<T> target = S1Mission().Evaluate(s.t);
      s.pd_I = target.pd_I;
      s.d_hat_I = target.pd_dot_I - c.current_I;
      const OuterLoopCommand<T> cmd =
          c.outer.CalcControl(Vector2<T>(s.x(0), s.x(1)), s.x(2), s.pd_I, s.d_hat_I);
      s.u_d = cmd.u_d;
      s.r_d = cmd.r_d;
      s.tau = c.inner.CalcControl(Vector3<T>(s.x(3), s.x(4), s.x(5)), s.u_d, s.r_d);
      out.push_back(s);
    }
    return out;
  }();
  return samples;
}

}  // namespace shoal::bench
