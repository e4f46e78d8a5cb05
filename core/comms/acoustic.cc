#include "core/comms/acoustic.h"

#include "core/common/validate.h"

namespace shoal {

void ValidateAcousticConfig(const AcousticConfig& c, const std::string& prefix) {
  RequirePositive(prefix + ".cycle", c.cycle);
  RequirePositive(prefix + ".sound_speed", c.sound_speed);
  RequireNonNegative(prefix + ".processing_delay", c.processing_delay);
  if (c.processing_delay >= c.cycle) {
    ThrowParameterError(prefix + ".processing_delay", FormatValue(c.processing_delay),
                        "must be shorter than the TDMA cycle (" + FormatValue(c.cycle) + " s)");
  }
  RequireFinite(prefix + ".loss_probability", c.loss_probability);
  if (c.loss_probability < 0.0 || c.loss_probability > 1.0) {
    ThrowParameterError(prefix + ".loss_probability", FormatValue(c.loss_probability),
                        "must be in [0, 1]");
  }
  RequireNonNegative(prefix + ".burst_start", c.burst_start);
  RequireNonNegative(prefix + ".burst_duration", c.burst_duration);
  RequireNonNegative(prefix + ".q_position", c.q_position);
  RequireNonNegative(prefix + ".q_speed", c.q_speed);
  RequireNonNegative(prefix + ".q_angle", c.q_angle);
  RequireNonNegative(prefix + ".q_rate", c.q_rate);
  RequireNonNegative(prefix + ".q_range", c.q_range);
}

}  // namespace shoal
