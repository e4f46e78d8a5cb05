#pragma once
/// @file
/// The certified sampling period of a leader's outer law (issue 16, part 3; proofs/sampled.md):
/// a sandwich on the period of (4.11) sampled and held. Below: the largest period whose sampled
/// certificate (proofs/closed_loop.h with period > 0) passes, found by bisection, each test a
/// full certificate; a certificate at h covers every sampling whose intervals are at most h.
/// Above: the smallest period at which the scenario's own simulation with `controller.rate =
/// 1/h` loses the track, a divergence witness that replays in `shoal simulate`.

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "core/sim/scenario.h"
#include "proofs/certificate.h"

namespace shoal::checks {

struct PeriodSearchOptions {
  /// Bisection stops when the untested gap is within this relative width: upper / lower <= 1 + it.
  double tolerance{0.1};
  double min_period{1e-4};  ///< s: no certificate is tried below it
  long max_boxes{400000};   ///< each tested certificate's budget per band
  int threads{1};           ///< each certificate's bands on threads (the same bytes for any count)
  /// The run diverges when max |e| after the first switch exceeds max(1 m, this * the continuous
  /// run's).
  double divergence_factor{10.0};
  double max_simulated_period{1.0};  ///< s: the simulated grid stops here
  int screen_points{2000};           ///< seeded points per band of the screen (ScreenSampledPeriod)
};

/// One simulated period: its max |e| after the first switch (m).
struct SimulatedPeriod {
  double period{0.0};
  double dt{0.0};
  double max_error{0.0};
  bool diverged{false};
};

struct PeriodTrial {
  double period{0.0};
  proofs::Verdict verdict{proofs::Verdict::kInconclusive};
  double seconds{0.0};
};

/// The screen of one period: the largest g / V = (V_dot + gamma V) / V found at seeded points of
/// every band of the planned certificate, with the hold's offset at each corner of its enclosure
/// there (double). Positive: a point where the certificate's band function is positive for an
/// offset its enclosure holds, so no enclosure of it can prove the band: the certificate at this
/// period cannot pass. Not a proof of anything; it saves the minutes of a certificate that cannot
/// pass (a sampled band has no certified counterexample: the hold's tau = 0 is the continuous
/// loop, which decreases).
struct PeriodScreen {
  double period{0.0};
  double worst{0.0};  ///< max g / V found
  int mode{0};
  int band{0};
  [[nodiscard]] bool passes() const { return worst < 0.0; }
};
PeriodScreen ScreenSampledPeriod(const Scenario& scenario, std::size_t vehicle, double period,
                                 const PeriodSearchOptions& options);

struct PeriodSandwich {
  /// The largest tested period whose certificate passed (0: none passed); `certificate` is it (or,
  /// when none passed, the one at the smallest period tried).
  double certified{0.0};
  proofs::Certificate certificate;
  std::vector<PeriodTrial> trials;  ///< the certificates, in the order tested
  /// The screen's bisection: its largest passing period and smallest failing one (0 / NaN if none).
  std::vector<PeriodScreen> screens;
  double screen_passed{0.0};
  double screen_failed{0.0};
  double continuous_max_error{0.0};  ///< the continuous run's max |e| after the first switch (m)
  /// The smallest simulated period at which the run diverged (NaN: none up to
  /// max_simulated_period), with its max |e|, and the largest simulated one below it that did not.
  double diverging{0.0};
  double diverging_max_error{0.0};
  double stable{0.0};
  std::vector<SimulatedPeriod> simulated;
  std::string witness;  ///< the `shoal simulate` command that replays the divergence ("" if none)
};

/// The simulated upper bound alone: periods j dt (the scenario's dt) for j = 1, 2, ... until the
/// run diverges, then refined on a grid ten times finer between the last stable and the first
/// diverging one. @throws ParameterError for a vehicle index past the scenario's or options out
/// of range.
PeriodSandwich FindDivergingPeriod(const Scenario& scenario, std::size_t vehicle,
                                   const PeriodSearchOptions& options);

/// Geometric bisection of a monotone predicate below `upper` (where it is taken to fail): the
/// largest tested period at which `passes` holds, starting from `start` (< upper) and halving
/// down to min_period while it fails, then bisecting until upper / lower <= 1 + tolerance. Each
/// call is recorded in `trials` (verdict passed or not). 0 if none passed. @throws ParameterError
/// unless start, upper, options.tolerance and options.min_period are finite and > 0.
double BisectPeriod(const std::function<proofs::Verdict(double)>& passes, double start,
                    double upper, const PeriodSearchOptions& options,
                    std::vector<PeriodTrial>* trials);

/// The sandwich: FindDivergingPeriod; the screen's bisection below it (seconds); then the
/// certificates (checks::PlanClosedLoop with options.period, proofs::CertifyClosedLoop), each a
/// full certificate, from the screen's largest passing period down (BisectPeriod with upper =
/// the screen's smallest failing period); if the screen passes nowhere, one certificate at the
/// smallest period it tried. With no diverging period the screen starts from
/// max_simulated_period. Deterministic.
PeriodSandwich SearchSampledPeriod(const Scenario& scenario, std::size_t vehicle,
                                   const PeriodSearchOptions& options);

}  // namespace shoal::checks
