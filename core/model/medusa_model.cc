#include "core/model/medusa_model.h"

#include <cmath>

#include "core/common/validate.h"

namespace shoal {

void ValidateMedusaParameters(const MedusaParameters<double>& p) {
  const std::pair<const char*, double> all[] = {
      {"m", p.m},           {"Iz", p.Iz},     {"X_udot", p.X_udot}, {"Y_vdot", p.Y_vdot},
      {"N_rdot", p.N_rdot}, {"X_u", p.X_u},   {"Y_v", p.Y_v},       {"N_r", p.N_r},
      {"X_uu", p.X_uu},     {"Y_vv", p.Y_vv}, {"N_rr", p.N_rr}};
  // The field's name is built only for a value that fails (the certificates construct the laws,
  // and so validate the model, once per box).
  for (const auto& [name, value] : all) {
    if (!std::isfinite(value)) RequireFinite(std::string("model.") + name, value);
  }
  RequirePositive("model.m", p.m);
  RequirePositive("model.Iz", p.Iz);
  if (!(p.m_u() > 0))
    ThrowParameterError("model.m_u = m - X_udot", FormatValue(p.m_u()), "must be > 0");
  if (!(p.m_v() > 0))
    ThrowParameterError("model.m_v = m - Y_vdot", FormatValue(p.m_v()), "must be > 0");
  if (!(p.m_r() > 0))
    ThrowParameterError("model.m_r = Iz - N_rdot", FormatValue(p.m_r()), "must be > 0");
  const std::pair<const char*, double> drag[] = {{"X_u", p.X_u},   {"Y_v", p.Y_v},
                                                 {"N_r", p.N_r},   {"X_uu", p.X_uu},
                                                 {"Y_vv", p.Y_vv}, {"N_rr", p.N_rr}};
  for (const auto& [name, value] : drag) {
    if (value > 0) {
      ThrowParameterError(std::string("model.") + name, FormatValue(value),
                          "must be <= 0 (drag must dissipate energy)");
    }
  }
}

double CalcSteadySurge(const MedusaParameters<double>& p, double tau_u) {
  // (a + b |u|) u = tau, a = -X_u >= 0, b = -X_|u|u >= 0: u = sign(tau) 2|tau| / (a + sqrt(a^2 + 4
  // b |tau|)), the stable form of the quadratic root (no cancellation for small tau).
  const double a = -p.X_u;
  const double b = -p.X_uu;
  const double t = std::abs(tau_u);
  const double denominator = a + std::sqrt(a * a + 4.0 * b * t);
  if (!(denominator > 0.0) || !std::isfinite(tau_u)) return 0.0;
  return std::copysign(2.0 * t / denominator, tau_u);
}

}  // namespace shoal
