#pragma once
/// @file
/// Range-only geometry (Sec. 5.2) along a mission: the disambiguation bit of (5.34) with an
/// exact orientation predicate, the conditioning of the localisation (5.33)-(5.34), and the
/// acoustic reach of the GCV.
///
/// Conditioning: the two range circles, about leader 1 and leader 2 with radii d1 and d2, meet at
/// the follower at the angle gamma between the directions from the leaders, in [0, pi]. With the
/// unit vectors u1, u2 from the leaders to the follower as the rows of H (the Jacobian of the
/// ranges), GDOP = sqrt(trace((H^T H)^-1)) = sqrt(2) / |sin gamma|: a range error of sigma moves
/// the fix by about GDOP sigma. At gamma = 0 or pi the circles are tangent (the follower is on
/// the leaders' line) and the fix is lost. A stretch is weak while min(gamma, pi - gamma) is
/// below the weak angle.

#include <span>
#include <string>
#include <vector>

#include "core/math/scalar.h"

namespace shoal::geometry {

struct RangeConditioning {
  double angle{0.0};  ///< intersection angle gamma of the range circles (rad), [0, pi]
  double gdop{0.0};   ///< sqrt(2) / |sin gamma|; +infinity on the leaders' line
};

/// @param p1_I, p2_I leaders 1 and 2, p_I the follower ({I}, m). A follower on a leader is
/// gamma = 0.
RangeConditioning CalcRangeConditioning(const Vector2<double>& p1_I, const Vector2<double>& p2_I,
                                        const Vector2<double>& p_I);

struct WeakStretch {
  double t_start{0.0};
  double t_end{0.0};
  double min_angle{0.0};  ///< smallest min(gamma, pi - gamma) in the stretch (rad)
  double t_min{0.0};
};

/// A range-only follower's geometry along the mission, at the samples.
struct RangeFollowerGeometry {
  std::vector<double> angle;  ///< gamma (rad)
  std::vector<double> gdop;
  std::vector<int> side;  ///< exact disambiguation bit (CalcDisambiguationSideExact)
  /// Samples where core's double CalcDisambiguationSide disagrees with the exact bit.
  long side_disagreements{0};
  std::vector<WeakStretch> weak;
  double min_angle{0.0};  ///< smallest min(gamma, pi - gamma) over the mission (rad)
  double t_min_angle{0.0};
  double max_gdop{0.0};
};

/// @param t sample times (s); p1, p2, p the leaders' and follower's positions at them.
/// @param weak_angle threshold on min(gamma, pi - gamma) (rad), in (0, pi/2].
/// @pre equal sizes, not empty.
RangeFollowerGeometry AnalyseRangeFollower(std::span<const double> t,
                                           std::span<const Vector2<double>> p1,
                                           std::span<const Vector2<double>> p2,
                                           std::span<const Vector2<double>> p, double weak_angle);

/// A stretch during which a served vehicle is out of the GCV's acoustic range.
struct ReachViolation {
  double t_start{
      0.0};  ///< when the distance first exceeds the range (s), linear motion between samples
  double t_end{0.0};  ///< when it is back within range (or the end of the run)
  double max_distance{0.0};
  double t_max{0.0};
};

struct ReachResult {
  double max_distance{0.0};
  double t_max{0.0};
  std::vector<ReachViolation> violations;
};

/// Distance between the GCV and one vehicle it serves along the mission, against the acoustic
/// range: with linear motion between samples the squared distance is a convex quadratic in
/// time on each interval, so the maximum is at a sample and the crossings are its roots.
/// @pre equal sizes, not empty; range finite and > 0.
ReachResult CheckAcousticReach(std::span<const double> t, std::span<const Vector2<double>> gcv,
                               std::span<const Vector2<double>> vehicle, double range);

}  // namespace shoal::geometry
