#include "checks/geometry/formation_design.h"

#include <rapidcheck/catch.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "core/common/validate.h"

namespace shoal::geometry {
namespace {

rc::Gen<double> GenReal(double lo, double hi) {
  return rc::gen::map(rc::gen::inRange(0, 1000001),
                      [lo, hi](int k) { return lo + (hi - lo) * (k / 1000000.0); });
}

// A leader and strategy-3 followers with the given offsets.
Scenario Formation(const std::vector<std::pair<double, double>>& offsets) {
  Scenario s = MakeBuiltinScenario("S2");
  s.vehicles.resize(1);
  for (std::size_t i = 0; i < offsets.size(); ++i) {
    VehicleConfig f = MakeBuiltinScenario("S2").vehicles[1];
    f.name = "f" + std::to_string(i + 1);
    f.follower.relay.clear();
    f.follower.dx = offsets[i].first;
    f.follower.dy = offsets[i].second;
    s.vehicles.push_back(f);
  }
  return s;
}

TEST_CASE("FormationDesign: the closed form matches hand values", "[geometry][design]") {
  // Straight: Pythagoras. In a 10 m turn, targets 10 m apart along the path: the chord 20 sin(0.5).
  REQUIRE(CalcStrategy3TargetDistance(10, 2, 20, -1, 0.0) == Approx(std::hypot(10.0, 3.0)));
  REQUIRE(CalcStrategy3TargetDistance(0, 0, 10, 0, 0.1) == Approx(20.0 * std::sin(0.5)));
  REQUIRE(CalcStrategy3TargetDistance(0, 0, 10, 0, -0.1) == Approx(20.0 * std::sin(0.5)));
  // Side by side (same dx): |dy_i - dy_j| whatever the turn.
  REQUIRE(CalcStrategy3TargetDistance(10, 2, 10, -2, 0.1) == Approx(4.0));
  // Same dx and dy = 5 m to the right in a 10 m right turn: radius 5 about the centre; the
  // leader (radius 10) and the target, 1 rad apart: law of cosines.
  REQUIRE(CalcStrategy3TargetDistance(0, 0, 10, 5, 0.1) ==
          Approx(std::sqrt(100.0 + 25.0 - 2.0 * 10.0 * 5.0 * std::cos(1.0))));
}

TEST_CASE(
    "FormationDesign: the closed form agrees with the targets built by (5.7) for random offsets",
    "[geometry][design]") {
  rc::prop("closed form = |pd_i - pd_j| from CalcStrategy3Target", [] {
    const std::pair<double, double> a{*GenReal(0.5, 30), *GenReal(-5, 5)},
        b{*GenReal(0.5, 30), *GenReal(-5, 5)};
    const double kappa = *GenReal(-0.2, 0.2);
    const Scenario s = Formation({a, b});
    const std::vector<Vector2<double>> targets = CalcSteadyStateTargets(s, kappa);
    const double built = (targets[1] - targets[2]).norm();
    RC_ASSERT(std::abs(CalcStrategy3TargetDistance(a.first, a.second, b.first, b.second, kappa) -
                       built) <= 1e-9);
    RC_ASSERT(std::abs(CalcStrategy3TargetDistance(0, 0, a.first, a.second, kappa) -
                       targets[1].norm()) <= 1e-9);
  });
}

TEST_CASE("FormationDesign: S3's minimum target distances over its 10 m turns",
          "[geometry][design]") {
  const Scenario s = MakeBuiltinScenario("S3");
  REQUIRE(MissionMinTurnRadius(s) == 10.0);
  const FormationDesignReport r = CheckFormationDesign(s, 10.0);
  REQUIRE(r.pairs.size() == 10);
  REQUIRE(r.skipped.empty());
  auto pair = [&](int i, int j) -> const DesignPair& {
    for (const DesignPair& p : r.pairs) {
      if (p.i == i && p.j == j) return p;
    }
    FAIL("no pair");
    return r.pairs[0];
  };
  // v1-v2 and v2-v3: 10 m apart along the path, closest in the tightest turn, either direction.
  for (const DesignPair* p : {&pair(0, 1), &pair(1, 2)}) {
    REQUIRE(p->min_distance == Approx(20.0 * std::sin(0.5)).epsilon(1e-9));
    REQUIRE(p->analytic_min == Approx(p->min_distance).epsilon(1e-9));
    REQUIRE(std::abs(p->kappa_at_min) == Approx(0.1));
    REQUIRE(p->max_discrepancy < 1e-9);
  }
  REQUIRE(pair(0, 2).min_distance == Approx(20.0 * std::sin(1.0)).epsilon(1e-9));
  // v4 and v5 sit at (0, -2) and (0, 2) in {M}: rigidly 4 m apart; no closed form (ranges).
  REQUIRE(pair(3, 4).min_distance == Approx(4.0).epsilon(1e-9));
  REQUIRE(std::isnan(pair(3, 4).analytic_min));
  REQUIRE(r.pairs[static_cast<std::size_t>(r.minimum)].min_distance == Approx(4.0).epsilon(1e-9));
  // Straight paths only: the v1-v2 distance is dx.
  const FormationDesignReport straight =
      CheckFormationDesign(s, std::numeric_limits<double>::infinity());
  REQUIRE(straight.pairs[0].min_distance == Approx(10.0));
}

TEST_CASE("FormationDesign: a design with crossing targets is found, with its turn radius",
          "[geometry][design]") {
  // f1 10 m back and 3 m right, f2 14 m back and 3 m left: in a right turn of radius R the
  // targets' circles have radii R - 3 and R + 3; the gap closes in the tightest turns.
  const Scenario s = Formation({{10, 3}, {14, -3}});
  const FormationDesignReport r = CheckFormationDesign(s, 4.0, 4001);
  const DesignPair& p = r.pairs[2];  // f1-f2
  REQUIRE(p.i == 1);
  REQUIRE(p.j == 2);
  REQUIRE(p.analytic_min < std::hypot(4.0, 6.0) - 0.5);  // tighter than on the straight
  REQUIRE(p.min_distance == Approx(p.analytic_min).margin(1e-6));
  REQUIRE(p.max_discrepancy < 1e-9);
  REQUIRE(CheckFormationDesign(s, std::numeric_limits<double>::infinity()).pairs[2].min_distance ==
          Approx(std::hypot(4.0, 6.0)));
}

TEST_CASE("FormationDesign: bad turn radii are rejected", "[geometry][design]") {
  const Scenario s = MakeBuiltinScenario("S3");
  REQUIRE_THROWS_WITH(CheckFormationDesign(s, 0.0),
                      "--min-turn-radius = 0: must be > 0 (inf: straight paths only)");
  REQUIRE_THROWS_AS(CheckFormationDesign(s, std::numeric_limits<double>::quiet_NaN()),
                    ParameterError);
  REQUIRE_THROWS_AS(CheckFormationDesign(s, -3.0), ParameterError);
}

}  // namespace
}  // namespace shoal::geometry
