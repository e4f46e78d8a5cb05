#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "checks/cli/commands.h"
#include "core/io/atomic_file.h"
#include "core/io/scenario_yaml.h"
#include "core/sim/simulation.h"
#include "proofs/prop42.h"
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

}  // namespace

Action AddCertifyCommand(CLI::App& app) {
  struct Options {
    std::string scenario;
    std::string out;
    std::string vehicle;
    std::vector<std::string> overrides;
    double theta = 0.5;
    double from = 60.0;
    double u_tilde = NAN, v = NAN, d_tilde = NAN;
    int max_boxes = 400000;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("certify", "Certify Prop. 4.2 (outer-loop ISS) for a scenario's gains");
  cmd->add_option("scenario", o->scenario, "Built-in scenario or YAML file")->required();
  cmd->add_option("--out", o->out, "Certificate file (default: out/<scenario>/certificate.json)");
  cmd->add_option("--vehicle", o->vehicle, "Vehicle whose gains are certified (default: the first)");
  cmd->add_option("--set", o->overrides, "Override a scenario field (repeatable)");
  cmd->add_option("--theta", o->theta, "theta of Prop. 4.2, in (0, 1)");
  cmd->add_option("--u-tilde", o->u_tilde, "Bound on the inner-loop error |[u - u_d, r - r_d]| (default: measured)");
  cmd->add_option("--v", o->v, "Bound on |v| in m/s (default: measured)");
  cmd->add_option("--d-tilde", o->d_tilde, "Bound on |d - d_hat| in m/s (default: 0 for exact d, else measured)");
  cmd->add_option("--from", o->from, "Measure the default bounds from this time on (s), after the transient");
  cmd->add_option("--max-boxes", o->max_boxes, "Branch-and-bound budget");
  return [o] {
    RequireNonNegative("--from", o->from);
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
      ThrowParameterError("--vehicle", v.name, "uses the heading-surge law; Prop. 4.2 is about (4.11)");
    }
    proofs::Prop42Inputs in;
    in.k11 = {v.outer.K(0, 0), v.outer.K(0, 0)};
    in.k12 = {v.outer.K(0, 1), v.outer.K(0, 1)};
    in.k22 = {v.outer.K(1, 1), v.outer.K(1, 1)};
    in.n = {v.outer.n, v.outer.n};
    in.delta = {v.outer.delta, v.outer.delta};
    in.theta = {o->theta, o->theta};
    in.max_boxes = o->max_boxes;
    std::map<std::string, std::string> provenance;
    const bool measure = std::isnan(o->u_tilde) || std::isnan(o->v) || std::isnan(o->d_tilde);
    SimulationResult sim;
    if (measure) sim = Simulate(scenario);
    const std::string measured = "measured from a simulation of " + scenario.name + " for " +
                                 FormatValue(o->from) + " s <= t <= the end - 2 s: an observation, not a proof";
    const std::string p = v.name + "/";
    if (std::isnan(o->u_tilde)) {
      double worst = 0.0;
      const std::vector<double>& ut = sim.Column(p + "u_tilde");
      const std::vector<double>& rt = sim.Column(p + "r_tilde");
      for (std::size_t k = 0; k < sim.time.size(); ++k) {
        if (InWindow(sim, k, o->from)) worst = std::max(worst, std::hypot(ut[k], rt[k]));
      }
      in.u_tilde = worst;
      provenance["bound.u_tilde"] = measured;
    } else {
      in.u_tilde = o->u_tilde;
      provenance["bound.u_tilde"] = "given with --u-tilde (assumed)";
    }
    if (std::isnan(o->v)) {
      in.v = MaxInWindow(sim, p + "v", o->from);
      provenance["bound.v"] = measured;
    } else {
      in.v = o->v;
      provenance["bound.v"] = "given with --v (assumed)";
    }
    if (std::isnan(o->d_tilde)) {
      const bool exact = v.role == VehicleRole::kLeader && v.disturbance == DisturbanceSource::kExact;
      in.d_tilde = exact ? 0.0 : (v.role == VehicleRole::kLeader ? scenario.current_I.norm() : NAN);
      if (std::isnan(in.d_tilde)) {
        ThrowParameterError("--d-tilde", "(not given)", "give a bound on the estimate error for a follower");
      }
      provenance["bound.d_tilde"] = exact ? "0: the scenario gives the vehicle the exact d" : "|Vc|: the current is ignored";
    } else {
      in.d_tilde = o->d_tilde;
      provenance["bound.d_tilde"] = "given with --d-tilde (assumed)";
    }
    proofs::Certificate cert = proofs::CertifyProp42(in);
    cert.provenance = provenance;
    cert.tool_version = "shoal 0.1.0";
    cert.library_versions = "Eigen " + std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) +
                            "." + std::to_string(EIGEN_MINOR_VERSION) + ", " + proofs::IntervalLibraryVersion();
    PrintCertificate(cert);
    const std::string out = o->out.empty() ? "out/" + scenario.name + "/certificate.json" : o->out;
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
