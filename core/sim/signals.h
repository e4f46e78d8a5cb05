#pragma once
/// @file
/// The signals a run logs per vehicle, typed (issue 17, part 2). Code reads a run's series as
/// `result.Series(vehicle, Signal::kE)`; the signal's name ("e") is used only at the file and
/// Python boundary, where the column of timeseries.csv is "<vehicle>/<name>".

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

#include "core/model/thrusters.h"
#include "core/sim/scenario.h"

namespace shoal {

enum class Signal : std::uint8_t {
  // Every vehicle (VehicleSignals), in column order.
  kX,          ///< x (m), north
  kY,          ///< y (m), east
  kPsi,        ///< psi (rad), heading
  kU,          ///< u (m/s), surge
  kV,          ///< v (m/s), sway
  kR,          ///< r (rad/s), yaw rate
  kUD,         ///< u_d (m/s), the surge command
  kRD,         ///< r_d (rad/s), the yaw-rate command
  kPsiD,       ///< psi_d (rad), the heading command (heading/surge law), else NaN
  kEX,         ///< e_x (m), the tracking error (4.1) in {B}; under realism the true one
  kEY,         ///< e_y (m)
  kE,          ///< e (m), |e|
  kPdX,        ///< pd_x (m), the target
  kPdY,        ///< pd_y (m)
  kUTilde,     ///< u_tilde (m/s), u - u_d of the law at the row's state
  kRTilde,     ///< r_tilde (rad/s)
  kTauU,       ///< tau_u (N)
  kTauR,       ///< tau_r (N m)
  kSegment,    ///< segment, the index of the mission segment of the target
  kFs,         ///< F_s (N), starboard thruster
  kFp,         ///< F_p (N), port thruster
  kSaturated,  ///< saturated, 1 when a thruster limit bound
  // A relative-position follower (FollowerSignals).
  kVcHatX,  ///< vc_hat_x (m/s), the current estimate
  kVcHatY,  ///< vc_hat_y (m/s)
  kPdDotX,  ///< pd_dot_x (m/s), the target's velocity
  kPdDotY,  ///< pd_dot_y (m/s)
  // A ranges follower (FollowerSignals).
  kDHatX,      ///< d_hat_x (m/s), the estimate of d = pd_dot - Vc
  kDHatY,      ///< d_hat_y (m/s)
  kMpX,        ///< Mp_x (m), the localised midpoint
  kMpY,        ///< Mp_y (m)
  kLocStatus,  ///< loc_status: 0 ok, 1 projected, 2 degenerate, 3 invalid
  // Under realism (TrialSignals).
  kEHatX,     ///< e_hat_x (m), the error a follower believes
  kEHatY,     ///< e_hat_y (m)
  kPHatX,     ///< p_hat_x (m), the position the vehicle believes
  kPHatY,     ///< p_hat_y (m)
  kUMeas,     ///< u_meas (m/s), the surge the vehicle measures
  kFused,     ///< fused, relative fixes fused so far
  kRejected,  ///< rejected, relative fixes rejected as outliers so far
  kMode,      ///< mode: 0 tracking, 1 waiting, 2 invalid command replaced by zero thrust
};

inline constexpr std::size_t kSignalCount = static_cast<std::size_t>(Signal::kMode) + 1;

/// The signal's name: its column in timeseries.csv is "<vehicle>/<name>".
std::string_view SignalName(Signal s);

/// The signal of a name, if there is one (exact spelling).
std::optional<Signal> SignalFromName(std::string_view name);

/// The signals logged for every vehicle, in column order.
std::span<const Signal> VehicleSignals();
inline constexpr std::size_t kVehicleSignalCount = 22;  ///< VehicleSignals().size()

/// One row of VehicleSignals(), in its order: the state x, the commands, the error e and target
/// pd, the law's command at the row's own state `law` (u_tilde = u - law_u, r_tilde = r - law_r),
/// the torques, the target's segment and the thrusters' forces. The one writer of these columns
/// (the continuous simulation and the sea trial both call it).
std::array<double, kVehicleSignalCount> VehicleSignalValues(
    const VehicleState<double>& x, double u_d, double r_d, double psi_d, const Vector2<double>& e,
    const Vector2<double>& pd, const Vector2<double>& law, const Vector2<double>& tau, int segment,
    const ThrusterOutput& thrust);

/// The extra signals of a follower, after VehicleSignals(): relative position vc_hat_x,
/// vc_hat_y, pd_dot_x, pd_dot_y; ranges d_hat_x, d_hat_y, Mp_x, Mp_y, loc_status. None for
/// leaders.
std::span<const Signal> FollowerSignals(VehicleRole role);

/// The extra signals of a vehicle under realism, after FollowerSignals(role): leaders p_hat_x,
/// p_hat_y (navigation), u_meas, mode; followers e_hat_x, e_hat_y, p_hat_x, p_hat_y, u_meas,
/// fused, rejected, mode.
std::span<const Signal> TrialSignals(VehicleRole role);

}  // namespace shoal
