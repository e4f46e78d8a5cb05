#pragma once
/// @file
/// The falsify-versus-certify sandwich: the worst |e'| a search found (a lower bound on the
/// true worst case) against the Prop. 4.2 certificate for the same input bounds (an upper
/// bound). A ratio above 1 would be a counterexample to the certificate.

#include <optional>
#include <string>

#include "checks/closed_loop/plan.h"
#include "checks/worst_case/vehicle_problem.h"
#include "proofs/certificate.h"
#include "proofs/closed_loop.h"

namespace shoal::checks {

struct SandwichResult {
  bool available{false};
  std::string reason;          ///< why not available, or what was certified
  double worst{0.0};           ///< the worst |e'| found (m)
  double certified{0.0};       ///< max(|e'(start)|, certified ultimate bound on |e'|) (m)
  double ratio{0.0};           ///< worst / certified
  bool counterexample{false};  ///< ratio > 1: the certificate's claim is broken by the signal
  // The certificate's inputs: the bounds of (4.12)-(4.16) along the worst trajectory.
  double theta{0.0};
  /// max |Gamma [u - u_d, r - r_d]| / |Gamma| over the window, times kInputMargin: the
  /// certificate's u_tilde input (only Gamma u_tilde enters (4.12))
  double u_tilde_bound{0.0};
  double v_bound{0.0};  ///< max |v| over the window, times kInputMargin
  /// leaders: the search's bound on |d_tilde| (norm; box: sqrt(2) times), or without a signal
  /// the largest |d - d_hat| measured; followers: the largest true |d - d_hat| measured
  double d_tilde_bound{0.0};
  /// followers: max |w(t)| of (4.12) times kInputMargin, the certificate's W (given directly,
  /// as `shoal certify` does with measured bounds); -1: leaders (the component bounds)
  double w_bound{-1.0};
  /// followers: max |Vc_hat - Vc| over the window (the observer's part of d_tilde)
  double observer_error{0.0};
  /// "measured" (along the worst trajectory) or "nominal" (along the zero-signal run)
  std::string inputs;
  double ultimate_bound{0.0};  ///< the certificate's "ultimate_bound_e_prime" (m)
  double e_prime_start{0.0};   ///< |e'| at the window's start (m)
  std::string certificate_verdict;
  double certificate_seconds{0.0};
  /// With CertificateInputs::kClosedLoop (CalcClosedLoopSandwich); unset otherwise.
  struct ClosedLoop {
    double current{0.0};  ///< the certificate's bound.current: |Vc| + the current signal's bound
    double d_tilde{0.0};  ///< its bound.d_tilde: the d source's error + the signal's bound
    int start_segment{0};
    /// V_m(x(T0)) / level[L] of the start segment's mode m: <= 1 for the claim to cover the
    /// window (and the entry time from the start's level must fit in what is left of the segment)
    double start_level{0.0};
    /// max over the window of V_m(x(t)) / level[L], m the mode of t's segment: above 1 the worst
    /// trajectory left a certified set, a counterexample
    double max_level{0.0};
    std::string standing;  ///< the certificate's: "proved" when it passed
    /// the screen's one band did not pass, so the whole certificate was not made (the verdict
    /// and standing are the screen's)
    bool screen_only{false};
    /// the certificate file (FormatCertificateJson); empty when the screen stopped the search
    std::string certificate_json;
  };
  std::optional<ClosedLoop> closed_loop;
};

/// Measured bounds are inflated by this factor so that they cover the trajectory between the
/// integration steps too.
inline constexpr double kInputMargin = 1.01;

/// Ratio and verdict of a worst value against a certified bound.
SandwichResult CompareWithBound(double worst, double certified);

/// Certifies Prop. 4.2 (proofs::CertifyProp42) for the vehicle's gains and input bounds, and
/// compares. The bounds come from `worst` (CertificateInputs::kMeasured: a valid certificate
/// for the signal found, so a ratio above 1 would contradict Prop. 4.2) or from the zero-signal
/// run (kNominal: the bounds `shoal certify` measures; a signal that leaves them can break the
/// certificate, and the sandwich then reports the counterexample). Leaders: u_tilde and v
/// measured, d_tilde from the search's bound (ISS components); followers: W = max |w(t)| with
/// the true d_tilde (observer error and path-generator error).
/// Not available for the Lyapunov-margin objective, or when the certificate does not pass
/// (for example when the measured input breaks (4.16)); `reason` says why.
/// With CertificateInputs::kClosedLoop, CalcClosedLoopSandwich (on one thread) instead.
SandwichResult CalcSandwich(const WindowProblem& problem, const WindowTrajectory& worst,
                            double worst_value);

/// A leader's whole closed loop (proofs/closed_loop.h, issue 15) against the worst signal: the
/// certificate is planned for the scenario (checks::PlanClosedLoop) with the signal's bound added
/// to its exogenous inputs (ClosedLoopSandwichInputs: estimate-error: bound.d_tilde; current:
/// bound.current and, as the vehicle does not know it, bound.d_tilde; a box bound counts sqrt(2)
/// times), so nothing in it is measured. Its band obligations hold at every value of the inputs in
/// their boxes, so for a signal that varies in time too. Whether its claim covers the window is
/// decided first (CheckClosedLoopCoverage), and the certificate is made only when it would. Then a
/// screen (kClosedLoopScreenBoxes) stops a bound past the plan's room in seconds, and the whole
/// certificate is made and compared (CompareWithClosedLoop): |e'| <= mode[m].bound.e_prime while
/// a segment of mode m lasts, so on the window the largest of these over the modes it visits (at a
/// switch instant itself, where the state is in both sets, the smaller of the two); a ratio above
/// 1 against it, or a state of the worst trajectory outside its segment's set
/// (relative slack 1e-6 for the integration), is a counterexample. Not available when the claim
/// does not cover the window or the certificate does not pass; `reason` says why. `threads` for
/// the bands (the file is the same); `plan` the planner's options (the tests' smaller plans).
SandwichResult CalcClosedLoopSandwich(const WindowProblem& problem, const WindowTrajectory& worst,
                                      double worst_value, int threads = 1,
                                      const ClosedLoopPlanOptions& plan = {});
/// The same with the certificate's inputs given (ClosedLoopSandwichInputs, its threads set).
SandwichResult CalcClosedLoopSandwich(const WindowProblem& problem, const WindowTrajectory& worst,
                                      double worst_value, const proofs::ClosedLoopInputs& inputs);

/// Whether the closed-loop certificate made from `inputs` covers the window of `worst`: the window
/// lies in the mission, its start x(T0) is in the start segment's set {V_m <= level[L]}, and when
/// the window runs past that segment's end the time to reach {V_m <= level[0]} from x(T0)'s level
/// (the bands' rates) fits in what is left of the segment. Decided in double, with a relative
/// margin of 1e-9. `uncovered` is empty when it covers the window, else says why.
struct ClosedLoopCoverage {
  std::string uncovered;
  int start_segment{0};
  double start_level{0.0};  ///< V_m(x(T0)) / level[L]
};
ClosedLoopCoverage CheckClosedLoopCoverage(const WindowProblem& problem,
                                           const WindowTrajectory& worst,
                                           const proofs::ClosedLoopInputs& inputs);

/// Before the whole certificate, CalcClosedLoopSandwich certifies the first segment's innermost
/// band alone within this many boxes (ClosedLoopScreenInputs); when that does not pass, the
/// sandwich is not available and the other bands are not searched. At the plan's rate S1's band
/// needs 29 195 boxes at |d - d_hat| <= 1e-4 m/s (48 715 with a current of 1e-4 m/s too).
inline constexpr long kClosedLoopScreenBoxes = 200000;
/// The screen's inputs: mode segments[0].mode with its levels [level[0], level[1]] and first rate,
/// as the one mode of one segment (so no dwell or entry), the budget at most
/// kClosedLoopScreenBoxes.
proofs::ClosedLoopInputs ClosedLoopScreenInputs(const proofs::ClosedLoopInputs& inputs);

/// The certificate's inputs: the plan of the problem's scenario and vehicle with the signal's
/// bound added (threads = 1).
proofs::ClosedLoopInputs ClosedLoopSandwichInputs(const WindowProblem& problem,
                                                  const ClosedLoopPlanOptions& plan = {});
/// The comparison of `worst` (and `worst_value`) with `certificate`, made from `inputs`: the
/// coverage first, then the verdict, then the bound and the sets along the trajectory.
SandwichResult CompareWithClosedLoop(const WindowProblem& problem, const WindowTrajectory& worst,
                                     double worst_value, const proofs::ClosedLoopInputs& inputs,
                                     const proofs::Certificate& certificate);

}  // namespace shoal::checks
