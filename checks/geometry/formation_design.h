#pragma once
/// @file
/// Formation design check: for the formation's offsets and the leader's range of turn radii,
/// the minimum distance between the vehicles' targets in steady state (the leader on a path of
/// constant curvature kappa for longer than every dx, the range-only followers' leaders on
/// their targets).
///
/// Closed form for the leader and strategy-3 followers (5.4)/(5.7): on a path of curvature
/// kappa, target i lies dx_i back along the path and dy_i to its right, so on the circle of
/// signed radius 1/kappa - dy_i about the turn centre, at the angle kappa dx_i back; with
/// D = dx_i - dx_j the law of cosines gives
///   |pd_i - pd_j|^2 = (dy_i - dy_j)^2 + (1 - kappa dy_i)(1 - kappa dy_j) D^2 sinc^2(kappa D / 2),
/// which at kappa = 0 is D^2 + (dy_i - dy_j)^2. (The leader is dx = dy = 0.)
/// Confirmation: the targets are constructed independently, with the core's strategy-3 target
/// (CalcStrategy3Target, (5.7)) and range-only target (5.35) pd = pM + R(psi_M) Mpd, and their
/// distances computed with CGAL's exact kernel (PointSquaredDistance, kEpeck).

#include <string>
#include <vector>

#include "core/sim/scenario.h"

namespace shoal::geometry {

/// The closed form of @file: distance (m) between the strategy-3 targets (dx_i, dy_i) and
/// (dx_j, dy_j) on a path of curvature kappa (1/m, > 0 turning right).
double CalcStrategy3TargetDistance(double dx_i, double dy_i, double dx_j, double dy_j,
                                   double kappa);

/// Steady-state target of every vehicle the check covers on a path of curvature kappa, with the
/// leader at the origin heading North (m, {I}). Vehicles not covered (strategy 1 or 2) are NaN.
std::vector<Vector2<double>> CalcSteadyStateTargets(const Scenario& scenario, double kappa);

struct DesignPair {
  int i{0};
  int j{0};
  /// From the construction (core + CGAL), over the kappa grid refined by golden section (m).
  double min_distance{0.0};
  double kappa_at_min{0.0};  ///< 1/m; 0 is a straight line
  /// The closed form's minimum (leader/strategy-3 pairs; NaN otherwise) and where (1/m).
  double analytic_min{0.0};
  double analytic_kappa{0.0};
  /// max over the grid of |closed form - construction| (m); NaN without a closed form.
  double max_discrepancy{0.0};
};

struct FormationDesignReport {
  double min_turn_radius{0.0};       ///< m; kappa ranges over [-1/R, 1/R] (both turn directions)
  int samples{0};                    ///< grid points in kappa
  std::vector<DesignPair> pairs;     ///< every pair of covered vehicles
  std::vector<std::string> skipped;  ///< vehicles not covered, with the reason
  int minimum{-1};                   ///< index into pairs, -1 if none
};

/// @param min_turn_radius the leader's tightest turn (m), > 0, or +infinity for straight paths
/// only; @param samples kappa grid size, >= 3. @throws ParameterError for bad arguments (naming
/// "--min-turn-radius" style fields) or a scenario that fails ValidateScenario.
FormationDesignReport CheckFormationDesign(const Scenario& scenario, double min_turn_radius,
                                           int samples = 2001);

/// The tightest arc radius of the scenario's mission (m), or +infinity when it has no arcs.
double MissionMinTurnRadius(const Scenario& scenario);

}  // namespace shoal::geometry
