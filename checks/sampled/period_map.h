#pragma once
/// @file
/// The sampled outer law's one-period map, linearised: why (4.11) held at a few hertz loses the
/// track (docs/sampled.md). An estimate by finite differences of the core's own laws and model,
/// not a certificate: its verdicts say "linearised".

#include <complex>
#include <vector>

#include "core/guidance/mission.h"
#include "core/sim/scenario.h"

namespace shoal::checks {

/// The one-period map of a leader's loop about a relative equilibrium, linearised.
struct PeriodMapLinearisation {
  double period{0.0};  ///< h (s): (4.11) sampled and held over [t, t + h)
  double spectral_radius{
      0.0};  ///< max |eigenvalue| of dPhi/dz; > 1: the sampled loop is unstable there
  /// The eigenvalue of largest modulus and its equivalent continuous rate log(lambda) / h (1/s):
  /// its imaginary part is the mode's frequency (rad/s).
  std::complex<double> dominant{0.0, 0.0};
  std::complex<double> dominant_rate{0.0, 0.0};
  double residual{0.0};  ///< |Phi(z*) - z*|: how close z* is to the sampled loop's fixed point
};

/// Phi_h linearised at the state `x_eq` of vehicle `v` at time `t_eq` (a leader with the
/// outer-inner or full-information law, inner loop (4.22) continuous on the held u_d, r_d):
/// z = [e (4.1), psi - chi, u, v, r] relative to the mission's target, the map from z at t_eq
/// to z at t_eq + h with (4.11) evaluated once at t_eq (zero-order hold), RK4 with `substeps`
/// steps. On a straight or an arc with no current the map does not depend on t_eq, and at a
/// relative equilibrium of the continuous loop the held command is the continuous one, so
/// x_eq from a settled continuous run is the sampled loop's fixed point too. The map is of the
/// unsaturated model: v.thrusters is not applied (the linearisation is about a point where the
/// thrusters are within their limits).
/// @throws ParameterError if h is not finite and > 0, substeps < 1, t_eq or x_eq is not finite,
/// or the vehicle is not such a leader.
PeriodMapLinearisation LinearisePeriodMap(const VehicleConfig& v, const Mission& mission,
                                          const Vector2<double>& current_I, double t_eq,
                                          const VehicleState<double>& x_eq, double h,
                                          int substeps = 20);

/// The largest period of a grid h = h_min, h_min + step, ... at which the spectral radius is
/// still below 1, refined by bisection to `tolerance` (s); 0 if it is unstable at h_min.
/// Linearised: a period just below the result is locally stable at that equilibrium, not proved.
/// @throws ParameterError unless h_min, step and tolerance are finite and > 0 and h_max >= h_min
/// is finite, or as LinearisePeriodMap.
double FindCriticalPeriod(const VehicleConfig& v, const Mission& mission,
                          const Vector2<double>& current_I, double t_eq,
                          const VehicleState<double>& x_eq, double h_min, double h_max, double step,
                          double tolerance = 1e-4);

}  // namespace shoal::checks
