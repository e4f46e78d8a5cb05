#include "core/sensors/sensors.h"

#include <cmath>

#include "core/common/validate.h"

namespace shoal {

namespace {

void RequireProbability(const std::string& field, double p) {
  RequireFinite(field, p);
  if (p < 0.0 || p > 1.0)
    ThrowParameterError(field, FormatValue(p), "must be a probability in [0, 1]");
}

}  // namespace

std::string_view ToString(SurgeSource source) {
  switch (source) {
    case SurgeSource::kRpm:
      return "rpm";
    case SurgeSource::kMeasured:
      return "measured";
  }
  return "?";
}

void ValidateSensorConfig(const SensorConfig& c, const std::string& prefix) {
  RequirePositive(prefix + ".gps_rate", c.gps_rate);
  RequireNonNegative(prefix + ".gps_sigma", c.gps_sigma);
  RequireNonNegative(prefix + ".compass_sigma", c.compass_sigma);
  RequireFinite(prefix + ".compass_bias", c.compass_bias);
  RequireFinite(prefix + ".compass_bias_step", c.compass_bias_step);
  RequireNonNegative(prefix + ".compass_bias_time", c.compass_bias_time);
  RequireNonNegative(prefix + ".gyro_sigma", c.gyro_sigma);
  RequireNonNegative(prefix + ".surge_sigma", c.surge_sigma);
  RequireFinite(prefix + ".rpm_scale", c.rpm_scale);
  if (!(c.rpm_scale >= 0.5 && c.rpm_scale <= 2.0)) {
    ThrowParameterError(prefix + ".rpm_scale", FormatValue(c.rpm_scale),
                        "must be in [0.5, 2] (the RPM map's scale error)");
  }
  RequireNonNegative(prefix + ".dvl_sigma", c.dvl_sigma);
  RequireNonNegative(prefix + ".usbl_sigma", c.usbl_sigma);
  RequireNonNegative(prefix + ".usbl_sigma_per_m", c.usbl_sigma_per_m);
  RequireNonNegative(prefix + ".usbl_bearing_sigma", c.usbl_bearing_sigma);
  RequireProbability(prefix + ".usbl_outlier_probability", c.usbl_outlier_probability);
  RequireNonNegative(prefix + ".usbl_outlier_sigma", c.usbl_outlier_sigma);
  RequireNonNegative(prefix + ".range_sigma", c.range_sigma);
  RequireNonNegative(prefix + ".range_sigma_per_m", c.range_sigma_per_m);
  RequireProbability(prefix + ".range_outlier_probability", c.range_outlier_probability);
  RequireNonNegative(prefix + ".range_outlier_sigma", c.range_outlier_sigma);
}

Vector2<double> MeasureGps(const Vector2<double>& p, const SensorConfig& c, Random* rng) {
  const double nx = rng->Normal(c.gps_sigma);
  const double ny = rng->Normal(c.gps_sigma);
  return {p(0) + nx, p(1) + ny};
}

double MeasureCompass(double psi, double t, const SensorConfig& c, Random* rng) {
  const double step =
      c.compass_bias_step != 0.0 && t >= c.compass_bias_time ? c.compass_bias_step : 0.0;
  return math::WrapToPi(psi + c.compass_bias + step + rng->Normal(c.compass_sigma));
}

double MeasureYawRate(double r, const SensorConfig& c, Random* rng) {
  return r + rng->Normal(c.gyro_sigma);
}

double SurgeFromThrust(const VehicleModel<double>& model, double tau_u) {
  return CalcSteadySurge(model, tau_u);
}

double MeasureSurge(double u_true, double tau_u, const VehicleModel<double>& model,
                    const SensorConfig& c, Random* rng) {
  const double base =
      c.surge == SurgeSource::kRpm ? c.rpm_scale * SurgeFromThrust(model, tau_u) : u_true;
  return base + rng->Normal(c.surge_sigma);
}

RelativeFix MeasureUsbl(const Vector2<double>& rel_I, double heading_error, const SensorConfig& c,
                        Random* rng) {
  const double range = rel_I.norm();
  const double bearing = std::atan2(rel_I(1), rel_I(0));
  const double sigma_r = c.usbl_sigma + c.usbl_sigma_per_m * range;
  const double measured_range = std::max(0.0, range + rng->Normal(sigma_r));
  const double measured_bearing = bearing + heading_error + rng->Normal(c.usbl_bearing_sigma);
  RelativeFix fix;
  fix.rel_I =
      measured_range * Vector2<double>(std::cos(measured_bearing), std::sin(measured_bearing));
  const bool outlier = rng->Bernoulli(c.usbl_outlier_probability);
  const double ox = rng->Normal(c.usbl_outlier_sigma);
  const double oy = rng->Normal(c.usbl_outlier_sigma);
  if (outlier) {
    fix.rel_I += Vector2<double>(ox, oy);
    fix.outlier = true;
  }
  // Nominal covariance: sigma_r along the bearing, range * sigma_angle across it.
  const double sigma_angle2 =
      c.usbl_bearing_sigma * c.usbl_bearing_sigma + c.compass_sigma * c.compass_sigma;
  const Matrix2<double> R = Rotation(bearing);
  Matrix2<double> D = Matrix2<double>::Zero();
  D(0, 0) = sigma_r * sigma_r;
  D(1, 1) = std::max(range * range * sigma_angle2, 1e-6);
  fix.covariance = R * D * R.transpose();
  return fix;
}

double RangeSigma(double range, const SensorConfig& c) {
  return c.range_sigma + c.range_sigma_per_m * range;
}

double MeasureRange(double range, const SensorConfig& c, Random* rng, bool* outlier) {
  double measured = range + rng->Normal(RangeSigma(range, c));
  const bool is_outlier = rng->Bernoulli(c.range_outlier_probability);
  const double jump = rng->Normal(c.range_outlier_sigma);
  if (is_outlier) measured += jump;
  if (outlier != nullptr) *outlier = is_outlier;
  return std::max(0.0, measured);
}

Vector2<double> MeasureDvl(const Vector2<double>& v_I, const SensorConfig& c, Random* rng) {
  const double nx = rng->Normal(c.dvl_sigma);
  const double ny = rng->Normal(c.dvl_sigma);
  return {v_I(0) + nx, v_I(1) + ny};
}

}  // namespace shoal
