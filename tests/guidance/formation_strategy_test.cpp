// A follower's path generator behind one interface (core/guidance/formation_strategy.h): each
// strategy is its functions, bit for bit, and strategy 3 keeps its broadcast history.
#include "core/guidance/formation_strategy.h"

#include <cmath>

#include <catch2/catch.hpp>

#include "core/common/validate.h"
#include "tests/common/allocation_counter.h"

namespace shoal {
namespace {

// A leader on a slow turn: (V_L, chi_L, w_L) at t, and a USBL fix that moves.
LeaderBroadcast<double> BroadcastAt(double t) { return {0.5, 0.02 * t, 0.02}; }
Vector2<double> UsblAt(double t) { return {9.0 + 0.1 * std::sin(t), -1.5 + 0.05 * t}; }

TEST_CASE("FormationStrategy: each strategy is its target functions, bit for bit",
          "[guidance][strategy]") {
  const double dx = 10.0, dy = 2.0;
  for (const PathStrategy kind :
       {PathStrategy::kStrategy1, PathStrategy::kStrategy2, PathStrategy::kStrategy3}) {
    for (const bool avoid : {false, true}) {
      for (const DiscontinuityMethod method :
           {DiscontinuityMethod::kRecordedPath, DiscontinuityMethod::kThesis}) {
        FormationStrategy strategy({kind, dx, dy, avoid, method});
        REQUIRE(strategy.strategy() == kind);
        Strategy3Options options;
        options.avoid_discontinuities = avoid;
        Strategy3PathGenerator generator(dx, dy, options);
        ThesisDiscontinuityAvoidance thesis(dx, dy, options);
        for (int k = 0; k < 200; ++k) {
          const double t = 0.2 * k, psi = 0.3 + 0.01 * k;
          const FormationTarget<double> got = strategy.Step(t, BroadcastAt(t), UsblAt(t), psi);
          FormationTarget<double> want;
          if (kind == PathStrategy::kStrategy1) {
            want = CalcStrategy1Target(BroadcastAt(t), UsblAt(t), psi, 0.0, dx, dy);
          } else if (kind == PathStrategy::kStrategy2) {
            want = CalcStrategy2Target(BroadcastAt(t), UsblAt(t), psi, dx, dy);
          } else {
            generator.AddBroadcast(t, BroadcastAt(t));
            want = avoid && method == DiscontinuityMethod::kThesis
                       ? thesis.Step(t, BroadcastAt(t), UsblAt(t), psi)
                       : generator.CalcTarget(UsblAt(t), psi);
          }
          INFO("strategy " << static_cast<int>(kind) << " avoid " << avoid << " step " << k);
          REQUIRE(got.e == want.e);
          REQUIRE(got.pd_dot_I == want.pd_dot_I);
        }
      }
    }
  }
}

TEST_CASE("FormationStrategy: the strategies differ, and bad offsets are refused",
          "[guidance][strategy]") {
  FormationStrategy one({PathStrategy::kStrategy1, 10.0, 2.0, false, {}});
  FormationStrategy three({PathStrategy::kStrategy3, 10.0, 2.0, false, {}});
  FormationTarget<double> a, b;
  for (int k = 0; k < 100; ++k) {
    const double t = 0.2 * k;
    a = one.Step(t, BroadcastAt(t), UsblAt(t), 0.4);
    b = three.Step(t, BroadcastAt(t), UsblAt(t), 0.4);
  }
  REQUIRE((a.e - b.e).norm() > 1e-6);  // a turning leader: the heading frame is not the path's
  REQUIRE_THROWS_AS(FormationStrategy({PathStrategy::kStrategy3, -1.0, 0.0, false, {}}),
                    ParameterError);
  // Every strategy refuses a NaN or non-positive offset, naming the field.
  for (const PathStrategy kind : {PathStrategy::kStrategy1, PathStrategy::kStrategy2}) {
    REQUIRE_THROWS_WITH(FormationStrategy({kind, 0.0, 0.0, false, {}}),
                        Catch::Contains("formation.dx = 0"));
    REQUIRE_THROWS_WITH(FormationStrategy({kind, 10.0, std::nan(""), false, {}}),
                        Catch::Contains("formation.dy = nan: must be finite"));
  }
}

TEST_CASE("FormationStrategy: a step allocates nothing", "[guidance][strategy][alloc]") {
  if (!testing::AllocationCountingAvailable()) {
    WARN("allocation counting is unavailable in this build (sanitizer); skipped");
    return;
  }
  FormationStrategy thesis(
      {PathStrategy::kStrategy3, 10.0, 2.0, true, DiscontinuityMethod::kThesis});
  FormationStrategy recorded({PathStrategy::kStrategy3, 10.0, 2.0, true, {}});
  FormationStrategy two({PathStrategy::kStrategy2, 10.0, 2.0, false, {}});
  double checksum = 0.0;
  testing::AllocationCounter counter;
  for (int k = 0; k < 2000; ++k) {
    const double t = 0.2 * k;
    checksum += thesis.Step(t, BroadcastAt(t), UsblAt(t), 0.4).e.sum();
    checksum += recorded.Step(t, BroadcastAt(t), UsblAt(t), 0.4).e.sum();
    checksum += two.Step(t, BroadcastAt(t), UsblAt(t), 0.4).e.sum();
  }
  REQUIRE(counter.count() == 0);
  REQUIRE(std::isfinite(checksum));
}

}  // namespace
}  // namespace shoal
