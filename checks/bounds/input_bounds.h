#pragma once
/// @file
/// The one input-bound policy (issue 15, docs/input-bounds.md): the bounds on the inputs of
/// Prop. 4.2's ISS input w (4.12) that `shoal certify`, `shoal tune`, `shoal geometry`'s
/// certified separation, the monitors and the worst-case sandwich give a certificate, each with
/// its provenance (proofs::Source):
/// - **exogenous** where the scenario fixes it by construction (a leader's exact d: d~ = 0; one
///   that ignores the current: |Vc|; one with no feedforward and no manoeuvre: the mission's
///   speed + |Vc|), or where the user gives a bound on the estimate error d~;
/// - **assumed** where the user gives a bound on a state of the loop (u~, v): which option;
/// - **measured** otherwise: the largest value over a measuring window of one run, times a
///   factor. A sampled maximum is *not* inflated by a proved bound on the motion between
///   samples, and the provenance says so: it is an observation, and a certificate that uses it
///   is conditional.
///
/// The signals are those of the simulation as it ran (LoopSignals): u~ against the law at the
/// row's own state (a sampled law's hold is part of w), the true d = pd_dot - Vc of the target
/// (a leader's manoeuvre included; a follower's target by central differences of the logged
/// target) and the vehicle's own d_hat.

#include <cstddef>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/guidance/mission.h"
#include "core/sim/scenario.h"
#include "core/sim/simulation.h"
#include "proofs/certificate.h"
#include "proofs/prop42.h"

namespace shoal::checks {

/// The window of every measured bound: from <= t <= end - end_margin. The end is left out
/// because when the mission ends the target stops and u_d jumps.
struct MeasuringWindow {
  double from{60.0};       ///< s, >= 0
  double end_margin{2.0};  ///< s, >= 0
  [[nodiscard]] bool Contains(double t, double duration) const {
    return t >= from && t <= duration - end_margin;
  }
  /// "60 s <= t <= the end - 2 s"
  [[nodiscard]] std::string Describe() const;
};

/// The factor every measured maximum is multiplied by unless a command is given another
/// (`--bound-factor`): a margin for other gains and other runs, not a proof.
inline constexpr double kDefaultBoundFactor = 1.2;

/// The signals of (4.12) of one vehicle at each row of a run. NaN where a row cannot form them.
struct LoopSignals {
  std::vector<double> t;
  double duration{0.0};                  ///< the run's duration (the window's end)
  double delta{0.0};                     ///< the vehicle's delta (4.6)
  std::vector<Vector2<double>> u_tilde;  ///< [u - u_d, r - r_d], u_bar_d of the law at this row
  std::vector<double> v;                 ///< sway (m/s)
  std::vector<Vector2<double>> d;        ///< d = pd_dot - Vc in {I} (m/s)
  std::vector<Vector2<double>> d_hat;    ///< the vehicle's estimate of d in {I}
  std::vector<Vector2<double>> w;        ///< (4.12): Gamma u~ + [0, v] - R(psi)^T (d - d_hat)
  /// |Gamma u~| / |Gamma| with |Gamma| = max(1, |delta|): what Prop. 4.2's u~ bounds (its W is
  /// |Gamma| u~ + v + d~, and (4.12) uses only Gamma u~).
  [[nodiscard]] double GammaUTildeNorm(std::size_t k) const;
};

/// A leader's virtual target at the rows of r, as Simulate moved it: the mission's, or under a
/// scheduled manoeuvre (PerturbationSchedule::manoeuvre) the manoeuvring one.
std::vector<PathSample<double>> LeaderTargets(const Scenario& scenario, std::size_t index,
                                              const SimulationResult& r);

/// The signals of vehicle `index` of `scenario` along `r` (a run of that scenario). A
/// full-information vehicle (4.8) feeds its sway forward: [0, v] is not part of its w. With
/// `scheduled_current`, a scheduled current perturbation (PerturbationSchedule::kCurrent) is part
/// of the true d (as Simulate applies it) but not of the vehicle's d_hat; without it the current
/// is the scenario's constant one (what the monitors assume, and test).
LoopSignals CalcLoopSignals(const Scenario& scenario, const SimulationResult& r, std::size_t index,
                            bool scheduled_current = false);

/// One bound with where it comes from.
struct InputBound {
  double value{std::numeric_limits<double>::quiet_NaN()};
  proofs::Provenance provenance;
};

/// The bounds Prop. 4.2 (and 4.6's d~) consume, for one vehicle.
struct InputBounds {
  InputBound u_tilde;  ///< |Gamma u~| / |Gamma|
  InputBound v;        ///< |v| (m/s)
  InputBound d_tilde;  ///< |d - d_hat| (m/s)
  /// |w| of (4.12) directly (m/s), used instead of the components when no bound is given
  /// (value < 0: not used). Smaller than |Gamma| u~ + v + d~ when the yaw-rate error dominates u~.
  InputBound w;
  [[nodiscard]] bool UsesW() const { return w.value >= 0.0; }
  /// Sets Prop42Inputs::u_tilde, v, d_tilde and w, and the provenance keys "bound.u_tilde",
  /// "bound.v", "bound.d_tilde" and "bound.w" (only when used).
  void ApplyTo(proofs::Prop42Inputs* in,
               std::map<std::string, proofs::Provenance>* provenance) const;
};

/// A bound the user gives (NaN: not given), with the option or key that gave it.
struct GivenBound {
  double value{std::numeric_limits<double>::quiet_NaN()};
  std::string option;
  [[nodiscard]] bool given() const { return value == value; }
};

struct InputBoundOptions {
  MeasuringWindow window;
  double factor{kDefaultBoundFactor};  ///< >= 1, finite
  GivenBound u_tilde{.option = "--u-tilde"};
  GivenBound v{.option = "--v"};
  GivenBound d_tilde{.option = "--d-tilde"};
  /// Which run the measurements come from, for the provenance ("a simulation of S1").
  std::string run;
  /// The option that sets window.from, named when the window holds no row.
  std::string window_option{"--from"};
  /// The delta (4.6) the measured u~ and |w| must hold for, as an interval (NaN: the vehicle's
  /// own): tune's candidates have other deltas, and (4.12) weighs the yaw-rate error by delta.
  /// u~ is taken at its worst delta of the interval, |w| at its worst end (it is convex in delta).
  double delta_lo{std::numeric_limits<double>::quiet_NaN()};
  double delta_hi{std::numeric_limits<double>::quiet_NaN()};
};

/// @throws ParameterError for a factor < 1 or not finite, a negative or non-finite window or
/// given bound (naming its option).
void ValidateInputBoundOptions(const InputBoundOptions& options);

/// The policy's d~ where the scenario fixes it by construction (exogenous): a leader's exact d
/// (0), one that ignores the current (|Vc|), one with no feedforward and no manoeuvre (the
/// mission's speed + |Vc|); nullopt where it does not (a follower, a scheduled estimate error or
/// current). @throws ParameterError for an index past the scenario's vehicles.
std::optional<InputBound> ExogenousDTilde(const Scenario& scenario, std::size_t index);

/// The policy: vehicle `index` of `scenario`, measured along `r` where a bound is neither
/// given nor exogenous. Deterministic: the same vehicle, run, window, factor and given bounds
/// give the same bounds in every command. A scheduled current perturbation or estimate error, or
/// a manoeuvre (for a leader without feedforward), leaves d~ measured, never "by construction".
/// @throws ParameterError for a scenario with the Ch. 6 realism (its vehicles' d_hat and current
/// are not those of the continuous loop the policy reads), or a window with no row.
InputBounds MeasureInputBounds(const Scenario& scenario, const SimulationResult& r,
                               std::size_t index, const InputBoundOptions& options);

/// The measured part of the policy on signals that do not come from a SimulationResult (the
/// worst-case search's trajectories): the maxima over the rows `in_window` accepts, times
/// `factor`, each measured with the note `note`.
InputBounds ReduceLoopSignals(const LoopSignals& signals,
                              const std::function<bool(std::size_t)>& in_window, double factor,
                              const std::string& note,
                              double delta_lo = std::numeric_limits<double>::quiet_NaN(),
                              double delta_hi = std::numeric_limits<double>::quiet_NaN());

}  // namespace shoal::checks
