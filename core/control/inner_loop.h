#pragma once
/// @file
/// Inner (dynamic) loop of Ch. 4: the representative implementable law (4.22) and the full
/// law (4.21), driving nu = [u, v, r] to nu_d = [u_d, 0, r_d].

#include <string>

#include "core/math/scalar.h"
#include "core/model/medusa_model.h"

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
  InnerLoopController(const MedusaParameters<T>& model, const InnerLoopGains<T>& gains)
      : model_(model), gains_(gains) {
    ValidateMedusaParameters(model.template cast<double>());
    ValidateInnerLoopGains({math::ToDouble(gains.k_u), math::ToDouble(gains.k_r)});
  }

  const MedusaParameters<T>& model() const { return model_; }
  const InnerLoopGains<T>& gains() const { return gains_; }

  /// Implementable law (4.22): tau = -Kd (nu - nu_d) + D(nu) nu_d, nu_d = [u_d, 0, r_d].
  /// Sway is unactuated, so only [tau_u, tau_r] is returned.
  Vector2<T> CalcControl(const Vector3<T>& nu, const T& u_d, const T& r_d) const {
    const Vector3<T> d = CalcDrag(model_, nu);
    return Vector2<T>(-gains_.k_u * (nu(0) - u_d) + d(0) * u_d,
                      -gains_.k_r * (nu(2) - r_d) + d(2) * r_d);
  }

  /// Full law (4.21): tau = -Kd nu_tilde + [C(nu) + D(nu)] nu_d + M nu_d_dot, with
  /// nu_d = [u_d, 0, r_d] and nu_d_dot = [u_d_dot, 0, r_d_dot]. Rows 1 and 3 (surge, yaw).
  Vector2<T> CalcFullControl(const Vector3<T>& nu, const T& u_d, const T& r_d, const T& u_d_dot,
                             const T& r_d_dot) const {
    const Vector3<T> d = CalcDrag(model_, nu);
    const T& u = nu(0);
    const T& v = nu(1);
    // C(nu) nu_d with C = [[0, 0, -m_v v], [0, 0, m_u u], [m_v v, -m_u u, 0]], nu_d(1) = 0.
    const T c_u = -model_.m_v() * v * r_d;
    const T c_r = model_.m_v() * v * u_d;
    return Vector2<T>(-gains_.k_u * (u - u_d) + c_u + d(0) * u_d + model_.m_u() * u_d_dot,
                      -gains_.k_r * (nu(2) - r_d) + c_r + d(2) * r_d + model_.m_r() * r_d_dot);
  }

 private:
  MedusaParameters<T> model_;
  InnerLoopGains<T> gains_;
};

extern template class InnerLoopController<double>;
extern template class InnerLoopController<AutoDiffXd>;

}  // namespace shoal
