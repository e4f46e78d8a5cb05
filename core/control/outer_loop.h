#pragma once
/// @file
/// Outer-loop trajectory-tracking laws of Ch. 4: the implementable law (4.11) and the
/// full-information law (4.8), on the shifted error e' = e - [delta, 0] (4.6)-(4.7).

#include <string>

#include "core/math/scalar.h"

namespace shoal {

/// Gains of the outer loop (4.11). Defaults are the thesis's simulation gains (Sec. 7.1).
template <typename T = double>
struct OuterLoopGains {
  Matrix2<T> K{Matrix2<T>::Identity() * T(0.5)};  ///< K = K^T > 0 (1/s)
  T n{5.0};                                       ///< saturation scale of tanh(e'/n) (m)
  T delta{-0.02};                                 ///< controlled point offset (m), delta < 0

  template <typename U>
  OuterLoopGains<U> cast() const {
    Matrix2<U> K_u;
    for (int i = 0; i < 4; ++i) K_u(i) = math::Cast<U>(K(i));
    return {K_u, math::Cast<U>(n), math::Cast<U>(delta)};
  }
};

/// @throws ParameterError if delta is not finite and < 0 (delta = 0 makes Gamma singular),
/// if n is not finite and > 0, or if K is not finite, symmetric and positive definite.
/// `prefix` names the owner in the message, e.g. "vehicles[0].controller".
void ValidateOuterLoopGains(const OuterLoopGains<double>& gains,
                            const std::string& prefix = "controller");

/// Tracking errors in {B}: e = R(psi)^T (p - pd) (4.1) and e' = e - [delta, 0] (4.6).
template <typename T>
struct TrackingError {
  Vector2<T> e;
  Vector2<T> e_prime;
};

/// (4.1), (4.6). @param p_I, pd_I vehicle and target positions in {I} (m).
template <typename T>
TrackingError<T> CalcTrackingError(const Vector2<T>& p_I, const T& psi, const Vector2<T>& pd_I,
                                   const T& delta) {
  TrackingError<T> out;
  out.e = Rotation(psi).transpose() * (p_I - pd_I);
  out.e_prime = out.e - Vector2<T>(delta, T(0.0));
  return out;
}

/// The outer loop's output: surge and yaw-rate references for the inner loop.
template <typename T>
struct OuterLoopCommand {
  T u_d;
  T r_d;
  TrackingError<T> error;
};

/// Outer-loop trajectory-tracking controller (4.8)/(4.11). Immutable; the step is const,
/// allocation-free and never throws for double.
template <typename T>
class OuterLoopController {
 public:
  /// @throws ParameterError if the gains fail ValidateOuterLoopGains (checked on their values).
  explicit OuterLoopController(const OuterLoopGains<T>& gains);

  const OuterLoopGains<T>& gains() const { return gains_; }

  /// Gamma = diag(1, -delta) of (4.7).
  Matrix2<T> Gamma() const;

  /// Implementable law (4.11): u_bar_d = Gamma^-1 (R(psi)^T d_hat - K tanh(e'/n)).
  /// @param d_hat_I estimate of d = pd_dot - Vc in {I} (m/s).
  OuterLoopCommand<T> CalcControl(const Vector2<T>& p_I, const T& psi, const Vector2<T>& pd_I,
                                  const Vector2<T>& d_hat_I) const;
  /// (4.11) with the rotation R = R(psi) given: for a caller that has it already (the
  /// simulation's RK4 stage, which also needs it for the kinematics (3.12)). The same result, bit
  /// for bit, as the overload that takes psi.
  OuterLoopCommand<T> CalcControl(const Vector2<T>& p_I, const Matrix2<T>& R,
                                  const Vector2<T>& pd_I, const Vector2<T>& d_hat_I) const;

  /// (4.11) from a tracking error e = R(psi)^T (p - pd) (4.1) that the vehicle measures
  /// directly, as a formation follower does through its path generator ((5.11) or (5.35)).
  OuterLoopCommand<T> CalcControlFromError(const Vector2<T>& e, const T& psi,
                                           const Vector2<T>& d_hat_I) const;
  /// The same with R = R(psi) computed once by the caller.
  OuterLoopCommand<T> CalcControlFromError(const Vector2<T>& e, const Matrix2<T>& R,
                                           const Vector2<T>& d_hat_I) const;

  /// Full-information law (4.8): u_bar_d = Gamma^-1 (-[0, v] + R(psi)^T d - K tanh(e'/n)).
  /// @param d_I the true d = pd_dot - Vc in {I}; @param v the true sway speed.
  OuterLoopCommand<T> CalcFullInformationControl(const Vector2<T>& p_I, const T& psi,
                                                 const Vector2<T>& pd_I, const Vector2<T>& d_I,
                                                 const T& v) const;
  /// (4.8) with the rotation R = R(psi) given (as CalcControl).
  OuterLoopCommand<T> CalcFullInformationControl(const Vector2<T>& p_I, const Matrix2<T>& R,
                                                 const Vector2<T>& pd_I, const Vector2<T>& d_I,
                                                 const T& v) const;
  /// (4.8) from the error e in {B} (4.1), with R = R(psi).
  OuterLoopCommand<T> CalcFullInformationControlFromError(const Vector2<T>& e, const Matrix2<T>& R,
                                                          const Vector2<T>& d_I, const T& v) const;

 private:
  OuterLoopCommand<T> CalcFromFeedforward(const TrackingError<T>& error,
                                          const Vector2<T>& feedforward_B) const;
  // (4.6) and the feedforward R^T d_I + extra_B, with R = R(psi) computed once by the caller.
  OuterLoopCommand<T> CalcWithRotation(const Vector2<T>& e, const Matrix2<T>& R,
                                       const Vector2<T>& feedforward_I,
                                       const Vector2<T>& extra_B) const;
  OuterLoopGains<T> gains_;
};

// Definitions are in the header so that other scalars (proofs/ intervals) can instantiate;
// double and AutoDiffXd are compiled once, in outer_loop.cc. The steps are `inline`, so that a
// caller (the simulation's RK4 stages) may inline them despite the extern declarations.
template <typename T>
OuterLoopController<T>::OuterLoopController(const OuterLoopGains<T>& gains) : gains_(gains) {
  OuterLoopGains<double> values;
  for (int i = 0; i < 4; ++i) values.K(i) = math::ToDouble(gains.K(i));
  values.n = math::ToDouble(gains.n);
  values.delta = math::ToDouble(gains.delta);
  ValidateOuterLoopGains(values);
}

template <typename T>
Matrix2<T> OuterLoopController<T>::Gamma() const {
  Matrix2<T> gamma = Matrix2<T>::Zero();
  gamma(0, 0) = T(1.0);
  gamma(1, 1) = -gains_.delta;
  return gamma;
}

template <typename T>
inline OuterLoopCommand<T> OuterLoopController<T>::CalcFromFeedforward(
    const TrackingError<T>& error, const Vector2<T>& feedforward_B) const {
  const Vector2<T> scaled = error.e_prime / gains_.n;
  const Vector2<T> rhs = feedforward_B - gains_.K * VectorTanh(scaled);
  // Gamma^-1 = diag(1, -1/delta).
  return OuterLoopCommand<T>{rhs(0), -rhs(1) / gains_.delta, error};
}

template <typename T>
inline OuterLoopCommand<T> OuterLoopController<T>::CalcWithRotation(
    const Vector2<T>& e, const Matrix2<T>& R, const Vector2<T>& feedforward_I,
    const Vector2<T>& extra_B) const {
  TrackingError<T> error;
  error.e = e;
  error.e_prime = e - Vector2<T>(gains_.delta, T(0.0));  // (4.6)
  const Vector2<T> feedforward_B = R.transpose() * feedforward_I + extra_B;
  return CalcFromFeedforward(error, feedforward_B);
}

template <typename T>
inline OuterLoopCommand<T> OuterLoopController<T>::CalcControl(const Vector2<T>& p_I, const T& psi,
                                                               const Vector2<T>& pd_I,
                                                               const Vector2<T>& d_hat_I) const {
  return CalcControl(p_I, Rotation(psi), pd_I, d_hat_I);
}

template <typename T>
inline OuterLoopCommand<T> OuterLoopController<T>::CalcControl(const Vector2<T>& p_I,
                                                               const Matrix2<T>& R,
                                                               const Vector2<T>& pd_I,
                                                               const Vector2<T>& d_hat_I) const {
  const Vector2<T> e = R.transpose() * (p_I - pd_I);  // (4.1)
  return CalcWithRotation(e, R, d_hat_I, Vector2<T>::Zero());
}

template <typename T>
inline OuterLoopCommand<T> OuterLoopController<T>::CalcControlFromError(
    const Vector2<T>& e, const T& psi, const Vector2<T>& d_hat_I) const {
  return CalcWithRotation(e, Rotation(psi), d_hat_I, Vector2<T>::Zero());
}

template <typename T>
inline OuterLoopCommand<T> OuterLoopController<T>::CalcControlFromError(
    const Vector2<T>& e, const Matrix2<T>& R, const Vector2<T>& d_hat_I) const {
  return CalcWithRotation(e, R, d_hat_I, Vector2<T>::Zero());
}

template <typename T>
inline OuterLoopCommand<T> OuterLoopController<T>::CalcFullInformationControl(
    const Vector2<T>& p_I, const T& psi, const Vector2<T>& pd_I, const Vector2<T>& d_I,
    const T& v) const {
  return CalcFullInformationControl(p_I, Rotation(psi), pd_I, d_I, v);
}

template <typename T>
inline OuterLoopCommand<T> OuterLoopController<T>::CalcFullInformationControl(
    const Vector2<T>& p_I, const Matrix2<T>& R, const Vector2<T>& pd_I, const Vector2<T>& d_I,
    const T& v) const {
  const Vector2<T> e = R.transpose() * (p_I - pd_I);  // (4.1)
  const T minus_v = -v;
  return CalcWithRotation(e, R, d_I, Vector2<T>(T(0.0), minus_v));  // -[0, v] of (4.8)
}

template <typename T>
inline OuterLoopCommand<T> OuterLoopController<T>::CalcFullInformationControlFromError(
    const Vector2<T>& e, const Matrix2<T>& R, const Vector2<T>& d_I, const T& v) const {
  const T minus_v = -v;
  return CalcWithRotation(e, R, d_I, Vector2<T>(T(0.0), minus_v));  // -[0, v] of (4.8)
}

// NOLINTBEGIN(bugprone-macro-parentheses): PREFIX is "template" or "extern template"
#define SHOAL_OUTER_LOOP_TEMPLATES(PREFIX, T) PREFIX class OuterLoopController<T>;
// NOLINTEND(bugprone-macro-parentheses)
SHOAL_DECLARE_TEMPLATES_ON_DEFAULT_SCALARS(SHOAL_OUTER_LOOP_TEMPLATES)

}  // namespace shoal
