#pragma once
/// @file
/// Prop. 4.1 / 4.2 as a certificate: the outer loop (4.11) is ISS with respect to
/// w = Gamma u_tilde + [0, v] - R^T d_tilde (4.12), with the input restriction (4.16), the
/// decrease radius (4.17), and an independent interval branch-and-bound check of
/// V_dot <= -(1 - theta) e'^T K e' tanh(|e'|/n)/|e'| on an annulus, computed with the core's own
/// OuterLoopController instantiated on the sound interval scalar.

#include <optional>

#include "proofs/certificate.h"

namespace shoal {
// Declared, not included: proofs/ sources must include the interval scalar's headers before the
// core templates (proofs/interval/interval.h).
template <typename T>
struct OuterLoopGains;
}  // namespace shoal

namespace shoal::proofs {

/// How the decrease on the annulus is proved.
enum class Prop42Method {
  /// An interval branch and bound of the slack computed by the core's own OuterLoopController
  /// (4.11) on the interval scalar: it checks the code, and its leaves are the cover the
  /// independent checker and the Coq export re-evaluate. The default.
  kBranchAndBound,
  /// The thesis's algebra: for (4.11), V_dot = -e'^T K e' tanh(|e'|/n)/|e'| + e'^T w, so the
  /// slack is at most |e'| (W - theta lambda_min(K) tanh(|e'|/n)) (exact for K = k I), which
  /// is negative beyond rho and decreases with |e'|: one interval evaluation at the inner radius
  /// decides the annulus (proofs/prop42.md). Sound for every K of the box; it trusts the
  /// algebra, not the code, and stores no cover. About 1000 times faster (tune's candidates).
  kAnalytic,
};

/// Inputs of the Prop. 4.2 certificate. Every gain may be an interval (a box of gains); the
/// certificate then holds for every gain in the box. K = [[k11, k12], [k12, k22]].
struct Prop42Inputs {
  Bounds k11{0.5, 0.5};
  Bounds k12{0.0, 0.0};
  Bounds k22{0.5, 0.5};
  Bounds n{5.0, 5.0};
  Bounds theta{0.5, 0.5};  ///< 0 < theta < 1
  Bounds delta{-0.02, -0.02};
  /// Component bounds of the input, combined as in (4.12)-(4.16):
  /// |w| <= W = |Gamma| u_tilde + v + d_tilde with |Gamma| = max(1, |delta|).
  double u_tilde{0.0};  ///< bound on |[u - u_d, r - r_d]|
  double v{0.0};        ///< bound on |v| (m/s)
  double d_tilde{0.0};  ///< bound on |d - d_hat| (m/s)
  /// A bound on |w| given directly (m/s), used instead of the component bounds when >= 0 (the
  /// issue's "given directly"): for example the largest |w(t)| of (4.12) along a trajectory,
  /// which is much smaller than |Gamma| u_tilde + v + d_tilde when the yaw-rate error dominates
  /// u_tilde (it enters w scaled by |delta|). -1: not given.
  double w{-1.0};
  /// The branch-and-bound covers inner_factor * rho <= |e'| <= outer_radius.
  double inner_factor{1.05};
  double outer_radius{100.0};
  int max_boxes{400000};
  /// The input map stores "search.analytic" = 1 only for kAnalytic, so a branch-and-bound
  /// certificate is the same bytes as before the method existed.
  Prop42Method method{Prop42Method::kBranchAndBound};
};

/// The conclusions of a passed Prop. 4.2 certificate, typed (their keys in the file in quotes).
struct Prop42Conclusions {
  Bounds
      ultimate_bound_e_prime;  ///< "ultimate_bound_e_prime": |e'| after a finite time (m), (4.17)
  Bounds ultimate_bound_e;     ///< "ultimate_bound_e": |e| <= |e'| + |delta| (m)
  Bounds decrease_radius;      ///< "decrease_radius": rho = n artanh(W / (theta lambda_min)) (m)
  Bounds lambda_min_K;         ///< "lambda_min_K"
};

/// The conclusions of `certificate` when it is a passed Prop. 4.2 certificate; nullopt otherwise
/// (a certificate that did not pass concludes nothing). @throws CertificateError naming a
/// conclusion that a passed one lacks.
std::optional<Prop42Conclusions> Prop42ConclusionsOf(const Certificate& certificate);

/// The inputs for one (point) gain set: K, n and delta from `gains`, theta as given; the input
/// bounds and the search settings keep their defaults (set them afterwards).
Prop42Inputs Prop42InputsFromGains(const OuterLoopGains<double>& gains, double theta);

/// @throws ParameterError for malformed inputs (lo > hi, non-finite values, negative bounds,
/// theta outside (0, 1), a non-positive budget). A hypothesis that fails is not an error: it
/// is a failed obligation of the returned certificate.
Certificate CertifyProp42(const Prop42Inputs& inputs);

/// The inputs of a stored Prop. 4.2 certificate. @throws CertificateError naming a missing input.
Prop42Inputs Prop42InputsFromCertificate(const Certificate& certificate, const std::string& source);

/// Converts to and from a certificate's input map (exact).
std::map<std::string, Bounds> ToInputMap(const Prop42Inputs& inputs);

}  // namespace shoal::proofs
