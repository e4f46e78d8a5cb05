#include "checks/geometry/exact.h"

#include <gmp.h>
#include <rapidcheck/catch.h>

#include <catch2/catch.hpp>
#include <cmath>

#include "core/guidance/range_only.h"

namespace shoal::geometry {
namespace {

rc::Gen<double> GenReal(double lo, double hi) {
  return rc::gen::map(rc::gen::inRange(0, 1000001),
                      [lo, hi](int k) { return lo + (hi - lo) * (k / 1000000.0); });
}

// Sign of (b - a) x (c - a) in exact rational arithmetic (GMP), independent of CGAL.
int ExactOrientation(const Vector2<double>& a, const Vector2<double>& b, const Vector2<double>& c) {
  mpq_t v[6], l, r;
  const double in[6] = {a(0), a(1), b(0), b(1), c(0), c(1)};
  for (int i = 0; i < 6; ++i) mpq_init(v[i]), mpq_set_d(v[i], in[i]);
  mpq_init(l);
  mpq_init(r);
  mpq_sub(v[2], v[2], v[0]);  // b - a
  mpq_sub(v[3], v[3], v[1]);
  mpq_sub(v[4], v[4], v[0]);  // c - a
  mpq_sub(v[5], v[5], v[1]);
  mpq_mul(l, v[2], v[5]);
  mpq_mul(r, v[3], v[4]);
  const int sign = mpq_cmp(l, r);
  for (int i = 0; i < 6; ++i) mpq_clear(v[i]);
  mpq_clear(l);
  mpq_clear(r);
  return sign > 0 ? 1 : (sign < 0 ? -1 : 0);
}

TEST_CASE(
    "Exact: the near-collinear segments of CGAL issue 4189 get their distance from every kernel",
    "[geometry][exact]") {
  // The two segments of https://github.com/CGAL/cgal/issues/4189: almost collinear, clearly
  // apart when drawn; Simple_cartesian<double> reported 0 before CGAL PR 4198 (CGAL 5.1). With
  // Debian's CGAL 5.5.1 all three kernels agree: kept as a regression check of the kernels this
  // library relies on. The case where the inexact kernel is still wrong is the next test.
  const Vector2<double> a0(-4.0380854964382, -1.9947196614192),
      a1(10.43442091460618, -0.5886833953492263);
  const Vector2<double> b0(-11.5138934277993, -2.721011070186227),
      b1(-8.822747585009402, -2.459560251317805);
  const double exact = SegmentSquaredDistance(a0, a1, b0, b1, KernelKind::kEpeck);
  // The closest points are b1 and a0 (b lies before a along the common direction).
  REQUIRE(exact == Approx((a0 - b1).squaredNorm()).epsilon(1e-12));
  REQUIRE(exact > 23.0);
  REQUIRE(SegmentSquaredDistance(a0, a1, b0, b1, KernelKind::kEpick) ==
          Approx(exact).epsilon(1e-12));
  REQUIRE(SegmentSquaredDistance(a0, a1, b0, b1, KernelKind::kInexact) ==
          Approx(exact).epsilon(1e-12));
}

TEST_CASE(
    "Exact: the orientation predicate near a line, where double arithmetic gets the side wrong",
    "[geometry][exact]") {
  // Kettner et al., "Classroom examples of robustness problems in geometric computations": points
  // p + (i, j) ulp near the line through q = (12, 12) and r = (24, 24). Epick and Epeck agree with
  // exact rationals everywhere; the plain double determinant (Simple_cartesian) and core's double
  // CalcDisambiguationSide do not.
  const Vector2<double> q(12.0, 12.0), r(24.0, 24.0);
  const double base = 0.5;
  int inexact_wrong = 0, core_wrong = 0, points = 0;
  for (int i = 0; i < 256; ++i) {
    for (int j = 0; j < 256; ++j) {
      const Vector2<double> p(base + i * std::ldexp(1.0, -53), base + j * std::ldexp(1.0, -53));
      const int truth = ExactOrientation(p, q, r);
      REQUIRE(OrientationSign(p, q, r, KernelKind::kEpick) == truth);
      REQUIRE(OrientationSign(p, q, r, KernelKind::kEpeck) == truth);
      inexact_wrong += OrientationSign(p, q, r, KernelKind::kInexact) != truth;
      // The bit: +1 on the +yM side of the line from leader 2 to leader 1, +1 on the line.
      const int bit_truth = ExactOrientation(r, q, p) >= 0 ? 1 : -1;
      REQUIRE(CalcDisambiguationSideExact(q, r, p) == bit_truth);
      core_wrong += CalcDisambiguationSide(q, r, p) != bit_truth;
      ++points;
    }
  }
  INFO(inexact_wrong << " of " << points << " inexact orientations wrong, " << core_wrong
                     << " double bits wrong");
  REQUIRE(inexact_wrong > 0);
  REQUIRE(core_wrong > 0);
}

TEST_CASE(
    "Exact: the disambiguation bit agrees with the sign convention of (5.34) for random geometries",
    "[geometry][exact][ranges]") {
  rc::prop("localising with the exact bit recovers the follower; the other bit its mirror image",
           [] {
             const Vector2<double> p1(*GenReal(-50, 50), *GenReal(-50, 50));
             const double psi = *GenReal(-3.14159, 3.14159), d = *GenReal(1, 30);
             const Vector2<double> p2 = p1 - d * Vector2<double>(std::cos(psi), std::sin(psi));
             const Vector2<double> p(*GenReal(-60, 60), *GenReal(-60, 60));
             const int side = CalcDisambiguationSideExact(p1, p2, p);
             const MobileFrame frame = CalcMobileFrame(p1, p2);
             const double d1 = (p - p1).norm(), d2 = (p - p2).norm();
             const Localisation loc = LocaliseFromRanges(frame.d, d1, d2, side);
             // Near the baseline the ranges can break the triangle inequality by rounding
             // (kProjected).
             RC_PRE(loc.status == LocalisationStatus::kOk);
             const Vector2<double> back = frame.pM_I + Rotation(frame.psi_M) * loc.Mp;
             RC_ASSERT((back - p).norm() <= 1e-6 * (1.0 + d1 + d2));
             // (5.34): Mp_y has the sign of the bit (+yM is to the right of xM, from leader 2 to
             // leader 1).
             const Vector2<double> Mp_true = Rotation(frame.psi_M).transpose() * (p - frame.pM_I);
             if (std::abs(Mp_true(1)) > 1e-6) {
               RC_ASSERT((Mp_true(1) > 0.0) == (side > 0));
               const Localisation wrong = LocaliseFromRanges(frame.d, d1, d2, -side);
               const Vector2<double> mirror = frame.pM_I + Rotation(frame.psi_M) * wrong.Mp;
               RC_ASSERT((mirror - p).norm() >= 1.9 * std::abs(Mp_true(1)) - 1e-6);
             }
           });
}

TEST_CASE("Exact: moving balls are apart exactly when the relative motion clears their radii",
          "[geometry][exact][certified]") {
  // Relative motion from (-10, 3) to (10, 3): closest at distance 3 from the origin.
  const Vector2<double> a0(0, 0), a1(1, 1), b0(-10, 3), b1(11, 4);
  REQUIRE(MovingBallsStayApart(a0, a1, 1.0, b0, b1, 1.999999));
  REQUIRE_FALSE(MovingBallsStayApart(a0, a1, 1.0, b0, b1, 2.0));  // touching is not apart
  REQUIRE(MovingBallsMarginLowerBound(a0, a1, 1.0, b0, b1, 1.5) <= 0.5);
  REQUIRE(MovingBallsMarginLowerBound(a0, a1, 1.0, b0, b1, 1.5) == Approx(0.5).epsilon(1e-14));
  // 0.1 + 0.2 is not 0.3 in doubles, but the sum is exact here: a segment at exactly 0.3 from
  // the origin is not clear of balls of radii 0.1 and 0.2 (their exact sum exceeds 0.3 as read).
  const Vector2<double> c0(-1, 0.3), c1(1, 0.3), o(0, 0);
  const bool apart = MovingBallsStayApart(o, o, 0.1, c0, c1, 0.2);
  // Exact: 0.3 (the double) vs 0.1 + 0.2 (the doubles, summed exactly).
  mpq_t x, y, s;
  mpq_init(x), mpq_init(y), mpq_init(s);
  mpq_set_d(x, 0.1), mpq_set_d(y, 0.2), mpq_add(s, x, y), mpq_set_d(x, 0.3);
  REQUIRE(apart == (mpq_cmp(x, s) > 0));
  mpq_clear(x), mpq_clear(y), mpq_clear(s);
  REQUIRE(MovingBallsMarginLowerBound(o, o, 0.1, c0, c1, 0.2) <= 0.0);
}

TEST_CASE("Exact: segment to polygon approach, contact and first contact", "[geometry][exact]") {
  const std::vector<Vector2<double>> square = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
  SegmentPolygonApproach a = CalcSegmentPolygonApproach({-5, 3}, {5, 3}, square);
  REQUIRE_FALSE(a.contact);
  REQUIRE(a.distance == Approx(2.0));
  a = CalcSegmentPolygonApproach({-5, 0}, {5, 0}, square);
  REQUIRE(a.contact);
  REQUIRE(a.distance == 0.0);
  REQUIRE(a.s == Approx(0.4));                                     // enters at x = -1
  a = CalcSegmentPolygonApproach({0.5, 0.5}, {0.5, 0.5}, square);  // resting inside
  REQUIRE(a.contact);
  // A degenerate polygon (one point): the distance from the point to the segment.
  a = CalcSegmentPolygonApproach({-5, 2}, {5, 2}, std::vector<Vector2<double>>{{1, 0}});
  REQUIRE(a.distance == Approx(2.0));
  REQUIRE(a.s == Approx(0.6));
}

}  // namespace
}  // namespace shoal::geometry
