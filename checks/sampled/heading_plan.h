#pragma once
/// @file
/// The planner of the heading/surge sampled-data certificate (proofs/sampled_heading.h; issue 16,
/// part 4): from a scenario's heading/surge leader and its mission, the numbers the certificate
/// checks (per curvature a centre, a factor U and a radius), chosen in double: the sample map's
/// fixed point by iteration and Newton's method, its Jacobian by central differences, U from a
/// discrete Lyapunov equation, and the radius by bisection on the certificate's own contraction
/// bound. Nothing here is a proof; the certificate decides. proofs/sampled.md says why.

#include <array>
#include <cstddef>

#include "core/sim/scenario.h"
#include "proofs/sampled_heading.h"

namespace shoal::checks {

struct HeadingSampledPlanOptions {
  /// The sampling period (s); 0: the vehicle's own (controller.rate, or realism.control_rate when
  /// the realism runs its loops).
  double period{0.0};
  /// P solves (A / rho0)^T P (A / rho0) - P = -diag(1 / scale^2), rho0 = the fraction of the way
  /// from the spectral radius of A = D(F^steps) at the fixed point to 1, so |U A U^-1|_2 < rho0.
  double rho_fraction{0.5};
  /// Scales of [e_x, e_y, phi, u, v, r, phi_d, I_psi, I_u] in the Lyapunov weight: a larger scale
  /// stretches the set along that state.
  std::array<double, 9> scale{1.0, 1.0, 0.3, 0.3, 0.3, 0.3, 0.3, 1.0, 1.0};
  /// Each mode's radius is this fraction of the largest radius (found by bisection) at which its
  /// contraction obligation holds.
  double radius_fraction{0.8};
  int substeps{128};  ///< the certificate's Picard substeps per period
  int steps{1};  ///< the certificate's periods per contraction map (HeadingSampledInputs::steps)
};

/// The sampled law's torques between samples are integrated like the simulation's steps: RK4 in
/// period / scenario.dt steps (the planner's double map).
/// @throws ParameterError, naming the field, for a vehicle this certificate does not cover: an
/// index past the scenario's, a follower, a controller other than heading-surge, no sampling
/// rate, a current on the vehicle, a scheduled perturbation or manoeuvre, or options out of range.
proofs::HeadingSampledInputs PlanSampledHeadingSurge(const Scenario& scenario, std::size_t vehicle,
                                                     const HeadingSampledPlanOptions& options = {});

}  // namespace shoal::checks
