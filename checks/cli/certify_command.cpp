#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "checks/cli/commands.h"
#include "core/guidance/mission.h"
#include "core/io/atomic_file.h"
#include "core/io/scenario_yaml.h"
#include "core/sim/simulation.h"
#include "proofs/prop42.h"
#include "proofs/prop46.h"
#include "proofs/recheck.h"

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
  std::cout << "  verdict: " << proofs::ToString(c.verdict()) << " (" << c.seconds << " s)\n";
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
  std::vector<std::string> overrides;
  double theta = 0.5;
  double from = 60.0;
  double u_tilde = NAN, v = NAN, d_tilde = NAN;
  double d_hat = NAN, d_hat_lateral = NAN, d_hat_dot = NAN;
  double level = NAN, level_outer = NAN;
  long max_boxes = 0;  // 0: the proposition's default
};

const std::string kMeasuredNote = ": an observation, not a proof";

// d_tilde: 0 when the scenario gives the leader the exact d, |Vc| when it ignores the current,
// else it must be given.
double DefaultDTilde(const Scenario& scenario, const VehicleConfig& v, const CertifyOptions& o,
                     std::map<std::string, std::string>* provenance) {
  if (!std::isnan(o.d_tilde)) {
    (*provenance)["bound.d_tilde"] = "given with --d-tilde (assumed)";
    return o.d_tilde;
  }
  if (v.role != VehicleRole::kLeader) {
    ThrowParameterError("--d-tilde", "(not given)", "give a bound on the estimate error for a follower");
  }
  const bool exact = v.disturbance == DisturbanceSource::kExact;
  (*provenance)["bound.d_tilde"] = exact ? "0: the scenario gives the vehicle the exact d" : "|Vc|: the current is ignored";
  return exact ? 0.0 : scenario.current_I.norm();
}

proofs::Certificate CertifyOuterLoop(const Scenario& scenario, const VehicleConfig& v, const CertifyOptions& o) {
  proofs::Prop42Inputs in;
  in.k11 = {v.outer.K(0, 0), v.outer.K(0, 0)};
  in.k12 = {v.outer.K(0, 1), v.outer.K(0, 1)};
  in.k22 = {v.outer.K(1, 1), v.outer.K(1, 1)};
  in.n = {v.outer.n, v.outer.n};
  in.delta = {v.outer.delta, v.outer.delta};
  in.theta = {o.theta, o.theta};
  if (o.max_boxes > 0) in.max_boxes = static_cast<int>(std::min<long>(o.max_boxes, 100000000));
  std::map<std::string, std::string> provenance;
  const bool measure = std::isnan(o.u_tilde) || std::isnan(o.v);
  SimulationResult sim;
  if (measure) sim = Simulate(scenario);
  const std::string measured = "measured from a simulation of " + scenario.name + " for " + FormatValue(o.from) +
                               " s <= t <= the end - 2 s" + kMeasuredNote;
  const std::string p = v.name + "/";
  if (std::isnan(o.u_tilde)) {
    double worst = 0.0;
    const std::vector<double>& ut = sim.Column(p + "u_tilde");
    const std::vector<double>& rt = sim.Column(p + "r_tilde");
    for (std::size_t k = 0; k < sim.time.size(); ++k) {
      if (InWindow(sim, k, o.from)) worst = std::max(worst, std::hypot(ut[k], rt[k]));
    }
    in.u_tilde = worst;
    provenance["bound.u_tilde"] = measured;
  } else {
    in.u_tilde = o.u_tilde;
    provenance["bound.u_tilde"] = "given with --u-tilde (assumed)";
  }
  if (std::isnan(o.v)) {
    in.v = MaxInWindow(sim, p + "v", o.from);
    provenance["bound.v"] = measured;
  } else {
    in.v = o.v;
    provenance["bound.v"] = "given with --v (assumed)";
  }
  in.d_tilde = DefaultDTilde(scenario, v, o, &provenance);
  proofs::Certificate cert = proofs::CertifyProp42(in);
  cert.provenance = provenance;
  return cert;
}

proofs::Certificate CertifyClosedLoop(const Scenario& scenario, const VehicleConfig& v, const CertifyOptions& o) {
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
  std::map<std::string, std::string> provenance;
  const double current = v.in_current ? scenario.current_I.norm() : 0.0;
  if (std::isnan(o.d_hat)) {
    in.d_hat = scenario.mission.speed + current;
    provenance["bound.d_hat"] = "mission speed + |Vc| = " + FormatValue(in.d_hat) + " m/s: |d| = |pd_dot - Vc| from the scenario";
  } else {
    in.d_hat = o.d_hat;
    provenance["bound.d_hat"] = "given with --d-hat (assumed)";
  }
  in.d_hat_lateral = std::isnan(o.d_hat_lateral) ? in.d_hat : o.d_hat_lateral;
  provenance["bound.d_hat_lateral"] =
      std::isnan(o.d_hat_lateral) ? "= bound.d_hat: no restriction of the heading" : "given with --d-hat-lateral (assumed)";
  if (std::isnan(o.d_hat_dot)) {
    in.d_hat_dot = MaxMissionAcceleration(scenario.mission);
    provenance["bound.d_hat_dot"] = "speed^2 x the largest curvature of the mission (|pd_ddot|, the current is constant)";
  } else {
    in.d_hat_dot = o.d_hat_dot;
    provenance["bound.d_hat_dot"] = "given with --d-hat-dot (assumed)";
  }
  in.d_tilde = DefaultDTilde(scenario, v, o, &provenance);
  if (std::isnan(o.level)) {
    in.level = proofs::SuggestProp46Level(in);
    provenance["level"] = in.level > 0.0 ? "the smallest level of a geometric grid at which sampled V_dot < 0 (a heuristic)"
                                         : "no level of the grid has sampled V_dot < 0";
    if (!(in.level > 0.0)) {
      std::cout << "Prop. 4.6: no level c in [1e-3, 1e4] has V_dot < 0 at every sample: (4.29) does not decrease "
                   "on any sampled level set for these gains and inputs; certifying c = 1 to show where it fails\n";
      in.level = 1.0;
    }
  } else {
    in.level = o.level;
    provenance["level"] = "given with --level";
  }
  in.level_outer = std::isnan(o.level_outer) ? in.level : o.level_outer;
  proofs::Certificate cert = proofs::CertifyProp46(in);
  cert.provenance = provenance;
  return cert;
}

}  // namespace

Action AddCertifyCommand(CLI::App& app) {
  auto o = std::make_shared<CertifyOptions>();
  CLI::App* cmd = app.add_subcommand("certify", "Certify a proposition (4.2, 4.6) for a scenario's gains");
  cmd->add_option("scenario", o->scenario, "Built-in scenario or YAML file")->required();
  cmd->add_option("--prop", o->prop, "4.2: outer-loop ISS (default); 4.6: closed-loop invariant set")
      ->check(CLI::IsMember({"4.2", "4.6"}));
  cmd->add_option("--out", o->out, "Certificate file (default: out/<scenario>/certificate-<prop>.json)");
  cmd->add_option("--vehicle", o->vehicle, "Vehicle whose gains are certified (default: the first)");
  cmd->add_option("--set", o->overrides, "Override a scenario field (repeatable)");
  cmd->add_option("--theta", o->theta, "theta of Prop. 4.2, in (0, 1)");
  cmd->add_option("--u-tilde", o->u_tilde, "4.2: bound on the inner-loop error |[u - u_d, r - r_d]| (default: measured)");
  cmd->add_option("--v", o->v, "4.2: bound on |v| in m/s (default: measured)");
  cmd->add_option("--d-tilde", o->d_tilde, "Bound on |d - d_hat| in m/s (default: 0 for exact d; a follower must give it)");
  cmd->add_option("--d-hat", o->d_hat, "4.6: bound on |R^T d_hat| in m/s (default: mission speed + |Vc|)");
  cmd->add_option("--d-hat-lateral", o->d_hat_lateral, "4.6: bound on |(R^T d_hat)_y| (default: --d-hat)");
  cmd->add_option("--d-hat-dot", o->d_hat_dot, "4.6: bound on |d_hat_dot| in m/s^2 (default: from the mission)");
  cmd->add_option("--level", o->level, "4.6: the level c of {V <= c} (default: a sampled suggestion)");
  cmd->add_option("--level-outer", o->level_outer, "4.6: prove V_dot < 0 on c <= V <= this (default: c)");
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
    int index = o->vehicle.empty() ? 0 : FindVehicle(scenario, o->vehicle);
    if (index < 0) ThrowParameterError("--vehicle", o->vehicle, "no vehicle has this name");
    const VehicleConfig& v = scenario.vehicles[static_cast<std::size_t>(index)];
    if (v.controller == ControllerKind::kHeadingSurge) {
      ThrowParameterError("--vehicle", v.name, "uses the heading-surge law; Props. 4.2 and 4.6 are about (4.11)");
    }
    proofs::Certificate cert = o->prop == "4.6" ? CertifyClosedLoop(scenario, v, *o) : CertifyOuterLoop(scenario, v, *o);
    cert.tool_version = "shoal 0.1.0";
    cert.library_versions = "Eigen " + std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) +
                            "." + std::to_string(EIGEN_MINOR_VERSION) + ", " + proofs::IntervalLibraryVersion();
    PrintCertificate(cert);
    const std::string out = o->out.empty() ? "out/" + scenario.name + "/certificate-" + o->prop + ".json" : o->out;
    io::WriteFileAtomically(out, proofs::FormatCertificateJson(cert));
    std::cout << "wrote " << out << "\n";
    return cert.verdict() == proofs::Verdict::kPassed ? 0 : 1;
  };
}

Action AddRecheckCommand(CLI::App& app) {
  auto file = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand("recheck", "Recompute a certificate from its inputs and compare every claim");
  cmd->add_option("certificate", *file, "Certificate JSON written by `shoal certify`")->required();
  return [file] {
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
    std::cout << *file << ": every obligation and conclusion rechecks; verdict "
              << proofs::ToString(r.recomputed.verdict()) << "\n";
    return r.recomputed.verdict() == proofs::Verdict::kPassed ? 0 : 1;
  };
}

}  // namespace shoal::cli
