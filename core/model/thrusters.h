#pragma once
/// @file
/// The MEDUSA's two thrusters (thesis Sec. 3.5): forces Fs (starboard) and Fp (port) along xB,
/// l = 0.15 m either side of the centre, give the surge force and the yaw moment
///   tau_u = Fs + Fp,   tau_r = l (Fp - Fs).
/// The thesis writes tau_r = 0.15 (Fs - Fp). In its frames ({B}: x forward, y to starboard, z down;
/// r > 0 turns to starboard) a forward force on the starboard side turns the vehicle to port, so
/// shoal uses the sign of the physics and F_s, F_p name the physical thrusters. With equal limits
/// on both thrusters the two conventions give the same dynamics; they differ in which column is
/// which. The laws of Ch. 4 and 6 command tau = [tau_u, tau_r]; the thrusters deliver it when both
/// forces are within their limits, and each thruster saturates at its own limit otherwise. The
/// thesis gives no limits: the defaults are an inference (docs/realism.md, "Thrusters").

#include <string>

#include "core/math/scalar.h"

namespace shoal {

struct ThrusterConfig {
  /// Whether the plant receives the thrusters' forces (true) or the commanded tau as it is
  /// (false, the default: the unsaturated model of the thesis's analysis and simulations). The
  /// sea trials' MEDUSAs (S4-S6) turn it on.
  bool enabled{false};
  double arm{0.15};  ///< l: each thruster's distance from the centre (m), thesis Sec. 3.5
  /// Largest forward force of one thruster (N), > 0. Inferred (not in the thesis): a thruster
  /// of about 2.2 kgf, the class of small AUV thrusters; two give 43 N, a steady surge of
  /// 1.3 m/s on the Table 3.2 drag, above every speed the thesis flew or simulated.
  double max_forward{21.6};
  double max_reverse{
      21.6};  ///< largest reverse force of one thruster (N), > 0; inferred as forward
};

/// Checks the thruster fields; `prefix` names them ("vehicles[0].thrusters").
/// @throws ParameterError naming the field, its value and what is allowed.
void ValidateThrusterConfig(const ThrusterConfig& c, const std::string& prefix);

/// [Fs, Fp] that give tau = [tau_u, tau_r] (Sec. 3.5, the sign of the physics):
/// Fs = (tau_u - tau_r / l) / 2, Fp = (tau_u + tau_r / l) / 2.
template <typename T>
Vector2<T> CalcThrusterForces(const Vector2<T>& tau, double arm) {
  const T half_u = T(0.5) * tau(0);
  const T half_differential = tau(1) / T(2.0 * arm);
  return Vector2<T>(half_u - half_differential, half_u + half_differential);
}

/// tau = [Fs + Fp, l (Fp - Fs)] (Sec. 3.5, the sign of the physics).
template <typename T>
Vector2<T> CalcThrusterTau(const Vector2<T>& forces, double arm) {
  return Vector2<T>(forces(0) + forces(1), T(arm) * (forces(1) - forces(0)));
}

/// What the thrusters make of a commanded tau.
struct ThrusterOutput {
  Vector2<double> commanded{0.0, 0.0};  ///< [Fs, Fp] the command asks for (N)
  Vector2<double> forces{0.0, 0.0};     ///< [Fs, Fp] delivered: each clipped to its limits (N)
  Vector2<double> tau{0.0, 0.0};        ///< the tau they give, the plant's input
  bool saturated{false};                ///< a force was clipped
};

/// Each thruster clipped to [-max_reverse, max_forward]; with c.enabled false, tau as commanded
/// (forces still reported, never saturated). Allocation-free, never throws.
inline ThrusterOutput ApplyThrusters(const ThrusterConfig& c, const Vector2<double>& tau) noexcept {
  ThrusterOutput out;
  out.commanded = CalcThrusterForces(tau, c.arm);
  if (!c.enabled) {
    out.forces = out.commanded;
    out.tau = tau;
    return out;
  }
  for (int k = 0; k < 2; ++k) {
    const double f = out.commanded(k);
    out.forces(k) = f > c.max_forward ? c.max_forward : f < -c.max_reverse ? -c.max_reverse : f;
  }
  out.saturated =
      out.commanded.allFinite() && out.forces != out.commanded;  // NaN is not a saturation
  out.tau = out.saturated ? CalcThrusterTau(out.forces, c.arm) : tau;
  return out;
}

/// The plant's input for a commanded tau (ApplyThrusters(c, tau).tau).
inline Vector2<double> ThrusterTau(const ThrusterConfig& c, const Vector2<double>& tau) noexcept {
  return c.enabled ? ApplyThrusters(c, tau).tau : tau;
}

}  // namespace shoal
