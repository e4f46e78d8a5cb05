#include "core/guidance/mission.h"

#include <catch2/catch.hpp>
#include <rapidcheck/catch.h>

#include "core/common/validate.h"
#include "tests/common/test_helpers.h"

namespace shoal {
namespace {

// Random valid missions: 1-8 segments, lines of 1-100 m, arcs of 2-50 m radius and
// +-(10-350) deg, any start and course, speed 0.1-2 m/s.
rc::Gen<MissionSpec> GenMissionSpec() {
  return rc::gen::exec([] {
    MissionSpec spec;
    spec.start_I =
        Vector2<double>(*rc::gen::inRange(-1000, 1000) * 0.1, *rc::gen::inRange(-1000, 1000) * 0.1);
    spec.course = *rc::gen::inRange(-314, 314) * 0.01;
    spec.speed = *rc::gen::inRange(10, 200) * 0.01;
    const int count = *rc::gen::inRange(1, 9);
    for (int i = 0; i < count; ++i) {
      if (*rc::gen::arbitrary<bool>()) {
        spec.segments.push_back(SegmentSpec::Line(*rc::gen::inRange(10, 1000) * 0.1));
      } else {
        const double sign = *rc::gen::arbitrary<bool>() ? 1.0 : -1.0;
        spec.segments.push_back(
            SegmentSpec::Arc(*rc::gen::inRange(20, 500) * 0.1,
                             sign * *rc::gen::inRange(10, 350) * math::kPi / 180.0));
      }
    }
    return spec;
  });
}

TEST_CASE("Mission: the lawnmower has the geometry of SCENARIOS.md", "[core][guidance]") {
  const Mission m(MakeLawnmowerSpec());
  REQUIRE(m.segments().size() == 5);
  REQUIRE(m.length() == Approx(120.0 + 20.0 * math::kPi));  // 182.8 m
  REQUIRE(m.duration() == Approx(365.66).margin(0.01));
  const std::pair<double, Vector2<double>> corners[] = {{40.0, {0.0, 40.0}},
                                                        {40.0 + 10.0 * math::kPi, {-20.0, 40.0}},
                                                        {80.0 + 10.0 * math::kPi, {-20.0, 0.0}},
                                                        {80.0 + 20.0 * math::kPi, {-40.0, 0.0}},
                                                        {m.length(), {-40.0, 40.0}}};
  for (const auto& [s, p] : corners) {
    INFO("s = " << s);
    REQUIRE((m.EvaluateAtArcLength(s).pd_I - p).norm() < 1e-12);
  }
  // Heading 90 -> 180 -> 270 deg through the first (right) turn.
  REQUIRE(m.EvaluateAtArcLength(40.0 + 5.0 * math::kPi).chi == Approx(math::kPi));
  REQUIRE(m.EvaluateAtArcLength(40.0 + 5.0 * math::kPi).chi_dot == Approx(0.05));
  REQUIRE(m.EvaluateAtArcLength(80.0 + 15.0 * math::kPi).chi_dot == Approx(-0.05));
}

TEST_CASE(
    "Mission: position and course are continuous across joins, and pd_dot is the derivative of pd",
    "[core][guidance]") {
  rc::prop("continuity", [] {
    const Mission m(*GenMissionSpec());
    for (const Segment& seg : m.segments()) {
      if (seg.s_start == 0.0) continue;
      const PathSample<double> before = m.EvaluateAtArcLength(seg.s_start - 1e-9);
      const PathSample<double> after = m.EvaluateAtArcLength(seg.s_start + 1e-9);
      RC_ASSERT((before.pd_I - after.pd_I).norm() <= 1e-7);
      RC_ASSERT(std::abs(math::WrapToPi(before.chi - after.chi)) <= 1e-7);
    }
    // Velocity is the time derivative of position (AutoDiff and central differences), and the
    // speed is the mission speed.
    const double t = *rc::gen::inRange(1, 1000) * 1e-3 * m.duration();
    const AutoDiffXd t_ad(t, Eigen::VectorXd::Ones(1));
    const PathSample<AutoDiffXd> sample = m.Evaluate(t_ad);
    const PathSample<double> plain = m.Evaluate(t);
    RC_ASSERT(std::abs(testing::Partial(sample.pd_I(0), 0) - plain.pd_dot_I(0)) <= 1e-12);
    RC_ASSERT(std::abs(testing::Partial(sample.pd_I(1), 0) - plain.pd_dot_I(1)) <= 1e-12);
    RC_ASSERT(std::abs(testing::Partial(sample.chi, 0) - plain.chi_dot) <= 1e-12);
    RC_ASSERT(std::abs(plain.pd_dot_I.norm() - m.speed()) <= 1e-12);
    const double h = 1e-5;
    if (m.FindSegment(m.speed() * (t - h)) == m.FindSegment(m.speed() * (t + h))) {
      const Vector2<double> fd = (m.Evaluate(t + h).pd_I - m.Evaluate(t - h).pd_I) / (2 * h);
      RC_ASSERT((fd - plain.pd_dot_I).norm() <= 1e-6);
    }
  });
}

TEST_CASE("Mission: before the start and after the end the target rests", "[core][guidance]") {
  const Mission m(MakeLawnmowerSpec());
  const PathSample<double> end = m.Evaluate(m.duration() + 10.0);
  REQUIRE((end.pd_I - Vector2<double>(-40.0, 40.0)).norm() < 1e-12);
  REQUIRE(end.pd_dot_I.norm() == 0.0);
  REQUIRE(end.chi_dot == 0.0);
  REQUIRE(end.segment == 4);
  const PathSample<double> before = m.Evaluate(-1.0);
  REQUIRE(before.pd_I.norm() == 0.0);
  REQUIRE(before.pd_dot_I.norm() == 0.0);
}

TEST_CASE("Mission: bad missions are rejected with the field, value and rule",
          "[core][guidance][errors]") {
  MissionSpec spec;
  REQUIRE_THROWS_WITH(Mission(spec), "mission.segments = []: a mission needs at least one segment");
  spec.segments = {SegmentSpec::Line(10.0), SegmentSpec::Arc(-5.0, 1.0)};
  REQUIRE_THROWS_WITH(Mission(spec),
                      "mission.segments[1].radius = -5: a turn radius must be > 0; turn left with "
                      "a negative angle");
  spec.segments = {SegmentSpec::Arc(0.0, 1.0)};
  REQUIRE_THROWS_WITH(Mission(spec), "mission.segments[0].radius = 0: must be finite and > 0");
  spec.segments = {SegmentSpec::Arc(5.0, 0.0)};
  REQUIRE_THROWS_WITH(Mission(spec),
                      Catch::Contains("mission.segments[0].angle = 0: must be finite and nonzero"));
  spec.segments = {SegmentSpec::Line(0.0)};
  REQUIRE_THROWS_WITH(Mission(spec), "mission.segments[0].length = 0: must be finite and > 0");
  spec.segments = {SegmentSpec::Line(std::nan(""))};
  REQUIRE_THROWS_WITH(Mission(spec), "mission.segments[0].length = nan: must be finite and > 0");
  spec.segments = {SegmentSpec::Line(10.0)};
  spec.speed = 0.0;
  REQUIRE_THROWS_WITH(Mission(spec), "mission.speed = 0: must be finite and > 0");
  spec.speed = 0.5;
  spec.start_I(1) = INFINITY;
  REQUIRE_THROWS_WITH(Mission(spec), "mission.start[1] = inf: must be finite");
}

}  // namespace
}  // namespace shoal
