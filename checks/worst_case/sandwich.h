#pragma once
/// @file
/// The falsify-versus-certify sandwich: the worst |e'| a search found (a lower bound on the
/// true worst case) against the Prop. 4.2 certificate for the same input bounds (an upper
/// bound). A ratio above 1 would be a counterexample to the certificate.

#include <string>

#include "checks/worst_case/vehicle_problem.h"

namespace shoal::checks {

struct SandwichResult {
  bool available{false};
  std::string reason;          ///< why not available, or what was certified
  double worst{0.0};           ///< the worst |e'| found (m)
  double certified{0.0};       ///< max(|e'(start)|, certified ultimate bound on |e'|) (m)
  double ratio{0.0};           ///< worst / certified
  bool counterexample{false};  ///< ratio > 1: the certificate's claim is broken by the signal
  // The certificate's inputs: the bounds of (4.12)-(4.16) along the worst trajectory.
  double theta{0.0};
  /// max |Gamma [u - u_d, r - r_d]| / |Gamma| over the window, times kInputMargin: the
  /// certificate's u_tilde input (only Gamma u_tilde enters (4.12))
  double u_tilde_bound{0.0};
  double v_bound{0.0};  ///< max |v| over the window, times kInputMargin
  /// leaders: the search's bound on |d_tilde| (norm; box: sqrt(2) times), or without a signal
  /// the largest |d - d_hat| measured; followers: the largest true |d - d_hat| measured
  double d_tilde_bound{0.0};
  /// followers: max |w(t)| of (4.12) times kInputMargin, the certificate's W (given directly,
  /// as `shoal certify` does with measured bounds); -1: leaders (the component bounds)
  double w_bound{-1.0};
  /// followers: max |Vc_hat - Vc| over the window (the observer's part of d_tilde)
  double observer_error{0.0};
  /// "measured" (along the worst trajectory) or "nominal" (along the zero-signal run)
  std::string inputs;
  double ultimate_bound{0.0};  ///< the certificate's "ultimate_bound_e_prime" (m)
  double e_prime_start{0.0};   ///< |e'| at the window's start (m)
  std::string certificate_verdict;
  double certificate_seconds{0.0};
};

/// Measured bounds are inflated by this factor so that they cover the trajectory between the
/// integration steps too.
inline constexpr double kInputMargin = 1.01;

/// Ratio and verdict of a worst value against a certified bound.
SandwichResult CompareWithBound(double worst, double certified);

/// Certifies Prop. 4.2 (proofs::CertifyProp42) for the vehicle's gains and input bounds, and
/// compares. The bounds come from `worst` (CertificateInputs::kMeasured: a valid certificate
/// for the signal found, so a ratio above 1 would contradict Prop. 4.2) or from the zero-signal
/// run (kNominal: the bounds `shoal certify` measures; a signal that leaves them can break the
/// certificate, and the sandwich then reports the counterexample). Leaders: u_tilde and v
/// measured, d_tilde from the search's bound (ISS components); followers: W = max |w(t)| with
/// the true d_tilde (observer error and path-generator error).
/// Not available for the Lyapunov-margin objective, or when the certificate does not pass
/// (for example when the measured input breaks (4.16)); `reason` says why.
SandwichResult CalcSandwich(const WindowProblem& problem, const WindowTrajectory& worst,
                            double worst_value);

}  // namespace shoal::checks
