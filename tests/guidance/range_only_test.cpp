#include "core/guidance/range_only.h"

#include <rapidcheck/catch.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "tests/common/allocation_counter.h"
#include "tests/common/test_helpers.h"

namespace shoal {
namespace {

rc::Gen<double> GenReal(double lo, double hi) {
  return rc::gen::map(rc::gen::inRange(0, 1000001),
                      [lo, hi](int k) { return lo + (hi - lo) * (k / 1000000.0); });
}

Vector2<double> GenPoint(double half_width) {
  return Vector2<double>(*GenReal(-half_width, half_width), *GenReal(-half_width, half_width));
}

TEST_CASE("RangeOnly: {M} has leader 1 at (d/2, 0) and yM to the right of xM (NED)",
          "[core][guidance][ranges]") {
  // Leaders on a North-pointing line: xM = North, so yM = R(0)[0, 1] = East (starboard).
  const Vector2<double> p1(10.0, 0.0), p2(0.0, 0.0), follower(5.0, 3.0);
  const MobileFrame frame = CalcMobileFrame(p1, p2);
  REQUIRE(frame.psi_M == 0.0);
  REQUIRE(frame.d == 10.0);
  REQUIRE(frame.pM_I == Vector2<double>(5.0, 0.0));
  REQUIRE(CalcDisambiguationSide(p1, p2, follower) == 1);
  REQUIRE(CalcDisambiguationSide(p1, p2, Vector2<double>(5.0, -3.0)) == -1);
  REQUIRE(CalcDisambiguationSide(p1, p2, Vector2<double>(20.0, 0.0)) == 1);  // on the line
  // Heading East (psi_M = pi/2): the right is South.
  REQUIRE(CalcDisambiguationSide(Vector2<double>(0.0, 10.0), Vector2<double>(0.0, 0.0),
                                 Vector2<double>(-2.0, 5.0)) == 1);
  const Localisation loc = LocaliseFromRanges(10.0, std::hypot(5.0, 3.0), std::hypot(5.0, 3.0), 1);
  REQUIRE(loc.status == LocalisationStatus::kOk);
  REQUIRE(loc.Mp(0) == Approx(0.0).margin(1e-14));
  REQUIRE(loc.Mp(1) == Approx(3.0));
}

TEST_CASE("RangeOnly: the sign of (5.33) puts a follower nearer leader 1 at Mp_x > 0",
          "[core][guidance][ranges]") {
  // Mp1 = [d/2, 0]: (x - d/2)^2 - (x + d/2)^2 = -2 d x = d1^2 - d2^2, so
  // x = -(d1^2 - d2^2) / (2 d), as EQUATIONS.md and the thesis state.
  const Localisation near_1 = LocaliseFromRanges(10.0, 4.0, 8.0, 1);
  REQUIRE(near_1.status == LocalisationStatus::kOk);
  REQUIRE(near_1.Mp(0) == Approx(-(16.0 - 64.0) / 20.0));
  REQUIRE(near_1.Mp(0) > 0.0);
  REQUIRE((near_1.Mp - Vector2<double>(5.0, 0.0)).norm() == Approx(4.0));
  REQUIRE((near_1.Mp - Vector2<double>(-5.0, 0.0)).norm() == Approx(8.0));
  REQUIRE(near_1.Mp(1) > 0.0);
  REQUIRE(LocaliseFromRanges(10.0, 4.0, 8.0, -1).Mp(1) == Approx(-near_1.Mp(1)));
}

TEST_CASE("RangeOnly: random leaders and follower -> ranges -> LocaliseFromRanges recovers Mp",
          "[core][guidance][ranges]") {
  rc::prop("round trip to 1e-9, both sides", [] {
    const Vector2<double> p1 = GenPoint(100.0), p2 = GenPoint(100.0), p = GenPoint(100.0);
    const MobileFrame frame = CalcMobileFrame(p1, p2);
    RC_PRE(frame.d > 1.0);
    const Vector2<double> Mp_true = Rotation(frame.psi_M).transpose() * (p - frame.pM_I);  // (5.36)
    RC_PRE(std::abs(Mp_true(1)) > 0.1);  // (5.34) is ill-conditioned on the leaders' line
    // The leaders sit where {M} says.
    RC_ASSERT(
        (Rotation(frame.psi_M).transpose() * (p1 - frame.pM_I) - Vector2<double>(frame.d / 2, 0.0))
            .norm() < 1e-12);
    const int side = CalcDisambiguationSide(p1, p2, p);
    RC_ASSERT(side == (Mp_true(1) > 0.0 ? 1 : -1));
    const Localisation loc = LocaliseFromRanges(frame.d, (p - p1).norm(), (p - p2).norm(), side);
    RC_ASSERT(loc.status == LocalisationStatus::kOk);
    RC_ASSERT(loc.violation == 0.0);
    RC_ASSERT((loc.Mp - Mp_true).norm() < 1e-9);
    // The wrong bit gives the mirror image.
    const Localisation mirror =
        LocaliseFromRanges(frame.d, (p - p1).norm(), (p - p2).norm(), -side);
    RC_ASSERT((mirror.Mp - Vector2<double>(Mp_true(0), -Mp_true(1))).norm() < 1e-9);
  });
}

TEST_CASE("RangeOnly: noisy ranges that break the triangle inequality are projected, finite",
          "[core][guidance][ranges]") {
  rc::prop("kProjected, Mp_y = 0, both range residuals = violation / 2", [] {
    const double d = *GenReal(1.0, 100.0);
    const Vector2<double> Mp1(d / 2.0, 0.0), Mp2(-d / 2.0, 0.0);
    // A follower near the leaders' line, with range noise up to 2 m.
    const Vector2<double> Mp(*GenReal(-2.0 * d, 2.0 * d), *GenReal(-0.5, 0.5));
    const double d1 = std::max(0.0, (Mp - Mp1).norm() + *GenReal(-2.0, 2.0));
    const double d2 = std::max(0.0, (Mp - Mp2).norm() + *GenReal(-2.0, 2.0));
    const double violation = std::max({0.0, d - d1 - d2, std::abs(d1 - d2) - d});
    const int side = *rc::gen::element(1, -1);
    const Localisation loc = LocaliseFromRanges(d, d1, d2, side);
    RC_ASSERT(loc.Mp.allFinite());
    if (violation > 0.0) {
      RC_ASSERT(loc.status == LocalisationStatus::kProjected);
      RC_ASSERT(loc.violation == Approx(violation).margin(1e-12));
      RC_ASSERT(loc.Mp(1) == 0.0);
      RC_ASSERT(std::abs(std::abs((loc.Mp - Mp1).norm() - d1) - violation / 2.0) < 1e-9);
      RC_ASSERT(std::abs(std::abs((loc.Mp - Mp2).norm() - d2) - violation / 2.0) < 1e-9);
    } else {
      RC_ASSERT(loc.status == LocalisationStatus::kOk);
      RC_ASSERT(std::abs((loc.Mp - Mp1).norm() - d1) < 1e-6);
      RC_ASSERT(std::abs((loc.Mp - Mp2).norm() - d2) < 1e-6);
    }
  });
  // Each of the three ways to break it, and continuity with (5.33) at the boundary.
  const Localisation apart = LocaliseFromRanges(10.0, 3.0, 4.0, 1);
  REQUIRE(apart.status == LocalisationStatus::kProjected);
  REQUIRE(apart.violation == Approx(3.0));
  REQUIRE(apart.Mp == Vector2<double>(0.5, 0.0));
  const Localisation beyond_2 = LocaliseFromRanges(10.0, 13.0, 2.0, -1);
  REQUIRE(beyond_2.status == LocalisationStatus::kProjected);
  REQUIRE(beyond_2.Mp == Vector2<double>(-7.5, 0.0));
  const Localisation beyond_1 = LocaliseFromRanges(10.0, 2.0, 13.0, 1);
  REQUIRE(beyond_1.Mp == Vector2<double>(7.5, 0.0));
  const Localisation touching = LocaliseFromRanges(10.0, 4.0, 6.0, 1);
  REQUIRE(touching.status == LocalisationStatus::kOk);
  REQUIRE(touching.Mp(0) == Approx(1.0));
  REQUIRE(touching.Mp(1) == 0.0);
  const Localisation just_apart = LocaliseFromRanges(10.0, 4.0, 6.0 - 1e-9, 1);
  REQUIRE(just_apart.status == LocalisationStatus::kProjected);
  REQUIRE((just_apart.Mp - touching.Mp).norm() < 1e-9);
}

TEST_CASE("RangeOnly: a baseline below min_baseline (d -> 0) is degenerate, finite",
          "[core][guidance][ranges]") {
  for (const double d : {0.4, 1e-3, 1e-12, 1e-300, 0.0}) {
    const Localisation loc = LocaliseFromRanges(d, 7.0, 7.2, -1);
    REQUIRE(loc.status == LocalisationStatus::kDegenerate);
    REQUIRE(loc.Mp.allFinite());
    REQUIRE(loc.Mp == Vector2<double>(0.0, -7.1));
    REQUIRE(loc.violation == Approx(0.5 - d));
  }
  // min_baseline = 0 still refuses d = 0 (no division by zero).
  const Localisation zero = LocaliseFromRanges(0.0, 3.0, 3.0, 1, 0.0);
  REQUIRE(zero.status == LocalisationStatus::kDegenerate);
  REQUIRE(zero.Mp == Vector2<double>(0.0, 3.0));
  REQUIRE(LocaliseFromRanges(0.4, 3.0, 3.1, 1, 0.1).status == LocalisationStatus::kOk);
}

TEST_CASE("RangeOnly: negative or non-finite ranges and a bad side are invalid, finite",
          "[core][guidance][ranges]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct Case {
    double d, d1, d2;
    int side;
    double min_baseline;
  };
  const Case cases[] = {{10.0, -1.0, 5.0, 1, 0.5}, {10.0, 5.0, -0.1, 1, 0.5},
                        {-10.0, 5.0, 5.0, 1, 0.5}, {10.0, nan, 5.0, 1, 0.5},
                        {10.0, 5.0, inf, -1, 0.5}, {nan, 5.0, 5.0, 1, 0.5},
                        {10.0, 6.0, 6.0, 0, 0.5},  {10.0, 6.0, 6.0, 2, 0.5},
                        {10.0, 6.0, 6.0, 1, nan},  {10.0, 6.0, 6.0, 1, -1.0}};
  for (const Case& c : cases) {
    const Localisation loc = LocaliseFromRanges(c.d, c.d1, c.d2, c.side, c.min_baseline);
    REQUIRE(loc.status == LocalisationStatus::kInvalid);
    REQUIRE(loc.Mp == Vector2<double>::Zero());
    REQUIRE(loc.violation == 0.0);
  }
  REQUIRE(LocalisationStatusName(LocalisationStatus::kInvalid) == "invalid");
  REQUIRE(LocalisationStatusName(LocalisationStatus::kProjected) == "projected");
  // Overflowing ranges: still never NaN.
  const Localisation huge = LocaliseFromRanges(1e300, 1e300, 1e300, 1);
  REQUIRE(huge.Mp.allFinite());
}

TEST_CASE("RangeOnly: AutoDiff derivatives of CalcRangeLocalisation match central differences",
          "[core][guidance][ranges]") {
  rc::prop("d Mp / d (d, d1, d2)", [] {
    const double d = *GenReal(2.0, 50.0);
    const Vector2<double> Mp(*GenReal(-40.0, 40.0), *GenReal(1.0, 40.0));
    const double d1 = (Mp - Vector2<double>(d / 2, 0.0)).norm();
    const double d2 = (Mp + Vector2<double>(d / 2, 0.0)).norm();
    const int side = *rc::gen::element(1, -1);
    Eigen::VectorXd x0(3);
    x0 << d, d1, d2;
    auto f = [side](const Eigen::VectorXd& v) -> Eigen::VectorXd {
      return CalcRangeLocalisation<double>(v(0), v(1), v(2), side);
    };
    const Eigen::MatrixXd numeric = testing::CentralDifferenceJacobian(f, x0, 1e-6);
    const auto ad = testing::MakeAutoDiffVariables(x0);
    const Eigen::Matrix<AutoDiffXd, Eigen::Dynamic, 1> out =
        CalcRangeLocalisation<AutoDiffXd>(ad(0), ad(1), ad(2), side);
    const Eigen::MatrixXd jac = testing::AutoDiffJacobian(out, 3);
    RC_ASSERT((jac - numeric).cwiseAbs().maxCoeff() < 1e-5 * (1.0 + jac.cwiseAbs().maxCoeff()));
    RC_ASSERT(std::abs(out(0).value() - f(x0)(0)) < 1e-12);
    // Analytic: d Mp_x / d d1 = -d1 / d.
    RC_ASSERT(std::abs(jac(0, 1) + d1 / d) < 1e-9);
    // A constant baseline (empty derivatives) with variable ranges.
    const AutoDiffXd d_const(d);
    const auto ad2 = testing::MakeAutoDiffVariables(x0.tail<2>());
    const Eigen::Matrix<AutoDiffXd, Eigen::Dynamic, 1> out2 =
        CalcRangeLocalisation<AutoDiffXd>(d_const, ad2(0), ad2(1), side);
    RC_ASSERT((testing::AutoDiffJacobian(out2, 2) - numeric.rightCols<2>()).cwiseAbs().maxCoeff() <
              1e-5 * (1.0 + jac.cwiseAbs().maxCoeff()));
  });
}

TEST_CASE("RangeOnly: CalcRangeOnlyError is R(psi)^T (p - pd) with p, pd from (5.35)-(5.36)",
          "[core][guidance][ranges]") {
  rc::prop("(5.37)", [] {
    const Vector2<double> pM = GenPoint(100.0), Mp = GenPoint(30.0), Mpd = GenPoint(30.0);
    const double psi_M = *GenReal(-4.0, 4.0), psi = *GenReal(-4.0, 4.0);
    const Vector2<double> p = pM + Rotation(psi_M) * Mp;    // (5.36)
    const Vector2<double> pd = pM + Rotation(psi_M) * Mpd;  // (5.35)
    const Vector2<double> expected = Rotation(psi).transpose() * (p - pd);
    RC_ASSERT((CalcRangeOnlyError<double>(Mp, Mpd, psi_M, psi) - expected).norm() < 1e-9);
  });
  // AutoDiff: d e / d psi = -S(1) e (derivative of R(psi_M - psi)).
  const Vector2<double> Mp(3.0, -2.0), Mpd(-1.0, 4.0);
  const AutoDiffXd psi(0.4, Eigen::VectorXd::Ones(1));
  const Vector2<AutoDiffXd> e = CalcRangeOnlyError<AutoDiffXd>(
      Mp.cast<AutoDiffXd>(), Mpd.cast<AutoDiffXd>(), AutoDiffXd(1.1), psi);
  const Vector2<double> e_val(e(0).value(), e(1).value());
  const Vector2<double> expected_rate = -(Skew(1.0) * e_val);
  REQUIRE(testing::Partial(e(0), 0) == Approx(expected_rate(0)));
  REQUIRE(testing::Partial(e(1), 0) == Approx(expected_rate(1)));
}

TEST_CASE("RangeOnly: CalcRangeOnlyTargetVelocity is the time derivative of (5.35)",
          "[core][guidance][ranges]") {
  rc::prop("(5.38) = d/dt (pM + R(psi_M) Mpd)", [] {
    const Vector2<double> pM = GenPoint(100.0), pM_dot = GenPoint(2.0), Mpd = GenPoint(30.0);
    const double psi_M = *GenReal(-4.0, 4.0), psi_M_dot = *GenReal(-0.5, 0.5);
    // Functions of time t at t = 0, seeded with their rates (one partial, d/dt).
    auto at_rate = [](double value, double rate) {
      return AutoDiffXd(value, Eigen::VectorXd::Constant(1, rate));
    };
    const Vector2<AutoDiffXd> pM_t(at_rate(pM(0), pM_dot(0)), at_rate(pM(1), pM_dot(1)));
    const AutoDiffXd psi_t = at_rate(psi_M, psi_M_dot);
    const Vector2<AutoDiffXd> pd_t = pM_t + Rotation(psi_t) * Mpd.cast<AutoDiffXd>();
    const Vector2<double> rate(testing::Partial(pd_t(0), 0), testing::Partial(pd_t(1), 0));
    const Vector2<double> pd_dot =
        CalcRangeOnlyTargetVelocity<double>(pM_dot, psi_M, psi_M_dot, Mpd);
    RC_ASSERT((pd_dot - rate).norm() < 1e-12);
  });
}

TEST_CASE("RangeOnly: LocaliseFromRanges and CalcRangeOnlyError allocate nothing",
          "[core][guidance][ranges][alloc]") {
  if (!testing::AllocationCountingAvailable()) {
    WARN("allocation counting is unavailable in this build (sanitizer); skipped");
    return;
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  double checksum = 0.0;
  testing::AllocationCounter counter;
  for (int k = 0; k < 1000; ++k) {
    const double d = (k % 10 == 0) ? 0.1 : 20.0;
    const double d1 = (k % 13 == 0) ? nan : 10.0 + 0.01 * k;
    const Localisation loc = LocaliseFromRanges(d, d1, 15.0 - 0.005 * k, k % 2 == 0 ? 1 : -1);
    const Vector2<double> e =
        CalcRangeOnlyError<double>(loc.Mp, Vector2<double>(-5.0, 10.0), 0.3, 0.001 * k);
    const Vector2<double> v =
        CalcRangeOnlyTargetVelocity<double>(Vector2<double>(1.0, 0.0), 0.3, 0.01, loc.Mp);
    checksum += e(0) + v(1) + loc.violation;
  }
  const long allocations = counter.count();
  REQUIRE(allocations == 0);
  REQUIRE(std::isfinite(checksum));
}

}  // namespace
}  // namespace shoal
