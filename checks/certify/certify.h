#pragma once
/// @file
/// `shoal certify` as a library call: the certificates of a scenario's vehicles (Props. 4.2,
/// 4.6 and (5.24)-(5.27)) with their input bounds from the one input-bound policy
/// (checks/bounds/input_bounds.h), their provenance, and the evidence that binds each to its
/// scenario. The CLI, the Python module and the examples call this; the certificate JSON they
/// write is the same bytes.

#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "checks/bounds/input_bounds.h"
#include "core/sim/scenario.h"
#include "proofs/certificate.h"

namespace shoal::checks {

/// What to certify. The bounds are NaN unless given (then the policy measures or derives them);
/// errors name the CLI's options (--vehicle, --from, ...).
struct CertifyRequest {
  /// Prop. 4.2 (outer-loop ISS), 4.6 (closed loop) or (5.27) (a follower's observer).
  proofs::Proposition prop{proofs::Proposition::kProp42};
  std::string vehicle;  ///< a vehicle's name; empty: the first (or, with `all`, every one)
  /// Every vehicle (or only `vehicle`) and every proposition that applies to it (4.2 and 5.27;
  /// 4.6 only on request).
  bool all{false};
  double theta{0.5};  ///< theta of Prop. 4.2 or of (5.25), in (0, 1)
  double from{60.0};  ///< the measuring window's start (s)
  double bound_factor{kDefaultBoundFactor};
  double u_tilde{NAN}, v{NAN}, d_tilde{NAN};  ///< 4.2: given bounds (--u-tilde, --v, --d-tilde)
  double d_hat{NAN}, d_hat_lateral{NAN}, d_hat_dot{NAN};  ///< 4.6
  double level{NAN}, level_outer{NAN};                    ///< 4.6
  double pd_ddot{NAN};                                    ///< 5.27, lower segment
  long max_boxes{0};                                      ///< 0: the proposition's default
  int threads{1};  ///< closed-loop: threads for its bands (execution only; the same certificate)
  /// sampled: the rate (Hz) of (4.11) sampled and held; NaN: the vehicle's controller.rate (which
  /// must then be > 0).
  double rate{NAN};
  /// sampled: search the largest certified period instead (checks/sampled/period_search.h): the
  /// certificate is the one at that period, and the sandwich is in its evidence and the notes.
  bool max_period{false};
  double period_tolerance{0.1};  ///< the search's relative stopping width
  /// 4.2: "bnb" (the branch and bound, with a cover; the default) or "analytic" (Prop42Method).
  std::string method{"bnb"};
};

/// One certificate of the request.
struct CertifiedVehicle {
  std::size_t index{0};  ///< the vehicle's index in the scenario
  std::string vehicle;
  proofs::Proposition prop{proofs::Proposition::kProp42};
  proofs::Certificate certificate;
  /// What the command says beside the certificate (e.g. that no sampled level of (4.29) decreases).
  std::vector<std::string> notes;
  /// A falsifier broke the certificate's claim (a passed closed-loop certificate's trajectories,
  /// checks/closed_loop/falsify.h): the command exits 1 and the notes say where.
  bool counterexample{false};
};

/// The propositions that apply to a vehicle: 4.2 to the law (4.11), 4.6 too when the vehicle is
/// a MEDUSA (its certificate is written for (3.13)), 5.27 to a follower's observer.
std::vector<proofs::Proposition> ApplicablePropositions(const VehicleConfig& v);

/// The policy's options for a request (the run's note names `scenario_name`).
InputBoundOptions CertifyPolicy(const CertifyRequest& request, const std::string& scenario_name);

/// @throws ParameterError for a request the scenario cannot answer: an unknown proposition or
/// vehicle, a window past the run's end, a bad factor, theta or budget, a given bound < 0.
void ValidateCertifyRequest(const Scenario& scenario, const CertifyRequest& request);

/// Sets the certificate's tool_version (ToolVersion) and library_versions ("Eigen x.y.z, " and
/// the interval libraries'), as every certificate file the tool writes carries them.
void StampVersions(proofs::Certificate* certificate);

/// Certifies the request (validated first). The run behind the measured bounds is simulated
/// once, only when a bound is measured. Each certificate carries its provenance, the tool and
/// interval-library versions and the evidence (scenario name and SHA-256 of its canonical YAML,
/// vehicle, window, factor). Deterministic.
std::vector<CertifiedVehicle> CertifyScenario(const Scenario& scenario,
                                              const CertifyRequest& request);

}  // namespace shoal::checks
