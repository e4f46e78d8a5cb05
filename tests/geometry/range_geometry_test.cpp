#include "checks/geometry/range_geometry.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

namespace shoal::geometry {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST_CASE("RangeGeometry: intersection angle and GDOP of the range circles", "[geometry][ranges]") {
  const Vector2<double> p1(5, 0), p2(-5, 0);
  // On the perpendicular bisector at 5 m: the circles meet at right angles, GDOP sqrt(2).
  RangeConditioning c = CalcRangeConditioning(p1, p2, Vector2<double>(0, 5));
  REQUIRE(c.angle == Approx(kPi / 2));
  REQUIRE(c.gdop == Approx(std::sqrt(2.0)));
  // S3's ranges targets: 2 m off a 10 m baseline, 2 atan(5/2) = 136.4 deg.
  c = CalcRangeConditioning(p1, p2, Vector2<double>(0, -2));
  REQUIRE(c.angle == Approx(2.0 * std::atan(2.5)));
  REQUIRE(c.gdop == Approx(std::sqrt(2.0) / std::sin(2.0 * std::atan(2.5))));
  // On the line through the leaders (between them or beyond): tangent circles, the fix is lost.
  REQUIRE(CalcRangeConditioning(p1, p2, Vector2<double>(0, 0)).angle == Approx(kPi));
  REQUIRE(CalcRangeConditioning(p1, p2, Vector2<double>(0, 0)).gdop > 1e12);
  REQUIRE(CalcRangeConditioning(p1, p2, Vector2<double>(9, 0)).angle == 0.0);
  REQUIRE(std::isinf(CalcRangeConditioning(p1, p2, Vector2<double>(9, 0)).gdop));
}

TEST_CASE(
    "RangeGeometry: a follower crossing the leaders' line is marked weak there, with the exact bit "
    "flipping",
    "[geometry][ranges]") {
  // Leaders fixed on the North axis; the follower moves East through the midpoint at t = 10 s.
  std::vector<double> t;
  std::vector<Vector2<double>> p1, p2, p;
  for (int k = 0; k <= 200; ++k) {
    t.push_back(0.1 * k);
    p1.emplace_back(5, 0);
    p2.emplace_back(-5, 0);
    p.emplace_back(0, -5 + 0.05 * k);
  }
  const double weak = 15.0 * kPi / 180.0;
  const RangeFollowerGeometry g = AnalyseRangeFollower(t, p1, p2, p, weak);
  REQUIRE(g.weak.size() == 1);
  // min(gamma, pi - gamma) < 15 deg while 2 atan(5/|y|) > 165 deg, i.e. |y| < 5 tan(7.5 deg).
  const double y = 5.0 * std::tan(7.5 * kPi / 180.0);
  REQUIRE(g.weak[0].t_start == Approx(10.0 - y / 0.5).margin(0.1));
  REQUIRE(g.weak[0].t_end == Approx(10.0 + y / 0.5).margin(0.1));
  REQUIRE(g.weak[0].min_angle == Approx(0.0).margin(1e-12));
  REQUIRE(g.weak[0].t_min == Approx(10.0));
  // West of the line (E < 0) is the left of xM (North): -1; East +1; on the line +1.
  REQUIRE(g.side.front() == -1);
  REQUIRE(g.side.back() == 1);
  REQUIRE(g.side[100] == 1);
  REQUIRE(g.side_disagreements == 0);
  // A follower that keeps away from the line has no weak stretch.
  std::vector<Vector2<double>> away(p.size(), Vector2<double>(0, 4));
  REQUIRE(AnalyseRangeFollower(t, p1, p2, away, weak).weak.empty());
}

TEST_CASE("AcousticReach: leaving and re-entering the range are timed between samples",
          "[geometry][acoustic]") {
  // The vehicle moves away at 1 m/s for 20 s, then back: out of a 10 m range for 10 s < t < 30 s,
  // with samples every 0.7 s (neither crossing is a sample).
  std::vector<double> t;
  std::vector<Vector2<double>> gcv, v;
  for (int k = 0; k <= 57; ++k) {
    const double tk = 0.7 * k;
    t.push_back(tk);
    gcv.emplace_back(3, 4);
    v.emplace_back(3 + (tk < 20 ? tk : 40 - tk), 4);
  }
  const ReachResult r = CheckAcousticReach(t, gcv, v, 10.0);
  REQUIRE(r.violations.size() == 1);
  REQUIRE(r.violations[0].t_start == Approx(10.0).epsilon(1e-12));
  REQUIRE(r.violations[0].t_end == Approx(30.0).epsilon(1e-12));
  REQUIRE(r.violations[0].max_distance == Approx(19.7));  // the sample at t = 20.3 s
  REQUIRE(r.max_distance == Approx(19.7));
  // A range it never exceeds: no violation.
  REQUIRE(CheckAcousticReach(t, gcv, v, 25.0).violations.empty());
}

}  // namespace
}  // namespace shoal::geometry
