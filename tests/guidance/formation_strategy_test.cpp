// A follower's path generator behind one interface (core/guidance/formation_strategy.h): each
// strategy is its functions, bit for bit, and strategy 3 keeps its broadcast history.
#include "core/guidance/formation_strategy.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <vector>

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

// A leader on a straight, a 15 s turn and a straight again, its speed 0.5 + a: the thesis's
// avoidance switches case at both segment changes.
template <typename T>
LeaderBroadcast<T> SegmentedBroadcastAt(double t, const T& a) {
  const double turning = t >= 10.0 && t < 25.0 ? 0.05 : 0.0;
  const double chi = 0.05 * std::min(std::max(t - 10.0, 0.0), 15.0);
  return {T(0.5 + a), T(chi), T(turning)};
}

using Ad1 = Eigen::AutoDiffScalar<Eigen::Matrix<double, 1, 1>>;

Vector2<double> FixAt(double t) { return {9.0 + 0.1 * std::sin(t), -1.5}; }
Vector2<Ad1> ToAd(const Vector2<double>& v) { return {Ad1(v(0)), Ad1(v(1))}; }

template <typename T>
void RequireSameTarget(const FormationTarget<T>& got, const FormationTarget<double>& want) {
  for (int i = 0; i < 2; ++i) {
    REQUIRE(math::ToDouble(got.e(i)) == want.e(i));
    REQUIRE(math::ToDouble(got.pd_dot_I(i)) == want.pd_dot_I(i));
    REQUIRE(math::ToDouble(got.offset_I(i)) == want.offset_I(i));
  }
  REQUIRE(math::ToDouble(got.chi_target) == want.chi_target);
}

// dx is not a whole number of steps of path (0.1 m each): with dx = 10 the target at 30 s is
// exactly at the turn's start, where e(a) has a kink (AutoDiff takes the piece the walk-back
// ends in, central differences the mean of both sides).
constexpr double kDx = 10.37;
constexpr double kDy = 2.0;
const FormationStrategyConfig kConfigs[] = {
    {PathStrategy::kStrategy1, kDx, kDy, false, DiscontinuityMethod::kRecordedPath},
    {PathStrategy::kStrategy2, kDx, kDy, false, DiscontinuityMethod::kRecordedPath},
    {PathStrategy::kStrategy3, kDx, kDy, false, DiscontinuityMethod::kRecordedPath},  // raw
    {PathStrategy::kStrategy3, kDx, kDy, true, DiscontinuityMethod::kRecordedPath},
    {PathStrategy::kStrategy3, kDx, kDy, true, DiscontinuityMethod::kThesis},
};

TEST_CASE(
    "BasicFormationStrategy on AutoDiff: the double strategy's values bit for bit, its state "
    "handed over by CastFrom, and derivatives that match central differences",
    "[guidance][strategy][autodiff]") {
  for (std::size_t c = 0; c < std::size(kConfigs); ++c) {
    const FormationStrategyConfig& config = kConfigs[c];
    INFO("configuration " << c);
    // Handovers on the first straight, inside the turn, just after it and on the last straight;
    // the derivatives from the first (a handover inside the turn would give the thesis's turn
    // curvature, the largest |kappa| since the turn began, a kink at a = 0).
    for (const int handover : {40, 60, 127, 135}) {
      INFO("handover at step " << handover);
      // The double strategy with the leader's speed 0.5 + a from the handover on (before,
      // a = 0): its targets from there, for the central differences (h well below strategy 3's
      // merge tolerance of 1e-6 on the curvature, so that both sides merge the same pieces).
      const auto run = [&](double a) {
        FormationStrategy s(config);
        std::vector<FormationTarget<double>> out;
        for (int j = 0; j < 250; ++j) {
          const double t = 0.2 * j;
          const FormationTarget<double> target =
              s.Step(t, SegmentedBroadcastAt(t, j < handover ? 0.0 : a), FixAt(t), 0.3);
          if (j >= handover) out.push_back(target);
        }
        return out;
      };
      const double h = 1e-7;
      const std::vector<FormationTarget<double>> plus = run(h), minus = run(-h);
      FormationStrategy strategy(config);
      int k = 0;
      for (; k < handover; ++k) {
        const double t = 0.2 * k;
        strategy.Step(t, SegmentedBroadcastAt(t, 0.0), FixAt(t), 0.3);
      }
      BasicFormationStrategy<Ad1> jet = BasicFormationStrategy<Ad1>::CastFrom(strategy);
      REQUIRE(jet.strategy() == config.strategy);
      const Ad1 a(0.0, Eigen::Matrix<double, 1, 1>(1.0));
      double largest = 0.0;
      for (; k < 250; ++k) {
        const double t = 0.2 * k;
        const FormationTarget<double> want =
            strategy.Step(t, SegmentedBroadcastAt(t, 0.0), FixAt(t), 0.3);
        const FormationTarget<Ad1> got =
            jet.Step(t, SegmentedBroadcastAt(t, a), ToAd(FixAt(t)), Ad1(0.3));
        INFO("step " << k);
        RequireSameTarget(got, want);
        if (handover != 40) continue;
        const auto j = static_cast<std::size_t>(k - handover);
        for (int i = 0; i < 2; ++i) {
          const double fd_e = (plus[j].e(i) - minus[j].e(i)) / (2.0 * h);
          const double fd_v = (plus[j].pd_dot_I(i) - minus[j].pd_dot_I(i)) / (2.0 * h);
          REQUIRE(got.e(i).derivatives()(0) == Approx(fd_e).margin(1e-6).epsilon(1e-5));
          REQUIRE(got.pd_dot_I(i).derivatives()(0) == Approx(fd_v).margin(1e-6).epsilon(1e-5));
          largest = std::max({largest, std::abs(fd_e), std::abs(fd_v)});
        }
      }
      // The speed matters (pd_dot for every strategy; e for strategy 3, whose target is placed
      // by the recorded path or the turn): the comparison is not of zeros.
      if (handover == 40) REQUIRE(largest > 0.1);
    }
  }
}

TEST_CASE(
    "BasicThesisDiscontinuityAvoidance: CastFrom inside a case hands over the case and its "
    "state",
    "[guidance][strategy][autodiff]") {
  const Strategy3Options options;
  ThesisDiscontinuityAvoidance probe(kDx, kDy, options);
  // The steps at which the avoidance is inside case 3 or 4 (after the segment changes).
  std::vector<int> inside;
  for (int k = 0; k < 250; ++k) {
    const double t = 0.2 * k;
    probe.Step(t, SegmentedBroadcastAt(t, 0.0), FixAt(t), 0.3);
    if (probe.current_case() != ThesisDiscontinuityAvoidance::Case::kSameSegment)
      inside.push_back(k);
  }
  REQUIRE(inside.size() > 10);
  for (const int handover : {inside.front(), inside[inside.size() / 2], inside.back()}) {
    INFO("handover after step " << handover);
    ThesisDiscontinuityAvoidance thesis(kDx, kDy, options);
    int k = 0;
    for (; k <= handover; ++k) {
      const double t = 0.2 * k;
      thesis.Step(t, SegmentedBroadcastAt(t, 0.0), FixAt(t), 0.3);
    }
    auto jet = BasicThesisDiscontinuityAvoidance<Ad1>::CastFrom(thesis);
    REQUIRE(static_cast<int>(jet.current_case()) == static_cast<int>(thesis.current_case()));
    REQUIRE(jet.current_case() != BasicThesisDiscontinuityAvoidance<Ad1>::Case::kSameSegment);
    REQUIRE(jet.corrected_steps() == thesis.corrected_steps());
    for (; k < 250; ++k) {
      const double t = 0.2 * k;
      const FormationTarget<double> want =
          thesis.Step(t, SegmentedBroadcastAt(t, 0.0), FixAt(t), 0.3);
      const FormationTarget<Ad1> got =
          jet.Step(t, SegmentedBroadcastAt(t, Ad1(0.0)), ToAd(FixAt(t)), Ad1(0.3));
      INFO("step " << k);
      RequireSameTarget(got, want);
      REQUIRE(static_cast<int>(jet.current_case()) == static_cast<int>(thesis.current_case()));
    }
    REQUIRE(jet.corrected_steps() == thesis.corrected_steps());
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
