#pragma once
/// @file
/// The worst-case problem for a relative-position follower (Sec. 5.1) with its leader: the
/// follower's on-board loop (its own formation strategy: 1 (5.4)-(5.6), 2 (5.7)-(5.9) or 3
/// (5.11)/(5.14) with either segment-change handling; upper-segment observer (5.20), outer loop
/// (4.11), inner loop (4.22)), its leader's
/// continuous closed loop, and the signals: a time-varying current on the follower (its observer
/// must track it, so the d_tilde of Prop. 4.2 is the observer's error) and a manoeuvre of the
/// leader's virtual target (speed and course-rate deviations, broadcast to the follower).
///
/// Values: in double the window is run with the core's FollowerController, as Simulate runs it,
/// so a replay through `shoal simulate` reproduces the objective. Gradients: exact, by
/// forward-mode AutoDiff (16 partials per pass, ceil(P / 16) passes) through the same loop on
/// the AutoDiff scalar: the core templates for the leader, the outer and inner loops and the
/// model, the observer's exact discretisation, and the core's path generator itself
/// (BasicFormationStrategy<T>, core/guidance/formation_strategy.h). No finite differences. The
/// cost of a gradient grows with the number of parameters: short windows (the CLI's default for
/// followers is 30 s with 10 intervals).

#include <memory>

#include "checks/worst_case/vehicle_problem.h"

namespace shoal::checks {

class FollowerWindowProblem : public WindowProblem {
 public:
  /// @throws ParameterError as ValidateWorstCaseConfig, or for a leader.
  FollowerWindowProblem(const Scenario& scenario, const WorstCaseConfig& config);
  ~FollowerWindowProblem() override;

  void Samples(const Eigen::VectorXd& p, std::vector<double>* g) const override;
  Eigen::VectorXd WeightedGradient(const Eigen::VectorXd& p, const SampleWeights& c) const override;
  WindowTrajectory Trajectory(const Eigen::VectorXd& p) const override;

  /// The target e and the commands the scalar-generic loop (the one the gradients come from)
  /// computes in double, one per step, next to FollowerController's: the largest difference
  /// of e (m), for the test that the two agree.
  double MirrorDifference(const Eigen::VectorXd& p) const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace shoal::checks
