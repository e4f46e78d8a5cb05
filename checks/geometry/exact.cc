// One of the two translation units that include CGAL (with neighbours.cc): kernels, the
// orientation predicate, segment distances, convex hulls and the exact disc test.
#include "checks/geometry/exact.h"

#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/convex_hull_2.h>
#include <CGAL/squared_distance_2.h>
#include <CGAL/Polygon_2_algorithms.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace shoal::geometry {

namespace {

using Inexact = CGAL::Simple_cartesian<double>;
using Epick = CGAL::Exact_predicates_inexact_constructions_kernel;
using Epeck = CGAL::Exact_predicates_exact_constructions_kernel;

template <typename K>
typename K::Point_2 ToPoint(const Vector2<double>& p) {
  return typename K::Point_2(p(0), p(1));
}

template <typename K>
int Orientation(const Vector2<double>& a, const Vector2<double>& b, const Vector2<double>& c) {
  const CGAL::Orientation o = CGAL::orientation(ToPoint<K>(a), ToPoint<K>(b), ToPoint<K>(c));
  return o == CGAL::LEFT_TURN ? 1 : (o == CGAL::RIGHT_TURN ? -1 : 0);
}

template <typename K>
double SquaredDistance(const Vector2<double>& a0, const Vector2<double>& a1,
                       const Vector2<double>& b0, const Vector2<double>& b1) {
  const typename K::Segment_2 a(ToPoint<K>(a0), ToPoint<K>(a1));
  const typename K::Segment_2 b(ToPoint<K>(b0), ToPoint<K>(b1));
  return CGAL::to_double(CGAL::squared_distance(a, b));
}

template <typename K>
double PointDistance2(const Vector2<double>& a, const Vector2<double>& b) {
  return CGAL::to_double(CGAL::squared_distance(ToPoint<K>(a), ToPoint<K>(b)));
}

// Parameters (s, u) in [0, 1]^2 of the closest points of [p0, p1] and [q0, q1], in doubles
// (Ericson, Real-Time Collision Detection, 5.1.9). Used only to place the closest approach in
// time; the distance itself comes from CGAL.
double ClosestParameter(const Vector2<double>& p0, const Vector2<double>& p1,
                        const Vector2<double>& q0, const Vector2<double>& q1) {
  const Vector2<double> d1 = p1 - p0;
  const Vector2<double> d2 = q1 - q0;
  const Vector2<double> r = p0 - q0;
  const double a = d1.squaredNorm();
  const double e = d2.squaredNorm();
  const double f = d2.dot(r);
  constexpr double kTiny = 1e-300;
  if (a <= kTiny) return 0.0;
  const double c = d1.dot(r);
  if (e <= kTiny) return std::clamp(-c / a, 0.0, 1.0);
  const double b = d1.dot(d2);
  const double denom = a * e - b * b;
  double s = denom > kTiny ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
  double u = (b * s + f) / e;
  if (u < 0.0) {
    s = std::clamp(-c / a, 0.0, 1.0);
  } else if (u > 1.0) {
    s = std::clamp((b - c) / a, 0.0, 1.0);
  }
  return s;
}

// First s in [0, 1] at which r0 + s (r1 - r0) lies in the convex polygon (counter-clockwise
// hull), by clipping against its half-planes in doubles (Cyrus-Beck). Only called when the
// exact predicates found contact, so a value always exists up to rounding.
double FirstParameterInside(const Vector2<double>& r0, const Vector2<double>& r1,
                            const std::vector<Vector2<double>>& hull) {
  double enter = 0.0;
  const Vector2<double> d = r1 - r0;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Vector2<double>& a = hull[i];
    const Vector2<double>& b = hull[(i + 1) % hull.size()];
    const Vector2<double> edge = b - a;
    // Inside is to the left of a counter-clockwise edge: cross(edge, x - a) >= 0.
    const double at0 = edge(0) * (r0(1) - a(1)) - edge(1) * (r0(0) - a(0));
    const double rate = edge(0) * d(1) - edge(1) * d(0);
    if (at0 < 0.0 && rate > 0.0) enter = std::max(enter, -at0 / rate);
  }
  return std::clamp(enter, 0.0, 1.0);
}

}  // namespace

int OrientationSign(const Vector2<double>& a, const Vector2<double>& b, const Vector2<double>& c,
                    KernelKind kernel) {
  switch (kernel) {
    case KernelKind::kInexact:
      return Orientation<Inexact>(a, b, c);
    case KernelKind::kEpick:
      return Orientation<Epick>(a, b, c);
    case KernelKind::kEpeck:
      return Orientation<Epeck>(a, b, c);
  }
  return 0;
}

int CalcDisambiguationSideExact(const Vector2<double>& p1_I, const Vector2<double>& p2_I,
                                const Vector2<double>& p_I) {
  // (p1 - p2) x (p - p2) > 0: p is to the right of xM in NED, the +yM side of (5.34).
  return Orientation<Epick>(p2_I, p1_I, p_I) >= 0 ? 1 : -1;
}

double PointSquaredDistance(const Vector2<double>& a, const Vector2<double>& b, KernelKind kernel) {
  switch (kernel) {
    case KernelKind::kInexact:
      return PointDistance2<Inexact>(a, b);
    case KernelKind::kEpick:
      return PointDistance2<Epick>(a, b);
    case KernelKind::kEpeck:
      return PointDistance2<Epeck>(a, b);
  }
  return std::numeric_limits<double>::quiet_NaN();
}

double SegmentSquaredDistance(const Vector2<double>& a0, const Vector2<double>& a1,
                              const Vector2<double>& b0, const Vector2<double>& b1,
                              KernelKind kernel) {
  switch (kernel) {
    case KernelKind::kInexact:
      return SquaredDistance<Inexact>(a0, a1, b0, b1);
    case KernelKind::kEpick:
      return SquaredDistance<Epick>(a0, a1, b0, b1);
    case KernelKind::kEpeck:
      return SquaredDistance<Epeck>(a0, a1, b0, b1);
  }
  return std::numeric_limits<double>::quiet_NaN();
}

SegmentPolygonApproach CalcSegmentPolygonApproach(const Vector2<double>& r0,
                                                  const Vector2<double>& r1,
                                                  std::span<const Vector2<double>> polygon) {
  using Point = Epick::Point_2;
  using Segment = Epick::Segment_2;
  std::vector<Point> points;
  points.reserve(polygon.size());
  for (const Vector2<double>& p : polygon) points.push_back(ToPoint<Epick>(p));
  std::vector<Point> hull_points;
  CGAL::convex_hull_2(points.begin(), points.end(), std::back_inserter(hull_points));
  std::vector<Vector2<double>> hull;
  hull.reserve(hull_points.size());
  for (const Point& p : hull_points) hull.emplace_back(p.x(), p.y());

  const Point a = ToPoint<Epick>(r0);
  const Point b = ToPoint<Epick>(r1);
  const bool moving = a != b;
  SegmentPolygonApproach out;

  // Contact: an end inside the hull (exact bounded-side test), or the motion crosses an edge.
  bool contact = false;
  if (hull_points.size() >= 3) {
    for (const Point& end : {a, b}) {
      if (CGAL::bounded_side_2(hull_points.begin(), hull_points.end(), end, Epick()) !=
          CGAL::ON_UNBOUNDED_SIDE) {
        contact = true;
      }
    }
  }
  double best = std::numeric_limits<double>::infinity();
  double best_s = 0.0;
  // A point or a segment has one "edge" (from vertex 0 to vertex (0 + 1) % size).
  const std::size_t edges = hull_points.size() <= 2 ? 1 : hull_points.size();
  for (std::size_t i = 0; i < edges; ++i) {
    const Point& e0 = hull_points[i];
    const Point& e1 = hull_points[(i + 1) % hull_points.size()];
    const Vector2<double>& h0 = hull[i];
    const Vector2<double>& h1 = hull[(i + 1) % hull.size()];
    double d2 = 0.0;
    if (moving) {
      const Segment motion(a, b);
      if (e0 == e1) {
        if (CGAL::do_intersect(motion, e0)) contact = true;
        d2 = CGAL::squared_distance(motion, e0);
      } else {
        const Segment edge(e0, e1);
        if (CGAL::do_intersect(motion, edge)) contact = true;
        d2 = CGAL::squared_distance(motion, edge);
      }
    } else {
      if (e0 == e1) {
        if (a == e0) contact = true;
        d2 = CGAL::squared_distance(a, e0);
      } else {
        const Segment edge(e0, e1);
        if (edge.has_on(a)) contact = true;
        d2 = CGAL::squared_distance(a, edge);
      }
    }
    if (d2 < best) {
      best = d2;
      best_s = moving ? ClosestParameter(r0, r1, h0, h1) : 0.0;
    }
  }
  out.contact = contact;
  if (contact) {
    out.distance = 0.0;
    out.s = (!moving || hull.size() < 3) ? best_s : FirstParameterInside(r0, r1, hull);
  } else {
    out.distance = std::sqrt(best);
    out.s = best_s;
  }
  return out;
}

namespace {

// Exact squared distance from the origin to the relative motion [b0 - a0, b1 - a1], and the
// exact (ra + rb)^2.
std::pair<Epeck::FT, Epeck::FT> RelativeMotion(const Vector2<double>& a0, const Vector2<double>& a1,
                                               double ra, const Vector2<double>& b0,
                                               const Vector2<double>& b1, double rb) {
  const Epeck::Point_2 origin(0, 0);
  const Epeck::Point_2 r0 = origin + (ToPoint<Epeck>(b0) - ToPoint<Epeck>(a0));
  const Epeck::Point_2 r1 = origin + (ToPoint<Epeck>(b1) - ToPoint<Epeck>(a1));
  const Epeck::FT d2 = r0 == r1 ? CGAL::squared_distance(origin, r0)
                                : CGAL::squared_distance(origin, Epeck::Segment_2(r0, r1));
  const Epeck::FT sum = Epeck::FT(ra) + Epeck::FT(rb);
  return {d2, sum * sum};
}

}  // namespace

bool MovingBallsStayApart(const Vector2<double>& a0, const Vector2<double>& a1, double ra,
                          const Vector2<double>& b0, const Vector2<double>& b1, double rb) {
  const auto [d2, r2] = RelativeMotion(a0, a1, ra, b0, b1, rb);
  return d2 > r2;
}

double MovingBallsMarginLowerBound(const Vector2<double>& a0, const Vector2<double>& a1, double ra,
                                   const Vector2<double>& b0, const Vector2<double>& b1,
                                   double rb) {
  const auto [d2, r2] = RelativeMotion(a0, a1, ra, b0, b1, rb);
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // sqrt is correctly rounded: one step down from the sqrt of the enclosure's lower end is a
  // lower bound on the distance, one step up from the sqrt of the radius' upper end an upper
  // bound on ra + rb, and one step down after the subtraction keeps the difference a lower bound.
  const double distance_lo =
      std::nextafter(std::sqrt(std::max(CGAL::to_interval(d2).first, 0.0)), -kInf);
  const double radius_hi = std::nextafter(std::sqrt(CGAL::to_interval(r2).second), kInf);
  return std::nextafter(distance_lo - radius_hi, -kInf);
}

}  // namespace shoal::geometry
