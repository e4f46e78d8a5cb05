#include "core/model/cybership2_model.h"

#include <cmath>
#include <limits>
#include <string>

#include "core/common/validate.h"

namespace shoal {

void ValidateModel(const CyberShip2Parameters<double>& p) {
  CyberShip2Parameters<double>::ForEachField(p, [](const char* name, double value) {
    if (!std::isfinite(value)) RequireFinite(std::string("model.") + name, value);
  });
  RequirePositive("model.m", p.m);
  RequirePositive("model.Iz", p.Iz);
  const std::pair<const char*, double> masses[] = {{"model.m11 = m - X_udot", p.m11()},
                                                   {"model.m22 = m - Y_vdot", p.m22()},
                                                   {"model.m33 = Iz - N_rdot", p.m33()}};
  for (const auto& [name, value] : masses)
    if (!(value > 0)) ThrowParameterError(name, FormatValue(value), "must be > 0");
  if (p.Y_rdot != p.N_vdot) {
    ThrowParameterError(
        "model.N_vdot", FormatValue(p.N_vdot),
        "must equal model.Y_rdot = " + FormatValue(p.Y_rdot) + " (a symmetric mass matrix)");
  }
  const double det = p.m22() * p.m33() - p.m23() * p.m32();
  if (!(det > 0)) {
    ThrowParameterError("model.m22 m33 - m23 m32", FormatValue(det),
                        "must be > 0 (a positive definite mass matrix)");
  }
  const std::pair<const char*, double> drag[] = {
      {"X_u", p.X_u},   {"X_uu", p.X_uu}, {"X_uuu", p.X_uuu}, {"Y_v", p.Y_v},
      {"Y_vv", p.Y_vv}, {"N_r", p.N_r},   {"N_rr", p.N_rr}};
  for (const auto& [name, value] : drag) {
    if (value > 0) {
      ThrowParameterError(std::string("model.") + name, FormatValue(value),
                          "must be <= 0 (drag must dissipate energy)");
    }
  }
}

double CalcSteadySurge(const CyberShip2Parameters<double>& p, double tau_u) {
  if (!std::isfinite(tau_u) || tau_u == 0.0) return 0.0;
  // g(s) = (a + b s + c s^2) s - t on s = |u| >= 0, a = -X_u, b = -X_|u|u, c = -X_uuu >= 0:
  // increasing and convex, so Newton's method from a point above the root decreases to it.
  const double a = -p.X_u;
  const double b = -p.X_uu;
  const double c = -p.X_uuu;
  const double t = std::abs(tau_u);
  if (!(a > 0.0 || b > 0.0 || c > 0.0)) return 0.0;
  // Above the root: each term alone reaches t there.
  double s = std::numeric_limits<double>::infinity();
  if (a > 0.0) s = std::fmin(s, t / a);
  if (b > 0.0) s = std::fmin(s, std::sqrt(t / b));
  if (c > 0.0) s = std::fmin(s, std::cbrt(t / c));
  for (int i = 0; i < 200; ++i) {
    const double g = ((a + b * s + c * s * s) * s) - t;
    const double slope = a + 2.0 * b * s + 3.0 * c * s * s;
    if (!(g > 0.0) || !std::isfinite(g) || !(slope > 0.0)) break;
    const double next = s - g / slope;
    // From above, Newton's steps stay above the positive root (convexity): a step that is not
    // smaller, or not positive (an overflow of g), ends the iteration at the last good point.
    if (!(next < s) || !(next > 0.0)) break;
    s = next;
  }
  return std::copysign(s, tau_u);
}

}  // namespace shoal
