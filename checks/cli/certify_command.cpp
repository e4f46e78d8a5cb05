#include <cmath>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "checks/cli/commands.h"
#include "core/estimation/observer.h"
#include "core/guidance/mission.h"
#include "core/io/atomic_file.h"
#include "core/io/scenario_yaml.h"
#include "core/sim/simulation.h"
#include "proofs/observer_cert.h"
#include "proofs/prop42.h"
#include "proofs/prop46.h"
#include "proofs/recheck.h"
#include "proofs/sha256.h"

namespace shoal::cli {

namespace {

void PrintCertificate(const proofs::Certificate& c) {
  std::cout << "Prop. " << c.proposition << ": " << c.title << "\n";
  for (const proofs::Obligation& o : c.obligations) {
    std::cout << "  " << std::left << std::setw(13) << proofs::ToString(o.verdict) << std::setw(26) << o.name
              << " enclosure [" << std::setprecision(6) << o.enclosure.lo << ", " << o.enclosure.hi << "]  margin >= "
              << o.margin.lo << (o.detail.empty() ? "" : "  (" + o.detail + ")") << "\n";
  }
  for (const auto& [name, b] : c.conclusions) {
    std::cout << "  conclusion " << name << " in [" << b.lo << ", " << b.hi << "]\n";
  }
  std::cout << "  verdict: " << proofs::DescribeVerdict(c) << " (" << c.seconds << " s)\n";
}

// The measurement window: from the end of the start-up to 2 s before the end of the run
// (when the mission ends the target stops and u_d jumps, which is not part of the mission).
bool InWindow(const SimulationResult& r, std::size_t k, double from) {
  return r.time[k] >= from && r.time[k] <= r.duration - 2.0;
}

// max over the window of a column's absolute value.
double MaxInWindow(const SimulationResult& r, const std::string& column, double from) {
  double out = 0.0;
  const std::vector<double>& c = r.Column(column);
  for (std::size_t k = 0; k < r.time.size(); ++k) {
    if (InWindow(r, k, from)) out = std::max(out, std::abs(c[k]));
  }
  return out;
}

// The largest |pd_ddot| of the mission: speed^2 times the largest curvature (exact for the
// lawnmower of lines and arcs).
double MaxMissionAcceleration(const MissionSpec& spec) {
  const Mission mission(spec);
  double curvature = 0.0;
  for (const Segment& s : mission.segments()) curvature = std::max(curvature, std::abs(s.curvature));
  return spec.speed * spec.speed * curvature;
}

struct CertifyOptions {
  std::string scenario;
  std::string out;
  std::string vehicle;
  std::string prop = "4.2";
  bool all = false;
  std::vector<std::string> overrides;
  double theta = 0.5;
  double from = 60.0;
  double u_tilde = NAN, v = NAN, d_tilde = NAN;
  double d_hat = NAN, d_hat_lateral = NAN, d_hat_dot = NAN;
  double level = NAN, level_outer = NAN;
  double pd_ddot = NAN;
  long max_boxes = 0;  // 0: the proposition's default
};

// The simulation behind the measured default bounds, run once and only when a bound is measured.
class Measurements {
 public:
  Measurements(const Scenario& scenario, double from) : scenario_(scenario), from_(from) {}
  const SimulationResult& sim() {
    if (!done_) {
      sim_ = Simulate(scenario_);
      done_ = true;
    }
    return sim_;
  }
  std::string Note() const {
    return "measured from a simulation of " + scenario_.name + " for " + FormatValue(from_) +
           " s <= t <= the end - 2 s: an observation, not a proof";
  }
  double MaxAbs(const std::string& column) { return MaxInWindow(sim(), column, from_); }
  // max over the window of |(a, b)|.
  double MaxNorm(const std::string& a, const std::string& b, double a0 = 0.0, double b0 = 0.0) {
    const SimulationResult& r = sim();
    const std::vector<double>& x = r.Column(a);
    const std::vector<double>& y = r.Column(b);
    double out = 0.0;
    for (std::size_t k = 0; k < r.time.size(); ++k) {
      if (InWindow(r, k, from_)) out = std::max(out, std::hypot(x[k] - a0, y[k] - b0));
    }
    return out;
  }
  // max over the window of |d^2/dt^2 (x, y)|, central differences of the recorded signal, or of
  // |d/dt (x, y) - (a0, b0)| for order 1.
  double MaxRate(const std::string& a, const std::string& b, int order, double a0 = 0.0, double b0 = 0.0) {
    const SimulationResult& r = sim();
    const std::vector<double>& x = r.Column(a);
    const std::vector<double>& y = r.Column(b);
    double out = 0.0;
    for (std::size_t k = 1; k + 1 < r.time.size(); ++k) {
      if (!InWindow(r, k - 1, from_) || !InWindow(r, k + 1, from_)) continue;
      const double h = r.time[k + 1] - r.time[k];
      double dx, dy;
      if (order == 2) {
        dx = (x[k + 1] - 2.0 * x[k] + x[k - 1]) / (h * h);
        dy = (y[k + 1] - 2.0 * y[k] + y[k - 1]) / (h * h);
      } else {
        dx = (x[k + 1] - x[k - 1]) / (2.0 * h) - a0;
        dy = (y[k + 1] - y[k - 1]) / (2.0 * h) - b0;
      }
      out = std::max(out, std::hypot(dx, dy));
    }
    return out;
  }

 private:
  const Scenario& scenario_;
  double from_;
  bool done_ = false;
  SimulationResult sim_;
};

using Provenances = std::map<std::string, proofs::Provenance>;

// A bound given as an option, or computed by `otherwise` with its note. A given bound on a state
// of the loop (u_tilde, v) is assumed; on an exogenous input (the current, d's motion) exogenous.
double GivenOr(double given, const std::string& option, const std::string& key, const std::function<double()>& otherwise,
               const std::string& note, proofs::Source computed, Provenances* provenance,
               proofs::Source when_given = proofs::Source::kAssumed) {
  if (!std::isnan(given)) {
    (*provenance)[key] = {when_given, "given with " + option};
    return given;
  }
  (*provenance)[key] = {computed, note};
  return otherwise();
}

// d_tilde(t) = d - d_hat in {I} at each recorded row (NaN where it cannot be formed: the first
// and last rows when it needs central differences of the recorded target):
// - a leader with the exact d: 0; one that ignores the current (d_hat = pd_dot): -Vc; one with
//   d_hat = 0: d = pd_dot - Vc;
// - a relative-position follower: Vc_hat - Vc (its target rate comes from the path generator,
//   exactly);
// - a ranges follower: pd_dot - Vc - d_hat.
// `measured` says whether the signal comes from the simulation (rather than from the scenario).
std::vector<Vector2<double>> DTildeSignal(const Scenario& scenario, const VehicleConfig& v, Measurements* m,
                                          std::string* what, bool* measured) {
  const SimulationResult& r = m->sim();
  const std::size_t rows = r.time.size();
  const Vector2<double> current = v.in_current ? scenario.current_I : Vector2<double>::Zero();
  const std::string p = v.name + "/";
  const auto nan = [] { return Vector2<double>(NAN, NAN); };
  std::vector<Vector2<double>> out(rows, Vector2<double>::Zero());
  // pd_dot - Vc by central differences of the recorded target.
  auto d_at = [&](std::size_t k) {
    if (k == 0 || k + 1 >= rows) return nan();
    const std::vector<double>& px = r.Column(p + "pd_x");
    const std::vector<double>& py = r.Column(p + "pd_y");
    const double h2 = r.time[k + 1] - r.time[k - 1];
    return Vector2<double>((px[k + 1] - px[k - 1]) / h2 - current(0), (py[k + 1] - py[k - 1]) / h2 - current(1));
  };
  *measured = true;
  switch (v.role) {
    case VehicleRole::kLeader:
      if (v.disturbance == DisturbanceSource::kExact) {
        *what = "0: the scenario gives the vehicle the exact d";
        *measured = false;
      } else if (v.disturbance == DisturbanceSource::kTargetVelocity) {
        *what = "|Vc|: the current is ignored";
        *measured = false;
        for (Vector2<double>& x : out) x = -current;
      } else {
        *what = "|d|: d_hat = 0 (|pd_dot - Vc|, pd_dot by central differences of the recorded target)";
        for (std::size_t k = 0; k < rows; ++k) out[k] = d_at(k);
      }
      break;
    case VehicleRole::kRelativePosition: {
      *what = "|Vc - Vc_hat|";
      const std::vector<double>& hx = r.Column(p + "vc_hat_x");
      const std::vector<double>& hy = r.Column(p + "vc_hat_y");
      for (std::size_t k = 0; k < rows; ++k) out[k] = Vector2<double>(hx[k], hy[k]) - current;
      break;
    }
    case VehicleRole::kRanges: {
      *what = "|pd_dot - Vc - d_hat| (pd_dot by central differences of the recorded target)";
      const std::vector<double>& hx = r.Column(p + "d_hat_x");
      const std::vector<double>& hy = r.Column(p + "d_hat_y");
      for (std::size_t k = 0; k < rows; ++k) out[k] = d_at(k) - Vector2<double>(hx[k], hy[k]);
      break;
    }
  }
  return out;
}

// The bound on |d - d_hat|: given with --d-tilde (assumed), or the largest |d_tilde(t)| over the
// window (DTildeSignal).
double DefaultDTilde(const Scenario& scenario, const VehicleConfig& v, const CertifyOptions& o, Measurements* m,
                     Provenances* provenance) {
  proofs::Provenance& entry = (*provenance)["bound.d_tilde"];
  std::string& note = entry.detail;
  if (!std::isnan(o.d_tilde)) {
    // The estimate error of d is an exogenous input of the loop (issue 15).
    entry.source = proofs::Source::kExogenous;
    note = "given with --d-tilde";
    return o.d_tilde;
  }
  bool measured = false;
  const std::vector<Vector2<double>> d_tilde = DTildeSignal(scenario, v, m, &note, &measured);
  entry.source = measured ? proofs::Source::kMeasured : proofs::Source::kExogenous;
  if (measured) note += ", " + m->Note();
  double out = 0.0;
  for (std::size_t k = 0; k < d_tilde.size(); ++k) {
    if (InWindow(m->sim(), k, o.from) && d_tilde[k].allFinite()) out = std::max(out, d_tilde[k].norm());
  }
  return out;
}

// The largest |w(t)| of (4.12) over the window, w = Gamma u_tilde + [0, v] - R(psi)^T d_tilde,
// Gamma u_tilde = [u - u_d, -delta (r - r_d)]: what Prop. 4.2 needs, without the factor the
// component bounds lose (the yaw-rate error enters w scaled by |delta|).
double MaxW(const Scenario& scenario, const VehicleConfig& v, const CertifyOptions& o, Measurements* m) {
  std::string what;
  bool measured = false;
  const std::vector<Vector2<double>> d_tilde = DTildeSignal(scenario, v, m, &what, &measured);
  const SimulationResult& r = m->sim();
  const std::string p = v.name + "/";
  const std::vector<double>& ut = r.Column(p + "u_tilde");
  const std::vector<double>& rt = r.Column(p + "r_tilde");
  const std::vector<double>& sway = r.Column(p + "v");
  const std::vector<double>& psi = r.Column(p + "psi");
  double out = 0.0;
  for (std::size_t k = 0; k < r.time.size(); ++k) {
    if (!InWindow(r, k, o.from) || !d_tilde[k].allFinite()) continue;
    const Vector2<double> w = Vector2<double>(ut[k], sway[k] - v.outer.delta * rt[k]) -
                              Rotation(psi[k]).transpose() * d_tilde[k];  // (4.12)
    out = std::max(out, w.norm());
  }
  return out;
}

proofs::Certificate CertifyOuterLoop(const Scenario& scenario, const VehicleConfig& v, const CertifyOptions& o,
                                     Measurements* m) {
  proofs::Prop42Inputs in = proofs::Prop42InputsFromGains(v.outer, o.theta);
  if (o.max_boxes > 0) in.max_boxes = static_cast<int>(std::min<long>(o.max_boxes, 100000000));
  Provenances provenance;
  const std::string p = v.name + "/";
  in.u_tilde = GivenOr(o.u_tilde, "--u-tilde", "bound.u_tilde", [&] { return m->MaxNorm(p + "u_tilde", p + "r_tilde"); },
                       m->Note(), proofs::Source::kMeasured, &provenance);
  in.v = GivenOr(o.v, "--v", "bound.v", [&] { return m->MaxAbs(p + "v"); }, m->Note(), proofs::Source::kMeasured,
                 &provenance);
  in.d_tilde = DefaultDTilde(scenario, v, o, m, &provenance);
  // With every bound measured, W is measured directly (bound.w): the component bounds above are
  // kept for information. A bound given on the command line keeps the component form.
  if (std::isnan(o.u_tilde) && std::isnan(o.v) && std::isnan(o.d_tilde)) {
    in.w = MaxW(scenario, v, o, m);
    provenance["bound.w"] = {proofs::Source::kMeasured,
                             "max |w(t)| of (4.12) along the simulation (used for W; the component bounds are "
                             "for information), " + m->Note()};
  }
  proofs::Certificate cert = proofs::CertifyProp42(in);
  cert.provenance = provenance;
  return cert;
}

proofs::Certificate CertifyClosedLoop(const Scenario& scenario, const VehicleConfig& v, const CertifyOptions& o,
                                      Measurements* m) {
  proofs::Prop46Inputs in;
  in.k11 = v.outer.K(0, 0);
  in.k12 = v.outer.K(0, 1);
  in.k22 = v.outer.K(1, 1);
  in.n = v.outer.n;
  in.delta = v.outer.delta;
  in.k_u = v.inner.k_u;
  in.k_r = v.inner.k_r;
  in.model = v.model;
  if (o.max_boxes > 0) in.max_boxes = o.max_boxes;
  Provenances provenance;
  const double current = v.in_current ? scenario.current_I.norm() : 0.0;
  // |d_hat| and |d_hat_dot| are the mission's and the current's (exogenous); a bound on the lateral
  // part R(psi)^T d_hat restricts the heading, a state of the loop (assumed).
  in.d_hat = GivenOr(o.d_hat, "--d-hat", "bound.d_hat", [&] { return scenario.mission.speed + current; },
                     "mission speed + |Vc| = " + FormatValue(scenario.mission.speed + current) +
                         " m/s: |d| = |pd_dot - Vc| from the scenario",
                     proofs::Source::kExogenous, &provenance, proofs::Source::kExogenous);
  in.d_hat_lateral = std::isnan(o.d_hat_lateral) ? in.d_hat : o.d_hat_lateral;
  provenance["bound.d_hat_lateral"] =
      std::isnan(o.d_hat_lateral) ? proofs::Provenance{proofs::Source::kExogenous, "= bound.d_hat: no restriction of the heading"}
                                  : proofs::Provenance{proofs::Source::kAssumed, "given with --d-hat-lateral"};
  in.d_hat_dot = GivenOr(o.d_hat_dot, "--d-hat-dot", "bound.d_hat_dot", [&] { return MaxMissionAcceleration(scenario.mission); },
                         "speed^2 x the largest curvature of the mission (|pd_ddot|, the current is constant)",
                         proofs::Source::kExogenous, &provenance, proofs::Source::kExogenous);
  in.d_tilde = DefaultDTilde(scenario, v, o, m, &provenance);
  if (std::isnan(o.level)) {
    in.level = proofs::SuggestProp46Level(in);
    provenance["level"] = {proofs::Source::kChoice,
                           in.level > 0.0 ? "the smallest level of a geometric grid at which sampled V_dot < 0 (a heuristic)"
                                          : "no level of the grid has sampled V_dot < 0"};
    if (!(in.level > 0.0)) {
      std::cout << "Prop. 4.6: no level c in [1e-3, 1e4] has V_dot < 0 at every sample: (4.29) does not decrease "
                   "on any sampled level set for these gains and inputs; certifying c = 1 to show where it fails\n";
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
proofs::Certificate CertifyFollowerObserver(const VehicleConfig& v, const CertifyOptions& o, Measurements* m) {
  if (v.role == VehicleRole::kLeader) {
    ThrowParameterError("--vehicle", v.name, "is a leader: it has no observer (5.20)/(5.43) to certify");
  }
  const ObserverKind kind = v.role == VehicleRole::kRanges ? ObserverKind::kLowerDisturbance : ObserverKind::kUpperCurrent;
  const ObserverConfig& oc = v.follower.observer;
  proofs::ObserverCertInputs in = proofs::MakeObserverCertInputs(kind, oc.damping, oc.w1, oc.w2);
  in.theta = o.theta;
  Provenances provenance;
  const std::string p = v.name + "/";
  in.v = GivenOr(o.v, "--v", "bound.v", [&] { return m->MaxAbs(p + "v"); }, m->Note(), proofs::Source::kMeasured,
                 &provenance);
  if (kind == ObserverKind::kLowerDisturbance) {
    in.pd_ddot = GivenOr(o.pd_ddot, "--pd-ddot", "bound.pd_ddot", [&] { return m->MaxRate(p + "pd_x", p + "pd_y", 2); },
                         "second central differences of the recorded target, " + m->Note(), proofs::Source::kMeasured,
                         &provenance);
  } else {
    provenance["bound.pd_ddot"] = {proofs::Source::kChoice, "unused by the upper segment (5.22)"};
  }
  proofs::Certificate cert = proofs::CertifyObserver(in);
  cert.provenance = provenance;
  return cert;
}

// The propositions that apply to a vehicle: 4.2 and 4.6 to the law (4.11), 5.27 to a follower's
// observer.
std::vector<std::string> ApplicablePropositions(const VehicleConfig& v) {
  std::vector<std::string> out;
  if (v.controller != ControllerKind::kHeadingSurge) out = {"4.2", "4.6"};
  if (v.role != VehicleRole::kLeader) out.push_back("5.27");
  return out;
}

proofs::Certificate Certify(const std::string& prop, const Scenario& scenario, const VehicleConfig& v,
                            const CertifyOptions& o, Measurements* m) {
  if (prop == "5.27") return CertifyFollowerObserver(v, o, m);
  if (v.controller == ControllerKind::kHeadingSurge) {
    ThrowParameterError("--vehicle", v.name, "uses the heading-surge law; Props. 4.2 and 4.6 are about (4.11)");
  }
  return prop == "4.6" ? CertifyClosedLoop(scenario, v, o, m) : CertifyOuterLoop(scenario, v, o, m);
}

}  // namespace

Action AddCertifyCommand(CLI::App& app) {
  auto o = std::make_shared<CertifyOptions>();
  CLI::App* cmd = app.add_subcommand("certify", "Certify a proposition (4.2, 4.6, 5.27) for a scenario's gains");
  cmd->add_option("scenario", o->scenario, "Built-in scenario or YAML file")->required();
  cmd->add_option("--prop", o->prop,
                  "4.2: outer-loop ISS (default); 4.6: closed-loop invariant set; 5.27: a follower's observer")
      ->check(CLI::IsMember({"4.2", "4.6", "5.27"}));
  cmd->add_flag("--all", o->all,
                "Every vehicle and every proposition that applies to it (4.2 and 5.27); --out is then a folder");
  cmd->add_option("--out", o->out,
                  "Certificate file (default: out/<scenario>/certificate-<prop>.json); with --all a folder "
                  "(default: out/<scenario>/certificates)");
  cmd->add_option("--vehicle", o->vehicle, "Vehicle whose gains are certified (default: the first)");
  cmd->add_option("--set", o->overrides, "Override a scenario field (repeatable)");
  cmd->add_option("--theta", o->theta, "theta of Prop. 4.2 or of (5.25), in (0, 1)");
  cmd->add_option("--u-tilde", o->u_tilde, "4.2: bound on the inner-loop error |[u - u_d, r - r_d]| (default: measured)");
  cmd->add_option("--v", o->v, "4.2, 5.27: bound on |v| in m/s (default: measured)");
  cmd->add_option("--d-tilde", o->d_tilde, "Bound on |d - d_hat| in m/s (default: 0 for exact d, else measured)");
  cmd->add_option("--d-hat", o->d_hat, "4.6: bound on |R^T d_hat| in m/s (default: mission speed + |Vc|)");
  cmd->add_option("--d-hat-lateral", o->d_hat_lateral, "4.6: bound on |(R^T d_hat)_y| (default: --d-hat)");
  cmd->add_option("--d-hat-dot", o->d_hat_dot, "4.6: bound on |d_hat_dot| in m/s^2 (default: from the mission)");
  cmd->add_option("--level", o->level, "4.6: the level c of {V <= c} (default: a sampled suggestion)");
  cmd->add_option("--level-outer", o->level_outer, "4.6: prove V_dot < 0 on c <= V <= this (default: c)");
  cmd->add_option("--pd-ddot", o->pd_ddot, "5.27, lower segment: bound on |pd_ddot| in m/s^2 (default: measured)");
  cmd->add_option("--from", o->from, "Measure the default bounds from this time on (s), after the transient");
  cmd->add_option("--max-boxes", o->max_boxes, "Branch-and-bound budget (default: 400000 for 4.2, 3000000 for 4.6)");
  return [o] {
    RequireNonNegative("--from", o->from);
    if (o->max_boxes < 0) ThrowParameterError("--max-boxes", std::to_string(o->max_boxes), "must be >= 1");
    const Scenario scenario = io::LoadScenario(o->scenario, o->overrides);
    if (!(o->from < EffectiveDuration(scenario) - 2.0)) {
      ThrowParameterError("--from", FormatValue(o->from),
                          "must leave a measurement window before the end of the run (" +
                              FormatValue(EffectiveDuration(scenario)) + " s) minus 2 s");
    }
    Measurements measurements(scenario, o->from);
    // (vehicle index, proposition) pairs to certify.
    std::vector<std::pair<std::size_t, std::string>> jobs;
    if (o->all) {
      for (std::size_t i = 0; i < scenario.vehicles.size(); ++i) {
        if (!o->vehicle.empty() && scenario.vehicles[i].name != o->vehicle) continue;
        for (const std::string& prop : ApplicablePropositions(scenario.vehicles[i])) {
          if (prop != "4.6") jobs.emplace_back(i, prop);  // 4.6 only on request: see proofs/prop46.md
        }
      }
    } else {
      const int index = o->vehicle.empty() ? 0 : FindVehicle(scenario, o->vehicle);
      if (index < 0) ThrowParameterError("--vehicle", o->vehicle, "no vehicle has this name");
      jobs.emplace_back(static_cast<std::size_t>(index), o->prop);
    }
    if (jobs.empty()) ThrowParameterError("--vehicle", o->vehicle, "no vehicle has this name");
    const std::string folder = o->out.empty() ? "out/" + scenario.name + "/certificates" : o->out;
    bool all_passed = true;
    for (const auto& [index, prop] : jobs) {
      const VehicleConfig& v = scenario.vehicles[index];
      proofs::Certificate cert = Certify(prop, scenario, v, *o, &measurements);
      cert.tool_version = "shoal 0.1.0";
      cert.library_versions = "Eigen " + std::to_string(EIGEN_WORLD_VERSION) + "." +
                              std::to_string(EIGEN_MAJOR_VERSION) + "." + std::to_string(EIGEN_MINOR_VERSION) + ", " +
                              proofs::IntervalLibraryVersion();
      // The scenario it was made from (its measured bounds came from a run of it).
      cert.evidence = {{"scenario", scenario.name},
                       {"scenario_sha256", proofs::Sha256Hex(io::EmitScenarioYaml(scenario))},
                       {"vehicle", v.name}};
      std::cout << "[" << v.name << "] ";
      PrintCertificate(cert);
      const std::string out = o->all ? folder + "/" + v.name + "-" + prop + ".json"
                                     : (o->out.empty() ? "out/" + scenario.name + "/certificate-" + prop + ".json" : o->out);
      io::WriteFileAtomically(out, proofs::FormatCertificateJson(cert));
      std::cout << "wrote " << out << "\n";
      all_passed = all_passed && cert.verdict() == proofs::Verdict::kPassed;
    }
    return all_passed ? 0 : 1;
  };
}

Action AddRecheckCommand(CLI::App& app) {
  auto file = std::make_shared<std::string>();
  auto scenario_key = std::make_shared<std::string>();
  auto overrides = std::make_shared<std::vector<std::string>>();
  CLI::App* cmd = app.add_subcommand("recheck", "Recompute a certificate from its inputs and compare every claim");
  cmd->add_option("certificate", *file, "Certificate JSON written by `shoal certify`")->required();
  cmd->add_option("--scenario", *scenario_key,
                  "Also check that the certificate was made from this scenario (built-in id or YAML file): "
                  "the SHA-256 of its canonical YAML against the file's evidence");
  cmd->add_option("--set", *overrides, "Override a field of --scenario (repeatable), as for certify");
  return [file, scenario_key, overrides] {
    if (!overrides->empty() && scenario_key->empty()) {
      ThrowParameterError("--set", (*overrides)[0], "needs --scenario: it overrides a field of that scenario");
    }
    std::ifstream in(*file, std::ios::binary);
    if (!in) throw proofs::CertificateError(*file + ": cannot read the certificate");
    std::ostringstream text;
    text << in.rdbuf();
    const proofs::Certificate stored = proofs::ParseCertificateJson(text.str(), *file);
    const proofs::RecheckResult r = proofs::RecheckCertificate(stored, *file);
    if (!r.ok) {
      std::cout << *file << ": REJECTED, " << r.mismatches.size() << " claim(s) do not hold:\n";
      for (const std::string& m : r.mismatches) std::cout << "  " << m << "\n";
      return 1;
    }
    if (!scenario_key->empty()) {
      const Scenario scenario = io::LoadScenario(*scenario_key, *overrides);
      const std::string digest = proofs::Sha256Hex(io::EmitScenarioYaml(scenario));
      const auto it = stored.evidence.find("scenario_sha256");
      if (it == stored.evidence.end()) {
        std::cout << *file << ": REJECTED, it names no scenario (no evidence.scenario_sha256): made from inputs alone\n";
        return 1;
      }
      if (it->second != digest) {
        std::cout << *file << ": REJECTED, made from another scenario: evidence.scenario_sha256 " << it->second
                  << ", " << scenario.name << " " << digest << "\n";
        return 1;
      }
      std::cout << *file << ": made from " << scenario.name << " (SHA-256 " << digest << ")\n";
    }
    // The recomputation has no provenance: the standing is the stored file's (checked as read).
    std::cout << *file << ": every obligation and conclusion rechecks; verdict " << proofs::DescribeVerdict(stored)
              << "\n";
    return r.recomputed.verdict() == proofs::Verdict::kPassed ? 0 : 1;
  };
}

}  // namespace shoal::cli
