#include "core/control/vehicle_loop.h"

namespace shoal {

SHOAL_DEFINE_TEMPLATES_ON_DEFAULT_SCALARS(SHOAL_VEHICLE_LOOP_TEMPLATES)

}  // namespace shoal
