#pragma once
/// @file
/// One vehicle's control loop (issue 17, part 1): the law pair a vehicle flies, assembled once.
/// Either the outer loop (4.11) (or its full-information form (4.8)) with the inner loop (4.22),
/// or the heading/surge law (6.2)-(6.5) with its PID (the law of the MEDUSA trials). The
/// simulation (core/sim/simulation.cc), a follower's loop (core/sim/follower.h), the sea trial's
/// on-board loop (core/sim/trial_vehicle.h), the worst-case problems (checks/worst_case) and the
/// sampled law's period map (checks/sampled/period_map.cc) call it. Besides it only the proofs'
/// closed-loop fields (core/control/closed_loop.h, on the interval scalar), the Python bindings
/// and the benchmarks use the single laws.
///
/// In the Drake/Pinocchio shape: immutable parameters (VehicleLoop, built once from
/// VehicleLoopParameters and validated there), an explicit State (the heading/surge law's mode
/// and the PID's integrators), and CalcStep(inputs, state) const returning a typed StepReport.
/// Templated on the scalar (double, AutoDiff, the worst-case search's reduced AutoDiff); a step
/// never throws, and on double allocates nothing (AutoDiffXd's derivative vectors allocate).

#include <cmath>
#include <string>

#include "core/control/heading_surge.h"
#include "core/control/inner_loop.h"
#include "core/control/outer_loop.h"
#include "core/math/scalar.h"
#include "core/model/vehicle_model.h"

namespace shoal {

/// The law pair of a vehicle.
enum class ControllerKind {
  kOuterInner,       ///< outer loop (4.11) + inner loop (4.22), continuous time
  kFullInformation,  ///< full-information outer loop (4.8) + inner loop (4.22)
  kHeadingSurge,     ///< heading/surge law (6.2)-(6.5) + PID heading and surge inner loop
};

/// What the vehicle uses as d_hat in (4.11)/(6.2).
enum class DisturbanceSource {
  kExact,           ///< d = pd_dot - Vc, exactly (S1: the current is known)
  kTargetVelocity,  ///< pd_dot only: the current is unknown and ignored
  kZero,            ///< no feedforward at all
};

/// d_hat of (4.11) for a vehicle that uses `source`, from its target's velocity pd_dot and the
/// current Vc (both in {I}, m/s): pd_dot - Vc, pd_dot or 0.
template <typename T>
Vector2<T> CalcDisturbanceEstimate(DisturbanceSource source, const Vector2<T>& pd_dot_I,
                                   const Vector2<T>& current_I) {
  switch (source) {
    case DisturbanceSource::kExact:
      return pd_dot_I - current_I;
    case DisturbanceSource::kTargetVelocity:
      return pd_dot_I;
    case DisturbanceSource::kZero:
      break;
  }
  return Vector2<T>::Zero();
}

/// Everything that defines a vehicle's loop: the model the inner laws use and every gain.
template <typename T = double>
struct VehicleLoopParameters {
  ControllerKind kind{ControllerKind::kOuterInner};
  VehicleModel<T> model;
  OuterLoopGains<T> outer;       ///< (4.11)/(4.8)
  InnerLoopGains<T> inner;       ///< (4.22)
  HeadingSurgeGains<T> heading;  ///< (6.2)-(6.5)
  HeadingPidGains<T> pid;        ///< the heading/surge law's inner loop
};

/// What the loop reads at one instant.
template <typename T = double>
struct VehicleLoopInputs {
  /// R(psi), computed once by the caller (MakeVehicleLoopInputs) so that the plant's
  /// kinematics can share it.
  Matrix2<T> R{Matrix2<T>::Identity()};
  T psi{0.0};                           ///< heading (rad)
  Vector2<T> p_I{Vector2<T>::Zero()};   ///< own position in {I} (m)
  Vector2<T> pd_I{Vector2<T>::Zero()};  ///< the target in {I} (m)
  /// The tracking error in {B} from a path generator (a follower's (5.11) or (5.35), the trial's
  /// believed error), used instead of R^T (p - pd) (4.1) when error_given.
  Vector2<T> e{Vector2<T>::Zero()};
  bool error_given{false};
  Vector3<T> nu{Vector3<T>::Zero()};  ///< [u, v, r] as the vehicle measures them
  /// Remark 6: the surge comes from the thrusters' RPM, a function of the command itself, so the
  /// inner loops read u = u_d (the surge command is the drag feedforward that sustains u_d).
  bool surge_from_command{false};
  /// The feedforward: d_hat of (4.11) and (6.2); for the full-information law (4.8) the true
  /// d = pd_dot - Vc (m/s, {I}).
  Vector2<T> d_I{Vector2<T>::Zero()};
  T period{0.0};  ///< the heading/surge law's sampling period (s); unused by the other laws
};

/// The inputs at (p, psi, nu) against the target pd with feedforward d, R = R(psi).
template <typename T>
VehicleLoopInputs<T> MakeVehicleLoopInputs(const Vector2<T>& p_I, const T& psi, const Matrix2<T>& R,
                                           const Vector3<T>& nu, const Vector2<T>& pd_I,
                                           const Vector2<T>& d_I) {
  VehicleLoopInputs<T> in;
  in.R = R;
  in.psi = psi;
  in.p_I = p_I;
  in.pd_I = pd_I;
  in.nu = nu;
  in.d_I = d_I;
  return in;
}

/// The inputs with the tracking error e in {B} given (a follower's path generator).
template <typename T>
VehicleLoopInputs<T> MakeVehicleLoopInputsFromError(const Vector2<T>& e_B, const T& psi,
                                                    const Matrix2<T>& R, const Vector3<T>& nu,
                                                    const Vector2<T>& d_I) {
  VehicleLoopInputs<T> in;
  in.R = R;
  in.psi = psi;
  in.e = e_B;
  in.error_given = true;
  in.nu = nu;
  in.d_I = d_I;
  return in;
}

/// The state a loop keeps between steps: the heading/surge law's mode and the PID's
/// integrators (the outer-inner laws keep none).
template <typename T = double>
struct VehicleLoopState {
  HeadingSurgeState<T> heading;
  HeadingPidState<T> pid;
};

/// What a step did.
enum class StepStatus {
  kOk,              ///< the command is the law's
  kInvalidCommand,  ///< the law gave a non-finite command: replaced by zero thrust (and zero
                    ///< u_d, r_d, psi_d), never a NaN in a command
};

/// The typed report of one step.
template <typename T = double>
struct StepReport {
  Vector2<T> tau{Vector2<T>::Zero()};  ///< [tau_u, tau_r] (N, N m)
  T u_d{0.0};                          ///< surge command (m/s)
  T r_d{0.0};    ///< yaw-rate command (rad/s); heading/surge: the rate of psi_d over the period
  T psi_d{0.0};  ///< heading command (rad); the outer-inner laws: psi
  Vector2<T> e{Vector2<T>::Zero()};         ///< tracking error in {B} (4.1) (m)
  Vector2<T> e_prime{Vector2<T>::Zero()};   ///< (4.6) e - [delta, 0]; heading/surge: e
  Vector2<T> d_hat{Vector2<T>::Zero()};     ///< the feedforward used (m/s, {I})
  Vector3<T> nu_tilde{Vector3<T>::Zero()};  ///< [u - u_d, v, r - r_d] (4.23)
  bool holding{false};                      ///< heading/surge: psi_d held because |V_d| is small
  StepStatus status{StepStatus::kOk};
};

template <typename T = double>
class VehicleLoop {
 public:
  /// @throws ParameterError for an invalid model or invalid gains of the kind's laws (each law's
  /// constructor checks its own). The gains of the other pair are not read: its laws are built
  /// on their defaults and never run.
  explicit VehicleLoop(const VehicleLoopParameters<T>& p)
      : kind_(p.kind),
        outer_(heading() ? OuterLoopGains<T>{} : p.outer),
        inner_(p.model, heading() ? InnerLoopGains<T>{} : p.inner),
        heading_(heading() ? p.heading : HeadingSurgeGains<T>{}),
        pid_(p.model, heading() ? p.pid : HeadingPidGains<T>{}) {}

  ControllerKind kind() const { return kind_; }
  bool heading() const { return kind_ == ControllerKind::kHeadingSurge; }
  const OuterLoopController<T>& outer() const { return outer_; }
  const InnerLoopController<T>& inner() const { return inner_; }

  /// The outer-inner laws' outer command: (4.8) for full information, else (4.11), from
  /// e = R^T (p - pd) (4.1) or the given error.
  OuterLoopCommand<T> CalcOuter(const VehicleLoopInputs<T>& in) const {
    if (kind_ == ControllerKind::kFullInformation) {
      return in.error_given
                 ? outer_.CalcFullInformationControlFromError(in.e, in.R, in.d_I, in.nu(1))
                 : outer_.CalcFullInformationControl(in.p_I, in.R, in.pd_I, in.d_I, in.nu(1));
    }
    return in.error_given ? outer_.CalcControlFromError(in.e, in.R, in.d_I)
                          : outer_.CalcControl(in.p_I, in.R, in.pd_I, in.d_I);
  }

  /// The inner loop (4.22) on the command [u_d, r_d] (held by a sampled outer law).
  Vector2<T> CalcInner(const Vector3<T>& nu, const T& u_d, const T& r_d) const {
    return inner_.CalcControl(nu, u_d, r_d);
  }

  /// One step of the law pair at the inputs. The outer-inner laws are memoryless (`state` is
  /// not touched, and may be null); the heading/surge law advances `state` by in.period, and
  /// without a state or with a period that is not finite and > 0 reports kInvalidCommand with
  /// zero thrust.
  StepReport<T> CalcStep(const VehicleLoopInputs<T>& in, VehicleLoopState<T>* state) const {
    StepReport<T> out;
    out.d_hat = in.d_I;
    if (heading()) {
      // The law needs its state and a sampling period > 0: without them the step is refused as
      // an invalid command (zero thrust), never undefined.
      if (state == nullptr || !(math::ToDouble(in.period) > 0.0) ||
          !std::isfinite(math::ToDouble(in.period))) {
        out.status = StepStatus::kInvalidCommand;
        return out;
      }
      const T psi_d_before = state->heading.psi_d;
      const bool had_reference = state->heading.initialized;
      // (6.2)-(6.5); from a given error, p - pd = R(psi) e.
      const HeadingSurgeCommand<T> cmd =
          in.error_given
              ? heading_.CalcControl(Vector2<T>(in.R * in.e), in.psi, Vector2<T>::Zero(), in.d_I,
                                     in.period, &state->heading)
              : heading_.CalcControl(in.p_I, in.psi, in.pd_I, in.d_I, in.period, &state->heading);
      out.tau =
          pid_.CalcControl(Nu(in, cmd.u_d), in.psi, cmd.u_d, cmd.psi_d, in.period, &state->pid);
      out.u_d = cmd.u_d;
      out.psi_d = cmd.psi_d;
      out.r_d =
          had_reference ? T(math::WrapToPi<T>(T(cmd.psi_d - psi_d_before)) / in.period) : T(0.0);
      out.e = in.error_given ? in.e : cmd.e;
      out.e_prime = out.e;
      out.holding = cmd.holding;
    } else {
      const OuterLoopCommand<T> cmd = CalcOuter(in);
      out.tau = inner_.CalcControl(Nu(in, cmd.u_d), cmd.u_d, cmd.r_d);
      out.u_d = cmd.u_d;
      out.r_d = cmd.r_d;
      out.psi_d = in.psi;
      out.e = cmd.error.e;
      out.e_prime = cmd.error.e_prime;
    }
    out.nu_tilde = Vector3<T>(T(in.nu(0) - out.u_d), in.nu(1), T(in.nu(2) - out.r_d));
    Guard(&out);
    return out;
  }

 private:
  // What the inner loops read: the measured nu, or u = u_d with the surge from RPM (Remark 6).
  static Vector3<T> Nu(const VehicleLoopInputs<T>& in, const T& u_d) {
    return in.surge_from_command ? Vector3<T>(u_d, T(0.0), in.nu(2)) : in.nu;
  }

  static void Guard(StepReport<T>* out) {
    using std::isfinite;
    if (isfinite(math::ToDouble(out->tau(0))) && isfinite(math::ToDouble(out->tau(1))) &&
        isfinite(math::ToDouble(out->u_d)) && isfinite(math::ToDouble(out->r_d)) &&
        isfinite(math::ToDouble(out->psi_d)))
      return;
    out->tau.setZero();
    out->u_d = T(0.0);
    out->r_d = T(0.0);
    out->psi_d = T(0.0);
    out->status = StepStatus::kInvalidCommand;
  }

  ControllerKind kind_;
  OuterLoopController<T> outer_;
  InnerLoopController<T> inner_;
  HeadingSurgeController<T> heading_;
  HeadingPidController<T> pid_;
};

// NOLINTBEGIN(bugprone-macro-parentheses): PREFIX is "template" or "extern template"
#define SHOAL_VEHICLE_LOOP_TEMPLATES(PREFIX, T) PREFIX class VehicleLoop<T>;
// NOLINTEND(bugprone-macro-parentheses)
SHOAL_DECLARE_TEMPLATES_ON_DEFAULT_SCALARS(SHOAL_VEHICLE_LOOP_TEMPLATES)

}  // namespace shoal
