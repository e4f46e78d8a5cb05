#pragma once
/// @file
/// The observer bound of the formation chapter as a certificate (proposition "5.27"): for the
/// upper-segment current observer (5.20) or the lower-segment observer of d (5.43), with error
/// dynamics x_tilde_dot = L x_tilde + b, L = A - Ko C (5.21)/(5.44), it proves
/// - L is Hurwitz, with certified enclosures of eig(L) and their distance from the requested
///   poles;
/// - the Lyapunov equation L^T P + P L + Q = 0 (5.24) has a unique solution P = P^T, enclosed;
/// - P > 0 and Q > 0, with enclosures of lambda_min(P), lambda_max(P) and lambda_min(Q);
/// - the decrease radius (5.27) r = 2 lambda_max(P) |b| / (theta lambda_min(Q)): V = x^T P x
///   decreases, V_dot <= -(1 - theta) x^T Q x, wherever |x_tilde| >= r;
/// - **[beyond]** the ultimate bound r sqrt(lambda_max(P) / lambda_min(P)) on |x_tilde|. The
///   thesis stops at r, which is where V decreases, not a bound the error stays within.
///
/// Every number is computed from the exact values of the double inputs (dyadic rationals):
/// characteristic polynomials and the Lyapunov solution exactly (FLINT), roots isolated with
/// Arb, and every enclosure rounded outward to doubles. See proofs/observer.md.

#include <array>
#include <complex>
#include <map>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "core/estimation/observer.h"
#include "proofs/certificate.h"

namespace shoal::proofs {

/// Inputs of the observer certificate. Every number is an exact double; the certificate holds
/// for exactly these values. Default-constructed inputs are the thesis's upper-segment design
/// (Sec. 7.2: damping 0.7 at 0.7 and 1.4 rad/s) with Q = I, theta = 0.5 and no disturbance.
struct ObserverCertInputs {
  /// Upper segment (5.20), |b| = |v|; or lower segment (5.43), |b| <= sqrt(v^2 + |pd_ddot|^2).
  ObserverKind kind{ObserverKind::kUpperCurrent};
  /// Ko (4x2): innovation (m) to state rates; L = A - Ko C with A, C of MakeObserverMatrices.
  ObserverGain Ko{
      PlaceObserverPoles(ObserverKind::kUpperCurrent, MakeDampedPoles(0.7, 0.7, 1.4)).Ko};
  /// The poles Ko was designed for (1/s). Used only to report the distance of eig(L) from them.
  std::array<std::complex<double>, 4> requested_poles{MakeDampedPoles(0.7, 0.7, 1.4)};
  /// Q = Q^T of (5.24); must be positive definite (a failed obligation otherwise).
  Eigen::Matrix4d Q{Eigen::Matrix4d::Identity()};
  /// The split of x^T Q x in (5.25), in (0, 1).
  double theta{0.5};
  /// Bound on |v|, the sway speed (m/s).
  double v{0.0};
  /// Bound on |pd_ddot|, the target's acceleration (m/s^2); lower segment only (stored but
  /// unused for the upper segment).
  double pd_ddot{0.0};
};

/// The inputs for the thesis-style design: Ko = PlaceObserverPoles(kind,
/// MakeDampedPoles(damping, w1, w2)).Ko, the requested poles, Q = I, theta = 0.5, v = pd_ddot = 0
/// (set the bounds afterwards).
/// @throws ParameterError as MakeDampedPoles / PlaceObserverPoles do.
ObserverCertInputs MakeObserverCertInputs(ObserverKind kind, double damping, double w1, double w2);

/// Certifies (5.24)-(5.27) for `inputs`: proposition "5.27", obligations "L_hurwitz",
/// "Q_positive_definite", "lyapunov_solution_5_24", "P_positive_definite",
/// "decrease_radius_5_27", "ultimate_bound" (in this order), conclusions with the enclosures.
/// Deterministic: the same inputs give the same certificate bit for bit (seconds aside).
/// @throws ParameterError naming the field ("observer_cert.Ko[i][j]", "observer_cert.Q[i][j]",
/// "observer_cert.poles[i]", "observer_cert.theta", "observer_cert.bound.v",
/// "observer_cert.bound.pd_ddot", "observer_cert.kind") for non-finite values, theta outside
/// (0, 1), Q not exactly symmetric, negative bounds or an unknown kind. A hypothesis that fails
/// (L not Hurwitz, Q or P not positive definite) is not an error: it is a failed obligation.
Certificate CertifyObserver(const ObserverCertInputs& inputs);

/// The main conclusions of a passed (5.24)-(5.27) certificate, typed (their keys in the file in
/// quotes; the file also holds the eigenvalues "eig_L[i].re/.im" and the entries of P).
struct ObserverConclusions {
  Bounds max_re_eig_L;   ///< "max_re_eig_L" (1/s), < 0
  Bounds pole_distance;  ///< "pole_distance": the achieved poles' distance from the requested ones
  Bounds lambda_min_Q;   ///< "lambda_min_Q"
  Bounds lambda_min_P;   ///< "lambda_min_P"
  Bounds lambda_max_P;   ///< "lambda_max_P"
  Bounds b_norm;         ///< "b_norm": the bound on |b| (m/s)
  Bounds decrease_radius;  ///< "decrease_radius": r of (5.27)
  Bounds invariant_level;  ///< "invariant_level": lambda_max(P) r^2
  Bounds ultimate_bound;   ///< "ultimate_bound": on |x_tilde|
};

/// The conclusions of `certificate` when it is a passed (5.24)-(5.27) certificate; nullopt
/// otherwise. @throws CertificateError naming a conclusion that a passed one lacks.
std::optional<ObserverConclusions> ObserverConclusionsOf(const Certificate& certificate);

/// The inputs of a stored "5.27" certificate (exact round trip of ToInputMap).
/// @throws CertificateError naming the input that is missing, not a point (lo != hi) or
/// invalid (as CertifyObserver would reject it), with `source` (the file name) in front.
ObserverCertInputs ObserverCertInputsFromCertificate(const Certificate& certificate,
                                                     const std::string& source);

/// The certificate's input map: "kind" (0 upper, 1 lower), "Ko[i][j]", "Q[i][j]" (all 16),
/// "poles[i].re", "poles[i].im", "theta", "bound.v", "bound.pd_ddot", each a point.
std::map<std::string, Bounds> ToInputMap(const ObserverCertInputs& inputs);

}  // namespace shoal::proofs
