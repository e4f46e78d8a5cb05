#pragma once
/// @file
/// A relative-position follower's path generator behind one interface (issue 17, part 3): one of
/// the formation strategies of Sec. 5.1, chosen once, stepped the same way whichever it is. The
/// continuous simulation's follower (core/sim/follower.h) and the sea trial's on-board loop
/// (core/sim/trial_vehicle.h) step it; a new strategy is one more alternative here.
///
/// - Strategy 1 (5.4)-(5.6): the target from the leader's heading frame.
/// - Strategy 2 (5.7)-(5.9): from the leader's course frame.
/// - Strategy 3 (5.11), (5.14): from the leader's path, optionally with discontinuity avoidance:
///   the recorded path (Strategy3Options::avoid_discontinuities) or the thesis's Sec. 5.1.2
///   threshold-and-case algorithm (ThesisDiscontinuityAvoidance).

#include <optional>
#include <type_traits>
#include <variant>

#include "core/common/validate.h"
#include "core/guidance/formation_path.h"
#include "core/guidance/thesis_avoidance.h"

namespace shoal {

/// The formation strategies of Sec. 5.1.
enum class PathStrategy { kStrategy1, kStrategy2, kStrategy3 };

/// How strategy 3 avoids the target's jumps at the leader's turns (Sec. 5.1.2), when it does.
enum class DiscontinuityMethod { kRecordedPath, kThesis };

/// Everything that defines a follower's path generator.
struct FormationStrategyConfig {
  PathStrategy strategy{PathStrategy::kStrategy3};
  double dx{5.0};                     ///< the offset along the leader's frame (m), > 0
  double dy{0.0};                     ///< the offset across it (m)
  bool avoid_discontinuities{false};  ///< strategy 3 only
  DiscontinuityMethod discontinuity_method{DiscontinuityMethod::kRecordedPath};
};

/// Scalars: templated on the scalar T of the broadcasts, the fix and the target, so that the
/// worst-case search (checks/worst_case/follower_problem.cc) steps the follower's own strategy on
/// the AutoDiff scalar. The discrete choices (which strategy, strategy 3's pieces and cases) are
/// made on values; not for the interval scalar. FormationStrategy is the double instantiation.
template <typename T>
class BasicFormationStrategy {
 public:
  /// @throws ParameterError unless dx is finite and > 0 and dy finite (every strategy; strategy 3
  /// also checks its options, ValidateStrategy3).
  explicit BasicFormationStrategy(const FormationStrategyConfig& config) {
    RequirePositive("formation.dx", config.dx);
    RequireFinite("formation.dy", config.dy);
    switch (config.strategy) {
      case PathStrategy::kStrategy1:
        impl_.template emplace<Strategy1>(Strategy1{config.dx, config.dy});
        break;
      case PathStrategy::kStrategy2:
        impl_.template emplace<Strategy2>(Strategy2{config.dx, config.dy});
        break;
      case PathStrategy::kStrategy3: {
        Strategy3Options options;
        options.avoid_discontinuities = config.avoid_discontinuities;
        Strategy3& s = impl_.template emplace<Strategy3>(
            Strategy3{BasicStrategy3PathGenerator<T>(config.dx, config.dy, options), std::nullopt});
        if (config.avoid_discontinuities &&
            config.discontinuity_method == DiscontinuityMethod::kThesis)
          s.thesis.emplace(config.dx, config.dy, options);
        break;
      }
    }
  }

  /// The same strategy and state on another scalar, values only (AutoDiff derivatives start at
  /// zero): what the worst-case search takes over from the double run before its window.
  template <typename U>
  static BasicFormationStrategy CastFrom(const BasicFormationStrategy<U>& other) {
    BasicFormationStrategy out;
    if (const auto* s = std::get_if<typename BasicFormationStrategy<U>::Strategy3>(&other.impl_)) {
      Strategy3& mine = out.impl_.template emplace<Strategy3>(
          Strategy3{BasicStrategy3PathGenerator<T>::CastFrom(s->generator), std::nullopt});
      if (s->thesis)
        mine.thesis.emplace(BasicThesisDiscontinuityAvoidance<T>::CastFrom(*s->thesis));
    } else if (const auto* two =
                   std::get_if<typename BasicFormationStrategy<U>::Strategy2>(&other.impl_)) {
      out.impl_.template emplace<Strategy2>(Strategy2{two->dx, two->dy});
    } else {
      const auto& one = *std::get_if<typename BasicFormationStrategy<U>::Strategy1>(&other.impl_);
      out.impl_.template emplace<Strategy1>(Strategy1{one.dx, one.dy});
    }
    return out;
  }

  PathStrategy strategy() const {
    if (std::holds_alternative<Strategy1>(impl_)) return PathStrategy::kStrategy1;
    if (std::holds_alternative<Strategy2>(impl_)) return PathStrategy::kStrategy2;
    return PathStrategy::kStrategy3;
  }

  /// The target at time t (s) from the leader's broadcast b and the USBL fix R(psi)^T (pL - p)
  /// (m) at the follower's heading psi. Calls come in time order, one per control step (strategy
  /// 3 records the broadcasts). Allocation-free; never throws in double.
  FormationTarget<T> Step(double t, const LeaderBroadcast<T>& b, const Vector2<T>& usbl_B,
                          const T& psi) noexcept(std::is_same_v<T, double>) {
    if (Strategy3* s = std::get_if<Strategy3>(&impl_)) {
      s->generator.AddBroadcast(t, b);
      return s->thesis ? s->thesis->Step(t, b, usbl_B, psi)     // Sec. 5.1.2
                       : s->generator.CalcTarget(usbl_B, psi);  // (5.11), (5.14)
    }
    if (const Strategy2* s = std::get_if<Strategy2>(&impl_))
      return CalcStrategy2Target(b, usbl_B, psi, T(s->dx), T(s->dy));  // (5.7)-(5.9)
    const Strategy1& s = *std::get_if<Strategy1>(&impl_);
    // Strategy 1's pd_dot has a term R(psi) S(r) [-dx, dy] in the follower's own yaw rate. Fed
    // forward through Gamma^-1 it closes an algebraic loop r -> r_d of gain ~dx/|delta| (500 with
    // the thesis's gains) and the formation diverges, so the follower feeds forward the leader's
    // velocity only (r = 0 here); the rotating term acts as a disturbance.
    return CalcStrategy1Target(b, usbl_B, psi, T(0.0), T(s.dx), T(s.dy));  // (5.4)-(5.6)
  }

 private:
  template <typename U>
  friend class BasicFormationStrategy;

  BasicFormationStrategy() = default;

  struct Strategy1 {
    double dx, dy;
  };
  struct Strategy2 {
    double dx, dy;
  };
  struct Strategy3 {
    BasicStrategy3PathGenerator<T> generator;
    std::optional<BasicThesisDiscontinuityAvoidance<T>> thesis;
  };
  std::variant<Strategy1, Strategy2, Strategy3> impl_{Strategy1{5.0, 0.0}};
};

/// The follower's path generator in double: what the simulator and the sea trials run.
using FormationStrategy = BasicFormationStrategy<double>;

}  // namespace shoal
