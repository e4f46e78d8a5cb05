#include "core/sim/signals.h"

#include <array>

namespace shoal {
namespace {

// Indexed by the enum: one name per signal, in the enum's order.
constexpr std::array<std::string_view, kSignalCount> kNames = {
    "x",        "y",        "psi",     "u",       "v",     "r",         "u_d",        "r_d",
    "psi_d",    "e_x",      "e_y",     "e",       "pd_x",  "pd_y",      "u_tilde",    "r_tilde",
    "tau_u",    "tau_r",    "segment", "F_s",     "F_p",   "saturated", "vc_hat_x",   "vc_hat_y",
    "pd_dot_x", "pd_dot_y", "d_hat_x", "d_hat_y", "Mp_x",  "Mp_y",      "loc_status", "e_hat_x",
    "e_hat_y",  "p_hat_x",  "p_hat_y", "u_meas",  "fused", "rejected",  "mode"};

constexpr std::array kVehicle = {
    Signal::kX,      Signal::kY,        Signal::kPsi,  Signal::kU,       Signal::kV,
    Signal::kR,      Signal::kUD,       Signal::kRD,   Signal::kPsiD,    Signal::kEX,
    Signal::kEY,     Signal::kE,        Signal::kPdX,  Signal::kPdY,     Signal::kUTilde,
    Signal::kRTilde, Signal::kTauU,     Signal::kTauR, Signal::kSegment, Signal::kFs,
    Signal::kFp,     Signal::kSaturated};
constexpr std::array kRelative = {Signal::kVcHatX, Signal::kVcHatY, Signal::kPdDotX,
                                  Signal::kPdDotY};
constexpr std::array kRanges = {Signal::kDHatX, Signal::kDHatY, Signal::kMpX, Signal::kMpY,
                                Signal::kLocStatus};
constexpr std::array kTrialLeader = {Signal::kPHatX, Signal::kPHatY, Signal::kUMeas, Signal::kMode};
constexpr std::array kTrialFollower = {Signal::kEHatX,    Signal::kEHatY, Signal::kPHatX,
                                       Signal::kPHatY,    Signal::kUMeas, Signal::kFused,
                                       Signal::kRejected, Signal::kMode};

static_assert(kVehicle.size() == kVehicleSignalCount);

}  // namespace

std::array<double, kVehicleSignalCount> VehicleSignalValues(
    const VehicleState<double>& x, double u_d, double r_d, double psi_d, const Vector2<double>& e,
    const Vector2<double>& pd, const Vector2<double>& law, const Vector2<double>& tau, int segment,
    const ThrusterOutput& thrust) {
  return {x(0),
          x(1),
          x(2),
          x(3),
          x(4),
          x(5),
          u_d,
          r_d,
          psi_d,
          e(0),
          e(1),
          e.norm(),
          pd(0),
          pd(1),
          x(3) - law(0),
          x(5) - law(1),
          tau(0),
          tau(1),
          static_cast<double>(segment),
          thrust.forces(0),
          thrust.forces(1),
          thrust.saturated ? 1.0 : 0.0};
}

std::string_view SignalName(Signal s) { return kNames[static_cast<std::size_t>(s)]; }

std::optional<Signal> SignalFromName(std::string_view name) {
  for (std::size_t i = 0; i < kSignalCount; ++i) {
    if (kNames[i] == name) return static_cast<Signal>(i);
  }
  return std::nullopt;
}

std::span<const Signal> VehicleSignals() { return kVehicle; }

std::span<const Signal> FollowerSignals(VehicleRole role) {
  switch (role) {
    case VehicleRole::kLeader:
      return {};
    case VehicleRole::kRelativePosition:
      return kRelative;
    case VehicleRole::kRanges:
      return kRanges;
  }
  return {};
}

std::span<const Signal> TrialSignals(VehicleRole role) {
  if (role == VehicleRole::kLeader) return kTrialLeader;
  return kTrialFollower;
}

}  // namespace shoal
