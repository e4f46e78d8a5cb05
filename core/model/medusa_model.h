#pragma once
/// @file
/// MEDUSA 3-DOF model: kinematics with a constant current (3.11) and the surge, sway and yaw
/// dynamics (3.12)-(3.13). Templated on the scalar.

#include <string_view>

#include "core/math/scalar.h"
#include "core/model/kinematics.h"

namespace shoal {

/// Hydrodynamic and rigid-body coefficients of (3.12)-(3.13); defaults are Table 3.2 (MEDUSA
/// at the surface). Units: kg, kg m^2, kg/s, kg/m, kg m^2/s, kg m^2.
template <typename T = double>
struct MedusaParameters {
  T m{17.0};
  T Iz{1.0};
  T X_udot{-20.0};
  T Y_vdot{-30.0};
  T N_rdot{-8.69};
  T X_u{-0.2};
  T Y_v{-50.0};
  T N_r{-4.14};
  T X_uu{-25.0};  ///< X_|u|u
  T Y_vv{-0.01};  ///< Y_|v|v
  T N_rr{-6.23};  ///< N_|r|r

  /// m_u = m - X_udot, m_v = m - Y_vdot, m_r = Iz - N_rdot, m_uv = m_u - m_v (3.13).
  T m_u() const { return m - X_udot; }
  T m_v() const { return m - Y_vdot; }
  T m_r() const { return Iz - N_rdot; }
  T m_uv() const { return m_u() - m_v(); }

  /// The name a scenario file gives this model (`model: {type: medusa}`, the default).
  static constexpr std::string_view kName = "medusa";
  /// What the model is, for a scenario file's comment.
  static constexpr std::string_view kDescription = "(3.12)-(3.13); defaults are Table 3.2 (MEDUSA)";

  /// Calls f(name, field) for every coefficient, in the order of a scenario file.
  template <typename Self, typename F>
  static void ForEachField(Self& p, F&& f) {
    f("m", p.m);
    f("Iz", p.Iz);
    f("X_udot", p.X_udot);
    f("Y_vdot", p.Y_vdot);
    f("N_rdot", p.N_rdot);
    f("X_u", p.X_u);
    f("Y_v", p.Y_v);
    f("N_r", p.N_r);
    f("X_uu", p.X_uu);
    f("Y_vv", p.Y_vv);
    f("N_rr", p.N_rr);
  }

  template <typename U>
  MedusaParameters<U> cast() const {
    auto c = [](const T& x) { return math::Cast<U>(x); };
    return {c(m),   c(Iz),  c(X_udot), c(Y_vdot), c(N_rdot), c(X_u),
            c(Y_v), c(N_r), c(X_uu),   c(Y_vv),   c(N_rr)};
  }
};

/// Checks that every coefficient is finite, that m, Iz and the added-mass terms m_u, m_v, m_r
/// are positive, and that every drag coefficient is dissipative (X_u, X_|u|u, ... <= 0).
/// @throws ParameterError naming the field, its value and what is allowed.
void ValidateMedusaParameters(const MedusaParameters<double>& params);

/// One drag coefficient of (3.13), -linear - quadratic |speed| (e.g. d_u = -X_u - X_|u|u |u|).
template <typename T>
T CalcDragCoefficient(const T& linear, const T& quadratic, const T& speed) {
  using std::abs;
  // Named temporaries: Eigen's AutoDiffScalar mis-sizes derivatives when two unevaluated
  // expressions with differently sized derivatives meet, so every binary operation here has
  // an evaluated T on at least one side.
  const T magnitude = abs(speed);
  return T(-linear) - quadratic * magnitude;
}

/// The surge and yaw drag coefficients [d_u, d_r] of (3.12)-(3.13) alone (the inner loop's
/// (4.22) needs no sway drag): the same values as CalcDrag's.
template <typename T>
Vector2<T> CalcSurgeYawDrag(const MedusaParameters<T>& p, const T& u, const T& r) {
  return Vector2<T>(CalcDragCoefficient(p.X_u, p.X_uu, u), CalcDragCoefficient(p.N_r, p.N_rr, r));
}

/// Drag coefficients of D(nu) = diag(d_u, d_v, d_r) (3.13):
/// d_u = -X_u - X_|u|u |u|, d_v = -Y_v - Y_|v|v |v|, d_r = -N_r - N_|r|r |r|.
template <typename T>
Vector3<T> CalcDrag(const MedusaParameters<T>& p, const Vector3<T>& nu) {
  const Vector2<T> surge_yaw = CalcSurgeYawDrag(p, nu(0), nu(2));
  return Vector3<T>(surge_yaw(0), CalcDragCoefficient(p.Y_v, p.Y_vv, nu(1)), surge_yaw(1));
}

/// The vehicle-model interface (core/model/vehicle_model.h) for the MEDUSA: rows surge and yaw of
/// D(nu) w for w = [w_u, 0, w_r], the drag feedforward of (4.22) and (6.4)-(6.5):
/// [d_u(u) w_u, d_r(r) w_r].
template <typename T>
Vector2<T> CalcSurgeYawDamping(const MedusaParameters<T>& p, const Vector3<T>& nu, const T& w_u,
                               const T& w_r) {
  const Vector2<T> d = CalcSurgeYawDrag(p, nu(0), nu(2));
  return Vector2<T>(T(d(0) * w_u), T(d(1) * w_r));
}

/// Rows surge and yaw of C(nu) w for w = [w_u, 0, w_r] (4.21), with
/// C(nu) = [[0, 0, -m_v v], [0, 0, m_u u], [m_v v, -m_u u, 0]]: [-m_v v w_r, m_v v w_u].
template <typename T>
Vector2<T> CalcSurgeYawCoriolis(const MedusaParameters<T>& p, const Vector3<T>& nu, const T& w_u,
                                const T& w_r) {
  const T m_v_v = p.m_v() * nu(1);
  return Vector2<T>(T(T(-m_v_v) * w_r), T(m_v_v * w_u));
}

/// M w with M = diag(m_u, m_v, m_r) (3.13), the inertia of (4.21) and of V in (4.29).
template <typename T>
Vector3<T> CalcInertiaTimes(const MedusaParameters<T>& p, const Vector3<T>& w) {
  return Vector3<T>(T(p.m_u() * w(0)), T(p.m_v() * w(1)), T(p.m_r() * w(2)));
}

/// The steady surge speed under a constant surge force with v = r = 0: d_u(u) u = tau_u, i.e.
/// (a + b |u|) u = tau_u with a = -X_u, b = -X_|u|u (the RPM-based surge estimate of Sec. 6.1).
/// 0 when tau_u is not finite or the drag is zero.
double CalcSteadySurge(const MedusaParameters<double>& p, double tau_u);

/// Validation under the model interface's name (the same checks and messages).
inline void ValidateModel(const MedusaParameters<double>& p) { ValidateMedusaParameters(p); }

/// Body-frame accelerations nu_dot from (3.12)-(3.13), nu = [u, v, r], tau = [tau_u, tau_r]
/// (sway is not actuated):
///   m_u u_dot = m_v v r - d_u u + tau_u
///   m_v v_dot = -m_u u r - d_v v
///   m_r r_dot = m_uv u v - d_r r + tau_r
template <typename T>
Vector3<T> CalcNuDot(const MedusaParameters<T>& p, const Vector3<T>& nu, const Vector2<T>& tau) {
  const Vector3<T> d = CalcDrag(p, nu);
  const T& u = nu(0);
  const T& v = nu(1);
  const T& r = nu(2);
  const T m_u = p.m_u();
  const T m_v = p.m_v();
  const T m_r = p.m_r();
  const T m_uv = p.m_uv();
  const T vr = v * r;
  const T ur = u * r;
  const T uv = u * v;
  const T surge = T(m_v * vr) - T(d(0) * u) + tau(0);
  const T sway = T(-m_u * ur) - T(d(1) * v);
  const T yaw = T(m_uv * uv) - T(d(2) * r) + tau(1);
  return Vector3<T>(surge / m_u, sway / m_v, yaw / m_r);
}

}  // namespace shoal
