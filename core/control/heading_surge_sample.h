#pragma once
/// @file
/// The heading/surge law (6.2)-(6.5) with its PID inner loop, sampled and held as the MEDUSAs
/// fly it (Ch. 6, 5 Hz), written as one map from a sample instant to the next in the frame of
/// the target at that instant (issue 16, part 4; proofs/sampled.md, "The heading/surge law").
///
/// At a sample instant the target is put at the origin with course 0 (the law is invariant under
/// a rotation and a translation of {I}, the feedforward d_hat rotating with it), and the loop's
/// state is the sample state
///   xi = [e_x, e_y, phi, u, v, r, phi_d, I_psi, I_u]
/// with e = R(psi)^T (p - pd) (4.1), phi = psi - chi, nu = [u, v, r], phi_d the last commanded
/// heading less chi (the memory both the psi_d slew of (6.3) and the PID's heading-rate
/// feedforward keep) and the PID's two integral states. One period h:
///   1. the law (HeadingSurgeController) and the PID (HeadingPidController) at xi: tau, held;
///   2. the plant (3.11)-(3.13) under that tau for h (a `flow` the caller gives: RK4 in double for
///      the planner and the simulation's check, a validated enclosure in proofs/);
///   3. the state re-expressed in the frame of the target at t + h (TargetStep: its motion over h).
/// Templated on the scalar (double, AutoDiff, the interval jets), allocation-free.

#include "core/control/heading_surge.h"
#include "core/math/scalar.h"
#include "core/model/medusa_model.h"

namespace shoal {

/// xi = [e_x, e_y, phi, u, v, r, phi_d, I_psi, I_u].
template <typename T>
using HeadingSampleState = Eigen::Matrix<T, 9, 1>;

/// Indices into a HeadingSampleState.
struct HeadingSampleIndex {
  static constexpr int kEx = 0, kEy = 1, kPhi = 2, kU = 3, kV = 4, kR = 5, kPhiD = 6, kIntPsi = 7,
                       kIntU = 8;
};

/// The target's motion over one period, in its own frame at the period's start: the position it
/// reaches (m) and the course it has turned (rad).
template <typename T>
struct TargetStep {
  Vector2<T> displacement{T(0.0), T(0.0)};
  T turn{0.0};
};

/// The motion over `duration` s at speed V on a segment of constant curvature kappa (1/m, > 0
/// turning right, as Mission's arcs): a line (kappa = 0) moves V s along x; an arc turns kappa V s
/// and reaches [sin(turn), 1 - cos(turn)] / kappa.
template <typename T>
TargetStep<T> CalcTargetStep(const T& speed, double curvature, const T& duration) {
  using std::cos;
  using std::sin;
  TargetStep<T> out;
  if (curvature == 0.0) {
    out.displacement = Vector2<T>(T(speed * duration), T(0.0));
    return out;
  }
  out.turn = T(speed * duration) * curvature;
  out.displacement =
      Vector2<T>(T(sin(out.turn) / curvature), T(T(1.0 - cos(out.turn)) / curvature));
  return out;
}

/// `first`, then `second` (a period that spans a switch of segments).
template <typename T>
TargetStep<T> ComposeTargetSteps(const TargetStep<T>& first, const TargetStep<T>& second) {
  TargetStep<T> out;
  out.displacement = first.displacement + Rotation(first.turn) * second.displacement;
  out.turn = first.turn + second.turn;
  return out;
}

/// What the sampled law commands at a sample state: the torques it holds, the desired velocity
/// (6.2) (its norm decides the hold of Sec. 6.1.1), the new heading reference (less chi) and the
/// PID's integral states after the step.
template <typename T>
struct HeldHeadingCommand {
  Vector2<T> tau;
  Vector2<T> V_d;
  T u_d;
  T phi_d;
  T integral_psi;
  T integral_u;
};

/// Step 1 of the map: (6.2)-(6.5) and the PID at xi, both initialised and the hold released
/// (the law's own state machine otherwise), with period h and the feedforward d_hat in the
/// target's frame (the target's velocity [V, 0] when there is no current).
template <typename T>
HeldHeadingCommand<T> CalcHeldHeadingCommand(const HeadingSurgeController<T>& law,
                                             const HeadingPidController<T>& pid,
                                             const HeadingSampleState<T>& xi,
                                             const Vector2<T>& d_hat, const T& h) {
  using I = HeadingSampleIndex;
  const T& phi = xi(I::kPhi);
  const Vector2<T> p = Rotation(phi) * Vector2<T>(xi(I::kEx), xi(I::kEy));
  HeadingSurgeState<T> law_state;
  law_state.initialized = true;
  law_state.holding = false;
  law_state.psi_d = xi(I::kPhiD);
  const HeadingSurgeCommand<T> cmd =
      law.CalcControl(p, phi, Vector2<T>(T(0.0), T(0.0)), d_hat, h, &law_state);
  HeadingPidState<T> pid_state;
  pid_state.initialized = true;
  pid_state.psi_d_previous = xi(I::kPhiD);
  pid_state.integral_psi = xi(I::kIntPsi);
  pid_state.integral_u = xi(I::kIntU);
  const Vector3<T> nu(xi(I::kU), xi(I::kV), xi(I::kR));
  HeldHeadingCommand<T> out;
  out.tau = pid.CalcControl(nu, phi, cmd.u_d, cmd.psi_d, h, &pid_state);
  out.V_d = cmd.V_d;
  out.u_d = cmd.u_d;
  out.phi_d = cmd.psi_d;
  out.integral_psi = pid_state.integral_psi;
  out.integral_u = pid_state.integral_u;
  return out;
}

/// The vehicle state [p, psi, nu] in the target's frame at the sample instant.
template <typename T>
VehicleState<T> HeadingSampleToVehicle(const HeadingSampleState<T>& xi) {
  using I = HeadingSampleIndex;
  VehicleState<T> x;
  x.template head<2>() = Rotation(xi(I::kPhi)) * Vector2<T>(xi(I::kEx), xi(I::kEy));
  x(2) = xi(I::kPhi);
  x.template tail<3>() = xi.template segment<3>(I::kU);
  return x;
}

/// Step 3 of the map: the state after the period, re-expressed relative to the target after
/// `step`, with the command's memory.
template <typename T>
HeadingSampleState<T> HeadingSampleFromVehicle(const VehicleState<T>& x,
                                               const HeldHeadingCommand<T>& command,
                                               const TargetStep<T>& step) {
  using I = HeadingSampleIndex;
  HeadingSampleState<T> out;
  out.template head<2>() =
      Rotation(x(2)).transpose() * Vector2<T>(x.template head<2>() - step.displacement);
  out(I::kPhi) = x(2) - step.turn;
  out.template segment<3>(I::kU) = x.template tail<3>();
  out(I::kPhiD) = command.phi_d - step.turn;
  out(I::kIntPsi) = command.integral_psi;
  out(I::kIntU) = command.integral_u;
  return out;
}

/// The whole map xi_k -> xi_(k+1). `flow(x, tau)` returns the vehicle state after h under the
/// held tau, from x at the sample instant (both in the target's frame at that instant).
template <typename T, typename Flow>
HeadingSampleState<T> CalcHeadingSampleMap(const HeadingSurgeController<T>& law,
                                           const HeadingPidController<T>& pid,
                                           const HeadingSampleState<T>& xi, const Vector2<T>& d_hat,
                                           const T& h, const TargetStep<T>& step,
                                           const Flow& flow) {
  const HeldHeadingCommand<T> command = CalcHeldHeadingCommand(law, pid, xi, d_hat, h);
  const VehicleState<T> after = flow(HeadingSampleToVehicle(xi), command.tau);
  return HeadingSampleFromVehicle(after, command, step);
}

}  // namespace shoal
