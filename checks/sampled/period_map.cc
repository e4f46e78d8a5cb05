#include "checks/sampled/period_map.h"

#include <cmath>
#include <string>

#include <Eigen/Eigenvalues>

#include "core/common/validate.h"
#include "core/control/vehicle_loop.h"
#include "core/model/medusa_model.h"
#include "core/sim/rk4.h"

namespace shoal::checks {

namespace {

using Z = Eigen::Matrix<double, 6, 1>;
using State = VehicleState<double>;

// z = [e (4.1), psi - chi, u, v, r] relative to the target at t.
Z Relative(const PathSample<double>& target, const State& x) {
  Z z;
  z.head<2>() = Rotation(x(2)).transpose() * (x.head<2>() - target.pd_I);
  z(2) = math::WrapToPi(x(2) - target.chi);
  z.tail<3>() = x.tail<3>();
  return z;
}

State Absolute(const PathSample<double>& target, const Z& z) {
  State x;
  x(2) = target.chi + z(2);
  x.head<2>() = target.pd_I + Rotation(x(2)) * z.head<2>();
  x.tail<3>() = z.tail<3>();
  return x;
}

class PeriodMap {
 public:
  PeriodMap(const VehicleConfig& v, const Mission& mission, const Vector2<double>& current,
            double t0, double h, int substeps)
      : v_(v),
        mission_(mission),
        current_(v.in_current ? current : Vector2<double>::Zero()),
        loop_(MakeVehicleLoopParameters(v)),
        t0_(t0),
        h_(h),
        substeps_(substeps) {}

  // Phi_h(z): (4.11) (or (4.8)) at t0 from x(t0), held; (4.22) continuous on it.
  Z operator()(const Z& z) const {
    const PathSample<double> start = mission_.Evaluate(t0_);
    State x = Absolute(start, z);
    // The feedforward as Simulate's VehicleRunner: the true d for (4.8), else d_hat.
    const Vector2<double> d =
        v_.controller == ControllerKind::kFullInformation
            ? Vector2<double>(start.pd_dot_I - current_)
            : CalcDisturbanceEstimate(v_.disturbance, start.pd_dot_I, current_);
    const OuterLoopCommand<double> cmd = loop_.CalcOuter(MakeVehicleLoopInputs<double>(
        x.head<2>(), x(2), Rotation(x(2)), x.tail<3>(), start.pd_I, d));
    const double dt = h_ / substeps_;
    for (int k = 0; k < substeps_; ++k) {
      x = Rk4Step(
          [&](double, const State& s) {
            return CalcStateDerivative(v_.model, s, loop_.CalcInner(s.tail<3>(), cmd.u_d, cmd.r_d),
                                       current_);
          },
          t0_ + k * dt, x, dt);
    }
    return Relative(mission_.Evaluate(t0_ + h_), x);
  }

 private:
  const VehicleConfig& v_;
  const Mission& mission_;
  Vector2<double> current_;
  VehicleLoop<double> loop_;  // the vehicle's law pair (core/control/vehicle_loop.h)
  double t0_, h_;
  int substeps_;
};

}  // namespace

PeriodMapLinearisation LinearisePeriodMap(const VehicleConfig& v, const Mission& mission,
                                          const Vector2<double>& current_I, double t_eq,
                                          const VehicleState<double>& x_eq, double h,
                                          int substeps) {
  if (!(h > 0.0) || !std::isfinite(h))
    ThrowParameterError("period", FormatValue(h), "must be finite and > 0 s");
  if (substeps < 1) ThrowParameterError("substeps", std::to_string(substeps), "must be at least 1");
  RequireFinite("t_eq", t_eq);
  for (int i = 0; i < 6; ++i) RequireFinite("x_eq[" + std::to_string(i) + "]", x_eq(i));
  if (v.role != VehicleRole::kLeader || v.controller == ControllerKind::kHeadingSurge) {
    ThrowParameterError("vehicle", "\"" + v.name + "\"",
                        "needs a leader with the outer-inner or full-information law");
  }
  const PeriodMap phi(v, mission, current_I, t_eq, h, substeps);
  const Z z0 = Relative(mission.Evaluate(t_eq), x_eq);
  Eigen::Matrix<double, 6, 6> J;
  for (int i = 0; i < 6; ++i) {
    const double eps = 1e-6 * std::max(1.0, std::abs(z0(i)));
    Z a = z0, b = z0;
    a(i) += eps;
    b(i) -= eps;
    J.col(i) = (phi(a) - phi(b)) / (2.0 * eps);
  }
  PeriodMapLinearisation out;
  out.period = h;
  out.residual = (phi(z0) - z0).norm();
  const Eigen::EigenSolver<Eigen::Matrix<double, 6, 6>> solver(J, false);
  for (int i = 0; i < 6; ++i) {
    const std::complex<double> lambda = solver.eigenvalues()(i);
    if (std::abs(lambda) > out.spectral_radius) {
      out.spectral_radius = std::abs(lambda);
      out.dominant = lambda;
    }
  }
  out.dominant_rate = std::log(out.dominant) / h;
  return out;
}

double FindCriticalPeriod(const VehicleConfig& v, const Mission& mission,
                          const Vector2<double>& current_I, double t_eq,
                          const VehicleState<double>& x_eq, double h_min, double h_max, double step,
                          double tolerance) {
  const auto positive = [](const char* field, double value) {
    if (!(value > 0.0) || !std::isfinite(value))
      ThrowParameterError(field, FormatValue(value), "must be finite and > 0 s");
  };
  positive("h_min", h_min);
  positive("step", step);
  positive("tolerance", tolerance);
  if (!(h_max >= h_min) || !std::isfinite(h_max)) {
    ThrowParameterError("h_max", FormatValue(h_max),
                        "must be finite and >= h_min = " + FormatValue(h_min) + " s");
  }
  auto stable = [&](double h) {
    return LinearisePeriodMap(v, mission, current_I, t_eq, x_eq, h).spectral_radius < 1.0;
  };
  if (!stable(h_min)) return 0.0;
  double lo = h_min;
  for (double h = h_min + step; h <= h_max + 1e-12; h += step) {
    if (!stable(h)) {
      double hi = h;
      while (hi - lo > tolerance) {
        const double mid = 0.5 * (lo + hi);
        (stable(mid) ? lo : hi) = mid;
      }
      return lo;
    }
    lo = h;
  }
  return lo;
}

}  // namespace shoal::checks
