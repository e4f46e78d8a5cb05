#pragma once
/// @file
/// The geometric primitives of shoal's geometry checks, evaluated with CGAL kernels. CGAL is
/// private to checks/geometry (only exact.cc and neighbours.cc include it): this header takes
/// and returns plain doubles and Eigen vectors.
///
/// Kernels (CGAL 5.5): kInexact is Simple_cartesian<double> (predicates and constructions in
/// doubles, shown here only to compare against), kEpick is Exact_predicates_inexact_
/// constructions_kernel (every predicate exact, constructions such as a distance in doubles),
/// kEpeck is Exact_predicates_exact_constructions_kernel (lazy exact rationals). Points are
/// {I} coordinates [North, East] (m), taken as CGAL's (x, y).

#include <span>

#include "core/math/scalar.h"

namespace shoal::geometry {

enum class KernelKind { kInexact, kEpick, kEpeck };

/// Sign of the orientation of (a, b, c) in [North, East] coordinates: +1 when
/// (b - a) x (c - a) = (b_N - a_N)(c_E - a_E) - (b_E - a_E)(c_N - a_N) > 0, -1 when < 0, 0 when
/// collinear. With kEpick and kEpeck the sign is exact for the given doubles.
int OrientationSign(const Vector2<double>& a, const Vector2<double>& b, const Vector2<double>& c,
                    KernelKind kernel = KernelKind::kEpick);

/// The disambiguation bit of (5.34) (Sec. 5.2.1) with an exact orientation predicate: +1 when
/// p lies on the +yM side of the line from leader 2 (p2) to leader 1 (p1), i.e. to its right
/// (starboard) looking along xM, -1 on the other side, and +1 on the line (both choices give
/// Mp_y = 0 there), as core's CalcDisambiguationSide but never wrong near the line.
int CalcDisambiguationSideExact(const Vector2<double>& p1_I, const Vector2<double>& p2_I,
                                const Vector2<double>& p_I);

/// Squared distance between the points a and b (m^2), computed with the given kernel (kEpeck:
/// exact, then rounded to the nearest double).
double PointSquaredDistance(const Vector2<double>& a, const Vector2<double>& b, KernelKind kernel);

/// Squared distance between the segments [a0, a1] and [b0, b1] (m^2), computed with the
/// given kernel (kEpeck: exact, then rounded to the nearest double).
double SegmentSquaredDistance(const Vector2<double>& a0, const Vector2<double>& a1,
                              const Vector2<double>& b0, const Vector2<double>& b1,
                              KernelKind kernel);

/// Closest approach of a moving point to a convex polygon.
struct SegmentPolygonApproach {
  double distance{0.0};  ///< min over s in [0, 1] of dist(r0 + s (r1 - r0), polygon) (m)
  double s{0.0};         ///< where it is attained; on contact, the first s inside (m)
  bool contact{false};   ///< the segment meets the polygon (closed sets)
};

/// Distance from the segment [r0, r1] to the convex polygon with the given vertices (any
/// order, duplicates allowed; it is their convex hull, which may degenerate to a segment or a
/// point). Hull, containment and intersection are decided with exact predicates (kEpick); the
/// distance is an Epick construction. @pre polygon is not empty.
SegmentPolygonApproach CalcSegmentPolygonApproach(const Vector2<double>& r0,
                                                  const Vector2<double>& r1,
                                                  std::span<const Vector2<double>> polygon);

/// Exact test (kEpeck) for two balls whose centres move linearly, together in time, from a0
/// to a1 and from b0 to b1: true iff the centres stay further apart than ra + rb throughout,
/// i.e. the squared distance from the origin to the segment [b0 - a0, b1 - a1] exceeds
/// (ra + rb)^2, every difference, sum and square computed exactly. @pre ra, rb >= 0.
bool MovingBallsStayApart(const Vector2<double>& a0, const Vector2<double>& a1, double ra,
                          const Vector2<double>& b0, const Vector2<double>& b1, double rb);

/// min over the motion of |b - a| - (ra + rb), from an interval enclosure of the exact squared
/// distance (kEpeck), rounded towards -infinity: a certified lower bound on the margin by
/// which the balls stay apart (negative when they may meet).
double MovingBallsMarginLowerBound(const Vector2<double>& a0, const Vector2<double>& a1, double ra,
                                   const Vector2<double>& b0, const Vector2<double>& b1, double rb);

}  // namespace shoal::geometry
