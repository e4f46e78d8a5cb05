#pragma once
/// @file
/// A formation follower's on-board loop: path generator ((5.11)/(5.14) or (5.35)), observer
/// ((5.20) or (5.43)), outer loop (4.11) and inner loop (4.22). It sees only what reaches it
/// along the MORPH links (Sec. 5.1.4, 5.2.4): its own sensors and the messages relayed to it,
/// never another vehicle's state.

#include <optional>

#include "core/control/vehicle_loop.h"
#include "core/estimation/observer.h"
#include "core/guidance/formation_path.h"
#include "core/guidance/formation_strategy.h"
#include "core/guidance/range_only.h"
#include "core/sim/scenario.h"

namespace shoal {

/// Everything a follower receives at one instant.
struct FollowerInputs {
  // Own sensors: compass and body speeds (u from the thrusters or a DVL; v is not measured
  // and not used by the laws).
  double psi{0.0};
  Vector3<double> nu{0.0, 0.0, 0.0};
  // Relative-position followers: the leader's broadcast (V_L, chi_L, w_L), relayed by the
  // GCV, and the leader's position in the follower's {B}, from a USBL.
  LeaderBroadcast<double> broadcast{0.0, 0.0, 0.0};
  Vector2<double> usbl_B{0.0, 0.0};
  // Relative-position followers: a scheduled error of the d estimate (PerturbationSchedule::
  // kEstimateError, what a worst-case search varies and `shoal simulate` replays; {I}, m/s):
  // the outer loop uses d_hat = pd_dot - Vc_hat - estimate_error (pd_dot the strategy's, (5.14)
  // for strategy 3), so d_tilde grows by it
  // (as a leader's d_hat = d - value). The observer is untouched. Zero in normal operation.
  Vector2<double> estimate_error{0.0, 0.0};
  // Ranges followers: own pinger ranges to leader 1 and 2; the baseline between the leaders,
  // psi_M and the disambiguation bit, from the GCV (Sec. 5.2.4).
  double range1{0.0};
  double range2{0.0};
  double baseline{0.0};
  double psi_M{0.0};
  int side{1};
};

/// What a follower's step produced.
struct FollowerOutput {
  Vector2<double> tau{0.0, 0.0};  ///< [tau_u, tau_r]
  double u_d{0.0};
  double r_d{0.0};
  Vector2<double> e{0.0, 0.0};         ///< tracking error in {B} the follower used (m)
  Vector2<double> estimate{0.0, 0.0};  ///< Vc_hat (relative position) or d_hat (ranges), {I}
  Vector2<double> pd_dot_I{0.0, 0.0};  ///< (5.14) target velocity (relative position only)
  Vector2<double> Mp{0.0, 0.0};        ///< ranges: localisation in {M} (m)
  LocalisationStatus status{LocalisationStatus::kOk};
  /// kInvalidCommand: the law's command was not finite and was replaced by zero thrust
  /// (VehicleLoop).
  StepStatus status_command{StepStatus::kOk};
};

/// One follower's loop. Construct once; Step allocates nothing and never throws. A fix that
/// cannot be used (a non-finite USBL fix; ranges LocaliseFromRanges reports kDegenerate or
/// kInvalid) is replaced by the observer's prediction and skipped as its correction; a
/// non-finite broadcast is ignored by strategy 3 (Strategy3PathGenerator::AddBroadcast).
class FollowerController {
 public:
  /// @param dt the step (s): the observer is discretised exactly for it.
  /// @throws ParameterError for an invalid configuration (role kLeader included).
  FollowerController(const VehicleConfig& config, double dt);

  /// The commands at time t from the inputs at t, then the observer advanced to t + dt.
  FollowerOutput Step(double t, const FollowerInputs& in);

  VehicleRole role() const { return role_; }

 private:
  FollowerOutput StepRelativePosition(double t, const FollowerInputs& in);
  FollowerOutput StepRanges(const FollowerInputs& in);

  VehicleRole role_;
  FollowerConfig config_;
  VehicleLoop<double> loop_;               // (4.11) + (4.22) on the path generator's error
  std::optional<FormationStrategy> path_;  // relative-position followers: (5.4)-(5.14)
  DiscreteObserver observer_;
  bool initialized_{false};
  Vector2<double> last_y_{0.0, 0.0};
};

}  // namespace shoal
