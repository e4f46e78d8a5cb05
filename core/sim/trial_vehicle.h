#pragma once
/// @file
/// A vehicle's on-board loop under the implementation of Ch. 6 (Fig. 6.2): at the control
/// rate it takes its own sensors and the acoustic messages that have arrived, runs the Kalman
/// filters of Sec. 6.3, the strategy-3 or range-only path generator, the heading/surge law
/// (6.2)-(6.5) with the PID inner loop (or the outer loop (4.11) with (4.22)) and returns
/// torques held until the next tick. It never sees another vehicle's state.
///
/// Degraded behaviour (docs/realism.md): before the first usable fix a follower commands zero
/// thrust and reports kWaiting; between fixes the filters predict; a fix that is too old,
/// from the future, non-finite or gated out is not fused and is counted; a localisation from
/// ranges that is degenerate or invalid is skipped; a non-finite compass, speed or gyro
/// reading is replaced by the last finite one, a non-finite DVL or GPS reading is dropped
/// (TrialCounters::sensor_faults); after kMaxConsecutiveRejections fixes in a row are gated
/// out, the last two agreeing, the filter is re-initialised on the latest (gate lock-out
/// recovery). No command is ever NaN: a non-finite
/// result is replaced by zero thrust and reported as kInvalidCommand.

#include <array>
#include <optional>

#include "core/control/vehicle_loop.h"
#include "core/estimation/kalman.h"
#include "core/guidance/formation_path.h"
#include "core/guidance/formation_strategy.h"
#include "core/guidance/range_only.h"
#include "core/sim/scenario.h"

namespace shoal {

/// The leader's mission under fault injection (FaultConfig): its virtual target halts for
/// leader_stop_duration from leader_stop_time (zero velocity and course rate), then continues
/// where it stopped. Without a stop it is the mission. Allocation-free.
class TrialMission {
 public:
  TrialMission(const MissionSpec& spec, const FaultConfig& faults)
      : mission_(spec), faults_(faults) {}
  PathSample<double> Evaluate(double t) const {
    const double t0 = faults_.leader_stop_time;
    const double d = faults_.leader_stop_duration;
    if (d <= 0.0 || t < t0) return mission_.Evaluate(t);
    if (t >= t0 + d) return mission_.Evaluate(t - d);
    PathSample<double> halted = mission_.Evaluate(t0);
    halted.pd_dot_I.setZero();
    halted.chi_dot = 0.0;
    return halted;
  }
  const Mission& mission() const { return mission_; }

 private:
  Mission mission_;
  FaultConfig faults_;
};

/// One acoustic message as it reaches a vehicle (Sec. 5.1.4, 5.2.4, 6.2).
struct AcousticMessage {
  enum class Kind {
    kBroadcast,    ///< the leader's (V_L, chi_L, w_L), direct or relayed
    kRelativeFix,  ///< pL - p in {I}: the follower's own USBL fix, or the relay's two fixes
                   ///< combined
    kRanges,       ///< the follower's two ranges to its leaders, from one interrogation
    kFrame,        ///< from the GCV: the baseline d, psi_M and the disambiguation bit
  };
  Kind kind{Kind::kBroadcast};
  double t_valid{0.0};                                      ///< when the measurement was taken (s)
  double t_arrival{0.0};                                    ///< when it reaches the vehicle (s)
  Vector3<double> broadcast{0.0, 0.0, 0.0};                 ///< kBroadcast: V_L, chi_L, w_L
  Vector2<double> rel_I{0.0, 0.0};                          ///< kRelativeFix: pL - p (m)
  Matrix2<double> covariance{Matrix2<double>::Identity()};  ///< kRelativeFix (m^2)
  double range1{0.0};                                       ///< kRanges (m)
  double range2{0.0};
  double range_sigma1{0.1};
  double range_sigma2{0.1};
  double baseline{0.0};  ///< kFrame (m)
  double psi_M{0.0};     ///< kFrame (rad)
  int side{1};           ///< kFrame
  /// kBroadcast from a relay (FilterTuning::relay_current): the relay's current estimate Vc_hat
  /// in {I} (m/s, quantised) and the covariance to fuse it with ((m/s)^2).
  bool has_current{false};
  Vector2<double> current{0.0, 0.0};
  Matrix2<double> current_covariance{Matrix2<double>::Identity()};
};

/// The messages that arrived since the last tick, at most kCapacity (the rest are dropped
/// and counted). Allocation-free.
class Inbox {
 public:
  static constexpr int kCapacity = 32;
  void Clear() { count_ = 0; }
  /// False (and counted) when full.
  bool Push(const AcousticMessage& message) {
    if (count_ >= kCapacity) {
      ++dropped_;
      return false;
    }
    items_[static_cast<std::size_t>(count_++)] = message;
    return true;
  }
  int size() const { return count_; }
  const AcousticMessage& operator[](int i) const { return items_[static_cast<std::size_t>(i)]; }
  long dropped() const { return dropped_; }

 private:
  std::array<AcousticMessage, kCapacity> items_{};
  int count_{0};
  long dropped_{0};
};

/// A vehicle's own sensors at a tick.
struct OwnSensors {
  double psi{0.0};  ///< compass (rad)
  double u{0.0};    ///< surge speed as the vehicle knows it (from RPM, Remark 6) (m/s)
  double r{0.0};    ///< gyro (rad/s)
  bool has_dvl{false};
  Vector2<double> dvl_I{0.0, 0.0};  ///< DVL ground velocity in {I} (m/s)
  bool has_gps{false};
  Vector2<double> gps{0.0, 0.0};  ///< leaders: a GPS fix (m)
};

/// What the loop is doing.
enum class TrialMode {
  kTracking,        ///< filters initialised, commands from the estimates
  kWaiting,         ///< no usable fix yet: zero thrust
  kInvalidCommand,  ///< a non-finite command was replaced by zero thrust
};

std::string_view ToString(TrialMode mode);

/// A tick's result. `e` is the error the vehicle believes (from its filters).
struct TrialOutput {
  Vector2<double> tau{0.0, 0.0};
  double u_d{0.0};
  double r_d{0.0};  ///< heading-surge: the heading reference's rate
  double psi_d{0.0};
  Vector2<double> e{0.0, 0.0};         ///< estimated tracking error in {B} (m)
  Vector2<double> estimate{0.0, 0.0};  ///< Vc_hat (relative position) or d_hat (ranges), {I}
  Matrix2<double> estimate_covariance{Matrix2<double>::Zero()};  ///< its KF covariance ((m/s)^2)
  Vector2<double> pd_dot_I{0.0, 0.0};
  Vector2<double> p_hat{0.0, 0.0};  ///< leaders: navigation position estimate (m)
  Vector2<double> rel_hat{0.0,
                          0.0};  ///< followers: estimated p - pL (upper) or p - pd (lower), {I}
  Vector2<double> Mp{0.0, 0.0};  ///< ranges: the last localisation in {M}
  LocalisationStatus localisation{LocalisationStatus::kOk};
  TrialMode mode{TrialMode::kWaiting};
};

/// Counters of one vehicle's loop over the run.
struct TrialCounters {
  FilterCounters relative;       ///< the relative-position/current (or e_L, d) KF
  FilterCounters path;           ///< the path-parameter KF (followers) or the EKF (leaders)
  long localisation_skipped{0};  ///< ranges: degenerate or invalid localisations
  long invalid_commands{0};
  long waiting_ticks{0};
  long reinitialisations{
      0};  ///< relative KF re-initialised after kMaxConsecutiveRejections gated fixes
  long sensor_faults{
      0};  ///< non-finite own-sensor readings held (compass, speed, gyro) or dropped (DVL, GPS)
};

/// Adds the fusion counts of `from` to `to`.
void AddCounters(const FilterCounters& from, FilterCounters* to);

/// One vehicle's Ch. 6 loop. Construct once; Step allocates nothing and never throws.
class TrialVehicle {
 public:
  /// @param mission the leader's mission (leaders only track it; followers ignore it).
  /// @throws ParameterError for an invalid configuration.
  TrialVehicle(const VehicleConfig& config, const RealismConfig& realism,
               const TrialMission& mission);

  /// One tick at time t: fuses what arrived, computes the commands, predicts to t + period.
  TrialOutput Step(double t, const OwnSensors& own, const Inbox& inbox);

  /// Leaders: the broadcast (V_L, chi_L, w_L) it sends at t (nominal or from its EKF).
  LeaderBroadcast<double> Broadcast(double t) const;

  const TrialCounters& counters() const { return counters_; }
  double period() const { return period_; }

 private:
  TrialOutput StepLeader(double t, const OwnSensors& own);
  TrialOutput StepRelative(double t, const OwnSensors& own, const Inbox& inbox);
  TrialOutput StepRanges(double t, const OwnSensors& own, const Inbox& inbox);
  // Commands from the error e in {B} and d_hat in {I}; fills tau, u_d, psi_d, r_d.
  void Command(const Vector2<double>& e, const Vector2<double>& d_hat, const OwnSensors& own,
               TrialOutput* out);
  void Guard(TrialOutput* out);
  FilterCounters RelativeCounters() const;
  // Fuses a fix of e (p - pL or p - pd) valid at t_valid; initialises the filter on the first
  // one, and again after kMaxConsecutiveRejections gated fixes in a row (gate lock-out).
  void FusePosition(double t, double t_valid, const Vector2<double>& y, const Matrix2<double>& cov,
                    const Vector2<double>& z);

  static constexpr int kMaxConsecutiveRejections = 3;
  static constexpr double kInitialRateSigma =
      0.25;  ///< m/s: the current (or d) at (re)initialisation
  static constexpr double kInitialPositionSigma =
      1.0;  ///< m, added to the fix's own at (re)initialisation
  static constexpr double kAgreementSlack =
      3.0;  ///< m: two gated fixes a cycle apart "agree" within this
  static constexpr double kSurgeModelSigma =
      0.05;  ///< m/s: error of u from RPM (Remark 6), in the DVL's y'
  static constexpr double kSwaySigma = 0.02;  ///< m/s: the unmeasured sway, in the DVL's y'

  VehicleConfig config_;
  RealismConfig realism_;
  const TrialMission& mission_;
  double period_;
  VehicleLoop<double> loop_;  // (4.11) + (4.22), or (6.2)-(6.5) + PID at the control rate
  VehicleLoopState<double> loop_state_;
  RelativeKf relative_kf_;
  PathParameterKf path_kf_;
  LeaderEkf leader_ekf_;
  std::optional<FormationStrategy> path_;  // strategy 3 (5.11), (5.14), as in the trials
  bool relative_ready_{false};
  bool path_ready_{false};
  bool ekf_ready_{false};
  // Leaders: dead reckoning from the last GPS fix.
  bool has_fix_{false};
  Vector2<double> nav_p_{0.0, 0.0};
  // Ranges: the latest frame from the GCV.
  bool has_frame_{false};
  AcousticMessage frame_;
  Vector2<double> last_Mp_{0.0, 0.0};
  LocalisationStatus last_status_{LocalisationStatus::kOk};
  int consecutive_rejections_{0};         // gated fixes in a row
  Vector2<double> rejected_y_{0.0, 0.0};  // the last gated fix
  Matrix2<double> rejected_cov_{Matrix2<double>::Zero()};
  double last_psi_{0.0};
  double last_u_{0.0};
  double last_r_{0.0};
  bool has_chi_{false};
  double chi_unwrapped_{0.0};             // chi_L fed to the path generator, continuous across +-pi
  FilterCounters relative_before_reset_;  // the relative KF's counts before its last Reset
  TrialCounters counters_;
};

}  // namespace shoal
