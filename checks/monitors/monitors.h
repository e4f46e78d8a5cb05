#pragma once
/// @file
/// Lyapunov and ISS monitors along simulated trajectories (docs/monitors.md). For every vehicle
/// with the outer loop (4.11) (or (4.8)) and the inner loop (4.22), at every logged sample:
/// - V = 1/2 |e'|^2 (4.6) and V_dot, analytically (e'^T e'_dot with (4.7)) and from the
///   trajectory (central differences of V);
/// - the ISS input w = Gamma u_tilde + [0, v] - R^T d_tilde (4.12);
/// - the input restriction (4.16) |w| < theta lambda_min(K) and the radius (4.17)
///   rho = n artanh(|w| / (theta lambda_min(K)));
/// and they report where V failed to decrease although Prop. 4.2 requires it, the fraction of
/// time (4.16) held, where the analytic and the trajectory V_dot disagree (the model's
/// assumptions are broken), and, given a certificate's bounds, where the trajectory left them.
/// Followers' current observers: the estimate error against the ultimate bound of (5.27), and
/// (with a row at every step) V = x_tilde^T P x_tilde of (5.24) against the decrease of (5.27).
///
/// The monitors assume the thesis's constant current, `scenario.current`: a scheduled current
/// perturbation (PerturbationSchedule::kCurrent) is outside that assumption and is what the
/// consistency check must catch. A scheduled estimate error is known and enters d_tilde. A
/// scheduled leader manoeuvre (PerturbationSchedule::manoeuvre) is known too: the leader's d and
/// its followers' broadcasts are those of the manoeuvring virtual target (ApplyLeaderManoeuvre),
/// and its steps in [dV, dw] are input jumps, as a step of the estimate error is.

#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "core/sim/scenario.h"
#include "core/sim/simulation.h"

namespace shoal::checks {

/// The bounds and conclusion of a Prop. 4.2 certificate, to check a trajectory against.
struct CertifiedBounds {
  double from_time{0.0};  ///< check from this time on (s)
  /// hypothesis: |Gamma [u - u_d, r - r_d]| / |Gamma| <= u_tilde, |Gamma| = max(1, |delta|)
  /// (what (4.12)-(4.16) use of the inner-loop error)
  double u_tilde{0.0};
  double v{0.0};              ///< hypothesis: |v| <= v
  double d_tilde{0.0};        ///< hypothesis: |d - d_hat| <= d_tilde
  double e_prime_bound{0.0};  ///< conclusion: |e'(t)| <= max(|e'(from_time)|, e_prime_bound)
};

/// The bounds of a Prop. 4.2 certificate file (`shoal certify`): the upper ends of its input
/// bounds and of "ultimate_bound_e_prime", checked from `from_time` on.
/// @throws ParameterError naming the file if it cannot be read, is not a certificate, is not
/// for proposition 4.2 or did not pass.
CertifiedBounds LoadCertifiedBounds(const std::string& path, double from_time);

struct MonitorOptions {
  double theta{0.5};  ///< 0 < theta < 1, as in (4.16)-(4.17)
  /// Over a sample interval where decrease is required at both ends, V must fall by at least
  /// (1 - decrease_tolerance) of the required decrease (trapezoid of (1 - theta) e'^T K
  /// tanh(e'/n)).
  double decrease_tolerance{0.05};
  /// |V_dot trajectory - V_dot analytic| > model_abs_tolerance + model_rel_tolerance |V_dot
  /// analytic| is a model violation.
  double model_abs_tolerance{1e-3};
  double model_rel_tolerance{0.1};
  /// Observers: the error must stay within the ultimate bound of (5.27) after this time (s).
  double observer_settle_time{30.0};
  /// The observer's decrease is checked only where |x_tilde| >= max((5.27) radius, this): below
  /// it the sampled observer's second-order effects (z, y moving within a step) dominate.
  double observer_floor{1e-3};
  std::size_t max_events{50};  ///< per vehicle and check; the count is always complete
  bool has_certificate{false};
  CertifiedBounds certificate;
};

/// @throws ParameterError for theta outside (0, 1), negative tolerances or a negative
/// settle time (fields "monitors.theta", ...).
void ValidateMonitorOptions(const MonitorOptions& options);

/// A run of consecutive samples that violate one check.
struct MonitorEvent {
  std::string
      check;  ///< "decrease", "model", "input_restriction_4_16", "certificate_*", "observer_5_27"
  double t_start{0.0};
  double t_end{0.0};
  double t_worst{0.0};
  double value{0.0};                               ///< the checked quantity at t_worst
  double limit{0.0};                               ///< what it had to stay within
  Vector6<double> state{Vector6<double>::Zero()};  ///< [x, y, psi, u, v, r] at t_worst
};

struct VehicleMonitor {
  std::string vehicle;
  bool applicable{false};
  std::string reason;  ///< why not applicable
  std::vector<double> t;
  std::vector<double> V;                 ///< 1/2 |e'|^2
  std::vector<double> V_dot_analytic;    ///< e'^T e'_dot, (4.7)
  std::vector<double> V_dot_trajectory;  ///< central differences of V
  std::vector<double> w_norm;            ///< |w| (4.12)
  std::vector<double> radius;            ///< (4.17); +inf where (4.16) fails
  std::vector<bool> decrease_required;   ///< (4.16) holds and |e'| >= rho
  double lambda_min_K{0.0};
  double input_restriction_fraction{0.0};  ///< of the samples where (4.16) held
  long decrease_checked{0};                ///< sample intervals where decrease was required
  long decrease_violations{0};
  long model_violations{0};
  double max_model_mismatch{0.0};  ///< max |V_dot trajectory - V_dot analytic|
  /// A sampled outer law's rate (Hz; 0 = continuous). Its w (4.12) takes u_tilde against the law
  /// at each logged sample's state, so the zero-order hold's error is part of the input.
  double sampled_outer_rate{0.0};
  /// max |Gamma (u_bar_d held - u_bar_d of the law now)| over the logged samples (m/s); a sample
  /// that falls on a tick sees none, so log faster than the law (output_rate > rate) to see it.
  double max_hold_error{0.0};
  long input_restriction_violations{0};  ///< samples where (4.16) failed
  bool certificate_checked{false};
  long certificate_violations{0};
  bool has_observer{false};
  double observer_ultimate_bound{
      0.0};  ///< (5.27) times sqrt(lambda_max(P)/lambda_min(P)), |b| = max |v|
  double observer_max_error{0.0};  ///< max |Vc - Vc_hat| after the settle time
  long observer_violations{0};
  /// x_tilde^T P x_tilde against (5.27), from the observer replayed on the logged rows.
  bool observer_lyapunov_checked{false};
  std::string observer_lyapunov_reason;  ///< why not checked
  double observer_replay_error{0.0};     ///< max |replayed Vc_hat - logged Vc_hat|
  long observer_decrease_checked{0};
  long observer_decrease_violations{0};
  std::vector<MonitorEvent> events;

  /// A violation of a claim (decrease, model consistency, certificate, observer); a failed
  /// hypothesis (4.16) alone is reported but is not one.
  bool violated() const {
    return decrease_violations + model_violations + certificate_violations + observer_violations +
               observer_decrease_violations >
           0;
  }
};

struct MonitorReport {
  MonitorOptions options;
  std::vector<VehicleMonitor> vehicles;
  bool violated() const;
};

/// Runs the monitors on a finished simulation of `scenario`.
/// @throws ParameterError as ValidateMonitorOptions.
MonitorReport RunMonitors(const Scenario& scenario, const SimulationResult& result,
                          const MonitorOptions& options = {});

/// The report as a JSON object (the `monitors` section of summary.json): per vehicle the counts,
/// fractions and events; no time series.
std::string FormatMonitorsJson(const MonitorReport& report);

/// Writes monitors-V.svg into `dir`: V(t) per vehicle with the samples where decrease is
/// required marked, and |w| against theta lambda_min(K). Returns the path.
std::string WriteMonitorFigure(const MonitorReport& report, const std::string& dir);

}  // namespace shoal::checks
