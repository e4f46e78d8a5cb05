#include "core/sim/follower.h"

#include <cmath>

#include "core/common/validate.h"

namespace shoal {

namespace {

ObserverKind KindFor(VehicleRole role) {
  return role == VehicleRole::kRanges ? ObserverKind::kLowerDisturbance
                                      : ObserverKind::kUpperCurrent;
}

Eigen::Matrix<double, 4, 2> DesignGain(const VehicleConfig& config) {
  if (config.role == VehicleRole::kLeader) {
    ThrowParameterError("vehicles." + config.name + ".role", "leader",
                        "a FollowerController needs a relative-position or ranges follower");
  }
  const ObserverConfig& o = config.follower.observer;
  return PlaceObserverPoles(KindFor(config.role), MakeDampedPoles(o.damping, o.w1, o.w2)).Ko;
}

}  // namespace

FollowerController::FollowerController(const VehicleConfig& config, double dt)
    : role_(config.role),
      config_(config.follower),
      loop_(MakeVehicleLoopParameters(config)),
      observer_(KindFor(config.role), DesignGain(config), dt) {
  if (role_ == VehicleRole::kRelativePosition) path_.emplace(MakeFormationStrategyConfig(config_));
}

FollowerOutput FollowerController::Step(double t, const FollowerInputs& in) {
  return role_ == VehicleRole::kRanges ? StepRanges(in) : StepRelativePosition(t, in);
}

FollowerOutput FollowerController::StepRelativePosition(double t, const FollowerInputs& in) {
  const Matrix2<double> R = Rotation(in.psi);
  // A non-finite USBL fix is replaced by the observer's prediction of the leader's position,
  // R^T (pL - p)_hat, and skipped as a correction (DiscreteObserver::Step), as for ranges.
  const bool fix = in.usbl_B.allFinite();
  if (!initialized_ && fix) {
    Eigen::Matrix<double, 4, 1> x0;
    x0 << -(R * in.usbl_B), 0.0, 0.0;
    observer_.Reset(x0);
    initialized_ = true;
  }
  const Vector2<double> usbl_B =
      fix ? in.usbl_B : Vector2<double>(-(R.transpose() * observer_.state().head<2>()));
  const FormationTarget<double> target = path_->Step(t, in.broadcast, usbl_B, in.psi);
  const Vector2<double> y = -(R * in.usbl_B);  // e_U = p - pL (5.15); NaN without a fix: skipped
  FollowerOutput out;
  out.estimate = observer_.estimate();  // Vc_hat
  out.pd_dot_I = target.pd_dot_I;
  out.e = target.e;
  // d = pd_dot - Vc, less a scheduled estimate error (FollowerInputs::estimate_error).
  const Vector2<double> d_hat = target.pd_dot_I - out.estimate - in.estimate_error;
  const StepReport<double> step =
      loop_.CalcStep(MakeVehicleLoopInputsFromError(target.e, in.psi, R, in.nu, d_hat), nullptr);
  out.u_d = step.u_d;
  out.r_d = step.r_d;
  out.tau = step.tau;
  out.status_command = step.status;
  // z_U = R(psi) [u, 0] - pL_dot, pL_dot = R(chi_L) [V_L, 0] from the broadcast (5.15).
  const Vector2<double> pL_dot =
      Rotation(in.broadcast.chi_L) * Vector2<double>(in.broadcast.V_L, 0.0);
  const Vector2<double> z = R * Vector2<double>(in.nu(0), 0.0) - pL_dot;
  observer_.Step(z, y);
  return out;
}

FollowerOutput FollowerController::StepRanges(const FollowerInputs& in) {
  FollowerOutput out;
  const Localisation loc = LocaliseFromRanges(in.baseline, in.range1, in.range2, in.side,
                                              config_.min_baseline);  // (5.33)-(5.34)
  out.Mp = loc.Mp;
  out.status = loc.status;
  const bool usable =
      loc.status == LocalisationStatus::kOk || loc.status == LocalisationStatus::kProjected;
  const Matrix2<double> R = Rotation(in.psi);
  Vector2<double> y(std::nan(""), std::nan(""));
  if (usable) {
    y = Rotation(in.psi_M) * (loc.Mp - config_.target_M);  // e_L = p - pd
  }
  if (!initialized_) {
    Eigen::Matrix<double, 4, 1> x0;
    x0 << (usable ? y : Vector2<double>::Zero()), 0.0, 0.0;
    observer_.Reset(x0);
    initialized_ = true;
  }
  // (5.35) from the fix; without a usable fix, the observer's prediction of p - pd.
  out.e = usable ? CalcRangeOnlyError<double>(loc.Mp, config_.target_M, in.psi_M, in.psi)
                 : Vector2<double>(R.transpose() * observer_.state().head<2>());
  out.estimate = observer_.estimate();  // d_hat = (pd_dot - Vc)_hat (5.43)
  const StepReport<double> step = loop_.CalcStep(
      MakeVehicleLoopInputsFromError(out.e, in.psi, R, in.nu, out.estimate), nullptr);
  out.u_d = step.u_d;
  out.r_d = step.r_d;
  out.tau = step.tau;
  out.status_command = step.status;
  const Vector2<double> z = R * Vector2<double>(in.nu(0), 0.0);  // z_L = R(psi) [u, 0]
  observer_.Step(z, y);
  return out;
}

}  // namespace shoal
