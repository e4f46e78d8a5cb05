// The thesis's discontinuity avoidance (core/guidance/thesis_avoidance.h, Sec. 5.1.2): with the
// mission's broadcasts it gives the same target as the recorded-path generator (both integrate
// along the leader's true path), continuous across every segment change, where the raw
// (5.11)/(5.14) jumps; it goes through both of its cases; and it allocates nothing.
#include "core/guidance/thesis_avoidance.h"

#include <catch2/catch.hpp>

#include <cmath>

#include "core/common/validate.h"
#include "core/guidance/mission.h"
#include "core/io/scenario_yaml.h"
#include "core/sim/scenario.h"
#include "core/sim/simulation.h"
#include "tests/common/allocation_counter.h"

namespace shoal {
namespace {

LeaderBroadcast<double> BroadcastAt(const Mission& mission, double t) {
  const PathSample<double> s = mission.Evaluate(t);
  return {s.pd_dot_I.norm(), s.chi, s.chi_dot};
}

TEST_CASE(
    "ThesisAvoidance: continuous across the lawnmower's segment changes and equal to the recorded "
    "path",
    "[guidance][formation]") {
  const Mission mission(MakeLawnmowerSpec(0.5, 40.0, 10.0));  // 80 m straights, 10 m turns
  for (const double dy : {0.0, 2.0, -2.0}) {
    INFO("dy = " << dy);
    const double dx = 10.0;
    Strategy3Options options;
    ThesisDiscontinuityAvoidance thesis(dx, dy, options);
    Strategy3PathGenerator recorded(dx, dy, options);
    double worst_gap = 0.0, worst_step = 0.0, worst_raw_step = 0.0;
    Vector2<double> previous, previous_raw;
    bool saw_turn_case = false, saw_straight_case = false;
    const double step = 0.02;
    for (int k = 0; k * step <= 360.0; ++k) {
      const double t = k * step;
      const LeaderBroadcast<double> b = BroadcastAt(mission, t);
      recorded.AddBroadcast(t, b);
      const FormationTarget<double> a = thesis.Step(t, b, Vector2<double>(0.0, 0.0), 0.0);
      saw_turn_case |= thesis.current_case() == ThesisDiscontinuityAvoidance::Case::kLeaderInTurn;
      saw_straight_case |=
          thesis.current_case() == ThesisDiscontinuityAvoidance::Case::kLeaderOnStraight;
      const FormationTarget<double> raw =
          CalcStrategy3Target(b, Vector2<double>(0.0, 0.0), 0.0, dx, dy, options);
      if (t >= dx / 0.5 + 1.0) {  // once the recorded history is longer than dx
        worst_gap = std::max(
            worst_gap,
            (a.offset_I - recorded.CalcTarget(Vector2<double>(0.0, 0.0), 0.0).offset_I).norm());
      }
      if (k > 0) {
        worst_step = std::max(worst_step, (a.offset_I - previous).norm());
        worst_raw_step = std::max(worst_raw_step, (raw.offset_I - previous_raw).norm());
      }
      previous = a.offset_I;
      previous_raw = raw.offset_I;
    }
    INFO("thesis vs recorded " << worst_gap << " m; largest step " << worst_step << " m, raw "
                               << worst_raw_step << " m");
    REQUIRE(saw_turn_case);
    REQUIRE(saw_straight_case);
    REQUIRE(worst_gap < 1e-6);
    REQUIRE(worst_step < 0.05);     // smooth: |pd_dot - pL_dot| dt
    REQUIRE(worst_raw_step > 3.0);  // the jump the algorithm removes (negative control)
    REQUIRE(thesis.corrected_steps() > 0);
  }
}

TEST_CASE(
    "ThesisAvoidance: bad options are refused with the field named, and the step allocates nothing",
    "[guidance][formation][alloc]") {
  ThesisAvoidanceOptions bad;
  bad.jump_threshold = 0.0;
  REQUIRE_THROWS_WITH(ThesisDiscontinuityAvoidance(10.0, 0.0, Strategy3Options{}, bad),
                      Catch::Contains("ThesisAvoidanceOptions.jump_threshold = 0"));
  if (!testing::AllocationCountingAvailable()) {
    WARN("allocation counting is unavailable in this build (sanitizer); skipped");
    return;
  }
  const Mission mission(MakeLawnmowerSpec(0.5, 40.0, 10.0));
  ThesisDiscontinuityAvoidance thesis(10.0, 2.0, Strategy3Options{});
  double sink = 0.0;
  const testing::AllocationCounter counter;
  for (int k = 0; k < 20000; ++k)
    sink += thesis.Step(0.02 * k, BroadcastAt(mission, 0.02 * k), {1.0, 0.5}, 0.3).e(0);
  REQUIRE(counter.count() == 0);
  REQUIRE(std::isfinite(sink));
}

TEST_CASE("ThesisAvoidance: S5 and S6 with the thesis's algorithm lose their turn peaks",
          "[sim][realism]") {
  // Sec. 7.5 and 7.6 flew without it: peaks of 6-8 m at each turn entry and exit. With it the
  // SeaCat stays within 1 m after the start-up, as with the recorded path.
  Scenario s5 = MakeBuiltinScenario("S5");
  const SimulationResult off = Simulate(s5);
  s5.vehicles[1].follower.avoid_discontinuities = true;
  s5.vehicles[1].follower.discontinuity_method = DiscontinuityMethod::kThesis;
  const SimulationResult thesis = Simulate(s5);
  auto peak = [](const SimulationResult& r, const std::string& v) {
    double worst = 0.0;
    for (std::size_t k = 0; k < r.time.size(); ++k) {
      if (r.time[k] >= 120.0) worst = std::max(worst, r.Column(v + "/e")[k]);
    }
    return worst;
  };
  INFO("SeaCat after 120 s: off " << peak(off, "SeaCat") << " m, thesis " << peak(thesis, "SeaCat")
                                  << " m");
  REQUIRE(peak(off, "SeaCat") > 5.0);
  REQUIRE(peak(thesis, "SeaCat") < 1.0);
  Scenario s6 = MakeBuiltinScenario("S6");
  for (VehicleConfig& v : s6.vehicles) {
    v.follower.avoid_discontinuities = true;
    v.follower.discontinuity_method = DiscontinuityMethod::kThesis;
  }
  const SimulationResult r6 = Simulate(s6);
  REQUIRE_FALSE(r6.diverged);
  REQUIRE(peak(r6, "GCV") < 1.0);
  REQUIRE(peak(r6, "LSV") < 2.0);
}

TEST_CASE(
    "ThesisAvoidance: avoid_discontinuities reads off, recorded-path, thesis, and the older true "
    "and false",
    "[io][formation]") {
  Scenario s = MakeBuiltinScenario("S5");
  s.vehicles[1].follower.avoid_discontinuities = true;
  s.vehicles[1].follower.discontinuity_method = DiscontinuityMethod::kThesis;
  const std::string text = io::EmitScenarioYaml(s);
  REQUIRE(text.find("avoid_discontinuities: thesis") != std::string::npos);
  const Scenario back = io::ParseScenarioYaml(text, "s5.yaml");
  REQUIRE(back.vehicles[1].follower.avoid_discontinuities);
  REQUIRE(back.vehicles[1].follower.discontinuity_method == DiscontinuityMethod::kThesis);
  for (const auto& [value, avoid, method] :
       {std::tuple<const char*, bool, DiscontinuityMethod>{"off", false,
                                                           DiscontinuityMethod::kRecordedPath},
        {"false", false, DiscontinuityMethod::kRecordedPath},
        {"true", true, DiscontinuityMethod::kRecordedPath},
        {"recorded-path", true, DiscontinuityMethod::kRecordedPath},
        {"thesis", true, DiscontinuityMethod::kThesis}}) {
    INFO(value);
    const Scenario r =
        io::LoadScenario("S5", {std::string("vehicles[1].avoid_discontinuities=") + value});
    REQUIRE(r.vehicles[1].follower.avoid_discontinuities == avoid);
    if (avoid) REQUIRE(r.vehicles[1].follower.discontinuity_method == method);
  }
  REQUIRE_THROWS_WITH(io::LoadScenario("S5", {"vehicles[1].avoid_discontinuities=sometimes"}),
                      Catch::Contains("must be one of off, recorded-path, thesis"));
}

}  // namespace
}  // namespace shoal

namespace shoal {
namespace {

// A leader that stops for 10 s just after it leaves its first turn (the target still in the turn:
// case 4) and again 1 m into its second (the target still on the straight: case 3), then drives
// on; and the same run with every chi_L wrapped to (-pi, pi]. The target holds still in the
// stops, never jumps, and equals the recorded path's; the wrapping changes nothing.
TEST_CASE(
    "ThesisAvoidance: stops in both cases and wrapped courses leave the target continuous and "
    "exact",
    "[guidance][formation]") {
  const Mission mission(MakeLawnmowerSpec(0.5, 40.0, 10.0));  // 40 m lines, turns of radius 10 m
  const double V = 0.5, dx = 10.0, dy = 2.0, step = 0.02;
  const double first_exit = 40.0 + math::kPi * 10.0,
               second_entry = first_exit + 40.0;  // arc lengths
  std::vector<Vector2<double>> unwrapped;
  for (const bool wrap : {false, true}) {
    INFO("wrapped chi_L: " << wrap);
    ThesisDiscontinuityAvoidance thesis(dx, dy, Strategy3Options{});
    Strategy3PathGenerator recorded(dx, dy, Strategy3Options{});
    double s = 0.0, worst_gap = 0.0, worst_step = 0.0, stop_until = -1.0, worst_wrap = 0.0;
    Vector2<double> previous;
    bool stopped_in[3] = {false, false, false};
    bool stopped_once[2] = {false, false};
    for (int k = 0; k * step <= 330.0; ++k) {
      const double t = k * step;
      for (int j = 0; j < 2; ++j) {
        if (!stopped_once[j] && s >= (j == 0 ? first_exit : second_entry) + 1.0) {
          stopped_once[j] = true;
          stop_until = t + 10.0;
        }
      }
      const double speed = t < stop_until ? 0.0 : V;
      const PathSample<double> p = mission.EvaluateAtArcLength(s);
      LeaderBroadcast<double> b{speed, p.chi, p.chi_dot / V * speed};
      recorded.AddBroadcast(t, b);
      if (wrap) b.chi_L = math::WrapToPi(b.chi_L);
      const FormationTarget<double> a = thesis.Step(t, b, Vector2<double>(0.0, 0.0), 0.0);
      if (speed == 0.0) stopped_in[static_cast<int>(thesis.current_case())] = true;
      if (t > 25.0)
        worst_gap = std::max(
            worst_gap,
            (a.offset_I - recorded.CalcTarget(Vector2<double>(0.0, 0.0), 0.0).offset_I).norm());
      if (k > 0) worst_step = std::max(worst_step, (a.offset_I - previous).norm());
      if (wrap) {
        worst_wrap =
            std::max(worst_wrap, (a.offset_I - unwrapped[static_cast<std::size_t>(k)]).norm());
      } else {
        unwrapped.push_back(a.offset_I);
      }
      previous = a.offset_I;
      s += speed * step;
    }
    INFO("largest step " << worst_step << " m, gap to the recorded path " << worst_gap
                         << " m, to the unwrapped run " << worst_wrap << " m");
    REQUIRE(stopped_in[static_cast<int>(ThesisDiscontinuityAvoidance::Case::kLeaderOnStraight)]);
    REQUIRE(stopped_in[static_cast<int>(ThesisDiscontinuityAvoidance::Case::kLeaderInTurn)]);
    REQUIRE(worst_step < 0.05);
    // The two integrate the stop's edges differently (which broadcast's speed covers the step):
    // within two steps' motion.
    REQUIRE(worst_gap < 2.0 * V * step);
    REQUIRE(worst_wrap < 1e-9);
  }
}

}  // namespace
}  // namespace shoal
