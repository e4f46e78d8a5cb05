#include "checks/worst_case/sandwich.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "checks/bounds/input_bounds.h"
#include "proofs/prop42.h"

namespace shoal::checks {

SandwichResult CompareWithBound(double worst, double certified) {
  SandwichResult s;
  s.available = true;
  s.worst = worst;
  s.certified = certified;
  s.ratio = worst / certified;
  s.counterexample = s.ratio > 1.0;
  return s;
}

SandwichResult CalcSandwich(const WindowProblem& problem, const WindowTrajectory& worst,
                            double worst_value) {
  const WorstCaseConfig& config = problem.config();
  if (config.objective == WorstCaseObjective::kLyapunovMargin) {
    SandwichResult s;
    s.reason = "the Prop. 4.2 certificate bounds |e'|, not the Lyapunov margin";
    return s;
  }
  const bool measured = config.certificate == CertificateInputs::kMeasured;
  const WindowTrajectory nominal =
      measured ? WindowTrajectory{}
               : problem.Trajectory(Eigen::VectorXd::Zero(problem.num_parameters()));
  const WindowTrajectory& source = measured ? worst : nominal;
  const VehicleConfig& vehicle = problem.vehicle();
  // The one input-bound policy's reduction (checks/bounds/input_bounds.h) on the trajectory's
  // signals: max |Gamma u_tilde| / |Gamma|, |v|, |d_tilde| and |w| over its rows, x kInputMargin.
  LoopSignals signals;
  signals.t = source.t;
  signals.delta = vehicle.outer.delta;
  signals.u_tilde = source.u_tilde;
  signals.d = source.d_tilde;
  signals.d_hat.assign(source.t.size(), Vector2<double>::Zero());
  signals.w = source.w;
  double observer = 0.0;
  for (std::size_t k = 0; k < source.t.size(); ++k) {
    signals.v.push_back(source.x[k](4));
    if (k < source.observer_error.size()) observer = std::max(observer, source.observer_error[k]);
  }
  const InputBounds bounds = ReduceLoopSignals(
      signals, [](std::size_t) { return true; }, kInputMargin,
      measured ? "along the worst trajectory" : "along the zero-signal run");
  proofs::Prop42Inputs in = proofs::Prop42InputsFromGains(vehicle.outer, config.theta);
  std::map<std::string, proofs::Provenance> provenance;
  bounds.ApplyTo(&in, &provenance);
  // Prop. 4.2 for a leader takes the components: w along one trajectory is not a bound for the
  // signal's other values.
  if (!problem.is_follower()) in.w = -1.0;
  if (!problem.is_follower() && measured && config.signal != PerturbationSchedule::Kind::kNone) {
    // The signal's bound; and where the vehicle's own d_hat is not exact (it ignores the current,
    // or has none), what d - d_hat reached along the worst trajectory (issue 15: a target-velocity
    // d_hat in a 0.1 m/s current against a 0.01 m/s signal bound was a spurious counterexample).
    const double signal =
        config.bound_kind == BoundKind::kNorm ? config.bound : config.bound * std::sqrt(2.0);
    in.d_tilde = std::max(signal, bounds.d_tilde.value / kInputMargin);
  }
  const proofs::Certificate cert = proofs::CertifyProp42(in);
  const double e0 = worst.e_prime_norm.front();
  SandwichResult s;
  const std::optional<proofs::Prop42Conclusions> bound = proofs::Prop42ConclusionsOf(cert);
  const std::string along =
      measured ? "measured along the worst trajectory" : "measured along the zero-signal run";
  if (bound) {
    s = CompareWithBound(worst_value, std::max(e0, bound->ultimate_bound_e_prime.hi));
    s.ultimate_bound = bound->ultimate_bound_e_prime.hi;
    s.reason = "Prop. 4.2 certificate for the bounds " + along;
  } else {
    s.reason = "the Prop. 4.2 certificate did not pass for the bounds " + along + ":";
    for (const proofs::Obligation& o : cert.obligations) {
      if (o.verdict != proofs::Verdict::kPassed)
        s.reason += " " + o.name + " (" + proofs::ToString(o.verdict) + ")";
    }
    s.worst = worst_value;
  }
  s.theta = config.theta;
  s.u_tilde_bound = in.u_tilde;
  s.v_bound = in.v;
  s.d_tilde_bound = in.d_tilde;
  s.w_bound = in.w;
  s.observer_error = observer;
  s.inputs = std::string(ToString(config.certificate));
  s.e_prime_start = e0;
  s.certificate_verdict = proofs::ToString(cert.verdict());
  s.certificate_seconds = cert.seconds;
  return s;
}

}  // namespace shoal::checks
