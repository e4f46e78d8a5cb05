#pragma once
/// @file
/// Separation between vehicles over a mission, in continuous time, between footprints
/// (oriented rectangles), and the certified-ball test of certified separation.
///
/// Motion model between two samples t_k and t_k+1: positions move linearly in time (the relative
/// motion of two vehicles is a segment, not two points), headings turn linearly. The distance of
/// two footprints over the interval is computed with each heading held at its midpoint value,
/// exactly for that model (the Minkowski difference of the rectangles against the relative
/// segment, exact predicates), minus the rotation allowance c_a |dpsi_a| / 2 + c_b |dpsi_b| / 2
/// (c the footprint's circumradius): no point of a footprint moves further than c |dpsi| / 2
/// from where the midpoint heading puts it. So the reported distance is a lower bound on the
/// model's true minimum, exact when the headings are constant.

#include <array>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "core/math/scalar.h"

namespace shoal::geometry {

/// A vehicle's footprint: a rectangle centred at its position, `length` along the body x axis
/// (surge, heading psi) and `width` across. Defaults: the MEDUSA hull, two tubes about 1 m
/// long, 0.15 m in diameter, 0.15 m apart (EQUATIONS.md Sec. 2). Zero sizes are a point.
struct Footprint {
  double length{1.0};  ///< m, >= 0
  double width{0.45};  ///< m, >= 0
};

/// @throws ParameterError("<field>.length = -1: must be finite and >= 0") for a negative or
/// non-finite size.
void ValidateFootprint(const Footprint& footprint, const std::string& field);

/// Half the diagonal (m): the radius of the smallest disc about the centre holding the footprint.
double Circumradius(const Footprint& footprint);

/// Corners in {I} of the footprint at position p_I (m) and heading psi (rad), counter-clockwise in
/// [North, East] coordinates: p + R(psi) [+-length/2, +-width/2].
std::array<Vector2<double>, 4> FootprintCorners(const Footprint& footprint,
                                                const Vector2<double>& p_I, double psi);

/// Distance (m) between two footprints at fixed poses; 0 when they touch or overlap.
double CalcFootprintDistance(const Footprint& a, const Vector2<double>& p_a, double psi_a,
                             const Footprint& b, const Vector2<double>& p_b, double psi_b);

struct VehiclePose {
  Vector2<double> p{Vector2<double>::Zero()};  ///< position in {I} (m)
  double psi{0.0};                             ///< heading (rad)
};

/// Closest approach of two footprints over one sample interval.
struct IntervalApproach {
  double distance{0.0};  ///< lower bound on the minimum footprint distance (m), see @file
  double s{0.0};         ///< fraction of the interval where it is attained, in [0, 1]
  bool contact{false};   ///< the footprints (midpoint headings) meet in the interval
};

/// The closest approach over [t_k, t_k+1] of footprint a moving from a0 to a1 and b from b0 to b1
/// (motion model of @file).
IntervalApproach CalcIntervalApproach(const Footprint& a, const VehiclePose& a0,
                                      const VehiclePose& a1, const Footprint& b,
                                      const VehiclePose& b0, const VehiclePose& b1);

struct PairApproach {
  int i{0};
  int j{0};  ///< i < j
  IntervalApproach approach;
};

/// One step of N vehicles: every pair whose footprints may come within `search_radius` over the
/// interval (found with a kd-tree of the swept discs, FindNeighbourPairs), with its closest
/// approach. Pairs not listed stay further apart than search_radius. O(N log N + pairs).
/// @pre the three spans have the same size; search_radius finite and >= 0.
void CalcStepApproaches(std::span<const Footprint> footprints, std::span<const VehiclePose> before,
                        std::span<const VehiclePose> after, double search_radius,
                        std::vector<PairApproach>* out);

/// A vehicle's sampled motion: poses[k] at Tracks::t[k].
struct Track {
  std::string name;
  Footprint footprint;
  std::vector<VehiclePose> poses;
};

struct Tracks {
  std::vector<double> t;  ///< sample times (s), increasing
  std::vector<Track> vehicles;
};

/// @throws ParameterError for no vehicles, no samples, times not increasing or not finite, a
/// track of another length, a non-finite pose or a bad footprint (ValidateFootprint), naming the
/// field ("tracks.vehicles[2].footprint.width = -1: must be finite and >= 0").
void ValidateTracks(const Tracks& tracks);

/// The closest approach of one pair over the whole mission.
struct ClosestApproach {
  int i{0};
  int j{0};
  double distance{0.0};  ///< minimum footprint distance (m), lower bound (see @file)
  double t{0.0};         ///< when (s)
  Vector2<double> p_i{Vector2<double>::Zero()};  ///< centres at t (m)
  Vector2<double> p_j{Vector2<double>::Zero()};
  bool contact{false};
};

/// A stretch of time during which a pair is closer than the safety radius.
struct SeparationViolation {
  int i{0};
  int j{0};
  double t_start{0.0};  ///< start of the first sample interval below the radius (s)
  double t_end{0.0};    ///< end of the last (s)
  double t_min{0.0};    ///< closest approach within the stretch (s)
  double min_distance{0.0};
};

struct SeparationOptions {
  /// Pairs are examined while their footprints may be within this distance (m), >= 0; pairs
  /// that never come this close are counted in pairs_beyond, not listed.
  double search_radius{50.0};
  /// Safety radius (m): stretches with a footprint distance below it are violations. Unset: no
  /// check.
  std::optional<double> min_separation;
  /// Keep every examined pair's distance per interval (for figures; N small).
  bool keep_series{false};
};

struct SeparationReport {
  std::vector<ClosestApproach> pairs;           ///< pairs that came within search_radius, by (i, j)
  long pairs_beyond{0};                         ///< pairs never within search_radius
  std::vector<SeparationViolation> violations;  ///< by t_start
  /// keep_series: series[p][k] is pairs[p]'s distance over interval k (NaN when not examined).
  std::vector<std::vector<double>> series;
  /// Index into pairs of the smallest distance, or -1 when pairs is empty.
  int minimum{-1};
};

/// Continuous-time separation of every pair over the tracks (motion model of @file), one
/// CalcStepApproaches per sample interval. @throws ParameterError (ValidateTracks, or a
/// search_radius or min_separation that is negative or not finite).
SeparationReport CalcMissionSeparation(const Tracks& tracks, const SeparationOptions& options);

/// A ball around each vehicle's target: the certified bound |e| <= radius about centres[k].
struct BallTrack {
  std::string name;
  double radius{0.0};                    ///< m, >= 0
  std::vector<Vector2<double>> centres;  ///< at the tracks' times (m)
};

/// Outcome of the exact ball-separation proof.
struct BallSeparationResult {
  bool passed{false};
  /// Certified lower bound on min over pairs and t of |c_i - c_j| - (r_i + r_j) (m), over the
  /// pairs the neighbour search examined; pairs never examined stay further apart than
  /// `horizon`, so margin <= horizon.
  double margin{0.0};
  double horizon{0.0};
  int margin_i{-1}, margin_j{-1};
  double margin_t{0.0};  ///< start of the interval where the margin is attained (s)
  /// First failure (passed == false): the pair, the interval and the margin there.
  int fail_i{-1}, fail_j{-1};
  double fail_t_start{0.0}, fail_t_end{0.0};
  double fail_margin{0.0};
  long intervals{0};   ///< sample intervals covered
  long predicates{0};  ///< exact predicate evaluations
};

/// Proves with exact predicates (MovingBallsStayApart) that no two balls meet on
/// [t[k_from], t.back()], the centres moving linearly between samples. Candidate pairs per
/// interval come from FindNeighbourPairs with gap `horizon`. Stops at the first failure.
/// @pre balls' centres have t.size() entries; k_from < t.size().
BallSeparationResult CheckBallSeparation(std::span<const double> t,
                                         std::span<const BallTrack> balls, std::size_t k_from,
                                         double horizon);

}  // namespace shoal::geometry
