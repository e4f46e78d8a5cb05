#pragma once
/// @file
/// `shoal tune` as a library call (issue 17: a library user can reproduce the command): on one
/// vehicle of a scenario, the optional grid stages (the inner-loop gains, a follower's observer
/// poles), the input bounds of the one input-bound policy (checks/bounds/input_bounds.h)
/// measured with the scenario's own gains, the certified search of checks/tune/tune.h around
/// them, the re-check of the assumed bounds along the tuned run, and the optional worst-case and
/// geometry constraints. The CLI writes what this returns (tune.json, certificate.json,
/// tuned-scenario.yaml); the Python module returns the same content.

#include <atomic>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "checks/bounds/input_bounds.h"
#include "checks/tune/tune.h"
#include "core/sim/scenario.h"
#include "proofs/certificate.h"

namespace shoal::tune {

/// The command's options. Ranges left empty are built around the scenario's own gains
/// (k0/2..2k0, n0/2..2n0, 2delta0..delta0/2; k in 0.2..1 when K is not diag(k, k)). Errors name
/// the CLI's options (--k, --from, ...).
struct ScenarioTuneOptions {
  std::string vehicle;  ///< empty: the first
  std::optional<Range> k, n, delta;
  int divisions{3}, refinements{3}, threads{1}, max_boxes{20000};
  double theta{0.5}, from{60.0};
  double u_tilde{NAN}, v{NAN}, d_tilde{NAN};  ///< given bounds (NaN: the policy's)
  double bound_factor{checks::kDefaultBoundFactor};
  std::string objective{"bound"};  ///< bound, tracking, effort or mix
  std::vector<double> weights;     ///< mix only: three weights
  double max_r_d{std::numeric_limits<double>::infinity()},
      max_u_d{std::numeric_limits<double>::infinity()};
  double safety_radius{NAN}, acoustic_range{NAN};
  std::optional<Range> k_u, k_r;         ///< the inner-loop stage (either starts it)
  std::optional<Range> damping, w1, w2;  ///< the observer stage (any starts it)
  int inner_divisions{3}, observer_divisions{3};
  double max_tau_u{std::numeric_limits<double>::infinity()},
      max_tau_r{std::numeric_limits<double>::infinity()};
  /// How the candidates are certified (TuneSpec::method): "analytic" (the default; the chosen box
  /// is cross-checked by the branch and bound) or "bnb".
  std::string method{"analytic"};
  int worst_case_iterations{0};  ///< 0: no worst-case constraint
  double worst_case_bound{0.02};
  /// --rate (Hz): the chosen box's centre gains, the tuned scenario's, must also pass the
  /// sampled-data certificate (proofs/sampled.md) of (4.11) sampled and held at this rate: the
  /// certified boxes are tried in score order, at most rate_tries of them, and the first whose
  /// sampled certificate passes is chosen (TuneSpec::accept). NaN: no rate constraint. For a
  /// mission leader that the closed-loop certificate covers (checked before the search), whose
  /// controller.rate is 0 (continuous in the scenario) or this rate.
  double rate{NAN};
  long rate_max_boxes{400000};  ///< --rate-max-boxes: the sampled certificate's budget per band
  int rate_tries{3};            ///< --rate-tries, in [1, 100]
};

struct ScenarioTuneResult {
  /// tune.json's text (the stages, the bounds with their provenance, every candidate, the
  /// scenario's gains, the chosen box). Empty on an MPI rank other than 0.
  std::string json;
  bool found{false};  ///< a box was chosen: certificate and tuned_scenario are set
  std::optional<proofs::Certificate> certificate;
  std::optional<Scenario> tuned_scenario;  ///< named "<scenario>-tuned", the box's centre
  /// With --rate and a box found: the sampled certificate of the tuned scenario's gains at the rate
  /// (passed), bound to tuned_scenario (its evidence's scenario_sha256).
  std::optional<proofs::Certificate> sampled_certificate;
  bool searched{false};     ///< the certified search ran (no stage ended the command)
  bool interrupted{false};  ///< stopped by `stop`: a partial report
  std::size_t candidates{0};
  double seconds{0.0};
  /// 0: found, every check holds; 1: nothing found, or a check failed; 130: interrupted.
  int code{0};
  std::vector<std::string> messages;  ///< what the command prints, in order
};

/// Runs `shoal tune` on `scenario`. `say` (optional) receives each message as it is produced
/// (they are also in the result); `progress` and `stop` are those of Tune. Deterministic: the
/// same options give the same bytes on any thread or rank count.
/// @throws ParameterError naming the option for any bad option or a vehicle it does not apply to.
ScenarioTuneResult TuneScenario(const Scenario& scenario, const ScenarioTuneOptions& options,
                                const TuneProgress& progress = {},
                                const std::atomic<bool>* stop = nullptr,
                                const std::function<void(const std::string&)>& say = {});

}  // namespace shoal::tune
