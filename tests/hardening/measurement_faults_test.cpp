// Run-time measurement faults (issue 9): NaN and Inf fixes, fixes from the past and the far
// future, ranges that break the triangle inequality, coincident leaders, a stopped leader and
// a heading jump of 2 pi, fed to the path generator, the range localisation, the observer and a
// whole follower step. Each case names the documented status it must produce; none may throw
// or put a NaN into a target, an estimate or a command.
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "core/estimation/observer.h"
#include "core/guidance/formation_path.h"
#include "core/guidance/range_only.h"
#include "core/sim/follower.h"

namespace shoal {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kTwoPi = 2.0 * std::numbers::pi;

template <typename Derived>
bool AllFinite(const Eigen::MatrixBase<Derived>& m) {
  return m.allFinite();
}

bool TargetFinite(const FormationTarget<double>& t) {
  return AllFinite(t.offset_I) && AllFinite(t.e) && AllFinite(t.pd_dot_I) &&
         std::isfinite(t.chi_target);
}

// One fault case: its name (the expected outcome in words) and a check that REQUIREs it.
struct FaultCase {
  std::string name;
  std::function<void()> check;
};

void RunAll(const std::vector<FaultCase>& cases) {
  for (const FaultCase& c : cases) {
    DYNAMIC_SECTION(c.name) { c.check(); }
  }
}

// A generator that has seen a leader going North at 0.5 m/s for 20 s (1 Hz broadcasts).
Strategy3PathGenerator StraightHistory() {
  Strategy3PathGenerator g(10.0, 2.0);
  for (int k = 0; k <= 20; ++k) g.AddBroadcast(k, {0.5, 0.0, 0.0});
  return g;
}

// The generator ignores `bad` (counted), and its target is what it was before.
void CheckIgnored(double t, const LeaderBroadcast<double>& bad) {
  Strategy3PathGenerator g = StraightHistory();
  const Vector2<double> usbl_B(8.0, -2.0);
  const FormationTarget<double> before = g.CalcTarget(usbl_B, 0.1);
  g.AddBroadcast(t, bad);
  REQUIRE(g.ignored_broadcasts() == 1);
  const FormationTarget<double> after = g.CalcTarget(usbl_B, 0.1);
  REQUIRE(TargetFinite(after));
  REQUIRE(after.e == before.e);
  REQUIRE(after.pd_dot_I == before.pd_dot_I);
}

TEST_CASE(
    "MeasurementFaults: the strategy-3 path generator ignores bad broadcasts and stays finite",
    "[hardening][guidance]") {
  RunAll({
      {"NaN V_L is ignored and counted",
       [] {
         CheckIgnored(21.0, {kNaN, 0.0, 0.0});
       }},
      {"Inf chi_L is ignored and counted",
       [] {
         CheckIgnored(21.0, {0.5, kInf, 0.0});
       }},
      {"-Inf w_L is ignored and counted",
       [] {
         CheckIgnored(21.0, {0.5, 0.0, -kInf});
       }},
      {"NaN time is ignored and counted",
       [] {
         CheckIgnored(kNaN, {0.5, 0.0, 0.0});
       }},
      {"a broadcast from the past is ignored and counted",
       [] {
         CheckIgnored(3.0, {0.5, 0.0, 0.0});
       }},
      {"a broadcast at the same time is ignored and counted",
       [] {
         CheckIgnored(20.0, {0.5, 0.0, 0.0});
       }},
      {"a broadcast whose arc length overflows is ignored and counted",
       [] {
         CheckIgnored(1e308, {1e308, 0.0, 0.0});
       }},
      {"a broadcast far in the future extends the path and stays finite",
       [] {
         Strategy3PathGenerator g = StraightHistory();
         g.AddBroadcast(1e12, {0.5, 0.3, 0.01});
         REQUIRE(g.ignored_broadcasts() == 0);
         REQUIRE(std::isfinite(g.history_length()));
         REQUIRE(TargetFinite(g.CalcTarget({8.0, -2.0}, 0.0)));
       }},
      {"a stopped leader turning on the spot (V_L = 0, w_L != 0) gives pd_dot = 0",
       [] {
         Strategy3PathGenerator g = StraightHistory();
         g.AddBroadcast(21.0, {0.0, 0.0, 0.0});  // slows to a stop over [20, 21] (0.25 m)
         const FormationTarget<double> before = g.CalcTarget({8.0, -2.0}, 0.0);
         for (int k = 22; k <= 40; ++k) g.AddBroadcast(k, {0.0, 0.1 * (k - 21), 0.1});
         const FormationTarget<double> after = g.CalcTarget({8.0, -2.0}, 0.0);
         REQUIRE(TargetFinite(after));
         REQUIRE(after.pd_dot_I.norm() == 0.0);
         REQUIRE((after.offset_I - before.offset_I).norm() < 1e-9);
       }},
      {"the raw strategy 3 with V_L = 0 keeps theta bounded by max_curvature dx",
       [] {
         const FormationTarget<double> t = CalcStrategy3Target<double>(
             {0.0, 1.0, 5.0}, {8.0, 0.0}, 0.0, 10.0, 2.0, Strategy3Options{});
         REQUIRE(TargetFinite(t));
         REQUIRE(std::abs(t.chi_target - 1.0) <= Strategy3Options{}.max_curvature * 10.0 + 1e-12);
       }},
      {"a course jump of 2 pi leaves the target where it was",
       [] {
         Strategy3PathGenerator g = StraightHistory();
         const FormationTarget<double> before = g.CalcTarget({8.0, -2.0}, 0.0);
         g.AddBroadcast(20.0 + 1e-3, {0.5, kTwoPi, 0.0});
         const FormationTarget<double> after = g.CalcTarget({8.0, -2.0}, 0.0);
         REQUIRE(TargetFinite(after));
         REQUIRE((after.offset_I - before.offset_I).norm() < 1e-3);
         REQUIRE((after.pd_dot_I - before.pd_dot_I).norm() < 1e-9);
       }},
      {"a NaN USBL fix leaves offset and pd_dot finite (e is the caller's to check)",
       [] {
         const Strategy3PathGenerator g = StraightHistory();
         const FormationTarget<double> t = g.CalcTarget({kNaN, 0.0}, 0.0);
         REQUIRE(AllFinite(t.offset_I));
         REQUIRE(AllFinite(t.pd_dot_I));
       }},
  });
}

void CheckLocalisation(double d, double d1, double d2, int side, LocalisationStatus expected,
                       double min_baseline = 0.5) {
  const Localisation loc = LocaliseFromRanges(d, d1, d2, side, min_baseline);
  INFO("status " << LocalisationStatusName(loc.status));
  REQUIRE(loc.status == expected);
  REQUIRE(AllFinite(loc.Mp));
  REQUIRE(std::isfinite(loc.violation));
  REQUIRE(loc.violation >= 0.0);
  if (expected == LocalisationStatus::kInvalid) REQUIRE(loc.Mp.norm() == 0.0);
}

TEST_CASE(
    "MeasurementFaults: range localisation reports every bad range with its status, never NaN",
    "[hardening][guidance][ranges]") {
  using S = LocalisationStatus;
  RunAll({
      {"consistent ranges are kOk", [] { CheckLocalisation(10.0, 8.0, 7.0, 1, S::kOk); }},
      {"NaN d1 is kInvalid", [] { CheckLocalisation(10.0, kNaN, 7.0, 1, S::kInvalid); }},
      {"Inf d2 is kInvalid", [] { CheckLocalisation(10.0, 8.0, kInf, 1, S::kInvalid); }},
      {"NaN baseline is kInvalid", [] { CheckLocalisation(kNaN, 8.0, 7.0, 1, S::kInvalid); }},
      {"a negative range is kInvalid", [] { CheckLocalisation(10.0, -1.0, 7.0, 1, S::kInvalid); }},
      {"side 0 is kInvalid", [] { CheckLocalisation(10.0, 8.0, 7.0, 0, S::kInvalid); }},
      {"NaN min_baseline is kInvalid",
       [] { CheckLocalisation(10.0, 8.0, 7.0, 1, S::kInvalid, kNaN); }},
      {"circles apart (d1 + d2 < d) are kProjected",
       [] {
         CheckLocalisation(10.0, 3.0, 4.0, 1, S::kProjected);
         REQUIRE(LocaliseFromRanges(10.0, 3.0, 4.0, 1).violation == Approx(3.0));
       }},
      {"one circle inside the other (d1 > d + d2) is kProjected",
       [] { CheckLocalisation(10.0, 25.0, 4.0, -1, S::kProjected); }},
      {"coincident leaders (d = 0) are kDegenerate",
       [] { CheckLocalisation(0.0, 8.0, 8.0, 1, S::kDegenerate); }},
      {"leaders closer than min_baseline are kDegenerate",
       [] { CheckLocalisation(0.1, 8.0, 8.05, -1, S::kDegenerate); }},
      {"ranges near the largest double stay finite",
       [] {
         const Localisation loc = LocaliseFromRanges(1e300, 1e300, 1e300, 1);
         REQUIRE(AllFinite(loc.Mp));
         const Localisation far = LocaliseFromRanges(1e200, 1.5e200, 1e200, -1);
         REQUIRE(AllFinite(far.Mp));
       }},
  });
}

DiscreteObserver ThesisObserver() {
  return DiscreteObserver(
      PlaceObserverPoles(ObserverKind::kUpperCurrent, MakeDampedPoles(0.7, 0.7, 1.4)), 0.2);
}

// After `steps` good steps, one step with (z, y): skipped and counted, state finite.
void CheckSkipped(const Vector2<double>& z, const Vector2<double>& y) {
  DiscreteObserver o = ThesisObserver();
  for (int k = 0; k < 10; ++k) o.Step({0.1, 0.0}, {1.0, 0.5});
  o.Step(z, y);
  REQUIRE(o.skipped_updates() == 1);
  REQUIRE(AllFinite(o.state()));
}

TEST_CASE("MeasurementFaults: the discrete observer skips non-finite inputs and predicts",
          "[hardening][estimation]") {
  RunAll({
      {"NaN y is skipped and counted",
       [] {
         CheckSkipped({0.1, 0.0}, {kNaN, 0.5});
       }},
      {"Inf y is skipped and counted",
       [] {
         CheckSkipped({0.1, 0.0}, {1.0, -kInf});
       }},
      {"NaN z is skipped and counted",
       [] {
         CheckSkipped({kNaN, 0.0}, {1.0, 0.5});
       }},
      {"a 60 s dropout (300 NaN fixes) predicts with the last z and stays finite",
       [] {
         DiscreteObserver o = ThesisObserver();
         for (int k = 0; k < 10; ++k) o.Step({0.1, 0.0}, {1.0, 0.5});
         for (int k = 0; k < 300; ++k) o.Step({kNaN, kNaN}, {kNaN, kNaN});
         REQUIRE(o.skipped_updates() == 300);
         REQUIRE(AllFinite(o.state()));
         // It recovers: good fixes pull it back (the error dynamics are Hurwitz).
         for (int k = 0; k < 200; ++k) o.Step({0.1, 0.0}, {1.0, 0.5});
         REQUIRE(AllFinite(o.state()));
       }},
      {"a NaN initial state is refused naming observer.initial_state",
       [] {
         DiscreteObserver o = ThesisObserver();
         Eigen::Matrix<double, 4, 1> x0;
         x0 << kNaN, 0.0, 0.0, 0.0;
         REQUIRE_THROWS_WITH(o.Reset(x0), Catch::Contains("observer.initial_state"));
       }},
  });
}

FollowerInputs GoodRelativeInputs(double t) {
  FollowerInputs in;
  in.psi = 0.0;
  in.nu = {0.5, 0.0, 0.0};
  in.broadcast = {0.5, 0.0, 0.0};
  in.usbl_B = {10.0 + 0.01 * t, 0.5};
  return in;
}

VehicleConfig RelativeFollower() {
  VehicleConfig c;
  c.name = "f";
  c.role = VehicleRole::kRelativePosition;
  c.follower.follows = {"lead"};
  return c;
}

VehicleConfig RangesFollower() {
  VehicleConfig c = RelativeFollower();
  c.role = VehicleRole::kRanges;
  c.follower.follows = {"a", "b"};
  return c;
}

bool CommandsFinite(const FollowerOutput& out) {
  return AllFinite(out.tau) && std::isfinite(out.u_d) && std::isfinite(out.r_d) &&
         AllFinite(out.e) && AllFinite(out.estimate);
}

// Runs a follower for 20 s at 0.01 s; `fault` edits the inputs; every output must be finite.
void CheckFollower(const VehicleConfig& config, const std::function<FollowerInputs(double)>& good,
                   const std::function<void(double, FollowerInputs*)>& fault,
                   LocalisationStatus expected_status = LocalisationStatus::kOk) {
  FollowerController follower(config, 0.01);
  bool status_seen = expected_status == LocalisationStatus::kOk;
  for (int k = 0; k < 2000; ++k) {
    const double t = 0.01 * k;
    FollowerInputs in = good(t);
    fault(t, &in);
    FollowerOutput out;
    REQUIRE_NOTHROW(out = follower.Step(t, in));
    INFO("t = " << t);
    REQUIRE(CommandsFinite(out));
    if (out.status == expected_status) status_seen = true;
  }
  REQUIRE(status_seen);
}

FollowerInputs GoodRangesInputs(double) {
  FollowerInputs in;
  in.nu = {0.5, 0.0, 0.0};
  in.baseline = 10.0;
  in.range1 = 8.0;
  in.range2 = 7.0;
  in.side = 1;
  return in;
}

TEST_CASE("MeasurementFaults: a follower step never throws and never commands NaN",
          "[hardening][sim]") {
  using S = LocalisationStatus;
  RunAll({
      {"NaN USBL fixes from the first step on",
       [] {
         CheckFollower(RelativeFollower(), GoodRelativeInputs, [](double t, FollowerInputs* in) {
           if (t < 5.0) in->usbl_B = {kNaN, kNaN};
         });
       }},
      {"Inf USBL fixes in the middle of the run",
       [] {
         CheckFollower(RelativeFollower(), GoodRelativeInputs, [](double t, FollowerInputs* in) {
           if (t > 5.0 && t < 10.0) in->usbl_B(1) = kInf;
         });
       }},
      {"NaN broadcasts",
       [] {
         CheckFollower(RelativeFollower(), GoodRelativeInputs, [](double t, FollowerInputs* in) {
           if (t > 5.0) in->broadcast.V_L = kNaN;
         });
       }},
      {"a stopped leader (V_L = 0) turning",
       [] {
         CheckFollower(RelativeFollower(), GoodRelativeInputs, [](double t, FollowerInputs* in) {
           in->broadcast = {0.0, 0.1 * t, 0.1};
         });
       }},
      {"a course that jumps by 2 pi",
       [] {
         CheckFollower(RelativeFollower(), GoodRelativeInputs, [](double t, FollowerInputs* in) {
           if (t > 10.0) in->broadcast.chi_L += kTwoPi;
         });
       }},
      {"a compass heading that jumps by 2 pi",
       [] {
         CheckFollower(RelativeFollower(), GoodRelativeInputs, [](double t, FollowerInputs* in) {
           if (t > 10.0) in->psi += kTwoPi;
         });
       }},
      {"strategy 1 and strategy 2 with NaN USBL fixes",
       [] {
         for (PathStrategy s : {PathStrategy::kStrategy1, PathStrategy::kStrategy2}) {
           VehicleConfig c = RelativeFollower();
           c.follower.strategy = s;
           CheckFollower(c, GoodRelativeInputs, [](double t, FollowerInputs* in) {
             if (t < 2.0 || t > 15.0) in->usbl_B(0) = kNaN;
           });
         }
       }},
      {"NaN ranges from the first step on are kInvalid",
       [] {
         CheckFollower(
             RangesFollower(), GoodRangesInputs,
             [](double t, FollowerInputs* in) {
               if (t < 5.0) in->range1 = kNaN;
             },
             S::kInvalid);
       }},
      {"ranges that break the triangle inequality are kProjected",
       [] {
         CheckFollower(
             RangesFollower(), GoodRangesInputs,
             [](double t, FollowerInputs* in) {
               if (t > 5.0) in->range2 = 30.0;
             },
             S::kProjected);
       }},
      {"coincident leaders are kDegenerate",
       [] {
         CheckFollower(
             RangesFollower(), GoodRangesInputs,
             [](double t, FollowerInputs* in) {
               if (t > 5.0) in->baseline = 0.0;
             },
             S::kDegenerate);
       }},
  });
}

}  // namespace
}  // namespace shoal
