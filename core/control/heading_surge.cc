#include "core/control/heading_surge.h"

#include "core/common/validate.h"
#include "core/control/outer_loop.h"

namespace shoal {

void ValidateHeadingSurgeGains(const HeadingSurgeGains<double>& g, const std::string& prefix) {
  // K and n obey the same rules as in (4.11); delta does not enter (6.2).
  OuterLoopGains<double> outer;
  outer.K = g.K;
  outer.n = g.n;
  ValidateOuterLoopGains(outer, prefix);
  RequirePositive(prefix + ".hold_enter", g.hold_enter);
  RequirePositive(prefix + ".hold_exit", g.hold_exit);
  if (!(g.hold_exit > g.hold_enter)) {
    ThrowParameterError(prefix + ".hold_exit", FormatValue(g.hold_exit),
                        "must be > hold_enter = " + FormatValue(g.hold_enter) + " (hysteresis)");
  }
  RequirePositive(prefix + ".max_heading_rate", g.max_heading_rate);
}

void ValidateHeadingPidGains(const HeadingPidGains<double>& g, const std::string& prefix) {
  RequirePositive(prefix + ".kp_psi", g.kp_psi);
  RequireNonNegative(prefix + ".ki_psi", g.ki_psi);
  RequireNonNegative(prefix + ".kd_psi", g.kd_psi);
  RequirePositive(prefix + ".kp_u", g.kp_u);
  RequireNonNegative(prefix + ".ki_u", g.ki_u);
  RequirePositive(prefix + ".integral_limit", g.integral_limit);
}

SHOAL_DEFINE_TEMPLATES_ON_DEFAULT_SCALARS(SHOAL_HEADING_SURGE_TEMPLATES)

}  // namespace shoal
