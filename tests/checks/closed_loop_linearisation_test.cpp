// The heading-augmented closed loop (CalcPathFrameRates) about its relative equilibrium, against
// the independent derivation from the thesis's equations (issue 15) and against S1's run.
#include <algorithm>
#include <cmath>
#include <complex>

#include <catch2/catch.hpp>

#include "checks/closed_loop/linearisation.h"
#include "core/common/validate.h"
#include "core/sim/simulation.h"

namespace shoal::checks {
namespace {

TEST_CASE(
    "PathFrameLoop: S1's loop on a straight is stable with the modes of an independent derivation",
    "[checks][closed_loop]") {
  const Scenario s = MakeBuiltinScenario("S1");
  const VehicleConfig& v = s.vehicles[0];
  const PathFrameEquilibrium eq =
      FindPathFrameEquilibrium(v, s.mission.speed, 0.0, Vector2<double>::Zero());
  REQUIRE(eq.converged);
  REQUIRE(eq.stable());
  // On a straight the loop settles at e' = 0 with the heading along the path.
  REQUIRE(eq.state.norm() < 1e-9);
  // The NumPy derivation: -0.98, -0.72 +- 5.98i, -0.49, -0.13, -0.11.
  const std::complex<double> expected[] = {{-0.11, 0.0},  {-0.13, 0.0},   {-0.49, 0.0},
                                           {-0.72, 5.98}, {-0.72, -5.98}, {-0.98, 0.0}};
  for (const std::complex<double>& e : expected) {
    double nearest = INFINITY;
    for (const std::complex<double>& l : eq.eigenvalues)
      nearest = std::min(nearest, std::abs(l - e));
    INFO(e);
    REQUIRE(nearest < 0.01);
  }
}

TEST_CASE(
    "PathFrameLoop: on S1's 10 m arcs the equilibrium moves to the error the run shows in its "
    "turns",
    "[checks][closed_loop]") {
  const Scenario s = MakeBuiltinScenario("S1");
  const VehicleConfig& v = s.vehicles[0];
  const PathFrameEquilibrium right =
      FindPathFrameEquilibrium(v, s.mission.speed, 0.1, Vector2<double>::Zero());
  REQUIRE(right.converged);
  REQUIRE(right.stable());
  // The derivation: e' = (-0.090, -0.141) m, |e'| = 0.17 m on an arc of radius 10 m.
  REQUIRE(std::hypot(right.state(0), right.state(1)) == Approx(0.17).margin(0.01));
  REQUIRE(right.state(0) == Approx(-0.090).margin(0.005));
  REQUIRE(std::abs(right.state(1)) == Approx(0.141).margin(0.005));
  // Still stable there: the slowest pair is -0.117 +- 0.053i, the heading mode -0.73 +- 6.10i.
  REQUIRE(right.eigenvalues.front().real() == Approx(-0.117).margin(0.005));
  // A left turn mirrors it.
  const PathFrameEquilibrium left =
      FindPathFrameEquilibrium(v, s.mission.speed, -0.1, Vector2<double>::Zero());
  REQUIRE(left.state(0) == Approx(right.state(0)).margin(1e-9));
  REQUIRE(left.state(1) == Approx(-right.state(1)).margin(1e-9));
  REQUIRE_THROWS_AS(FindPathFrameEquilibrium(v, 0.0, 0.1, Vector2<double>::Zero()), ParameterError);
}

TEST_CASE(
    "PathFrameLoop: with the curvature as a worst-case input no quadratic set of the linearisation "
    "holds for the real loop",
    "[checks][closed_loop]") {
  // The first option (a quadratic V, kappa in [-1/R_min, 1/R_min] as an input), measured:
  // the best invariant ellipsoids of the linearised loop (alpha-shifted Gramians) hold for the
  // linearisation by construction, but the core's nonlinear field leaves them on a third of their
  // boundary, because they must allow a yaw-rate error of about 2 rad/s (arbitrary switching of
  // kappa may resonate the heading mode, damping 0.12).
  const Scenario s = MakeBuiltinScenario("S1");
  for (const double alpha : {0.05, 0.1, 0.2}) {
    const EllipsoidStudy e =
        StudyInvariantEllipsoid(s.vehicles[0], s.mission.speed, 0.1, alpha, 20000);
    INFO("alpha " << alpha << ": r_tilde extent " << e.extents[4] << ", phi " << e.extents[5]
                  << ", nonlinear V_dot >= 0 on " << e.nonlinear_positive);
    REQUIRE(e.linear_positive == 0.0);  // the construction holds (a check that it is not vacuous)
    REQUIRE(e.extents[4] > 1.0);        // |r_tilde| up to more than 1 rad/s
    REQUIRE(e.nonlinear_positive >
            0.25);  // the real loop leaves the set on a large part of its boundary
    REQUIRE(e.max_nonlinear_rate > 1.0);
  }
  REQUIRE_THROWS_AS(StudyInvariantEllipsoid(s.vehicles[0], 0.5, 0.0, 0.1, 10), ParameterError);
}

}  // namespace
}  // namespace shoal::checks
