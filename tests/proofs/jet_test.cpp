#include <catch2/catch.hpp>
#include <rapidcheck/catch.h>

#include "core/control/closed_loop.h"
#include "proofs/interval/jet.h"
#include "tests/common/test_helpers.h"

namespace shoal::proofs {
namespace {

rc::Gen<double> GenReal(double lo, double hi) {
  return rc::gen::map(rc::gen::inRange(0, 1000001),
                      [lo, hi](int k) { return lo + (hi - lo) * (k / 1000000.0); });
}

// One expression through every Jet operation and the two math specialisations, for any scalar.
template <typename T>
T Expression(const T& x, const T& y) {
  using std::abs;
  using std::cos;
  using std::sin;
  using std::sqrt;
  using std::tanh;
  const T s2 = x * x + y * y;
  using math::TanhOverNorm;  // unqualified, as core calls them: Jet's overloads are found by ADL
  using math::VectorTanhJacobianCoefficient;
  const T a = TanhOverNorm(s2);
  const T b = VectorTanhJacobianCoefficient(s2);
  const T c = sin(x) * cos(y) + tanh(x - y) / (T(2.0) + sqrt(T(1.0) + s2));
  return a * T(3.0) - b * y + c * abs(x) - T(T(x) / T(T(1.5) + y * y));
}

TEST_CASE("Jet: value and derivatives enclose the double value and AutoDiff derivatives on the box",
          "[proofs][interval][jet]") {
  rc::prop("enclosure at random points of random boxes", [] {
    const double x0 = *GenReal(-3, 3), y0 = *GenReal(-3, 3);
    const double wx = *GenReal(0, 0.5), wy = *GenReal(0, 0.5);
    const Interval X(x0, x0 + wx), Y(y0, y0 + wy);
    const Jet<2> f = Expression(Jet<2>::Variable(X, 0), Jet<2>::Variable(Y, 1));
    const double cx = X.mid(), cy = Y.mid();
    const Interval at_centre = Expression(Interval(cx), Interval(cy));
    const Interval centred =
        CentredForm(f, at_centre, std::array<Interval, 2>{X - Interval(cx), Y - Interval(cy)});
    for (int k = 0; k < 5; ++k) {
      const double px = x0 + wx * (*GenReal(0, 1)), py = y0 + wy * (*GenReal(0, 1));
      Eigen::VectorXd p(2);
      p << px, py;
      const auto ad = testing::MakeAutoDiffVariables(p);
      const AutoDiffXd e = Expression<AutoDiffXd>(ad(0), ad(1));
      RC_ASSERT(f.v.Contains(e.value()));
      RC_ASSERT(centred.Contains(e.value()));
      // AutoDiff through the double series branch of TanhOverNorm near 0 is exact to rounding;
      // allow a few ulps around the enclosure.
      const double tol = 1e-12;
      for (int i = 0; i < 2; ++i) {
        const double g = testing::Partial(e, i);
        RC_ASSERT(f.d[static_cast<std::size_t>(i)].lo() - tol <= g);
        RC_ASSERT(g <= f.d[static_cast<std::size_t>(i)].hi() + tol);
      }
    }
  });
}

TEST_CASE("Jet: the centred form is much tighter than the naive enclosure on small boxes",
          "[proofs][interval][jet]") {
  const Interval X(0.7, 0.7 + 1e-3), Y(-0.4, -0.4 + 1e-3);
  const Jet<2> f = Expression(Jet<2>::Variable(X, 0), Jet<2>::Variable(Y, 1));
  const Interval centred =
      CentredForm(f, Expression(Interval(X.mid()), Interval(Y.mid())),
                  std::array<Interval, 2>{X - Interval(X.mid()), Y - Interval(Y.mid())});
  INFO("naive " << f.v << ", centred " << centred);
  REQUIRE(centred.width() < 0.2 * f.v.width());
}

TEST_CASE("Jet: core's vector tanh and its Jacobian use Jet's rigorous overloads, also around 0",
          "[proofs][interval][jet]") {
  // core's generic TanhOverNorm would take its truncated series (not an enclosure) near 0, or
  // divide by an interval containing 0; the Jet overloads must be the ones chosen.
  const Vector2<Jet<2>> x(Jet<2>::Variable(Interval(-0.04, 0.04), 0),
                          Jet<2>::Variable(Interval(-0.04, 0.04), 1));
  const Vector2<Jet<2>> t = VectorTanh(x);
  const Matrix2<Jet<2>> B = VectorTanhJacobian(x);
  REQUIRE(t(0).v.IsFinite());
  REQUIRE(t(0).v.width() < 0.1);
  REQUIRE(t(0).d[0].Contains(1.0));
  REQUIRE(t(0).d[0].width() < 0.01);
  REQUIRE(B(0, 0).v.Contains(1.0));
  REQUIRE(B(0, 0).v.width() < 0.01);
  REQUIRE(B(0, 0).d[0].IsFinite());
}

TEST_CASE("Jet: the Jacobian coefficient's derivative is enclosed, 8/15 at 0 and decreasing",
          "[proofs][interval][jet]") {
  const Interval at0 = JacobianCoefficientDerivative(Interval(0.0));
  REQUIRE(at0.Contains(8.0 / 15.0));
  REQUIRE(at0.width() < 1e-15);
  for (const double u : {1e-8, 1e-3, 0.1, 0.9, 1.0, 3.0, 25.0, 400.0}) {
    // Central differences of the double coefficient, away from its series switch at 1e-4.
    const double h = u * 1e-4;
    if (u - h < 2e-4) continue;
    const double fd =
        (math::VectorTanhJacobianCoefficient(u + h) - math::VectorTanhJacobianCoefficient(u - h)) /
        (2 * h);
    const Interval d = JacobianCoefficientDerivative(Interval(u));
    INFO("u " << u << " fd " << fd << " enclosure " << d);
    REQUIRE(d.lo() <= fd * (1 + 1e-5) + 1e-12);
    REQUIRE(fd * (1 - 1e-5) - 1e-12 <= d.hi());
  }
  // Series at small u: 8/15 - (2 * 34/105) u + (2 * 12 * 62/2835) u^2 - ...
  const Interval small = JacobianCoefficientDerivative(Interval(1e-6));
  const double series = 8.0 / 15.0 - 68.0 / 105.0 * 1e-6 + 1488.0 / 2835.0 * 1e-12;
  REQUIRE(small.lo() <= series + 1e-17);
  REQUIRE(series - 1e-17 <= small.hi());
  // Over an interval: between the end values (decreasing).
  const Interval box = JacobianCoefficientDerivative(Interval(0.5, 2.0));
  REQUIRE(box.lo() <= JacobianCoefficientDerivative(Interval(2.0)).lo());
  REQUIRE(box.hi() >= JacobianCoefficientDerivative(Interval(0.5)).hi());
  REQUIRE(box.lo() > 0.0);
  REQUIRE_THROWS_AS(JacobianCoefficientDerivative(Interval(-2.0, -1.0)), std::domain_error);
}

TEST_CASE("Jet: the core's closed loop runs on Jet and its derivatives enclose AutoDiff's",
          "[proofs][interval][jet]") {
  const OuterLoopController<Jet<2>> outer(OuterLoopGains<double>{}.cast<Jet<2>>());
  const InnerLoopController<Jet<2>> inner(MedusaParameters<double>{}.cast<Jet<2>>(),
                                          InnerLoopGains<double>{}.cast<Jet<2>>());
  const Interval X(0.3, 0.31), Y(-0.2, -0.19);
  const Jet<2> ex = Jet<2>::Variable(X, 0), ey = Jet<2>::Variable(Y, 1);
  const Jet<2> zero(0.0);
  const ClosedLoopRates<Jet<2>> r = CalcClosedLoopRates<Jet<2>>(
      outer, inner, Vector2<Jet<2>>(ex, ey),
      Vector3<Jet<2>>(Jet<2>(0.05), Jet<2>(0.01), Jet<2>(-0.02)),
      Vector2<Jet<2>>(Jet<2>(0.5), zero), Vector2<Jet<2>>(zero, zero), Vector2<Jet<2>>(zero, zero));
  const OuterLoopController<AutoDiffXd> outer_ad(OuterLoopGains<double>{}.cast<AutoDiffXd>());
  const InnerLoopController<AutoDiffXd> inner_ad(MedusaParameters<double>{}.cast<AutoDiffXd>(),
                                                 InnerLoopGains<double>{}.cast<AutoDiffXd>());
  for (const auto& [px, py] :
       {std::pair{0.3, -0.2}, std::pair{0.305, -0.195}, std::pair{0.31, -0.19}}) {
    Eigen::VectorXd p(2);
    p << px, py;
    const auto ad = testing::MakeAutoDiffVariables(p);
    const AutoDiffXd c0(0.0);
    const ClosedLoopRates<AutoDiffXd> a = CalcClosedLoopRates<AutoDiffXd>(
        outer_ad, inner_ad, Vector2<AutoDiffXd>(ad(0), ad(1)),
        Vector3<AutoDiffXd>(AutoDiffXd(0.05), AutoDiffXd(0.01), AutoDiffXd(-0.02)),
        Vector2<AutoDiffXd>(AutoDiffXd(0.5), c0), Vector2<AutoDiffXd>(c0, c0),
        Vector2<AutoDiffXd>(c0, c0));
    REQUIRE(r.lyapunov_rate.v.Contains(a.lyapunov_rate.value()));
    for (int i = 0; i < 2; ++i) {
      const double g = testing::Partial(a.lyapunov_rate, i);
      INFO(i << ": " << g << " in " << r.lyapunov_rate.d[static_cast<std::size_t>(i)]);
      REQUIRE(r.lyapunov_rate.d[static_cast<std::size_t>(i)].lo() - 1e-9 <= g);
      REQUIRE(g <= r.lyapunov_rate.d[static_cast<std::size_t>(i)].hi() + 1e-9);
    }
  }
}

}  // namespace
}  // namespace shoal::proofs
