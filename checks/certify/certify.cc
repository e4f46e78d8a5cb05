#include "checks/certify/certify.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <sstream>

#include "checks/closed_loop/falsify.h"
#include "checks/closed_loop/plan.h"
#include "checks/sampled/heading_plan.h"
#include "checks/sampled/period_search.h"
#include "core/common/version.h"
#include "core/guidance/mission.h"
#include "core/io/scenario_yaml.h"
#include "core/sim/simulation.h"
#include "proofs/closed_loop.h"
#include "proofs/observer_cert.h"
#include "proofs/prop42.h"
#include "proofs/prop46.h"
#include "proofs/sampled_heading.h"
#include "proofs/sha256.h"

namespace shoal::checks {

namespace {

// The largest |pd_ddot| of the mission: speed^2 times the largest curvature (exact for the
// lawnmower of lines and arcs).
double MaxMissionAcceleration(const MissionSpec& spec) {
  const Mission mission(spec);
  double curvature = 0.0;
  for (const Segment& s : mission.segments())
    curvature = std::max(curvature, std::abs(s.curvature));
  return spec.speed * spec.speed * curvature;
}

// The simulation behind the measured default bounds, run once and only when a bound is measured.
class Measurements {
 public:
  Measurements(const Scenario& scenario, const CertifyRequest& o) : scenario_(scenario), o_(o) {}
  const SimulationResult& sim() {
    if (!done_) {
      sim_ = Simulate(scenario_);
      done_ = true;
    }
    return sim_;
  }
  [[nodiscard]] InputBoundOptions Policy() const { return CertifyPolicy(o_, scenario_.name); }
  // The policy's bounds for vehicle v (measured on this scenario's run where they are measured).
  InputBounds Bounds(const VehicleConfig& v) {
    return MeasureInputBounds(scenario_, sim(),
                              static_cast<std::size_t>(FindVehicle(scenario_, v.name)), Policy());
  }
  // max over the window of |d^2/dt^2 (x, y)|, second central differences of the recorded
  // signal, times the policy's factor.
  double MaxSecondDifference(const std::string& vehicle, Signal a, Signal b) {
    const SimulationResult& r = sim();
    const std::vector<double>& x = r.Series(vehicle, a);
    const std::vector<double>& y = r.Series(vehicle, b);
    const MeasuringWindow window = Policy().window;
    double out = 0.0;
    for (std::size_t k = 1; k + 1 < r.time.size(); ++k) {
      if (!window.Contains(r.time[k - 1], r.duration) ||
          !window.Contains(r.time[k + 1], r.duration))
        continue;
      const double h = r.time[k + 1] - r.time[k];
      out = std::max(out, std::hypot((x[k + 1] - 2.0 * x[k] + x[k - 1]) / (h * h),
                                     (y[k + 1] - 2.0 * y[k] + y[k - 1]) / (h * h)));
    }
    return out * o_.bound_factor;
  }
  [[nodiscard]] std::string Note() const {
    return "measured from a simulation of " + scenario_.name + " for " +
           Policy().window.Describe() + " x " + FormatValue(o_.bound_factor) +
           ": an observation, not a proof";
  }

 private:
  const Scenario& scenario_;
  const CertifyRequest& o_;
  bool done_ = false;
  SimulationResult sim_;
};

using Provenances = std::map<std::string, proofs::Provenance>;

// A bound given as an option, or computed by `otherwise` with its note (on an exogenous input:
// the mission, the current, d's motion).
double GivenOr(double given, const std::string& option, const std::string& key,
               const std::function<double()>& otherwise, const std::string& note,
               Provenances* provenance, proofs::Source when_given) {
  if (!std::isnan(given)) {
    (*provenance)[key] = {when_given, "given with " + option};
    return given;
  }
  (*provenance)[key] = {proofs::Source::kExogenous, note};
  return otherwise();
}

proofs::Certificate CertifyOuterLoop(const VehicleConfig& v, const CertifyRequest& o,
                                     Measurements* m) {
  proofs::Prop42Inputs in = proofs::Prop42InputsFromGains(v.outer, o.theta);
  if (o.max_boxes > 0) in.max_boxes = static_cast<int>(std::min<long>(o.max_boxes, 100000000));
  if (o.method == "analytic") in.method = proofs::Prop42Method::kAnalytic;
  Provenances provenance;
  m->Bounds(v).ApplyTo(&in, &provenance);
  proofs::Certificate cert = proofs::CertifyProp42(in);
  cert.provenance = provenance;
  return cert;
}

proofs::Certificate CertifyProp46Loop(const Scenario& scenario, const VehicleConfig& v,
                                      const CertifyRequest& o, Measurements* m,
                                      std::vector<std::string>* notes) {
  proofs::Prop46Inputs in;
  in.k11 = v.outer.K(0, 0);
  in.k12 = v.outer.K(0, 1);
  in.k22 = v.outer.K(1, 1);
  in.n = v.outer.n;
  in.delta = v.outer.delta;
  in.k_u = v.inner.k_u;
  in.k_r = v.inner.k_r;
  std::size_t index = 0;
  while (index + 1 < scenario.vehicles.size() && scenario.vehicles[index].name != v.name) ++index;
  in.model = RequireMedusa(v.model, "vehicles[" + std::to_string(index) + "].model.type",
                           "Prop. 4.6's certificate is written for the MEDUSA's (3.13)");
  if (o.max_boxes > 0) in.max_boxes = o.max_boxes;
  Provenances provenance;
  const double current = v.in_current ? scenario.current_I.norm() : 0.0;
  // |d_hat| and |d_hat_dot| are the mission's and the current's (exogenous); a bound on the lateral
  // part R(psi)^T d_hat restricts the heading, a state of the loop (assumed).
  in.d_hat = GivenOr(
      o.d_hat, "--d-hat", "bound.d_hat", [&] { return scenario.mission.speed + current; },
      "mission speed + |Vc| = " + FormatValue(scenario.mission.speed + current) +
          " m/s: |d| = |pd_dot - Vc| from the scenario",
      &provenance, proofs::Source::kExogenous);
  in.d_hat_lateral = std::isnan(o.d_hat_lateral) ? in.d_hat : o.d_hat_lateral;
  provenance["bound.d_hat_lateral"] =
      std::isnan(o.d_hat_lateral)
          ? proofs::Provenance{proofs::Source::kExogenous,
                               "= bound.d_hat: no restriction of the heading"}
          : proofs::Provenance{proofs::Source::kAssumed, "given with --d-hat-lateral"};
  in.d_hat_dot = GivenOr(
      o.d_hat_dot, "--d-hat-dot", "bound.d_hat_dot",
      [&] { return MaxMissionAcceleration(scenario.mission); },
      "speed^2 x the largest curvature of the mission (|pd_ddot|, the current is constant)",
      &provenance, proofs::Source::kExogenous);
  const InputBound d_tilde = m->Bounds(v).d_tilde;
  in.d_tilde = d_tilde.value;
  provenance["bound.d_tilde"] = d_tilde.provenance;
  if (std::isnan(o.level)) {
    in.level = proofs::SuggestProp46Level(in);
    provenance["level"] = {
        proofs::Source::kChoice,
        in.level > 0.0
            ? "the smallest level of a geometric grid at which sampled V_dot < 0 (a heuristic)"
            : "no level of the grid has sampled V_dot < 0"};
    if (!(in.level > 0.0)) {
      notes->push_back(
          "Prop. 4.6: no level c in [1e-3, 1e4] has V_dot < 0 at every sample: (4.29) does not "
          "decrease "
          "on any sampled level set for these gains and inputs; certifying c = 1 to show where it "
          "fails");
      in.level = 1.0;
    }
  } else {
    in.level = o.level;
    provenance["level"] = {proofs::Source::kChoice, "given with --level"};
  }
  in.level_outer = std::isnan(o.level_outer) ? in.level : o.level_outer;
  proofs::Certificate cert = proofs::CertifyProp46(in);
  cert.provenance = provenance;
  return cert;
}

// (5.24)-(5.27) for a follower's observer: upper segment (5.20) for a relative-position
// follower, lower segment (5.43) for a ranges follower.
proofs::Certificate CertifyFollowerObserver(const VehicleConfig& v, const CertifyRequest& o,
                                            Measurements* m) {
  if (v.role == VehicleRole::kLeader) {
    ThrowParameterError("--vehicle", v.name,
                        "is a leader: it has no observer (5.20)/(5.43) to certify");
  }
  const ObserverKind kind = v.role == VehicleRole::kRanges ? ObserverKind::kLowerDisturbance
                                                           : ObserverKind::kUpperCurrent;
  const ObserverConfig& oc = v.follower.observer;
  proofs::ObserverCertInputs in = proofs::MakeObserverCertInputs(kind, oc.damping, oc.w1, oc.w2);
  in.theta = o.theta;
  Provenances provenance;
  const InputBound v_bound = m->Bounds(v).v;
  in.v = v_bound.value;
  provenance["bound.v"] = v_bound.provenance;
  if (kind == ObserverKind::kLowerDisturbance) {
    if (std::isnan(o.pd_ddot)) {
      in.pd_ddot = m->MaxSecondDifference(v.name, Signal::kPdX, Signal::kPdY);
      provenance["bound.pd_ddot"] = {
          proofs::Source::kMeasured,
          "second central differences of the recorded target, " + m->Note()};
    } else {
      in.pd_ddot = o.pd_ddot;
      provenance["bound.pd_ddot"] = {proofs::Source::kAssumed, "given with --pd-ddot"};
    }
  } else {
    provenance["bound.pd_ddot"] = {proofs::Source::kChoice, "unused by the upper segment (5.22)"};
  }
  proofs::Certificate cert = proofs::CertifyObserver(in);
  cert.provenance = provenance;
  return cert;
}

// --prop sampled --max-period: the sandwich on the period (checks/sampled/period_search.h).
proofs::Certificate CertifyMaxPeriod(const Scenario& scenario, std::size_t index,
                                     const CertifyRequest& o, std::vector<std::string>* notes) {
  PeriodSearchOptions search;
  search.tolerance = o.period_tolerance;
  if (o.max_boxes > 0) search.max_boxes = o.max_boxes;
  search.threads = std::max(1, o.threads);
  const PeriodSandwich s = SearchSampledPeriod(scenario, index, search);
  for (const PeriodScreen& p : s.screens) {
    notes->push_back(
        "period screen: h = " + FormatValue(p.period) +
        " s: max (V_dot + rate V) / V = " + FormatValue(p.worst) + " at sampled points (mode " +
        std::to_string(p.mode) + ", band " + std::to_string(p.band) +
        "): " + (p.passes() ? "a certificate may pass" : "no certificate of this plan can pass"));
  }
  for (const PeriodTrial& t : s.trials) {
    notes->push_back("period search: h = " + FormatValue(t.period) + " s (" +
                     FormatValue(1.0 / t.period) + " Hz): " + proofs::ToString(t.verdict) + " in " +
                     FormatValue(std::round(t.seconds * 10.0) / 10.0) + " s");
  }
  const std::string lower = s.certified > 0.0 ? FormatValue(s.certified) + " s (" +
                                                    FormatValue(1.0 / s.certified) + " Hz)"
                                              : "none";
  const std::string upper =
      std::isfinite(s.diverging)
          ? FormatValue(s.diverging) + " s (" + FormatValue(1.0 / s.diverging) + " Hz, max |e| " +
                FormatValue(s.diverging_max_error) + " m after the first switch against " +
                FormatValue(s.continuous_max_error) + " m continuous)"
          : "none up to " + FormatValue(search.max_simulated_period) + " s";
  notes->push_back("sandwich: certified period " + lower +
                   " (every sampling with intervals at most it); the simulation "
                   "diverges at " +
                   upper + (s.witness.empty() ? std::string() : "; witness: " + s.witness));
  proofs::Certificate cert = s.certificate;
  cert.evidence["period_search.certified"] = FormatValue(s.certified);
  cert.evidence["period_search.diverging"] = FormatValue(s.diverging);
  cert.evidence["period_search.stable_simulated"] = FormatValue(s.stable);
  cert.evidence["period_search.witness"] = s.witness;
  cert.evidence["period_search.screen"] = "passes at " + FormatValue(s.screen_passed) +
                                          " s, fails at " + FormatValue(s.screen_failed) + " s";
  std::string trials;
  for (const PeriodTrial& t : s.trials)
    trials +=
        (trials.empty() ? "" : ", ") + FormatValue(t.period) + ": " + proofs::ToString(t.verdict);
  cert.evidence["period_search.trials"] = trials;
  return cert;
}

proofs::Certificate Certify(proofs::Proposition prop, const Scenario& scenario,
                            const VehicleConfig& v, const CertifyRequest& o, Measurements* m,
                            std::vector<std::string>* notes, bool* counterexample) {
  if (prop == proofs::Proposition::kObserver) return CertifyFollowerObserver(v, o, m);
  if (v.controller == ControllerKind::kHeadingSurge && prop == proofs::Proposition::kSampled) {
    // The law flown at sea (issue 16, part 4): (6.2)-(6.5) and the PID sampled and held.
    const auto index = static_cast<std::size_t>(&v - scenario.vehicles.data());
    if (o.max_period) {
      ThrowParameterError(
          "--max-period", "(set)",
          "searches the period of (4.11) only; vehicle " + v.name + " flies the heading-surge law");
    }
    HeadingSampledPlanOptions plan;
    if (!std::isnan(o.rate)) {
      if (!(o.rate > 0.0 && std::isfinite(o.rate)))
        ThrowParameterError("--rate", FormatValue(o.rate), "must be > 0 (Hz)");
      plan.period = 1.0 / o.rate;
    }
    proofs::Certificate cert =
        proofs::CertifySampledHeadingSurge(PlanSampledHeadingSurge(scenario, index, plan));
    notes->push_back(
        "the heading/surge law's sample map, with the exact state at each sample (no navigation "
        "filter): "
        "per segment a set proved invariant, and each switch's entry into the next set "
        "(proofs/sampled.md)");
    return cert;
  }
  if (v.controller == ControllerKind::kHeadingSurge) {
    ThrowParameterError("--vehicle", v.name,
                        "uses the heading-surge law; Props. 4.2, 4.6 and the closed loop are about "
                        "(4.11) (its sampled "
                        "certificate: --prop sampled)");
  }
  if (prop == proofs::Proposition::kClosedLoop || prop == proofs::Proposition::kSampled) {
    // The loop on its mission, end to end (proofs/closed_loop.h): its hypotheses are exogenous, so
    // nothing is measured. Sampled: the same loop with (4.11) sampled and held (issue 16).
    ClosedLoopPlanOptions plan;
    if (o.max_boxes > 0) plan.max_boxes = o.max_boxes;
    const auto index = static_cast<std::size_t>(&v - scenario.vehicles.data());
    if (prop == proofs::Proposition::kSampled && o.max_period) {
      return CertifyMaxPeriod(scenario, index, o, notes);
    }
    if (prop == proofs::Proposition::kSampled) {
      const double rate = std::isnan(o.rate) ? v.control_rate : o.rate;
      if (!(rate > 0.0 && std::isfinite(rate))) {
        ThrowParameterError(
            std::isnan(o.rate) ? "vehicles[" + std::to_string(index) + "].controller.rate"
                               : std::string("--rate"),
            FormatValue(rate), "must be > 0 (Hz) for the sampled certificate: give --rate");
      }
      plan.period = 1.0 / rate;
    }
    proofs::ClosedLoopInputs inputs = PlanClosedLoop(scenario, index, plan);
    inputs.threads = std::max(1, o.threads);
    proofs::Certificate cert = proofs::CertifyClosedLoop(inputs);
    if (cert.verdict() == proofs::Verdict::kPassed) {
      notes->push_back(
          "the conclusions hold from the first segment start at which the state is in its mode's "
          "set "
          "(the run's start is usually outside it: tests/proofs/closed_loop_test.cpp measures when "
          "S1 enters)");
      if (!(inputs.period > 0.0)) {
        // The check that can fail: trajectories from the sets' boundaries against the claims.
        const ClosedLoopFalsification f = FalsifyClosedLoop(inputs);
        const double bound = cert.conclusions.at("bound.e_prime").hi;
        std::ostringstream line;
        line << "falsifier (checks/closed_loop/falsify.h): " << f.trajectories
             << " trajectories from the boundary of each segment's set (ascent and random "
                "points), RK4 at 10 ms through the rest of the mission: max |e'| "
             << f.max_e_prime << " m against the certified " << bound << " m (ratio "
             << f.max_e_prime / bound << "), max |e| " << f.max_e << " m; "
             << (f.violated ? "COUNTEREXAMPLE: " + f.violation
                            : std::string("none left its set or missed its entry"));
        notes->push_back(line.str());
        if (f.violated) *counterexample = true;
      }
    }
    return cert;
  }
  return prop == proofs::Proposition::kProp46 ? CertifyProp46Loop(scenario, v, o, m, notes)
                                              : CertifyOuterLoop(v, o, m);
}

// The (vehicle index, proposition) pairs of a request.
std::vector<std::pair<std::size_t, proofs::Proposition>> Jobs(const Scenario& scenario,
                                                              const CertifyRequest& o) {
  std::vector<std::pair<std::size_t, proofs::Proposition>> jobs;
  if (o.all) {
    for (std::size_t i = 0; i < scenario.vehicles.size(); ++i) {
      if (!o.vehicle.empty() && scenario.vehicles[i].name != o.vehicle) continue;
      for (const proofs::Proposition prop : ApplicablePropositions(scenario.vehicles[i])) {
        if (prop != proofs::Proposition::kProp46)
          jobs.emplace_back(i, prop);  // 4.6 only on request: see proofs/prop46.md
      }
    }
  } else {
    const int index = o.vehicle.empty() ? 0 : FindVehicle(scenario, o.vehicle);
    if (index < 0) ThrowParameterError("--vehicle", o.vehicle, "no vehicle has this name");
    jobs.emplace_back(static_cast<std::size_t>(index), o.prop);
  }
  if (jobs.empty()) ThrowParameterError("--vehicle", o.vehicle, "no vehicle has this name");
  return jobs;
}

}  // namespace

std::vector<proofs::Proposition> ApplicablePropositions(const VehicleConfig& v) {
  std::vector<proofs::Proposition> out;
  // Prop. 4.6 is written for the MEDUSA's (3.13) (core/model/vehicle_model.h); Prop. 4.2 is about
  // the outer loop alone, whatever the model.
  if (v.controller != ControllerKind::kHeadingSurge) {
    out = {proofs::Proposition::kProp42};
    if (v.model.medusa() != nullptr) out.push_back(proofs::Proposition::kProp46);
  }
  if (v.role != VehicleRole::kLeader) out.push_back(proofs::Proposition::kObserver);
  return out;
}

InputBoundOptions CertifyPolicy(const CertifyRequest& request, const std::string& scenario_name) {
  InputBoundOptions b;
  b.window.from = request.from;
  b.factor = request.bound_factor;
  b.u_tilde.value = request.u_tilde;
  b.v.value = request.v;
  b.d_tilde.value = request.d_tilde;
  b.run = "a simulation of " + scenario_name;
  return b;
}

void ValidateCertifyRequest(const Scenario& scenario, const CertifyRequest& request) {
  if (request.method != "bnb" && request.method != "analytic") {
    ThrowParameterError("--method", request.method, "must be bnb or analytic");
  }
  if (request.method == "analytic" && request.prop != proofs::Proposition::kProp42 &&
      !request.all) {
    ThrowParameterError(
        "--method", request.method,
        "applies to Prop. 4.2 only (this is " + std::string(proofs::ToString(request.prop)) + ")");
  }
  const InputBoundOptions policy = CertifyPolicy(request, scenario.name);
  ValidateInputBoundOptions(policy);
  if (request.max_boxes < 0)
    ThrowParameterError("--max-boxes", std::to_string(request.max_boxes), "must be >= 1");
  if (!(request.from < EffectiveDuration(scenario) - policy.window.end_margin)) {
    ThrowParameterError("--from", FormatValue(request.from),
                        "must leave a measurement window before the end of the run (" +
                            FormatValue(EffectiveDuration(scenario)) + " s) minus " +
                            FormatValue(policy.window.end_margin) + " s");
  }
  (void)Jobs(scenario, request);  // names an unknown vehicle
}

void StampVersions(proofs::Certificate* certificate) {
  certificate->tool_version = ToolVersion();
  certificate->library_versions =
      "Eigen " + std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) +
      "." + std::to_string(EIGEN_MINOR_VERSION) + ", " + proofs::IntervalLibraryVersion();
}

std::vector<CertifiedVehicle> CertifyScenario(const Scenario& scenario,
                                              const CertifyRequest& request) {
  ValidateCertifyRequest(scenario, request);
  Measurements measurements(scenario, request);
  const std::string scenario_sha256 = proofs::Sha256Hex(io::EmitScenarioYaml(scenario));
  std::vector<CertifiedVehicle> out;
  for (const auto& [index, prop] : Jobs(scenario, request)) {
    const VehicleConfig& v = scenario.vehicles[index];
    CertifiedVehicle c;
    c.index = index;
    c.vehicle = v.name;
    c.prop = prop;
    c.certificate = Certify(prop, scenario, v, request, &measurements, &c.notes, &c.counterexample);
    StampVersions(&c.certificate);
    // The scenario it was made from (its measured bounds came from a run of it).
    // (Merged: the period search's sandwich is already there.)
    c.certificate.evidence.insert({{"scenario", scenario.name},
                                   {"scenario_sha256", scenario_sha256},
                                   {"vehicle", v.name},
                                   {"measuring_window", measurements.Policy().window.Describe()},
                                   {"bound_factor", FormatValue(request.bound_factor)}});
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace shoal::checks
