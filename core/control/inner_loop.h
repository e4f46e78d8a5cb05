#pragma once
/// @file
/// Inner (dynamic) loop of Ch. 4: the representative implementable law (4.22) and the full
/// law (4.21), driving nu = [u, v, r] to nu_d = [u_d, 0, r_d].

#include <string>

#include "core/math/scalar.h"
#include "core/model/vehicle_model.h"

namespace shoal {

/// Kd = diag(k_u, 0, k_r) of (4.22). Defaults are the thesis's (Sec. 7.1).
template <typename T = double>
struct InnerLoopGains {
  T k_u{10.0};  ///< surge gain (kg/s)
  T k_r{10.0};  ///< yaw-rate gain (kg m^2/s)

  template <typename U>
  InnerLoopGains<U> cast() const {
    return {math::Cast<U>(k_u), math::Cast<U>(k_r)};
  }
};

/// @throws ParameterError unless k_u and k_r are finite and > 0.
void ValidateInnerLoopGains(const InnerLoopGains<double>& gains,
                            const std::string& prefix = "controller");

/// Inner-loop controller. Immutable; steps are const and allocation-free.
template <typename T>
class InnerLoopController {
 public:
  /// @throws ParameterError if the model or the gains are invalid (checked on their values).
  InnerLoopController(const VehicleModel<T>& model, const InnerLoopGains<T>& gains)
      : model_(model), gains_(gains) {
    ValidateModel(model.template cast<double>());
    ValidateInnerLoopGains({math::ToDouble(gains.k_u), math::ToDouble(gains.k_r)});
  }

  const VehicleModel<T>& model() const { return model_; }
  const InnerLoopGains<T>& gains() const { return gains_; }

  /// Implementable law (4.22): tau = -Kd (nu - nu_d) + D(nu) nu_d, nu_d = [u_d, 0, r_d].
  /// Sway is unactuated, so only [tau_u, tau_r] is returned. D(nu) is the vehicle model's
  /// (core/model/vehicle_model.h; diag(d_u, d_v, d_r) of (3.13) for the MEDUSA).
  Vector2<T> CalcControl(const Vector3<T>& nu, const T& u_d, const T& r_d) const {
    // Rows surge and yaw of D(nu) nu_d, nu_d = [u_d, 0, r_d].
    const Vector2<T> d_nu_d = CalcSurgeYawDamping(model_, nu, u_d, r_d);
    // Evaluated temporaries keep AutoDiff derivative sizes coherent (see CalcDrag).
    const T u_tilde = nu(0) - u_d;
    const T r_tilde = nu(2) - r_d;
    const T tau_u = d_nu_d(0) - T(gains_.k_u * u_tilde);
    const T tau_r = d_nu_d(1) - T(gains_.k_r * r_tilde);
    return Vector2<T>(tau_u, tau_r);
  }

  /// Full law (4.21): tau = -Kd nu_tilde + [C(nu) + D(nu)] nu_d + M nu_d_dot, with
  /// nu_d = [u_d, 0, r_d] and nu_d_dot = [u_d_dot, 0, r_d_dot]. Rows 1 and 3 (surge, yaw). M, C
  /// and D are the vehicle model's (for the MEDUSA, C = [[0, 0, -m_v v], [0, 0, m_u u],
  /// [m_v v, -m_u u, 0]] and M = diag(m_u, m_v, m_r)).
  Vector2<T> CalcFullControl(const Vector3<T>& nu, const T& u_d, const T& r_d, const T& u_d_dot,
                             const T& r_d_dot) const {
    const Vector2<T> d_nu_d = CalcSurgeYawDamping(model_, nu, u_d, r_d);
    const Vector2<T> c_nu_d = CalcSurgeYawCoriolis(model_, nu, u_d, r_d);
    const Vector3<T> m_nu_d_dot = CalcInertiaTimes(model_, Vector3<T>(u_d_dot, T(0.0), r_d_dot));
    const T ff_u = d_nu_d(0) + m_nu_d_dot(0);
    const T ff_r = d_nu_d(1) + m_nu_d_dot(2);
    const T tau_u = T(ff_u + c_nu_d(0)) - T(gains_.k_u * T(nu(0) - u_d));
    const T tau_r = T(ff_r + c_nu_d(1)) - T(gains_.k_r * T(nu(2) - r_d));
    return Vector2<T>(tau_u, tau_r);
  }

 private:
  VehicleModel<T> model_;
  InnerLoopGains<T> gains_;
};

// NOLINTBEGIN(bugprone-macro-parentheses): PREFIX is "template" or "extern template"
#define SHOAL_INNER_LOOP_TEMPLATES(PREFIX, T) PREFIX class InnerLoopController<T>;
// NOLINTEND(bugprone-macro-parentheses)
SHOAL_DECLARE_TEMPLATES_ON_DEFAULT_SCALARS(SHOAL_INNER_LOOP_TEMPLATES)

}  // namespace shoal
