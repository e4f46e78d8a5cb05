#pragma once
/// @file
/// The acoustic network of the trials (Sec. 6.2): a TDMA cycle with one slot per transmitting
/// node, propagation and processing delays, quantised fields, message loss and burst
/// dropouts. All of it is configuration plus small pure functions: the simulation
/// (core/sim/sea_trial.h) decides who transmits what in which slot.

#include <string>

#include "core/comms/random.h"

namespace shoal {

/// Acoustic channel settings. Defaults: the thesis gives the 5 s cycle and says every field is
/// quantised "with non-negligible quantisation steps" (Sec. 6.2) without the steps; the steps,
/// delays and losses below are documented assumptions (docs/realism.md).
struct AcousticConfig {
  double cycle{5.0};             ///< TDMA cycle (s), thesis Sec. 6.2
  double sound_speed{1500.0};    ///< speed of sound (m/s): propagation delay = range / c
  double processing_delay{0.5};  ///< decoding and hand-over after reception (s)
  double loss_probability{0.0};  ///< each message is lost independently with this probability
  double burst_start{0.0};     ///< every message received in [start, start + duration) is lost (s)
  double burst_duration{0.0};  ///< s; 0 = no burst
  double q_position{0.1};      ///< quantisation step of relayed positions (m)
  double q_speed{0.01};        ///< of V_L (m/s)
  double q_angle{0.0087266462599716477};  ///< of chi_L and psi_M (rad; 0.5 deg)
  double q_rate{0.0005};                  ///< of w_L (rad/s)
  double q_range{0.05};                   ///< of ranges and the baseline (m)
};

/// @throws ParameterError naming "<prefix>.<field>" unless cycle, sound_speed > 0, delays and
/// steps >= 0, 0 <= loss_probability <= 1, burst fields >= 0 (all finite).
void ValidateAcousticConfig(const AcousticConfig& config,
                            const std::string& prefix = "realism.acoustic");

/// x rounded to the nearest multiple of `step` (step 0: x unchanged). Non-finite x stays so.
inline double Quantize(double x, double step) {
  if (!(step > 0.0)) return x;
  return step * std::nearbyint(x / step);
}

/// The start of slot `slot` of `slots` in TDMA cycle `cycle_index` (s).
inline double SlotTime(const AcousticConfig& config, long cycle_index, int slot, int slots) {
  return config.cycle * (static_cast<double>(cycle_index) + static_cast<double>(slot) / slots);
}

/// Whether a message received at time t falls in the burst dropout.
inline bool InBurst(const AcousticConfig& config, double t) {
  return config.burst_duration > 0.0 && t >= config.burst_start &&
         t < config.burst_start + config.burst_duration;
}

/// Decides whether one message survives: the burst first, then one loss draw (always made, so
/// the stream's draws do not depend on the burst).
inline bool Delivered(const AcousticConfig& config, double t_received, Random* rng) {
  const bool lost = rng->Bernoulli(config.loss_probability);
  return !lost && !InBurst(config, t_received);
}

}  // namespace shoal
