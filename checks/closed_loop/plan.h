#pragma once
/// @file
/// The planner of the closed-loop certificate (proofs/closed_loop.h, issue 15): from a scenario's
/// leader and its mission, the numbers the certificate checks (per curvature: a centre, a
/// quadratic V, levels and rates), chosen in double by Newton's method, a Lyapunov equation and a
/// local ascent of V_dot / V on the level sets. Nothing here is a proof; the certificate decides.
/// proofs/closed-loop.md says how each number is chosen and why.

#include <array>
#include <cstddef>
#include <vector>

#include "core/sim/scenario.h"
#include "proofs/closed_loop.h"

namespace shoal::checks {

struct ClosedLoopPlanOptions {
  /// The decay the quadratic V is built for: A + alpha/2 I in the Lyapunov equation (1/s), below
  /// the loop's slowest decay (0.11 1/s for S1). 0.07 by measurement (proofs/closed-loop.md).
  double alpha{0.07};
  /// State scales of the Lyapunov equation's weight diag(1 / scale^2), [e'_x, e'_y, u, v, phi, r]:
  /// a larger scale stretches the set along that state.
  std::array<double, 6> scale{3.0, 3.0, 1.0, 1.0, 3.0, 1.0};
  /// c_0 < ... < c_L, the same for every mode. S1's: the largest c_L at which a local ascent finds
  /// V decreasing everywhere on {V = c} is about 0.13 (0.139 is not invariant); c_0 leaves the
  /// entry into the next mode's set a margin.
  std::vector<double> levels{0.012, 0.03, 0.06, 0.08, 0.1};
  /// Each band's rate is this fraction of the smallest decay -V_dot / V the ascent finds on the
  /// band's outer level set.
  double rate_fraction{0.5};
  int ascent_starts{48};    ///< seeded starts of the local ascent per level set
  long max_boxes{4000000};  ///< the certificate's budget per band
  /// > 0: plan the sampled certificate (issue 16) for (4.11) sampled and held every `period`
  /// seconds, whatever the scenario's controller.rate; the same V, levels and rates as the
  /// continuous plan, and the hold's bounds from their enclosures (EncloseClosedLoopHoldRates)
  /// with a relative margin `hold_margin`. 0: the continuous loop.
  double period{0.0};
  double hold_margin{0.05};
};

/// x = centre_m + U_m^-1 z: the state of mode `mode`'s coordinates z (V_m = |z|^2).
Vector6<double> ClosedLoopStateAt(const proofs::ClosedLoopMode& mode, const Vector6<double>& z);

/// The local ascent of V_m_dot / V_m on {V_m = level} from the direction z (scaled onto the
/// sphere |z| = sqrt(level)): projected gradient ascent with central-difference gradients, at most
/// 80 steps. The point reached and its V_dot / V. The planner's rates and the falsifier's starts
/// (checks/closed_loop/falsify.h) both use it.
struct LevelSetAscent {
  Vector6<double> x;
  double rate{0.0};
};
LevelSetAscent AscendRelativeRate(const proofs::ClosedLoopInputs& inputs, int mode, double level,
                                  Vector6<double> z);

/// The largest V_dot / V the seeded local ascent finds on {V_m = level} (double; < 0: decreasing
/// everywhere it looked). For the planner and the tests.
double MaxRelativeRate(const proofs::ClosedLoopInputs& inputs, int mode, double level, int starts);

/// @throws ParameterError, naming the field, for a vehicle this certificate does not cover: an
/// index past the scenario's, a follower, a heading-surge or full-information controller, a
/// sampled (`rate` > 0) one unless options.period > 0, an `inner_rate` > 0, a scheduled
/// perturbation or manoeuvre, the Ch. 6 realism, a d estimate of zero (`disturbance: zero`), a loop
/// with no stable equilibrium on a curvature of the mission, or options out of range. A current on
/// the vehicle becomes the input bound.current (its magnitude), and with `disturbance:
/// target-velocity` also bound.d_tilde (the same).
proofs::ClosedLoopInputs PlanClosedLoop(const Scenario& scenario, std::size_t vehicle,
                                        const ClosedLoopPlanOptions& options = {});

/// The refusals of PlanClosedLoop that do not depend on the gains: the options, and a vehicle
/// the certificate does not cover (an index past the scenario's, a follower, a heading-surge or
/// full-information controller, a sampled one unless options.period > 0, an `inner_rate` > 0, a
/// scheduled perturbation or manoeuvre, the Ch. 6 realism, a d estimate of zero). What
/// PlanClosedLoop adds is the gains' own: a loop with no stable equilibrium, or no positive
/// definite V.
/// @throws ParameterError naming the field.
void ValidateClosedLoopVehicle(const Scenario& scenario, std::size_t vehicle,
                               const ClosedLoopPlanOptions& options = {});

}  // namespace shoal::checks
