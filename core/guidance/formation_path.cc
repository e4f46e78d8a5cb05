#include "core/guidance/formation_path.h"

#include <algorithm>
#include <cmath>

#include "core/common/validate.h"

namespace shoal {

void ValidateStrategy3(double dx, double dy, const Strategy3Options& options,
                       const std::string& prefix) {
  RequirePositive(prefix + ".dx", dx);
  RequireFinite(prefix + ".dy", dy);
  RequirePositive(prefix + ".min_speed", options.min_speed);
  RequirePositive(prefix + ".max_curvature", options.max_curvature);
  if (!(std::isfinite(options.max_speed) && options.max_speed > options.min_speed)) {
    ThrowParameterError(prefix + ".max_speed", FormatValue(options.max_speed),
                        "must be finite and > min_speed = " + FormatValue(options.min_speed));
  }
  RequirePositive(prefix + ".merge_tolerance", options.merge_tolerance);
}

template class BasicStrategy3PathGenerator<double>;

SHOAL_DEFINE_TEMPLATES_ON_DEFAULT_SCALARS(SHOAL_FORMATION_PATH_TEMPLATES)

}  // namespace shoal
