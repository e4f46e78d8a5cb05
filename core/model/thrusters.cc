#include "core/model/thrusters.h"

#include <string>
#include <utility>

#include "core/common/validate.h"

namespace shoal {

void ValidateThrusterConfig(const ThrusterConfig& c, const std::string& prefix) {
  for (const auto& [name, value] : {std::pair<const char*, double>{"arm", c.arm},
                                    {"max_forward", c.max_forward},
                                    {"max_reverse", c.max_reverse}}) {
    RequireFinite(prefix + "." + name, value);
    RequirePositive(prefix + "." + name, value);
  }
}

}  // namespace shoal
