// The simulation's speed-ups that must not change a bit (issue 20): the outer law and the state
// derivative with a precomputed rotation, and an RK4 step from a given k1, against the plain
// forms on random inputs. (That whole runs are unchanged was checked once, by diff -r of every
// built-in scenario's outputs against the build before; bench/README.md.)
#include <cmath>

#include <catch2/catch.hpp>
#include <rapidcheck/catch.h>

#include "core/control/outer_loop.h"
#include "core/model/medusa_model.h"
#include "core/sim/rk4.h"

namespace shoal {
namespace {

double Draw(int lo, int hi, double scale) { return *rc::gen::inRange(lo, hi) * scale; }

TEST_CASE(
    "The outer law and the state derivative with a given rotation are bit for bit the plain ones",
    "[sim][speed]") {
  const OuterLoopController<double> outer(OuterLoopGains<double>{});
  const MedusaParameters<double> model;
  rc::prop("random states", [&] {
    const double psi = Draw(-400000, 400000, 1e-5);
    const Vector2<double> p(Draw(-10000, 10000, 1e-2), Draw(-10000, 10000, 1e-2));
    const Vector2<double> pd(Draw(-10000, 10000, 1e-2), Draw(-10000, 10000, 1e-2));
    const Vector2<double> d(Draw(-1000, 1000, 1e-3), Draw(-1000, 1000, 1e-3));
    const Matrix2<double> R = Rotation(psi);
    const OuterLoopCommand<double> a = outer.CalcControl(p, psi, pd, d);
    const OuterLoopCommand<double> b = outer.CalcControl(p, R, pd, d);
    RC_ASSERT(a.u_d == b.u_d);
    RC_ASSERT(a.r_d == b.r_d);
    const double v = Draw(-1000, 1000, 1e-4);
    const OuterLoopCommand<double> c = outer.CalcFullInformationControl(p, psi, pd, d, v);
    const OuterLoopCommand<double> e = outer.CalcFullInformationControl(p, R, pd, d, v);
    RC_ASSERT(c.u_d == e.u_d);
    RC_ASSERT(c.r_d == e.r_d);
    VehicleState<double> x;
    x << p, psi, Draw(-1000, 1000, 1e-3), Draw(-1000, 1000, 1e-3), Draw(-1000, 1000, 1e-3);
    const Vector2<double> tau(Draw(-1000, 1000, 1e-2), Draw(-1000, 1000, 1e-3));
    const Vector2<double> current(Draw(-100, 100, 1e-3), Draw(-100, 100, 1e-3));
    RC_ASSERT(CalcStateDerivative(model, x, tau, current) ==
              CalcStateDerivative(model, x, tau, current, R));
  });
}

TEST_CASE("An RK4 step from a given k1 is bit for bit the plain step", "[sim][speed]") {
  const MedusaParameters<double> model;
  const Vector2<double> tau(20.0, -1.5);
  const Vector2<double> current(0.1, -0.05);
  const auto f = [&](double, const VehicleState<double>& x) {
    return CalcStateDerivative(model, x, tau, current);
  };
  rc::prop("random states and steps", [&] {
    VehicleState<double> x;
    x << Draw(-1000, 1000, 1e-1), Draw(-1000, 1000, 1e-1), Draw(-400000, 400000, 1e-5),
        Draw(-1000, 1000, 1e-3), Draw(-1000, 1000, 1e-3), Draw(-1000, 1000, 1e-3);
    const double t = Draw(0, 100000, 1e-2);
    const double h = Draw(1, 1000, 1e-4);
    RC_ASSERT(Rk4Step(f, t, x, h) == Rk4StepFrom(f, t, x, f(t, x), h));
  });
}

}  // namespace
}  // namespace shoal
