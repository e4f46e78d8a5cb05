#pragma once
/// @file
/// The heading-augmented closed loop (CalcPathFrameRates: (4.11) + (4.22) on the model (3.13),
/// x = [e', u_tilde, v, r_tilde, phi = psi - chi]) about its relative equilibrium on a straight or
/// an arc: the equilibrium, the Jacobian and its eigenvalues (docs/closed-loop.md). The first step
/// towards the closed-loop certificate of issue 15: it shows where the loop settles on a moving
/// target and how fast, with the core's own vector field. Finite differences and Newton's method
/// in double: an estimate, not a certificate.

#include <array>
#include <complex>
#include <vector>

#include "core/math/scalar.h"
#include "core/sim/scenario.h"

namespace shoal::checks {

struct PathFrameEquilibrium {
  bool converged{false};                          ///< Newton's residual |f(x*)| fell below 1e-12
  Vector6<double> state;                          ///< x* = [e'_x, e'_y, u_tilde, v, r_tilde, phi]
  double residual{0.0};                           ///< |f(x*)|
  Eigen::Matrix<double, 6, 6> jacobian;           ///< df/dx at x* (central differences)
  std::vector<std::complex<double>> eigenvalues;  ///< sorted by real part, largest first
  /// max Re(eigenvalue) < 0: locally exponentially stable (linearised)
  [[nodiscard]] bool stable() const {
    return !eigenvalues.empty() && eigenvalues.front().real() < 0.0;
  }
};

/// The relative equilibrium of vehicle `v`'s closed loop (its gains, inner gains and model) for a
/// target at `speed` (m/s) on a path of `curvature` (1/m, > 0 right) in a current whose
/// components in the path frame are `current_P`, with the exact d (d_tilde = 0).
/// @throws ParameterError unless speed is finite and > 0 and curvature and current are finite,
/// or for a current on an arc (it turns with the path in the path frame: no equilibrium).
PathFrameEquilibrium FindPathFrameEquilibrium(const VehicleConfig& v, double speed,
                                              double curvature, const Vector2<double>& current_P);

/// The best quadratic invariant sets of the linearised loop with the curvature as a bounded input
/// of arbitrary switching, |kappa| <= kappa_max: for alpha in (0, 2 min |Re eig|), the ellipsoid
/// {x : x^T X^-1 x <= 1} with (A + alpha/2) X + X (A + alpha/2)^T + kappa_max^2 (B B^T / alpha +
/// epsilon I) = 0 is invariant for x_dot = A x + B kappa (the S-procedure; epsilon covers modes
/// the curvature does not reach). Its boundary is then sampled with the core's nonlinear field,
/// to measure whether the same set could be certified for the real loop (docs/closed-loop.md).
struct EllipsoidStudy {
  double alpha{0.0};
  std::array<double, 6> extents{};  ///< max |x_i| on the ellipsoid, sqrt(X_ii)
  long samples{0};                  ///< boundary points x (each with kappa = +-kappa_max)
  double linear_positive{
      0.0};  ///< fraction with V_dot >= 0 for the linearisation (0 by construction)
  double nonlinear_positive{0.0};  ///< fraction with V_dot >= 0 for CalcPathFrameRates
  double max_nonlinear_rate{0.0};  ///< max V_dot / V on the boundary, nonlinear field
};

/// @throws ParameterError unless kappa_max > 0, alpha > 0 and samples >= 1; the loop on a
/// straight must be stable (else there is no invariant set to study).
EllipsoidStudy StudyInvariantEllipsoid(const VehicleConfig& v, double speed, double kappa_max,
                                       double alpha, long samples, unsigned seed = 1);

}  // namespace shoal::checks
