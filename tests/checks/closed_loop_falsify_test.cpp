// The closed-loop certificate's falsifier (checks/closed_loop/falsify.h): on S1's plan, which the
// certificate proves (proofs/closed-loop.md), no trajectory from the sets' boundaries breaks a
// claim and they stay inside the certified |e'| <= 0.694 m; a level past the invariant one
// and a segment shorter than the entry time are caught.
#include "checks/closed_loop/falsify.h"

#include <catch2/catch.hpp>

#include "checks/closed_loop/plan.h"
#include "core/common/validate.h"
#include "core/sim/scenario.h"

namespace shoal::checks {
namespace {

TEST_CASE(
    "ClosedLoopFalsify: S1's certified plan holds along trajectories from its sets' boundaries, "
    "inside its bound",
    "[closed_loop][checks]") {
  const proofs::ClosedLoopInputs in = PlanClosedLoop(MakeBuiltinScenario("S1"), 0);
  const ClosedLoopFalsification f = FalsifyClosedLoop(in);
  INFO(f.violation);
  REQUIRE_FALSE(f.violated);
  REQUIRE(f.trajectories == 16 * static_cast<int>(in.segments.size()));
  INFO("max |e'| " << f.max_e_prime << " m, max |e| " << f.max_e << " m");
  REQUIRE(f.max_e_prime > 0.1);    // the boundary is reached (|e'| of the sets' points)
  REQUIRE(f.max_e_prime < 0.694);  // proofs/closed-loop.md: the certified |e'| <= 0.694 m
  // Repeatable for a seed.
  const ClosedLoopFalsification again = FalsifyClosedLoop(in);
  REQUIRE(again.max_e_prime == f.max_e_prime);
}

TEST_CASE(
    "ClosedLoopFalsify: a level past the invariant one and a segment shorter than its entry time "
    "are counterexamples",
    "[closed_loop][checks]") {
  const Scenario s = MakeBuiltinScenario("S1");
  // On the straight's {V = 0.2} the planner's ascent finds V_dot / V = +0.107 (proofs/
  // closed-loop.md): from there a trajectory leaves {V <= 0.2}.
  ClosedLoopPlanOptions wide;
  wide.levels = {0.012, 0.03, 0.06, 0.1, 0.2};
  const ClosedLoopFalsification past = FalsifyClosedLoop(PlanClosedLoop(s, 0, wide));
  INFO(past.violation);
  REQUIRE(past.violated);
  REQUIRE_THAT(past.violation, Catch::Contains("left segment 0's set"));
  // The first straight cut to 10 s: the state cannot reach level[0] before the switch.
  proofs::ClosedLoopInputs short_segment = PlanClosedLoop(s, 0);
  short_segment.segments[0].duration = 10.0;
  const ClosedLoopFalsification early = FalsifyClosedLoop(short_segment);
  REQUIRE(early.violated);
  REQUIRE_THAT(early.violation, Catch::Contains("the entry time did not fit in the segment"));
  // Refusals.
  proofs::ClosedLoopInputs sampled = PlanClosedLoop(s, 0);
  sampled.period = 0.002;
  REQUIRE_THROWS_WITH(FalsifyClosedLoop(sampled), Catch::Contains("closed_loop.period"));
  ClosedLoopFalsifyOptions none;
  none.ascent_starts = none.random_starts = 0;
  REQUIRE_THROWS_WITH(FalsifyClosedLoop(PlanClosedLoop(s, 0), none),
                      Catch::Contains("falsify.starts"));
}

}  // namespace
}  // namespace shoal::checks
