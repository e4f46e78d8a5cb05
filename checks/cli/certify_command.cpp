#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>

#include "checks/bounds/input_bounds.h"
#include "checks/cli/commands.h"
#include "proofs/checker/checker.h"
#include "core/estimation/observer.h"
#include "core/guidance/mission.h"
#include "core/common/version.h"
#include "core/io/atomic_file.h"
#include "core/io/output_folder.h"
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
  double bound_factor = checks::kDefaultBoundFactor;
  double u_tilde = NAN, v = NAN, d_tilde = NAN;
  double d_hat = NAN, d_hat_lateral = NAN, d_hat_dot = NAN;
  double level = NAN, level_outer = NAN;
  double pd_ddot = NAN;
  long max_boxes = 0;  // 0: the proposition's default
};

// The options of the one input-bound policy (checks/bounds/input_bounds.h) for these options.
checks::InputBoundOptions Policy(const CertifyOptions& o, const std::string& scenario) {
  checks::InputBoundOptions b;
  b.window.from = o.from;
  b.factor = o.bound_factor;
  b.u_tilde.value = o.u_tilde;
  b.v.value = o.v;
  b.d_tilde.value = o.d_tilde;
  b.run = "a simulation of " + scenario;
  return b;
}

// The simulation behind the measured default bounds, run once and only when a bound is measured.
class Measurements {
 public:
  Measurements(const Scenario& scenario, const CertifyOptions& o) : scenario_(scenario), o_(o) {}
  const SimulationResult& sim() {
    if (!done_) {
      sim_ = Simulate(scenario_);
      done_ = true;
    }
    return sim_;
  }
  checks::InputBoundOptions Policy() const { return cli::Policy(o_, scenario_.name); }
  // The policy's bounds for vehicle v (measured on this scenario's run where they are measured).
  checks::InputBounds Bounds(const VehicleConfig& v) {
    return checks::MeasureInputBounds(scenario_, sim(), static_cast<std::size_t>(FindVehicle(scenario_, v.name)), Policy());
  }
  // max over the window of |d^2/dt^2 (x, y)|, second central differences of the recorded
  // signal, times the policy's factor.
  double MaxSecondDifference(const std::string& a, const std::string& b) {
    const SimulationResult& r = sim();
    const std::vector<double>& x = r.Column(a);
    const std::vector<double>& y = r.Column(b);
    const checks::MeasuringWindow window = Policy().window;
    double out = 0.0;
    for (std::size_t k = 1; k + 1 < r.time.size(); ++k) {
      if (!window.Contains(r.time[k - 1], r.duration) || !window.Contains(r.time[k + 1], r.duration)) continue;
      const double h = r.time[k + 1] - r.time[k];
      out = std::max(out, std::hypot((x[k + 1] - 2.0 * x[k] + x[k - 1]) / (h * h), (y[k + 1] - 2.0 * y[k] + y[k - 1]) / (h * h)));
    }
    return out * o_.bound_factor;
  }
  std::string Note() const {
    return "measured from a simulation of " + scenario_.name + " for " + Policy().window.Describe() + " x " +
           FormatValue(o_.bound_factor) + ": an observation, not a proof";
  }

 private:
  const Scenario& scenario_;
  const CertifyOptions& o_;
  bool done_ = false;
  SimulationResult sim_;
};

using Provenances = std::map<std::string, proofs::Provenance>;

// A bound given as an option, or computed by `otherwise` with its note (on an exogenous input:
// the mission, the current, d's motion).
double GivenOr(double given, const std::string& option, const std::string& key, const std::function<double()>& otherwise,
               const std::string& note, Provenances* provenance, proofs::Source when_given) {
  if (!std::isnan(given)) {
    (*provenance)[key] = {when_given, "given with " + option};
    return given;
  }
  (*provenance)[key] = {proofs::Source::kExogenous, note};
  return otherwise();
}

proofs::Certificate CertifyOuterLoop(const VehicleConfig& v, const CertifyOptions& o, Measurements* m) {
  proofs::Prop42Inputs in = proofs::Prop42InputsFromGains(v.outer, o.theta);
  if (o.max_boxes > 0) in.max_boxes = static_cast<int>(std::min<long>(o.max_boxes, 100000000));
  Provenances provenance;
  m->Bounds(v).ApplyTo(&in, &provenance);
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
                     &provenance, proofs::Source::kExogenous);
  in.d_hat_lateral = std::isnan(o.d_hat_lateral) ? in.d_hat : o.d_hat_lateral;
  provenance["bound.d_hat_lateral"] =
      std::isnan(o.d_hat_lateral) ? proofs::Provenance{proofs::Source::kExogenous, "= bound.d_hat: no restriction of the heading"}
                                  : proofs::Provenance{proofs::Source::kAssumed, "given with --d-hat-lateral"};
  in.d_hat_dot = GivenOr(o.d_hat_dot, "--d-hat-dot", "bound.d_hat_dot", [&] { return MaxMissionAcceleration(scenario.mission); },
                         "speed^2 x the largest curvature of the mission (|pd_ddot|, the current is constant)",
                         &provenance, proofs::Source::kExogenous);
  const checks::InputBound d_tilde = m->Bounds(v).d_tilde;
  in.d_tilde = d_tilde.value;
  provenance["bound.d_tilde"] = d_tilde.provenance;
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
  const checks::InputBound v_bound = m->Bounds(v).v;
  in.v = v_bound.value;
  provenance["bound.v"] = v_bound.provenance;
  if (kind == ObserverKind::kLowerDisturbance) {
    if (std::isnan(o.pd_ddot)) {
      in.pd_ddot = m->MaxSecondDifference(p + "pd_x", p + "pd_y");
      provenance["bound.pd_ddot"] = {proofs::Source::kMeasured, "second central differences of the recorded target, " + m->Note()};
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
  return prop == "4.6" ? CertifyClosedLoop(scenario, v, o, m) : CertifyOuterLoop(v, o, m);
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
  cmd->add_option("--bound-factor", o->bound_factor, "Measured bounds are multiplied by this (>= 1; default 1.2)");
  CLI::Option* max_boxes =
      cmd->add_option("--max-boxes", o->max_boxes, "Branch-and-bound budget (default: 400000 for 4.2, 3000000 for 4.6)");
  return [o, max_boxes] {
    checks::ValidateInputBoundOptions(Policy(*o, o->scenario));
    // Given, it is a budget: 0 would silently mean the default.
    if ((max_boxes->count() > 0 && o->max_boxes < 1) || o->max_boxes < 0) {
      ThrowParameterError("--max-boxes", std::to_string(o->max_boxes), "must be >= 1");
    }
    const Scenario scenario = io::LoadScenario(o->scenario, o->overrides);
    const checks::MeasuringWindow window = Policy(*o, scenario.name).window;
    if (!(o->from < EffectiveDuration(scenario) - window.end_margin)) {
      ThrowParameterError("--from", FormatValue(o->from),
                          "must leave a measurement window before the end of the run (" +
                              FormatValue(EffectiveDuration(scenario)) + " s) minus " + FormatValue(window.end_margin) + " s");
    }
    Measurements measurements(scenario, *o);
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
    // --all writes a folder: locked and staged before the searches, replaced as a whole.
    std::optional<io::OutputFolder> staged;
    if (o->all) staged.emplace(folder, "certify");
    std::vector<std::string> written;
    // One file: its folder must be writable before the search (Prop. 4.6's takes seconds).
    const std::string single = o->out.empty() ? "out/" + scenario.name + "/certificate-" + o->prop + ".json" : o->out;
    if (!o->all) {
      const std::string parent = std::filesystem::path(single).parent_path().string();
      io::RequireWritableFolder(parent.empty() ? "." : parent, "--out");
    }
    bool all_passed = true;
    for (const auto& [index, prop] : jobs) {
      const VehicleConfig& v = scenario.vehicles[index];
      proofs::Certificate cert = Certify(prop, scenario, v, *o, &measurements);
      cert.tool_version = ToolVersion();
      cert.library_versions = "Eigen " + std::to_string(EIGEN_WORLD_VERSION) + "." +
                              std::to_string(EIGEN_MAJOR_VERSION) + "." + std::to_string(EIGEN_MINOR_VERSION) + ", " +
                              proofs::IntervalLibraryVersion();
      // The scenario it was made from (its measured bounds came from a run of it).
      cert.evidence = {{"scenario", scenario.name},
                       {"scenario_sha256", proofs::Sha256Hex(io::EmitScenarioYaml(scenario))},
                       {"vehicle", v.name},
                       {"measuring_window", measurements.Policy().window.Describe()},
                       {"bound_factor", FormatValue(o->bound_factor)}};
      std::cout << "[" << v.name << "] ";
      PrintCertificate(cert);
      const std::string out = o->all ? staged->staging() + "/" + v.name + "-" + prop + ".json" : single;
      io::WriteFileAtomically(out, proofs::FormatCertificateJson(cert));
      if (o->all) {
        written.push_back(staged->Final(out));
      } else {
        std::cout << "wrote " << out << "\n";
      }
      all_passed = all_passed && cert.verdict() == proofs::Verdict::kPassed;
    }
    if (staged) {
      staged->Commit();  // then say so: the files exist from here on
      for (const std::string& f : written) std::cout << "wrote " << f << "\n";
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
    std::ostringstream text;
    text << io::ReadFileLimited(*file, "certificate");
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
    // A Prop. 4.2 search's leaves, re-evaluated by the independent checker (proofs/checker).
    if (stored.proposition == "4.2" && stored.verdict() == proofs::Verdict::kPassed && stored.cover.empty()) {
      std::cout << *file << ": no leaf cover stored (the search kept more leaves than a file holds): the independent "
                           "checker did not run\n";
    }
    if (!stored.cover.empty()) {
      const checker::CheckResult c = checker::CheckProp42Certificate(text.str());
      if (!c.ok) {
        std::cout << *file << ": REJECTED by the independent checker, " << c.failures.size() << " finding(s):\n";
        for (std::size_t i = 0; i < std::min<std::size_t>(c.failures.size(), 10); ++i) std::cout << "  " << c.failures[i] << "\n";
        return 1;
      }
      std::cout << *file << ": independent check (" << c.method << "): the " << c.leaves
                << " leaves cover the claimed region and the decrease holds on each (" << c.evaluations
                << " enclosures, " << c.subdivided << " leaves bisected, " << c.seconds << " s)\n";
    }
    return r.recomputed.verdict() == proofs::Verdict::kPassed ? 0 : 1;
  };
}

}  // namespace shoal::cli
