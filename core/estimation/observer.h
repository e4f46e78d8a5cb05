#pragma once
/// @file
/// Linear observers of the formation chapter: the upper-segment current observer (5.15)-(5.27)
/// and the lower-segment observer of d = pd_dot - Vc (5.39)-(5.45); their pole placement, an
/// exact discretisation for a fixed-rate loop, and the ISS bound of (5.24)-(5.27).
///
/// State layout (both kinds): x = [e_x, e_y, w_x, w_y], all in {I}, where
/// - upper: e = e_U = p - pL (m), w = Vc (m/s);     A = [[0, I2], [0, 0]]
/// - lower: e = e_L = p - pd (m), w = d (m/s);      A = [[0, -I2], [0, 0]]
/// and B = [I2; 0], C = [I2, 0] for both. The error dynamics are x_tilde_dot = L x_tilde + b
/// with L = A - Ko C (5.21)/(5.44).

#include <Eigen/Core>
#include <array>
#include <complex>

#include "core/math/scalar.h"

namespace shoal {

/// Which of the thesis's two observers.
enum class ObserverKind {
  kUpperCurrent,      ///< (5.20): x = [e_U, Vc], z_U = R(psi)[u, 0] - pL_dot
  kLowerDisturbance,  ///< (5.43): x = [e_L, d], z_L = R(psi)[u, 0]
};

/// Observer gain Ko (4x2): maps the innovation y - C x_hat (m) to state rates.
using ObserverGain = Eigen::Matrix<double, 4, 2>;

/// The model matrices of (5.19)/(5.42): x_dot = A x + B z (+ b), y = C x.
struct ObserverMatrices {
  Eigen::Matrix4d A;
  Eigen::Matrix<double, 4, 2> B;
  Eigen::Matrix<double, 2, 4> C;
};

/// A, B, C of (5.19) (upper) or (5.42) (lower).
ObserverMatrices MakeObserverMatrices(ObserverKind kind);

/// Result of a pole placement: the gain, the error matrix and the verification.
struct ObserverDesign {
  ObserverKind kind{ObserverKind::kUpperCurrent};
  ObserverGain Ko{ObserverGain::Zero()};
  Eigen::Matrix4d L{Eigen::Matrix4d::Zero()};  ///< L = A - Ko C (5.21)/(5.44)
  std::array<std::complex<double>, 4> requested{};
  /// eig(L) computed by Eigen's EigenSolver, reordered to match `requested` one to one.
  std::array<std::complex<double>, 4> achieved{};
  /// max_i |achieved[i] - requested[i]| after the best matching (1/s). Near 1e-15 for
  /// distinct poles; near sqrt(machine eps) ~ 1e-8 for a repeated pole on one axis (a Jordan
  /// block: the eigenvalues are ill-conditioned, not the gain).
  double placement_error{0.0};
};

/// Places eig(A - Ko C) of (5.21)/(5.44) at `poles` (1/s).
///
/// (A, C) decouples into two 2-state, single-output axes (states {e_x, w_x} and {e_y, w_y}),
/// A_axis = [[0, s], [0, 0]], C_axis = [1, 0] with s = +1 (upper) or -1 (lower). The requested
/// eigenvalues are split into two groups of two (a complex-conjugate pair, or two reals; group
/// order follows the first index of each group, reals paired in the order given), the first
/// group goes to the x axis, the second to the y axis, and each axis gets its gain by
/// Ackermann's formula k = phi(A_axis) O_axis^-1 [0, 1]^T with O_axis = [C; C A_axis]. In
/// closed form, with char poly s^2 + a1 s + a0: upper k = [a1, a0], lower k = [a1, -a0].
/// eig(L) is then computed and matched against the request (`placement_error`).
///
/// Two poles are conjugates when |p_j - conj(p_i)| <= 1e-12 max(1, |p_i|); a pole with
/// 2 |Im p| <= 1e-12 max(1, |p|) is treated as real.
/// @throws ParameterError (field "observer.poles[i]") if a pole is not finite, has Re >= 0
/// ("unstable request"), or is complex without its conjugate among the others ("unplaceable:
/// complex poles must come in conjugate pairs").
ObserverDesign PlaceObserverPoles(ObserverKind kind,
                                  const std::array<std::complex<double>, 4>& poles);

/// The thesis's design (Sec. 7.2): two second-order pairs with damping `damping` and natural
/// frequencies w1, w2 (rad/s), returned as [pair at w1, pair at w2]. For damping < 1 each pair
/// is -zeta w +- i w sqrt(1 - zeta^2); for damping >= 1 the pair is real,
/// -w (zeta +- sqrt(zeta^2 - 1)). Thesis: MakeDampedPoles(0.7, 0.7, 1.4).
/// @throws ParameterError unless damping, w1, w2 are finite and > 0 (fields
/// "observer.damping", "observer.w1", "observer.w2").
std::array<std::complex<double>, 4> MakeDampedPoles(double damping, double w1, double w2);

/// The continuous-time observer (5.20) (upper) or (5.43) (lower):
///   x_hat_dot = A x_hat + B z + Ko (y - C x_hat).
/// @param Ko observer gain (from PlaceObserverPoles, or any 4x2 gain).
/// @param x_hat estimate [e_hat, w_hat] in {I} (m, m/s).
/// @param z input in {I} (m/s): z_U = R(psi)[u, 0] - pL_dot (5.18), or z_L = R(psi)[u, 0] (5.41).
/// @param y measurement of e in {I} (m): e_U from the USBL, e_L from the range localisation.
/// @return x_hat_dot (m/s, m/s^2).
template <typename T>
Eigen::Matrix<T, 4, 1> CalcObserverDerivative(ObserverKind kind, const ObserverGain& Ko,
                                              const Eigen::Matrix<T, 4, 1>& x_hat,
                                              const Vector2<T>& z, const Vector2<T>& y) {
  // Intermediate results are named T (evaluated temporaries, docs/scalars.md).
  const T sign = T(kind == ObserverKind::kUpperCurrent ? 1.0 : -1.0);
  const T innovation_x = y(0) - x_hat(0);
  const T innovation_y = y(1) - x_hat(1);
  Eigen::Matrix<T, 4, 1> out;
  for (int i = 0; i < 4; ++i) {
    const T correction_x = innovation_x * T(Ko(i, 0));
    const T correction_y = innovation_y * T(Ko(i, 1));
    const T correction = correction_x + correction_y;
    if (i < 2) {
      // e_dot = +-w + z (the rows [0, +-I2] of A and B = [I2; 0]).
      const T drift = sign * x_hat(i + 2);
      const T model = drift + z(i);
      out(i) = model + correction;
    } else {
      // w_dot = 0: constant current (5.19) or constant d (5.42).
      out(i) = correction;
    }
  }
  return out;
}

// NOLINTBEGIN(bugprone-macro-parentheses): PREFIX is "template" or "extern template"
#define SHOAL_OBSERVER_TEMPLATES(PREFIX, T)                                                  \
  PREFIX Eigen::Matrix<T, 4, 1> CalcObserverDerivative<T>(ObserverKind, const ObserverGain&, \
                                                          const Eigen::Matrix<T, 4, 1>&,     \
                                                          const Vector2<T>&, const Vector2<T>&);
// NOLINTEND(bugprone-macro-parentheses)
SHOAL_DECLARE_TEMPLATES_ON_DEFAULT_SCALARS(SHOAL_OBSERVER_TEMPLATES)

/// The observer (5.20)/(5.43) discretised exactly for z and y held constant over each step
/// (zero-order hold):
///   x_hat(k+1) = Phi x_hat(k) + Gz z(k) + Gy y(k),
///   Phi = exp(L h),  [Gz Gy] = Int_0^h exp(L s) ds [B Ko],
/// from one 8x8 matrix exponential exp([[L, [B Ko]], [0, 0]] h) in the constructor.
///
/// Exact for held inputs means: equal to integrating (5.20) with y(t) = y(k). A real
/// measurement moves within the step (e_dot != 0), so compared with the continuous observer
/// fed y(t) the estimate lags: for a constant e_dot = w the error at the sampling instants
/// settles at e_tilde ~ w h / 2 and w_tilde ~ (h^2 / 12) k2 w per axis (k2 = Ko(i+2, i)),
/// see docs/observers-and-ranges.md.
///
/// Step is allocation-free and never throws. A step with any non-finite component of z or y
/// is skipped as a correction: it propagates the model with y replaced by C x_hat (zero
/// innovation) and z replaced by the last finite z (zero before the first), and is counted in
/// skipped_updates().
class DiscreteObserver {
 public:
  /// @param Ko observer gain; @param step h (s).
  /// @throws ParameterError if Ko is not finite ("observer.Ko") or the step is not finite and
  /// > 0 ("observer.step"). L need not be Hurwitz (negative controls may use an unstable one).
  DiscreteObserver(ObserverKind kind, const ObserverGain& Ko, double step);
  DiscreteObserver(const ObserverDesign& design, double step);

  /// Sets x_hat, clears the held z and the skipped-update count.
  /// @throws ParameterError if x_hat0 is not finite ("observer.initial_state").
  void Reset(const Eigen::Matrix<double, 4, 1>& x_hat0);

  /// One step of h seconds. @param z input in {I} (m/s), @param y measured e in {I} (m),
  /// both held over the step.
  void Step(const Vector2<double>& z, const Vector2<double>& y);

  /// x_hat = [e_hat, w_hat].
  const Eigen::Matrix<double, 4, 1>& state() const { return x_hat_; }
  /// w_hat: Vc_hat (upper) or d_hat (lower), in {I} (m/s).
  Vector2<double> estimate() const { return x_hat_.tail<2>(); }
  /// Steps whose correction was skipped because z or y was not finite.
  long skipped_updates() const { return skipped_updates_; }

  ObserverKind kind() const { return kind_; }
  const ObserverGain& Ko() const { return Ko_; }
  double step() const { return step_; }
  const Eigen::Matrix4d& Phi() const { return Phi_; }
  const Eigen::Matrix<double, 4, 2>& Gz() const { return Gz_; }
  const Eigen::Matrix<double, 4, 2>& Gy() const { return Gy_; }

 private:
  ObserverKind kind_;
  ObserverGain Ko_;
  double step_;
  Eigen::Matrix4d Phi_;
  Eigen::Matrix<double, 4, 2> Gz_;
  Eigen::Matrix<double, 4, 2> Gy_;
  Eigen::Matrix<double, 4, 1> x_hat_{Eigen::Matrix<double, 4, 1>::Zero()};
  Vector2<double> z_held_{Vector2<double>::Zero()};
  long skipped_updates_{0};
};

/// The ISS bound of (5.24)-(5.27) for x_tilde_dot = L x_tilde + b, |b| <= b_norm.
struct ObserverBound {
  Eigen::Matrix4d P{Eigen::Matrix4d::Zero()};  ///< L^T P + P L + Q = 0 (5.24), P = P^T > 0
  double lambda_min_P{0.0};
  double lambda_max_P{0.0};
  double lambda_min_Q{0.0};
  double theta{0.0};
  double b_norm{0.0};
  /// (5.27): V = x^T P x decreases, V_dot <= -(1 - theta) x^T Q x, wherever
  /// |x_tilde| >= decrease_radius = 2 lambda_max(P) b_norm / (theta lambda_min(Q)).
  double decrease_radius{0.0};
  /// lambda_max(P) decrease_radius^2: the sublevel set {V <= invariant_level} contains the
  /// ball |x| <= decrease_radius and is positively invariant; every trajectory enters it.
  double invariant_level{0.0};
  /// **[beyond]** the ultimate bound on |x_tilde|: decrease_radius sqrt(lambda_max(P) /
  /// lambda_min(P)), the largest |x| in {V <= invariant_level}.
  double ultimate_radius{0.0};
  /// max |L^T P + P L + Q| entry of the computed P (the solve's accuracy).
  double lyapunov_residual{0.0};
};

/// Solves (5.24) by its Kronecker form (I (x) L^T + L^T (x) I) vec(P) = -vec(Q) and evaluates
/// (5.27) and the ultimate bound. Not a hot-path function (it allocates).
/// @param L = A - Ko C; @param Q = Q^T > 0; @param theta in (0, 1) of (5.25);
/// @param b_norm a bound on |b| (m/s): |v| for the upper observer (5.22),
/// |[R(psi)[0, v]; pd_ddot]| for the lower (5.45).
/// @throws ParameterError if L is not finite or not Hurwitz ("observer_bound.L"), Q is not
/// finite, symmetric and positive definite ("observer_bound.Q"), theta is not in (0, 1)
/// ("observer_bound.theta"), or b_norm is not finite and >= 0 ("observer_bound.b_norm").
ObserverBound CalcObserverBound(const Eigen::Matrix4d& L, const Eigen::Matrix4d& Q, double theta,
                                double b_norm);

}  // namespace shoal
