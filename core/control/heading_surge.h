#pragma once
/// @file
/// Heading/surge outer loop for vehicles whose inner loop takes (u_d, psi_d) (6.2)-(6.5),
/// with the psi_d hold of Sec. 6.1.1 (suggested by the thesis, not built there), and a
/// representative PID heading and surge inner loop with a ramp-tracking heading feedforward.

#include <string>

#include "core/math/scalar.h"
#include "core/model/vehicle_model.h"

namespace shoal {

/// Gains of the heading/surge law (6.2)-(6.5) and of its singularity handling.
template <typename T = double>
struct HeadingSurgeGains {
  Matrix2<T> K{Matrix2<T>::Identity() * T(0.5)};  ///< K = K^T > 0 (1/s)
  T n{5.0};                                       ///< saturation scale (m)
  T hold_enter{0.02};       ///< lambda: psi_d is held once |V_d| < hold_enter (m/s)
  T hold_exit{0.05};        ///< and released once |V_d| > hold_exit (hysteresis) (m/s)
  T max_heading_rate{0.5};  ///< psi_d slews towards the direction of V_d at most this fast (rad/s)

  template <typename U>
  HeadingSurgeGains<U> cast() const {
    Matrix2<U> K_u;
    for (int i = 0; i < 4; ++i) K_u(i) = math::Cast<U>(K(i));
    auto c = [](const T& x) { return math::Cast<U>(x); };
    return {K_u, c(n), c(hold_enter), c(hold_exit), c(max_heading_rate)};
  }
};

/// @throws ParameterError unless K is symmetric positive definite, n > 0,
/// 0 < hold_enter < hold_exit and max_heading_rate > 0 (all finite).
void ValidateHeadingSurgeGains(const HeadingSurgeGains<double>& gains,
                               const std::string& prefix = "controller");

/// Mode kept between steps by the heading/surge law.
template <typename T>
struct HeadingSurgeState {
  bool initialized{false};  ///< false until the first step sets psi_d
  bool holding{false};      ///< psi_d held because |V_d| is small
  T psi_d{0.0};             ///< the last commanded heading (rad)
};

template <typename T>
struct HeadingSurgeCommand {
  T u_d;           ///< surge reference (m/s), >= 0
  T psi_d;         ///< heading reference (rad), wrapped to [-pi, pi)
  Vector2<T> V_d;  ///< desired velocity in {I} (6.2)
  Vector2<T> e;    ///< tracking error in {B} (4.1)
  bool holding;    ///< psi_d was held this step
};

/// Heading/surge outer loop (6.2)-(6.5):
///   V_d = d_hat - R(psi) K tanh(e/n),  u_d = |V_d|,  psi_d = atan2(V_d,y, V_d,x).
/// psi_d is singular at V_d = 0 (6.14)-(6.15). Defined behaviour [beyond the thesis]:
/// - while |V_d| < hold_enter (until it exceeds hold_exit) psi_d is held;
/// - otherwise psi_d slews towards atan2(V_d) at most at max_heading_rate, so it never jumps;
/// - u_d = max(0, V_d . [cos psi_d, sin psi_d]), the part of V_d along the commanded heading,
///   which equals |V_d| once psi_d is aligned, and is continuous across the hold.
template <typename T>
class HeadingSurgeController {
 public:
  /// @throws ParameterError (see ValidateHeadingSurgeGains).
  explicit HeadingSurgeController(const HeadingSurgeGains<T>& gains);

  const HeadingSurgeGains<T>& gains() const { return gains_; }

  /// One step of period dt (s). Allocation-free; updates `state`.
  HeadingSurgeCommand<T> CalcControl(const Vector2<T>& p_I, const T& psi, const Vector2<T>& pd_I,
                                     const Vector2<T>& d_hat_I, const T& dt,
                                     HeadingSurgeState<T>* state) const {
    using std::cos;
    using std::sin;
    HeadingSurgeCommand<T> out;
    out.e = Rotation(psi).transpose() * (p_I - pd_I);
    out.V_d = d_hat_I - Rotation(psi) * (gains_.K * VectorTanh<T>(out.e / gains_.n));
    const double speed = math::ToDouble(out.V_d.norm());
    if (state->holding) {
      if (speed > math::ToDouble(gains_.hold_exit)) state->holding = false;
    } else if (speed < math::ToDouble(gains_.hold_enter)) {
      state->holding = state->initialized;
    }
    if (!state->initialized) {
      // First step: point at V_d, or keep the present heading if V_d is too small to say.
      state->psi_d =
          speed < math::ToDouble(gains_.hold_enter) ? psi : math::Atan2(out.V_d(1), out.V_d(0));
      state->initialized = true;
    } else if (!state->holding) {
      const T target = math::Atan2(out.V_d(1), out.V_d(0));
      const T max_step = gains_.max_heading_rate * dt;
      const T step =
          math::Saturate<T>(math::WrapToPi<T>(target - state->psi_d), -max_step, max_step);
      state->psi_d = math::WrapToPi<T>(state->psi_d + step);
    }
    out.psi_d = state->psi_d;
    out.holding = state->holding;
    const T along_x = out.V_d(0) * cos(out.psi_d);
    const T along_y = out.V_d(1) * sin(out.psi_d);
    const T along = along_x + along_y;
    out.u_d = math::Max<T>(along, T(0.0));
    return out;
  }

 private:
  HeadingSurgeGains<T> gains_;
};

/// Gains of the PID heading and surge inner loop.
template <typename T = double>
struct HeadingPidGains {
  T kp_psi{8.0};          ///< N m / rad
  T ki_psi{1.0};          ///< N m / (rad s)
  T kd_psi{6.0};          ///< N m s / rad, on (psi_d_dot - r)
  T kp_u{20.0};           ///< N s / m
  T ki_u{2.0};            ///< N / m
  T integral_limit{2.0};  ///< anti-windup bound on each integral state (rad s, m)

  template <typename U>
  HeadingPidGains<U> cast() const {
    auto c = [](const T& x) { return math::Cast<U>(x); };
    return {c(kp_psi), c(ki_psi), c(kd_psi), c(kp_u), c(ki_u), c(integral_limit)};
  }
};

/// @throws ParameterError unless kp_psi, kp_u, integral_limit > 0 and ki_psi, kd_psi, ki_u >= 0.
void ValidateHeadingPidGains(const HeadingPidGains<double>& gains,
                             const std::string& prefix = "controller.pid");

template <typename T>
struct HeadingPidState {
  bool initialized{false};
  T psi_d_previous{0.0};
  T integral_psi{0.0};
  T integral_u{0.0};
};

/// PID heading and surge inner loop, as run on the MEDUSAs (Ch. 6):
///   r_ff  = wrap(psi_d - psi_d_prev) / dt      (heading-rate feedforward)
///   tau_r = kp e_psi + ki Int e_psi + kd (r_ff - r) + d_r(r) r_ff,  e_psi = wrap(psi_d - psi)
///   tau_u = kp_u (u_d - u) + ki_u Int (u_d - u) + d_u(u) u_d
/// The drag feedforward makes a heading ramp psi_d = w t a steady state with e_psi = 0.
template <typename T>
class HeadingPidController {
 public:
  /// @throws ParameterError if the model or the gains are invalid.
  HeadingPidController(const VehicleModel<T>& model, const HeadingPidGains<T>& gains);

  /// One step of period dt (s). Returns [tau_u, tau_r]. Allocation-free; updates `state`.
  Vector2<T> CalcControl(const Vector3<T>& nu, const T& psi, const T& u_d, const T& psi_d,
                         const T& dt, HeadingPidState<T>* state) const {
    const T r_ff =
        state->initialized ? T(math::WrapToPi<T>(psi_d - state->psi_d_previous) / dt) : T(0.0);
    state->psi_d_previous = psi_d;
    state->initialized = true;
    const T e_psi = math::WrapToPi<T>(psi_d - psi);
    const T e_u = u_d - nu(0);
    const T limit = gains_.integral_limit;
    state->integral_psi = math::Saturate<T>(state->integral_psi + e_psi * dt, -limit, limit);
    state->integral_u = math::Saturate<T>(state->integral_u + e_u * dt, -limit, limit);
    // Rows surge and yaw of D(nu) [u_d, 0, r_ff] (the vehicle model's drag).
    const Vector2<T> ff = CalcSurgeYawDamping(model_, nu, u_d, r_ff);
    // Evaluated temporaries keep AutoDiff derivative sizes coherent (see CalcDrag).
    const T p_u = gains_.kp_u * e_u;
    const T i_u = gains_.ki_u * state->integral_u;
    const T& ff_u = ff(0);
    const T p_psi = gains_.kp_psi * e_psi;
    const T i_psi = gains_.ki_psi * state->integral_psi;
    const T d_psi = gains_.kd_psi * T(r_ff - nu(2));
    const T& ff_r = ff(1);
    return Vector2<T>(T(p_u + i_u) + ff_u, T(p_psi + i_psi) + T(d_psi + ff_r));
  }

 private:
  VehicleModel<T> model_;
  HeadingPidGains<T> gains_;
};

template <typename T>
HeadingSurgeController<T>::HeadingSurgeController(const HeadingSurgeGains<T>& g) : gains_(g) {
  HeadingSurgeGains<double> values;
  for (int i = 0; i < 4; ++i) values.K(i) = math::ToDouble(g.K(i));
  values.n = math::ToDouble(g.n);
  values.hold_enter = math::ToDouble(g.hold_enter);
  values.hold_exit = math::ToDouble(g.hold_exit);
  values.max_heading_rate = math::ToDouble(g.max_heading_rate);
  ValidateHeadingSurgeGains(values);
}

template <typename T>
HeadingPidController<T>::HeadingPidController(const VehicleModel<T>& model,
                                              const HeadingPidGains<T>& g)
    : model_(model), gains_(g) {
  ValidateModel(model.template cast<double>());
  ValidateHeadingPidGains({math::ToDouble(g.kp_psi), math::ToDouble(g.ki_psi),
                           math::ToDouble(g.kd_psi), math::ToDouble(g.kp_u), math::ToDouble(g.ki_u),
                           math::ToDouble(g.integral_limit)});
}

// NOLINTBEGIN(bugprone-macro-parentheses): PREFIX is "template" or "extern template"
#define SHOAL_HEADING_SURGE_TEMPLATES(PREFIX, T) \
  PREFIX class HeadingSurgeController<T>;        \
  PREFIX class HeadingPidController<T>;
// NOLINTEND(bugprone-macro-parentheses)
SHOAL_DECLARE_TEMPLATES_ON_DEFAULT_SCALARS(SHOAL_HEADING_SURGE_TEMPLATES)

}  // namespace shoal
