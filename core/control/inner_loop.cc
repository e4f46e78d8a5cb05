#include "core/control/inner_loop.h"

#include "core/common/validate.h"

namespace shoal {

void ValidateInnerLoopGains(const InnerLoopGains<double>& g, const std::string& prefix) {
  RequirePositive(prefix + ".k_u", g.k_u);
  RequirePositive(prefix + ".k_r", g.k_r);
}

SHOAL_DEFINE_TEMPLATES_ON_DEFAULT_SCALARS(SHOAL_INNER_LOOP_TEMPLATES)

}  // namespace shoal
