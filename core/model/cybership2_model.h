#pragma once
/// @file
/// CyberShip II, a second vehicle model of the model interface (core/model/vehicle_model.h): the
/// 1:70 supply-ship model of NTNU's Marine Cybernetics Laboratory (length 1.255 m, 23.8 kg), in
/// Fossen's 3-DOF manoeuvring form
///   M nu_dot + C(nu) nu + D(nu) nu = [tau_u, 0, tau_r]
/// with the coefficients identified by R. Skjetne, O. N. Smogeli and T. I. Fossen, "A nonlinear
/// ship manoeuvering model: identification and adaptive control with experiments for a model
/// ship", Modeling, Identification and Control 25(1):3-27, 2004. Unlike the MEDUSA's (3.13), the
/// mass matrix couples sway and yaw (m x_g), the damping is cubic in surge and couples sway and
/// yaw, and C(nu) has the added-mass terms. The vessel has a bow tunnel thruster; here it is
/// driven as the thesis's vehicles are, by a surge force and a yaw moment only (the sway row is
/// unactuated), so the thesis's laws apply unchanged. Templated on the scalar.

#include <string_view>

#include "core/math/scalar.h"
#include "core/model/kinematics.h"

namespace shoal {

/// Coefficients of the CyberShip II model (SI units: kg, kg m^2, m and the hydrodynamic
/// derivatives' units); defaults are the identified values of Skjetne, Smogeli and Fossen (2004).
template <typename T = double>
struct CyberShip2Parameters {
  T m{23.8};     ///< mass (kg)
  T Iz{1.76};    ///< yaw inertia about the body origin (kg m^2)
  T x_g{0.046};  ///< centre of gravity ahead of the body origin (m)
  T X_udot{-2.0};
  T Y_vdot{-10.0};
  T Y_rdot{0.0};
  T N_vdot{0.0};
  T N_rdot{-1.0};
  T X_u{-0.72253};
  T X_uu{-1.32742};   ///< X_|u|u
  T X_uuu{-5.86643};  ///< X_uuu (cubic surge drag)
  T Y_v{-0.88965};
  T Y_vv{-36.47287};  ///< Y_|v|v
  T Y_rv{-0.805};     ///< Y_|r|v
  T Y_r{-7.250};
  T Y_vr{-0.845};  ///< Y_|v|r
  T Y_rr{-3.450};  ///< Y_|r|r
  T N_v{0.03130};
  T N_vv{3.95645};  ///< N_|v|v
  T N_rv{0.130};    ///< N_|r|v
  T N_r{-1.900};
  T N_vr{0.080};   ///< N_|v|r
  T N_rr{-0.750};  ///< N_|r|r

  static constexpr std::string_view kName = "cybership2";
  static constexpr std::string_view kDescription =
      "CyberShip II (Skjetne, Smogeli and Fossen 2004); defaults are the identified values";

  /// Entries of M = M_RB + M_A: m11 = m - X_udot, m22 = m - Y_vdot, m23 = m x_g - Y_rdot,
  /// m32 = m x_g - N_vdot, m33 = Iz - N_rdot (m12 = m13 = m21 = m31 = 0).
  T m11() const { return m - X_udot; }
  T m22() const { return m - Y_vdot; }
  T m23() const { return T(m * x_g) - Y_rdot; }
  T m32() const { return T(m * x_g) - N_vdot; }
  T m33() const { return Iz - N_rdot; }

  /// Calls f(name, field) for every coefficient, in the order of a scenario file.
  template <typename Self, typename F>
  static void ForEachField(Self& p, F&& f) {
    f("m", p.m);
    f("Iz", p.Iz);
    f("x_g", p.x_g);
    f("X_udot", p.X_udot);
    f("Y_vdot", p.Y_vdot);
    f("Y_rdot", p.Y_rdot);
    f("N_vdot", p.N_vdot);
    f("N_rdot", p.N_rdot);
    f("X_u", p.X_u);
    f("X_uu", p.X_uu);
    f("X_uuu", p.X_uuu);
    f("Y_v", p.Y_v);
    f("Y_vv", p.Y_vv);
    f("Y_rv", p.Y_rv);
    f("Y_r", p.Y_r);
    f("Y_vr", p.Y_vr);
    f("Y_rr", p.Y_rr);
    f("N_v", p.N_v);
    f("N_vv", p.N_vv);
    f("N_rv", p.N_rv);
    f("N_r", p.N_r);
    f("N_vr", p.N_vr);
    f("N_rr", p.N_rr);
  }

  template <typename U>
  CyberShip2Parameters<U> cast() const {
    CyberShip2Parameters<U> out;
    ForEachField(*this, [&out](const char* name, const T& value) {
      CyberShip2Parameters<U>::ForEachField(out, [&](const char* other, U& field) {
        if (std::string_view(name) == other) field = math::Cast<U>(value);
      });
    });
    return out;
  }
};

/// Checks that every coefficient is finite, that m, Iz, m11, m22, m33 are positive and that M is
/// positive definite (m22 m33 - m23 m32 > 0, with m23 = m32: a symmetric added mass, Y_rdot =
/// N_vdot), and that the pure surge, sway and yaw damping dissipate (X_u, X_|u|u, X_uuu, Y_v,
/// Y_|v|v, N_r, N_|r|r <= 0). The cross terms (Y_r, Y_|r|v, Y_|v|r, Y_|r|r, N_v, N_|v|v, N_|r|v,
/// N_|v|r) may have either sign: the identified N_|v|r = 0.08 and N_|v|v = 3.96 are positive.
/// @throws ParameterError naming the field, its value and what is allowed.
void ValidateModel(const CyberShip2Parameters<double>& p);

/// D(nu) = [[d11, 0, 0], [0, d22, d23], [0, d32, d33]] of Skjetne et al. (2004):
///   d11 = -X_u - X_|u|u |u| - X_uuu u^2,
///   d22 = -Y_v - Y_|v|v |v| - Y_|r|v |r|,   d23 = -Y_r - Y_|v|r |v| - Y_|r|r |r|,
///   d32 = -N_v - N_|v|v |v| - N_|r|v |r|,   d33 = -N_r - N_|v|r |v| - N_|r|r |r|.
template <typename T>
struct CyberShip2Damping {
  T d11, d22, d23, d32, d33;
};
template <typename T>
CyberShip2Damping<T> CalcCyberShip2Damping(const CyberShip2Parameters<T>& p, const Vector3<T>& nu) {
  using std::abs;
  const T au = abs(nu(0));
  const T av = abs(nu(1));
  const T ar = abs(nu(2));
  const T uu = nu(0) * nu(0);
  return {T(T(T(-p.X_u) - T(p.X_uu * au)) - T(p.X_uuu * uu)),
          T(T(T(-p.Y_v) - T(p.Y_vv * av)) - T(p.Y_rv * ar)),
          T(T(T(-p.Y_r) - T(p.Y_vr * av)) - T(p.Y_rr * ar)),
          T(T(T(-p.N_v) - T(p.N_vv * av)) - T(p.N_rv * ar)),
          T(T(T(-p.N_r) - T(p.N_vr * av)) - T(p.N_rr * ar))};
}

/// The (1, 3) entry of C(nu) = C_RB + C_A (C is skew: c31 = -c13, c32 = -c23):
///   c13 = -m (x_g r + v) + Y_vdot v + (N_vdot + Y_rdot) r / 2,   c23 = (m - X_udot) u.
template <typename T>
T CalcCyberShip2C13(const CyberShip2Parameters<T>& p, const Vector3<T>& nu) {
  const T rigid = T(-p.m) * T(T(p.x_g * nu(2)) + nu(1));
  const T added = T(p.Y_vdot * nu(1)) + T(T(T(p.N_vdot + p.Y_rdot) * nu(2)) * T(0.5));
  return rigid + added;
}

/// Body-frame accelerations nu_dot = M^-1 ([tau_u, 0, tau_r] - C(nu) nu - D(nu) nu).
template <typename T>
Vector3<T> CalcNuDot(const CyberShip2Parameters<T>& p, const Vector3<T>& nu,
                     const Vector2<T>& tau) {
  const CyberShip2Damping<T> d = CalcCyberShip2Damping(p, nu);
  const T& u = nu(0);
  const T& v = nu(1);
  const T& r = nu(2);
  const T c13 = CalcCyberShip2C13(p, nu);
  const T c23 = p.m11() * u;
  // C(nu) nu = [c13 r, c23 r, -c13 u - c23 v]; D(nu) nu = [d11 u, d22 v + d23 r, d32 v + d33 r].
  const T f_u = T(tau(0) - T(c13 * r)) - T(d.d11 * u);
  const T f_v = T(T(-c23) * r) - T(T(d.d22 * v) + T(d.d23 * r));
  const T f_r = T(tau(1) + T(T(c13 * u) + T(c23 * v))) - T(T(d.d32 * v) + T(d.d33 * r));
  const T m22 = p.m22();
  const T m23 = p.m23();
  const T m32 = p.m32();
  const T m33 = p.m33();
  const T det = T(m22 * m33) - T(m23 * m32);
  return Vector3<T>(T(f_u / p.m11()), T(T(T(m33 * f_v) - T(m23 * f_r)) / det),
                    T(T(T(m22 * f_r) - T(m32 * f_v)) / det));
}

/// Rows surge and yaw of D(nu) w for w = [w_u, 0, w_r]: [d11 w_u, d33 w_r].
template <typename T>
Vector2<T> CalcSurgeYawDamping(const CyberShip2Parameters<T>& p, const Vector3<T>& nu, const T& w_u,
                               const T& w_r) {
  const CyberShip2Damping<T> d = CalcCyberShip2Damping(p, nu);
  return Vector2<T>(T(d.d11 * w_u), T(d.d33 * w_r));
}

/// Rows surge and yaw of C(nu) w for w = [w_u, 0, w_r]: [c13 w_r, -c13 w_u].
template <typename T>
Vector2<T> CalcSurgeYawCoriolis(const CyberShip2Parameters<T>& p, const Vector3<T>& nu,
                                const T& w_u, const T& w_r) {
  const T c13 = CalcCyberShip2C13(p, nu);
  return Vector2<T>(T(c13 * w_r), T(T(-c13) * w_u));
}

/// M w.
template <typename T>
Vector3<T> CalcInertiaTimes(const CyberShip2Parameters<T>& p, const Vector3<T>& w) {
  return Vector3<T>(T(p.m11() * w(0)), T(T(p.m22() * w(1)) + T(p.m23() * w(2))),
                    T(T(p.m32() * w(1)) + T(p.m33() * w(2))));
}

/// The steady surge speed under a constant surge force with v = r = 0 (C(nu) nu has no surge
/// term there): d11(u) u = tau_u, a strictly increasing cubic in u when X_u < 0. Newton's method
/// from above (the cubic is convex on u >= 0, so the iterates decrease monotonically to the root);
/// 0 when tau_u is not finite or the surge drag is zero (X_u = X_|u|u = X_uuu = 0: no steady
/// surge exists). Allocation-free and deterministic.
double CalcSteadySurge(const CyberShip2Parameters<double>& p, double tau_u);

}  // namespace shoal
