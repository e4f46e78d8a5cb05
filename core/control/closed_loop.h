#pragma once
/// @file
/// The closed-loop error dynamics of Sec. 4.3 with the implementable laws (4.11) and (4.22):
/// the shifted-error kinematics (4.7), the command rate (4.24)-(4.25), the inner-loop error
/// dynamics (4.23) and the exact derivative (4.30) of the closed-loop Lyapunov function (4.29).
///
/// Everything is in the body frame {B}: with the inputs R(psi)^T d_hat, R(psi)^T d_tilde and
/// R(psi)^T d_hat_dot the heading drops out. Templated on the scalar: double for monitors along
/// trajectories, AutoDiff for derivatives, and the sound interval of proofs/ for Prop. 4.6.

#include "core/control/inner_loop.h"
#include "core/control/outer_loop.h"
#include "core/math/scalar.h"
#include "core/model/vehicle_model.h"

namespace shoal {

/// (4.7): e'_dot = Gamma [u, r] + [0, v] - R(psi)^T d - S(r) e', Gamma = diag(1, -delta).
/// @param nu = [u, v, r]; @param d_B = R(psi)^T d, d = pd_dot - Vc (m/s).
template <typename T>
Vector2<T> CalcShiftedErrorRate(const Vector2<T>& e_prime, const Vector3<T>& nu, const T& delta,
                                const Vector2<T>& d_B) {
  // -S(r) e' = [r e'_y, -r e'_x]. Evaluated temporaries (docs/scalars.md).
  const T& u = nu(0);
  const T& v = nu(1);
  const T& r = nu(2);
  const T r_ey = r * e_prime(1);
  const T r_ex = r * e_prime(0);
  const T delta_r = delta * r;
  const T x = T(u - d_B(0)) + r_ey;
  const T y = T(T(v - delta_r) - d_B(1)) - r_ex;
  return Vector2<T>(x, y);
}

/// (4.24)-(4.25): the rate of the outer-loop command u_bar_d = [u_d, r_d] of (4.11),
///   d/dt u_bar_d = Gamma^-1 ( -S(r) R^T d_hat + R^T d_hat_dot - K B(e'/n) e'_dot / n ),
/// using d/dt R(psi)^T = -S(r) R(psi)^T and the Jacobian B of the vector tanh (4.26).
/// @param d_hat_B = R(psi)^T d_hat; @param d_hat_dot_B = R(psi)^T d_hat_dot (the inertial rate
/// of the estimate, expressed in {B}).
template <typename T>
Vector2<T> CalcCommandRate(const OuterLoopGains<T>& gains, const Vector2<T>& e_prime,
                           const Vector2<T>& e_prime_dot, const T& r, const Vector2<T>& d_hat_B,
                           const Vector2<T>& d_hat_dot_B) {
  const Vector2<T> scaled = e_prime / gains.n;
  const Matrix2<T> B = VectorTanhJacobian(scaled);
  const Vector2<T> scaled_rate = e_prime_dot / gains.n;
  const Vector2<T> tanh_rate = B * scaled_rate;
  const Vector2<T> k_rate = gains.K * tanh_rate;
  const T r_dy = r * d_hat_B(1);
  const T r_dx = r * d_hat_B(0);
  const T rhs_x = T(r_dy + d_hat_dot_B(0)) - k_rate(0);
  const T rhs_y = T(d_hat_dot_B(1) - r_dx) - k_rate(1);
  return Vector2<T>(rhs_x, T(-rhs_y) / gains.delta);  // Gamma^-1 = diag(1, -1/delta)
}

/// The closed loop (4.7), (4.23) in the errors x = (e', nu_tilde), nu_tilde = nu - nu_d =
/// [u - u_d, v, r - r_d] (sway is part of it), and the derivative of
///   V = 1/2 e'^T e' + 1/2 nu_tilde^T M nu_tilde   (4.29).
/// V_dot is affine in the inputs R^T d_tilde and R^T d_hat_dot; the two gradients are exact.
template <typename T>
struct ClosedLoopRates {
  Vector2<T> e_prime_dot;              ///< (4.7)
  Vector3<T> nu_tilde_dot;             ///< (4.23)
  Vector2<T> command;                  ///< [u_d, r_d] (4.11)
  Vector2<T> command_rate;             ///< [u_d_dot, r_d_dot] (4.24)
  T lyapunov;                          ///< V (4.29)
  T lyapunov_rate;                     ///< V_dot (4.30), exact (no norm bound)
  Vector2<T> lyapunov_rate_d_tilde;    ///< dV_dot / d(R^T d_tilde)
  Vector2<T> lyapunov_rate_d_hat_dot;  ///< dV_dot / d(R^T d_hat_dot)
};

/// Evaluates the closed loop of Prop. 4.6 at the error state (e', nu_tilde) and the body-frame
/// inputs: the outer loop (4.11) (core OuterLoopController), the inner loop (4.22) (core
/// InnerLoopController), the model (3.13) (CalcNuDot), (4.7) and (4.24). With d = d_hat + d_tilde.
/// Allocation-free; never throws for double.
template <typename T>
ClosedLoopRates<T> CalcClosedLoopRates(const OuterLoopController<T>& outer,
                                       const InnerLoopController<T>& inner,
                                       const Vector2<T>& e_prime, const Vector3<T>& nu_tilde,
                                       const Vector2<T>& d_hat_B, const Vector2<T>& d_tilde_B,
                                       const Vector2<T>& d_hat_dot_B) {
  const OuterLoopGains<T>& gains = outer.gains();
  const VehicleModel<T>& model = inner.model();
  ClosedLoopRates<T> out;
  // (4.11) at psi = 0: in {B} the heading drops out (the feedforward is R^T d_hat).
  const Vector2<T> e(T(e_prime(0) + gains.delta), e_prime(1));
  const OuterLoopCommand<T> cmd = outer.CalcControlFromError(e, T(0.0), d_hat_B);
  out.command = Vector2<T>(cmd.u_d, cmd.r_d);
  const Vector3<T> nu(T(nu_tilde(0) + cmd.u_d), nu_tilde(1), T(nu_tilde(2) + cmd.r_d));
  const Vector2<T> tau = inner.CalcControl(nu, cmd.u_d, cmd.r_d);  // (4.22)
  const Vector3<T> nu_dot = CalcNuDot(model, nu, tau);             // (3.13)
  const Vector2<T> d_B = d_hat_B + d_tilde_B;
  out.e_prime_dot = CalcShiftedErrorRate(e_prime, nu, gains.delta, d_B);
  out.command_rate = CalcCommandRate(gains, e_prime, out.e_prime_dot, nu(2), d_hat_B, d_hat_dot_B);
  out.nu_tilde_dot =
      Vector3<T>(T(nu_dot(0) - out.command_rate(0)), nu_dot(1), T(nu_dot(2) - out.command_rate(1)));
  // M nu_tilde, M = diag(m_u, m_v, m_r) for the MEDUSA (the vehicle model's inertia).
  const Vector3<T> M_nu_tilde = CalcInertiaTimes(model, nu_tilde);
  const T e_sq = e_prime.squaredNorm();
  const T nu_sq = nu_tilde.dot(M_nu_tilde);
  out.lyapunov = T(e_sq + nu_sq) * T(0.5);
  const T e_rate = e_prime.dot(out.e_prime_dot);
  const T nu_rate = M_nu_tilde.dot(out.nu_tilde_dot);
  out.lyapunov_rate = e_rate + nu_rate;
  // Gradients of the affine dependence. e'_dot contains -R^T d_tilde, and through it the
  // command rate contains +Gamma^-1 K B(e'/n) R^T d_tilde / n; the command rate contains
  // +Gamma^-1 R^T d_hat_dot. With m = [m_u u_tilde, m_r r_tilde] (the actuated rows of M nu_tilde):
  //   dV_dot/d(R^T d_tilde)   = -e' - (Gamma^-1 K B / n)^T m
  //   dV_dot/d(R^T d_hat_dot) = -Gamma^-1 m
  const Vector2<T> m(M_nu_tilde(0), T(T(-M_nu_tilde(2)) / gains.delta));  // Gamma^-1 m
  const Vector2<T> scaled = e_prime / gains.n;
  const Matrix2<T> B = VectorTanhJacobian(scaled);
  const Matrix2<T> KB = gains.K * B;
  const Vector2<T> KB_t_m = KB.transpose() * m;
  out.lyapunov_rate_d_tilde = Vector2<T>(T(T(-e_prime(0)) - T(KB_t_m(0) / gains.n)),
                                         T(T(-e_prime(1)) - T(KB_t_m(1) / gains.n)));
  out.lyapunov_rate_d_hat_dot = Vector2<T>(T(-m(0)), T(-m(1)));
  return out;
}

namespace internal {
// The target's velocity in {B} on the path-frame loops: R(psi)^T d = R(phi)^T ([V, 0] - c) with
// d = pd_dot - Vc, the estimate R(psi)^T d_hat = R(psi)^T d - d_tilde_B, and cos, sin of phi (for
// the rate of d).
template <typename T>
struct PathFrameTarget {
  T c;
  T s;
  Vector2<T> d_B;
  Vector2<T> d_hat_B;
};
template <typename T>
PathFrameTarget<T> CalcPathFrameTarget(const T& phi, const T& speed, const Vector2<T>& current_P,
                                       const Vector2<T>& d_tilde_B) {
  using std::cos;
  using std::sin;
  const T c = cos(phi);
  const T s = sin(phi);
  // R(phi)^T [a, b] = [c a + s b, -s a + c b].
  const T qx = T(speed - current_P(0));
  const T qy = T(-current_P(1));
  const Vector2<T> d_B(T(c * qx + s * qy), T(T(-s * qx) + c * qy));
  const Vector2<T> d_hat_B(T(d_B(0) - d_tilde_B(0)), T(d_B(1) - d_tilde_B(1)));
  return {c, s, d_B, d_hat_B};
}
}  // namespace internal

/// The heading-augmented closed loop of one vehicle on its moving target (issue 15): (4.7),
/// (4.11), (4.22)-(4.25) on the model (3.13), that is the closed loop of CalcClosedLoopRates,
/// with the heading relative to the target's course,
/// phi = psi - chi, as a sixth state, x = [e'_x, e'_y, u_tilde, v, r_tilde, phi]. The target
/// moves at speed V along a path of curvature kappa (chi_dot = kappa V; kappa > 0 turns right)
/// in a constant current whose components in the path frame are c = R(chi)^T Vc. With
/// R(psi)^T = R(phi)^T R(chi)^T:
///   R(psi)^T d = R(phi)^T ([V, 0] - c),  d = pd_dot - Vc,
///   R(psi)^T d_dot = R(phi)^T [0, kappa V^2]  (the current is constant, pd_ddot = chi_dot V n),
///   phi_dot = r - kappa V.
/// The vehicle's estimate is d_hat = d - d_tilde with `d_tilde_B` = R(psi)^T d_tilde at this
/// instant; d_tilde is taken constant in {I}, so d_hat_dot = d_dot. Unlike (4.29) with R^T d_hat
/// free in a disk, the heading feedback of (4.11) through R(psi)^T d_hat is kept, which is what
/// stabilises the loop on a moving target.
template <typename T>
Vector6<T> CalcPathFrameRates(const OuterLoopController<T>& outer,
                              const InnerLoopController<T>& inner, const Vector6<T>& x,
                              const T& speed, const T& curvature, const Vector2<T>& current_P,
                              const Vector2<T>& d_tilde_B) {
  const internal::PathFrameTarget<T> target =
      internal::CalcPathFrameTarget(x(5), speed, current_P, d_tilde_B);
  const T lateral = T(curvature * speed) * speed;
  const Vector2<T> d_dot_B(T(target.s * lateral), T(target.c * lateral));
  const ClosedLoopRates<T> rates =
      CalcClosedLoopRates(outer, inner, Vector2<T>(x(0), x(1)), Vector3<T>(x(2), x(3), x(4)),
                          target.d_hat_B, d_tilde_B, d_dot_B);
  const T r = T(x(4) + rates.command(1));
  Vector6<T> out;
  out << rates.e_prime_dot(0), rates.e_prime_dot(1), rates.nu_tilde_dot(0), rates.nu_tilde_dot(1),
      rates.nu_tilde_dot(2), T(r - T(curvature * speed));
  return out;
}

/// The command [u_d, r_d] of (4.11) at the path-frame state x = [e'_x, e'_y, u, v, phi, r] on a
/// target at speed V in a current with path-frame components c = R(chi)^T Vc, with the estimate
/// R(psi)^T d_hat = R(phi)^T ([V, 0] - c) - d_tilde_B (as CalcPathFrameRates). What a sampled
/// vehicle holds between samples (CalcPathFrameHeldRates).
template <typename T>
Vector2<T> CalcPathFrameCommand(const OuterLoopController<T>& outer, const Vector6<T>& x,
                                const T& speed, const Vector2<T>& current_P,
                                const Vector2<T>& d_tilde_B) {
  const internal::PathFrameTarget<T> target =
      internal::CalcPathFrameTarget(x(4), speed, current_P, d_tilde_B);
  const Vector2<T> e(T(x(0) + outer.gains().delta), x(1));
  const OuterLoopCommand<T> cmd =
      outer.CalcControlFromError(e, T(0.0), target.d_hat_B);  // (4.11) in {B}
  return Vector2<T>(cmd.u_d, cmd.r_d);
}

namespace internal {
// CalcPathFramePhysicalRates and CalcPathFrameHeldRates: the inner law tracks the command of (4.11)
// at x plus `hold_offset` when it is given (the sampled-data loop), the command itself when not.
template <typename T>
Vector6<T> PathFramePhysicalRates(const OuterLoopController<T>& outer,
                                  const InnerLoopController<T>& inner, const Vector6<T>& x,
                                  const T& speed, const T& curvature, const Vector2<T>& current_P,
                                  const Vector2<T>& d_tilde_B, const Vector2<T>* hold_offset) {
  const OuterLoopGains<T>& gains = outer.gains();
  const internal::PathFrameTarget<T> target =
      internal::CalcPathFrameTarget(x(4), speed, current_P, d_tilde_B);
  const Vector2<T> e_prime(x(0), x(1));
  const Vector2<T> e(T(e_prime(0) + gains.delta), e_prime(1));
  OuterLoopCommand<T> cmd = outer.CalcControlFromError(e, T(0.0), target.d_hat_B);  // (4.11) in {B}
  if (hold_offset != nullptr) {
    cmd.u_d = T(cmd.u_d + (*hold_offset)(0));
    cmd.r_d = T(cmd.r_d + (*hold_offset)(1));
  }
  const Vector3<T> nu(x(2), x(3), x(5));
  const Vector2<T> tau = inner.CalcControl(nu, cmd.u_d, cmd.r_d);  // (4.22)
  const Vector3<T> nu_dot = CalcNuDot(inner.model(), nu, tau);     // (3.13)
  const Vector2<T> e_prime_dot =
      CalcShiftedErrorRate(e_prime, nu, gains.delta, target.d_B);  // (4.7)
  Vector6<T> out;
  out << e_prime_dot(0), e_prime_dot(1), nu_dot(0), nu_dot(1), T(x(5) - T(curvature * speed)),
      nu_dot(2);
  return out;
}
}  // namespace internal

/// The same closed loop of one vehicle on its moving target as CalcPathFrameRates, in the
/// vehicle's own velocities: x = [e'_x, e'_y, u, v, phi, r] (the yaw rate last). The field is the
/// model (3.13) under the inner law (4.22) on the command (u_d, r_d) of (4.11) at the state, with
/// (4.7) and phi_dot = r - kappa V: no command rate (4.24) is needed, so the 1/delta of r_d is
/// never differenced against itself. Its equilibria and linearisation are those of
/// CalcPathFrameRates under the change of variables u = u_tilde + u_d, r = r_tilde + r_d. The
/// closed-loop certificate (proofs/closed_loop.h) encloses it; inputs as CalcPathFrameRates.
template <typename T>
Vector6<T> CalcPathFramePhysicalRates(const OuterLoopController<T>& outer,
                                      const InnerLoopController<T>& inner, const Vector6<T>& x,
                                      const T& speed, const T& curvature,
                                      const Vector2<T>& current_P, const Vector2<T>& d_tilde_B) {
  return internal::PathFramePhysicalRates<T>(outer, inner, x, speed, curvature, current_P,
                                             d_tilde_B, nullptr);
}

/// The sampled-data loop of issue 16 (docs/sampled.md): (4.11) evaluated at the sample instants
/// t_k and held (zero-order hold), (4.22) continuous on the held command. Between samples the
/// field is CalcPathFramePhysicalRates's with the inner law tracking the held command
/// [u_d, r_d](x_k) = [u_d, r_d](x) + hold_offset, hold_offset = [u_d, r_d](x_k) - [u_d, r_d](x):
/// the certificate (proofs/closed_loop.h, period > 0) encloses hold_offset over each box.
template <typename T>
Vector6<T> CalcPathFrameHeldRates(const OuterLoopController<T>& outer,
                                  const InnerLoopController<T>& inner, const Vector6<T>& x,
                                  const T& speed, const T& curvature, const Vector2<T>& current_P,
                                  const Vector2<T>& d_tilde_B, const Vector2<T>& hold_offset) {
  return internal::PathFramePhysicalRates<T>(outer, inner, x, speed, curvature, current_P,
                                             d_tilde_B, &hold_offset);
}

/// (4.24) along the path-frame loop: d/dt [u_d, r_d] of (4.11) at x = [e'_x, e'_y, u, v, phi, r],
/// with e'_dot from (4.7) in the vehicle's own velocities, R(psi)^T d_hat = R(phi)^T ([V, 0] - c) -
/// d_tilde_B and R(psi)^T d_hat_dot = R(phi)^T [0, kappa V^2] (the current and d_tilde constant in
/// {I}, as CalcPathFrameRates). It depends on the state only, not on the command the inner loop
/// tracks: under a zero-order hold the command's drift since the last sample is minus its integral.
template <typename T>
Vector2<T> CalcPathFrameCommandRate(const OuterLoopController<T>& outer, const Vector6<T>& x,
                                    const T& speed, const T& curvature, const Vector2<T>& current_P,
                                    const Vector2<T>& d_tilde_B) {
  const OuterLoopGains<T>& gains = outer.gains();
  const internal::PathFrameTarget<T> target =
      internal::CalcPathFrameTarget(x(4), speed, current_P, d_tilde_B);
  const T lateral = T(curvature * speed) * speed;
  const Vector2<T> d_dot_B(T(target.s * lateral), T(target.c * lateral));
  const Vector2<T> e_prime(x(0), x(1));
  const Vector3<T> nu(x(2), x(3), x(5));
  const Vector2<T> e_prime_dot =
      CalcShiftedErrorRate(e_prime, nu, gains.delta, target.d_B);                      // (4.7)
  return CalcCommandRate(gains, e_prime, e_prime_dot, x(5), target.d_hat_B, d_dot_B);  // (4.24)
}

}  // namespace shoal
