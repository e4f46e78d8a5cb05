#pragma once
/// @file
/// Sensor models of the trials (Ch. 6): GPS on surface vehicles, compass and yaw-rate gyro,
/// the surge speed computed from thruster RPM (Sec. 6.3.3, Remark 6), an optional DVL, a USBL
/// that fixes other vehicles' positions, and acoustic range pingers. Each draw comes from the
/// caller's Random stream, so runs repeat bit for bit. The thesis names the sensors but not
/// their noise: every default here is a documented assumption (docs/realism.md).

#include <string>

#include "core/comms/random.h"
#include "core/math/scalar.h"
#include "core/model/vehicle_model.h"

namespace shoal {

/// Where the surge speed the filters and inner loops use comes from.
enum class SurgeSource {
  kRpm,       ///< steady-state speed for the thrust, ignoring acceleration (Remark 6): MEDUSA
  kMeasured,  ///< the true u plus white noise (a vehicle with a good DVL or speed log)
};

std::string_view ToString(SurgeSource source);

/// One vehicle's sensors. Angles in rad, positions in m, speeds in m/s.
struct SensorConfig {
  double gps_rate{1.0};   ///< GPS fixes per second (leaders at the surface), Hz
  double gps_sigma{0.5};  ///< per axis (m)
  double compass_sigma{0.0087266462599716477};  ///< white noise (rad; 0.5 deg)
  double compass_bias{0.0};                     ///< constant bias (rad)
  double compass_bias_step{0.0};  ///< extra bias from compass_bias_time on (rad): fault injection
  double compass_bias_time{0.0};  ///< s; the step is off when compass_bias_step is 0
  double gyro_sigma{0.002};       ///< yaw-rate noise (rad/s)
  SurgeSource surge{SurgeSource::kRpm};
  double surge_sigma{0.005};  ///< noise on the surge speed either way (m/s)
  /// The RPM map's error: u_rpm = rpm_scale x the steady surge of the thrust (Remark 6's "static
  /// equation"). 1: the map is the model's own (exact but for the acceleration it ignores); the
  /// thesis gives no calibration error. In [0.5, 2].
  double rpm_scale{1.0};
  bool dvl{false};                 ///< carries a DVL (ground velocity at the control rate)
  double dvl_sigma{0.02};          ///< per axis (m/s)
  double usbl_sigma{0.1};          ///< USBL range noise at zero range (m)
  double usbl_sigma_per_m{0.005};  ///< and its growth with range (m per m)
  double usbl_bearing_sigma{0.017453292519943295};  ///< USBL bearing noise (rad; 1 deg)
  double usbl_outlier_probability{0.0};             ///< fraction of fixes replaced by an outlier
  double usbl_outlier_sigma{10.0};  ///< outliers: the fix moves by N(0, sigma^2) per axis (m)
  double range_sigma{0.1};          ///< range pinger noise at zero range (m)
  double range_sigma_per_m{0.002};
  double range_outlier_probability{0.0};
  double range_outlier_sigma{10.0};
};

/// @throws ParameterError naming "<prefix>.<field>" for a negative or non-finite noise, a
/// non-positive GPS rate, or a probability outside [0, 1].
void ValidateSensorConfig(const SensorConfig& config, const std::string& prefix);

/// A GPS fix of position p (m).
Vector2<double> MeasureGps(const Vector2<double>& p, const SensorConfig& config, Random* rng);

/// The compass at time t: psi + bias (+ the bias step from its time) + noise, wrapped.
double MeasureCompass(double psi, double t, const SensorConfig& config, Random* rng);

/// The yaw-rate gyro.
double MeasureYawRate(double r, const SensorConfig& config, Random* rng);

/// The surge speed the thrust tau_u sustains once the acceleration has died out, the model's
/// CalcSteadySurge: for the MEDUSA (-X_u - X_|u|u |u|) u = tau_u (3.12) with the sway-yaw
/// coupling ignored. This is how the
/// MEDUSAs compute u from the thruster RPM (Remark 6); it leads the true u while the vehicle
/// accelerates, which gives the saw-tooth error of Fig. 7.8b.
double SurgeFromThrust(const VehicleModel<double>& model, double tau_u);

/// The surge speed the vehicle's filters and loops use: SurgeFromThrust(tau_u) or the true u,
/// plus noise.
double MeasureSurge(double u_true, double tau_u, const VehicleModel<double>& model,
                    const SensorConfig& config, Random* rng);

/// A USBL (or relayed) fix of a relative position.
struct RelativeFix {
  Vector2<double> rel_I{0.0, 0.0};  ///< measured target - receiver, in {I} (m)
  Matrix2<double> covariance{Matrix2<double>::Identity()};  ///< its nominal covariance (m^2)
  bool outlier{false};  ///< ground truth, for statistics only: the filters never see it
};

/// Fixes rel_I = target - receiver: range and bearing noise in the receiver's frame, rotated
/// to {I} with the receiver's compass error `heading_error` (rad), plus an outlier with
/// probability usbl_outlier_probability. The nominal covariance is the range/bearing one
/// (including compass_sigma), not the outliers'.
RelativeFix MeasureUsbl(const Vector2<double>& rel_I, double heading_error,
                        const SensorConfig& config, Random* rng);

/// An acoustic range with range-dependent noise and outliers; never negative.
double MeasureRange(double range, const SensorConfig& config, Random* rng, bool* outlier = nullptr);

/// The nominal standard deviation of a range at `range` (m).
double RangeSigma(double range, const SensorConfig& config);

/// A DVL: the ground velocity in {I} (m/s), from the vehicle's body velocity and the current.
Vector2<double> MeasureDvl(const Vector2<double>& ground_velocity_I, const SensorConfig& config,
                           Random* rng);

}  // namespace shoal
