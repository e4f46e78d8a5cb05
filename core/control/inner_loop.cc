#include "core/control/inner_loop.h"

#include "core/common/validate.h"

namespace shoal {

void ValidateInnerLoopGains(const InnerLoopGains<double>& g, const std::string& prefix) {
  RequirePositive(prefix + ".k_u", g.k_u);
  RequirePositive(prefix + ".k_r", g.k_r);
}

template class InnerLoopController<double>;
template class InnerLoopController<AutoDiffXd>;

}  // namespace shoal
