#include "checks/worst_case/sandwich.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <map>
#include <sstream>

#include "checks/bounds/input_bounds.h"
#include "checks/certify/certify.h"
#include "checks/parallel/thread_pool.h"
#include "core/common/validate.h"
#include "core/io/scenario_yaml.h"
#include "core/guidance/mission.h"
#include "core/math/scalar.h"
#include "proofs/closed_loop.h"
#include "proofs/sha256.h"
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
  if (config.certificate == CertificateInputs::kClosedLoop)
    return CalcClosedLoopSandwich(problem, worst, worst_value);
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

namespace {

// Three significant digits, for the reason's words.
std::string Short(double value) {
  std::ostringstream out;
  out << std::setprecision(3) << value;
  return out.str();
}

// The path-frame state [e'_x, e'_y, u, v, phi, r] of the closed-loop certificate at step k of a
// window, and the segment of its time.
struct PathFrameSample {
  Vector6<double> x;
  int segment{0};
};
PathFrameSample PathFrameAt(const Mission& mission, const WindowTrajectory& w, std::size_t k) {
  const PathSample<double> target = mission.Evaluate(w.t[k]);
  const Vector6<double>& s = w.x[k];  // [x, y, psi, u, v, r]
  PathFrameSample out;
  out.x << w.e_prime[k](0), w.e_prime[k](1), s(3), s(4), math::WrapToPi(s(2) - target.chi), s(5);
  out.segment = target.segment;
  return out;
}

std::string InputsText(const proofs::ClosedLoopInputs& in) {
  return "|Vc| <= " + FormatValue(in.current) + " m/s, |d - d_hat| <= " + FormatValue(in.d_tilde) +
         " m/s";
}

// What every closed-loop sandwich reports, before the comparison.
SandwichResult Started(const WindowProblem& problem, const WindowTrajectory& worst,
                       double worst_value, const proofs::ClosedLoopInputs& in,
                       const ClosedLoopCoverage& coverage) {
  SandwichResult s;
  s.inputs = std::string(ToString(problem.config().certificate));
  s.worst = worst_value;
  s.d_tilde_bound = in.d_tilde;
  s.e_prime_start = worst.e_prime_norm.front();
  s.certificate_verdict = "not made";
  SandwichResult::ClosedLoop cl;
  cl.current = in.current;
  cl.d_tilde = in.d_tilde;
  cl.start_segment = coverage.start_segment;
  cl.start_level = coverage.start_level;
  s.closed_loop = cl;
  return s;
}

}  // namespace

proofs::ClosedLoopInputs ClosedLoopSandwichInputs(const WindowProblem& problem,
                                                  const ClosedLoopPlanOptions& plan) {
  const WorstCaseConfig& config = problem.config();
  proofs::ClosedLoopInputs in =
      PlanClosedLoop(problem.scenario(), static_cast<std::size_t>(problem.vehicle_index()), plan);
  // The signal's bound joins the exogenous inputs: an estimate error adds to d - d_hat; a current
  // adds to the current, which the vehicle's d_hat does not know of, so to d - d_hat too.
  const double signal =
      config.signal == PerturbationSchedule::Kind::kNone
          ? 0.0
          : (config.bound_kind == BoundKind::kNorm ? config.bound : config.bound * std::sqrt(2.0));
  if (config.signal == PerturbationSchedule::Kind::kCurrent) in.current += signal;
  in.d_tilde += signal;
  return in;
}

ClosedLoopCoverage CheckClosedLoopCoverage(const WindowProblem& problem,
                                           const WindowTrajectory& worst,
                                           const proofs::ClosedLoopInputs& in) {
  const Mission mission(problem.scenario().mission);
  const auto segment_start = [&](int k) {
    return mission.segments()[static_cast<std::size_t>(k)].s_start / mission.speed();
  };
  const int last = static_cast<int>(in.segments.size()) - 1;
  const double mission_end = segment_start(last) + in.segments.back().duration;
  const PathFrameSample start = PathFrameAt(mission, worst, 0);
  const int m = in.segments[static_cast<std::size_t>(start.segment)].mode;
  const proofs::ClosedLoopMode& mode = in.modes[static_cast<std::size_t>(m)];
  const double v0 = proofs::ClosedLoopLyapunov(in, m, start.x);
  ClosedLoopCoverage out;
  out.start_segment = start.segment;
  out.start_level = v0 / mode.level();
  // The time to reach {V <= level[0]} from the start's level, by the bands' rates. Decided in
  // double with a relative margin of 1e-9 against the window: this says whether the claim covers
  // the window, it proves nothing.
  constexpr double kMargin = 1e-9;
  double entry = 0.0;
  for (std::size_t j = 0; j + 1 < mode.levels.size() && v0 > mode.levels[j] * (1.0 - kMargin); ++j)
    entry += std::log(mode.levels[j + 1] / mode.levels[j]) / mode.rates[j];
  const double segment_end =
      segment_start(start.segment) + in.segments[static_cast<std::size_t>(start.segment)].duration;
  const double left = segment_end - worst.t.front();
  if (worst.t.back() > mission_end + 1e-9) {
    out.uncovered = "the window ends at " + FormatValue(worst.t.back()) +
                    " s, after the mission (" + FormatValue(mission_end) + " s)";
  } else if (v0 > mode.level() * (1.0 - kMargin)) {
    out.uncovered = "the window's start is outside segment " + std::to_string(start.segment) +
                    "'s set (V / level = " + Short(out.start_level) + ")";
  } else if (worst.t.back() > segment_end && entry * (1.0 + kMargin) > left) {
    out.uncovered = "from the window's start (V / level = " + Short(out.start_level) +
                    ") the inner set may take " + Short(entry) + " s to reach, and segment " +
                    std::to_string(start.segment) + " has " + Short(left) +
                    " s left before the window's switch";
  }
  return out;
}

SandwichResult CalcClosedLoopSandwich(const WindowProblem& problem, const WindowTrajectory& worst,
                                      double worst_value, int threads,
                                      const ClosedLoopPlanOptions& plan) {
  proofs::ClosedLoopInputs in = ClosedLoopSandwichInputs(problem, plan);
  in.threads = parallel::ThreadCount(threads);
  return CalcClosedLoopSandwich(problem, worst, worst_value, in);
}

SandwichResult CalcClosedLoopSandwich(const WindowProblem& problem, const WindowTrajectory& worst,
                                      double worst_value, const proofs::ClosedLoopInputs& in) {
  // Whether the claim would cover the window depends on the plan and the window's start only:
  // decided before any search.
  const ClosedLoopCoverage coverage = CheckClosedLoopCoverage(problem, worst, in);
  if (!coverage.uncovered.empty()) {
    SandwichResult s = Started(problem, worst, worst_value, in, coverage);
    s.reason = "the closed-loop certificate for " + InputsText(in) +
               " would not cover the window, so it was not made: " + coverage.uncovered;
    return s;
  }
  // The screen: the first segment's innermost band alone, on a smaller budget. It is the band
  // whose decrease (about gamma level[0]) the inputs' effect (about |input| sqrt(level[0])) eats
  // first; a bound past the plan's room leaves every band undecided to its whole budget, which on
  // S1 is minutes, and the screen says so in seconds.
  const proofs::ClosedLoopInputs screen = ClosedLoopScreenInputs(in);
  const proofs::Certificate screened = proofs::CertifyClosedLoop(screen);
  if (screened.verdict() != proofs::Verdict::kPassed) {
    SandwichResult s = CompareWithClosedLoop(problem, worst, worst_value, in, screened);
    s.reason += "; the screen (the first segment's band [" +
                FormatValue(screen.modes[0].levels[0]) + ", " +
                FormatValue(screen.modes[0].levels[1]) + "] within " +
                std::to_string(screen.max_boxes) + " boxes) stopped it before the other bands";
    s.closed_loop->screen_only = true;
    s.closed_loop->certificate_json.clear();  // not the whole loop's certificate: not written
    return s;
  }
  proofs::Certificate cert = proofs::CertifyClosedLoop(in);
  // What the file was made from, and where its input bounds come from (recheck does not compare
  // these: it recomputes the claims from the inputs).
  const WorstCaseConfig& config = problem.config();
  const Scenario& scenario = problem.scenario();
  StampVersions(&cert);
  cert.evidence = {{"scenario", scenario.name},
                   {"scenario_sha256", proofs::Sha256Hex(io::EmitScenarioYaml(scenario))},
                   {"vehicle", problem.vehicle().name},
                   {"worst_case.signal", std::string(ToString(config.signal))},
                   {"worst_case.bound", FormatValue(config.bound)},
                   {"worst_case.bound_kind", std::string(ToString(config.bound_kind))}};
  const std::string added = config.signal == PerturbationSchedule::Kind::kNone
                                ? std::string()
                                : " + the worst-case signal's bound (worst_case.bound " +
                                      FormatValue(config.bound) + ", " +
                                      std::string(ToString(config.bound_kind)) + ")";
  if (config.signal == PerturbationSchedule::Kind::kCurrent)
    cert.provenance["bound.current"].detail = "the scenario's current" + added;
  cert.provenance["bound.d_tilde"].detail = "the vehicle's d source's error" + added;
  return CompareWithClosedLoop(problem, worst, worst_value, in, cert);
}

proofs::ClosedLoopInputs ClosedLoopScreenInputs(const proofs::ClosedLoopInputs& inputs) {
  proofs::ClosedLoopInputs screen = inputs;
  const proofs::ClosedLoopSegment first = inputs.segments.front();
  proofs::ClosedLoopMode mode = inputs.modes[static_cast<std::size_t>(first.mode)];
  mode.levels.resize(2);
  mode.rates.resize(1);
  screen.modes = {mode};
  screen.segments = {{0, first.duration}};
  screen.max_boxes = std::min(inputs.max_boxes, kClosedLoopScreenBoxes);
  return screen;
}

SandwichResult CompareWithClosedLoop(const WindowProblem& problem, const WindowTrajectory& worst,
                                     double worst_value, const proofs::ClosedLoopInputs& in,
                                     const proofs::Certificate& cert) {
  const ClosedLoopCoverage coverage = CheckClosedLoopCoverage(problem, worst, in);
  SandwichResult s = Started(problem, worst, worst_value, in, coverage);
  SandwichResult::ClosedLoop& cl = *s.closed_loop;
  s.certificate_verdict = proofs::ToString(cert.verdict());
  s.certificate_seconds = cert.seconds;
  cl.standing = proofs::ToString(cert.standing());
  cl.certificate_json = proofs::FormatCertificateJson(cert);
  if (!coverage.uncovered.empty()) {
    s.reason = "the closed-loop certificate for " + InputsText(in) +
               " does not cover the window: " + coverage.uncovered;
    return s;
  }
  if (cert.verdict() != proofs::Verdict::kPassed) {
    s.reason = "the closed-loop certificate did not pass for " + InputsText(in) + ":";
    int listed = 0;
    for (const proofs::Obligation& o : cert.obligations) {
      if (o.verdict == proofs::Verdict::kPassed) continue;
      if (++listed <= 4) s.reason += " " + o.name + " (" + proofs::ToString(o.verdict) + ")";
    }
    if (listed > 4) s.reason += " and " + std::to_string(listed - 4) + " more";
    return s;
  }
  // Along the window: the largest V / level, and the bound on |e'| of each mode visited (the
  // mode's own set bound, mode[m].bound.e_prime, or the union's where the file has none). At a
  // switch instant itself the state is in both segments' sets (the ending one's is closed and
  // invariant up to its end), so the smaller of the two bounds holds there.
  const Mission mission(problem.scenario().mission);
  const auto mode_bound = [&](int m) {
    const auto it = cert.conclusions.find("mode[" + std::to_string(m) + "].bound.e_prime");
    return it != cert.conclusions.end() ? it->second.hi : cert.conclusions.at("bound.e_prime").hi;
  };
  double bound = 0.0;
  for (std::size_t k = 0; k < worst.t.size(); ++k) {
    const PathFrameSample p = PathFrameAt(mission, worst, k);
    const int m = in.segments[static_cast<std::size_t>(p.segment)].mode;
    cl.max_level = std::max(cl.max_level, proofs::ClosedLoopLyapunov(in, m, p.x) /
                                              in.modes[static_cast<std::size_t>(m)].level());
    double here = mode_bound(m);
    const bool at_switch =
        p.segment > 0 &&
        worst.t[k] ==
            mission.segments()[static_cast<std::size_t>(p.segment)].s_start / mission.speed();
    if (at_switch) {
      here = std::min(here, mode_bound(in.segments[static_cast<std::size_t>(p.segment - 1)].mode));
    }
    bound = std::max(bound, here);
  }
  const SandwichResult compared = CompareWithBound(worst_value, bound);
  s.available = true;
  s.certified = compared.certified;
  s.ratio = compared.ratio;
  s.ultimate_bound = bound;
  s.counterexample = compared.counterexample || cl.max_level > 1.0 + 1e-6;
  s.reason = "closed-loop certificate (" + cl.standing + ") for " + InputsText(in) +
             ": the window starts in segment " + std::to_string(coverage.start_segment) +
             "'s set (V / level = " + Short(coverage.start_level) + ")";
  return s;
}

}  // namespace shoal::checks
