#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>
#include <thread>

#include "checks/bounds/input_bounds.h"
#include "checks/certify/certify.h"
#include "checks/cli/commands.h"
#include "checks/commands/commands.h"
#include "proofs/checker/checker.h"
#include "core/io/atomic_file.h"
#include "core/io/output_folder.h"
#include "core/io/scenario_yaml.h"
#include "core/sim/simulation.h"
#include "proofs/recheck.h"
#include "proofs/sha256.h"

namespace shoal::cli {

struct CertifyOptions : checks::CertifyRequest {
  CertifyOptions() { threads = 0; }  // --threads: the hardware's by default
  std::string prop_text{"4.2"};      // --prop, parsed into CertifyRequest::prop
  std::string scenario;
  std::string out;
  std::vector<std::string> overrides;
};

Action AddCertifyCommand(CLI::App& app) {
  auto o = std::make_shared<CertifyOptions>();
  CLI::App* cmd = app.add_subcommand(
      "certify", "Certify a proposition (4.2, 4.6, 5.27) for a scenario's gains");
  cmd->add_option("scenario", o->scenario, "Built-in scenario or YAML file")->required();
  cmd->add_option("--prop", o->prop_text,
                  "4.2: outer-loop ISS (default); 4.6: closed-loop invariant set; 5.27: a "
                  "follower's observer; "
                  "closed-loop: a mission leader's whole loop on its mission, on exogenous bounds "
                  "only (minutes); "
                  "sampled: the same with (4.11) sampled and held at --rate (on a heading-surge "
                  "leader: its law "
                  "(6.2)-(6.5) with the PID, sampled and held, seconds)")
      ->check(CLI::IsMember({"4.2", "4.6", "5.27", "closed-loop", "sampled"}));
  cmd->add_flag("--all", o->all,
                "Every vehicle and every proposition that applies to it (4.2 and 5.27); --out is "
                "then a folder");
  cmd->add_option("--out", o->out,
                  "Certificate file (default: out/<scenario name>/certificate-<prop>.json); with "
                  "--all a folder "
                  "(default: out/<scenario name>/certificates)");
  cmd->add_option("--vehicle", o->vehicle,
                  "Vehicle whose gains are certified (default: the first)");
  cmd->add_option("--set", o->overrides, "Override a scenario field (repeatable)");
  cmd->add_option("--theta", o->theta, "theta of Prop. 4.2 or of (5.25), in (0, 1)");
  cmd->add_option("--u-tilde", o->u_tilde,
                  "4.2: bound on the inner-loop error |[u - u_d, r - r_d]| (default: measured)");
  cmd->add_option("--v", o->v, "4.2, 5.27: bound on |v| in m/s (default: measured)");
  cmd->add_option("--d-tilde", o->d_tilde,
                  "Bound on |d - d_hat| in m/s (default: 0 for exact d, else measured)");
  cmd->add_option("--d-hat", o->d_hat,
                  "4.6: bound on |R^T d_hat| in m/s (default: mission speed + |Vc|)");
  cmd->add_option("--d-hat-lateral", o->d_hat_lateral,
                  "4.6: bound on |(R^T d_hat)_y| (default: --d-hat)");
  cmd->add_option("--d-hat-dot", o->d_hat_dot,
                  "4.6: bound on |d_hat_dot| in m/s^2 (default: from the mission)");
  cmd->add_option("--level", o->level,
                  "4.6: the level c of {V <= c} (default: a sampled suggestion)");
  cmd->add_option("--level-outer", o->level_outer,
                  "4.6: prove V_dot < 0 on c <= V <= this (default: c)");
  cmd->add_option("--pd-ddot", o->pd_ddot,
                  "5.27, lower segment: bound on |pd_ddot| in m/s^2 (default: measured)");
  cmd->add_option("--from", o->from,
                  "Measure the default bounds from this time on (s), after the transient");
  cmd->add_option("--bound-factor", o->bound_factor,
                  "Measured bounds are multiplied by this (>= 1; default 1.2)");
  cmd->add_option("--method", o->method,
                  "4.2: bnb, the branch and bound on the core's code, with a leaf cover for the "
                  "independent checker "
                  "(default); analytic, the algebra of (4.11), in microseconds")
      ->check(CLI::IsMember({"bnb", "analytic"}));
  CLI::Option* max_boxes = cmd->add_option("--max-boxes", o->max_boxes,
                                           "Branch-and-bound budget (default: 400000 for 4.2, "
                                           "3000000 for 4.6, 4000000 per band for closed-loop)");
  cmd->add_option("--threads", o->threads,
                  "closed-loop, sampled: threads for its bands (0: the hardware's; the certificate "
                  "does not depend on it)");
  cmd->add_option("--rate", o->rate,
                  "sampled: the sampling rate in Hz (default: the vehicle's controller.rate; "
                  "heading-surge: or the "
                  "realism's control_rate)");
  cmd->add_flag(
      "--max-period", o->max_period,
      "sampled: bisect for the largest certified period (each step a full certificate, minutes "
      "each) "
      "against the smallest simulated period that diverges; writes the certificate at that period");
  cmd->add_option("--period-tolerance", o->period_tolerance,
                  "sampled --max-period: stop when the untested gap is within this relative width "
                  "(default 0.1)");
  return [o, max_boxes] {
    o->prop = proofs::ParseProposition(o->prop_text, "--prop");
    // Given, it is a budget: 0 would silently mean the default.
    if (max_boxes->count() > 0 && o->max_boxes < 1)
      ThrowParameterError("--max-boxes", std::to_string(o->max_boxes), "must be >= 1");
    commands::CertifyCommandRequest request;
    request.scenario = o->scenario;
    request.overrides = o->overrides;
    request.out = o->out;
    request.certify = static_cast<const checks::CertifyRequest&>(*o);
    return commands::RunCertify(request, {&std::cout, &std::cerr});
  };
}

Action AddRecheckCommand(CLI::App& app) {
  auto file = std::make_shared<std::string>();
  auto scenario_key = std::make_shared<std::string>();
  auto overrides = std::make_shared<std::vector<std::string>>();
  CLI::App* cmd = app.add_subcommand(
      "recheck", "Recompute a certificate from its inputs and compare every claim");
  cmd->add_option("certificate", *file, "Certificate JSON written by `shoal certify`")->required();
  cmd->add_option(
      "--scenario", *scenario_key,
      "Also check that the certificate was made from this scenario (built-in id or YAML file): "
      "the SHA-256 of its canonical YAML against the file's evidence");
  cmd->add_option("--set", *overrides,
                  "Override a field of --scenario (repeatable), as for certify");
  return [file, scenario_key, overrides] {
    if (!overrides->empty() && scenario_key->empty()) {
      ThrowParameterError("--set", (*overrides)[0],
                          "needs --scenario: it overrides a field of that scenario");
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
        std::cout << *file
                  << ": REJECTED, it names no scenario (no evidence.scenario_sha256): made from "
                     "inputs alone\n";
        return 1;
      }
      if (it->second != digest) {
        std::cout << *file << ": REJECTED, made from another scenario: evidence.scenario_sha256 "
                  << it->second << ", " << scenario.name << " " << digest << "\n";
        return 1;
      }
      std::cout << *file << ": made from " << scenario.name << " (SHA-256 " << digest << ")\n";
    }
    // The recomputation has no provenance: the standing is the stored file's (checked as read).
    std::cout << *file << ": every obligation and conclusion rechecks; verdict "
              << proofs::DescribeVerdict(stored) << "\n";
    // An independent checker's findings (proofs/checker): the file is rejected, exit 1.
    const auto rejected = [&](const checker::CheckResult& c) {
      std::cout << *file << ": REJECTED by the independent checker, " << c.failures.size()
                << " finding(s):\n";
      for (std::size_t i = 0; i < std::min<std::size_t>(c.failures.size(), 10); ++i)
        std::cout << "  " << c.failures[i] << "\n";
      return 1;
    };
    // A Prop. 4.2 search's leaves, re-evaluated by the independent checker (proofs/checker).
    if (stored.proposition == proofs::Proposition::kProp42 &&
        stored.inputs.count("search.analytic") > 0 &&
        stored.verdict() == proofs::Verdict::kPassed) {
      std::cout << *file
                << ": the decrease was decided by the analytic method (the algebra of (4.11), "
                   "proofs/prop42.md): no leaf cover, "
                   "so the independent checker did not run; `shoal certify --method bnb` checks "
                   "the code\n";
    } else if (stored.proposition == proofs::Proposition::kProp42 &&
               stored.verdict() == proofs::Verdict::kPassed && stored.cover.empty()) {
      std::cout << *file
                << ": no leaf cover stored (the search kept more leaves than a file holds): the "
                   "independent "
                   "checker did not run\n";
    }
    if (!stored.cover.empty()) {
      const checker::CheckResult c = checker::CheckProp42Certificate(text.str());
      if (!c.ok) return rejected(c);
      std::cout << *file << ": independent check (" << c.method << "): the " << c.leaves
                << " leaves cover the claimed region and the decrease holds on each ("
                << c.evaluations << " enclosures, " << c.subdivided << " leaves bisected, "
                << c.seconds << " s)\n";
    }
    // An observer certificate, re-derived by the independent checker (proofs/checker).
    if (stored.proposition == proofs::Proposition::kObserver &&
        stored.verdict() == proofs::Verdict::kPassed) {
      const checker::CheckResult c = checker::CheckObserverCertificate(text.str());
      if (!c.ok) return rejected(c);
      std::cout << *file << ": independent check (" << c.method
                << "): (5.24)'s solution is within the file's P, P > 0 and Q > 0 (so L is "
                   "Hurwitz), and the eigenvalue bounds, the radius (5.27) and the ultimate bound "
                   "hold ("
                << c.seconds << " s)\n";
    }
    // A Prop. 4.6 file, passed or failed, re-derived by the independent checker: its own V_dot
    // of (4.29) and its own search (passed), or the certified point (failed).
    if (stored.proposition == proofs::Proposition::kProp46 &&
        stored.verdict() != proofs::Verdict::kInconclusive) {
      const checker::CheckResult c = checker::CheckProp46Certificate(text.str());
      if (!c.ok) return rejected(c);
      std::cout << *file << ": independent check (" << c.method << "): "
                << (stored.verdict() == proofs::Verdict::kPassed
                        ? "V_dot < 0 on all " + std::to_string(c.leaves) + " boxes of its own cover"
                        : std::string("V_dot >= 0 at the file's certified point"))
                << " (" << c.evaluations << " enclosures, " << c.seconds << " s)\n";
    }
    // A continuous closed-loop file: every band's split tree re-proved by the independent
    // checker, with the dwell and entry at each switch and the sets' conclusions.
    if (stored.proposition == proofs::Proposition::kSampled &&
        stored.verdict() == proofs::Verdict::kPassed) {
      std::cout << *file
                << ": a sampled file: the independent checker checks the continuous loop only, so "
                   "it did not run\n";
    }
    if (stored.proposition == proofs::Proposition::kClosedLoop &&
        stored.verdict() == proofs::Verdict::kPassed && stored.trees.empty()) {
      std::cout << *file
                << ": no split trees stored (more codes than a file holds): the independent "
                   "checker did not run\n";
    } else if (stored.proposition == proofs::Proposition::kClosedLoop &&
               stored.verdict() == proofs::Verdict::kPassed) {
      const int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
      const checker::CheckResult c = checker::CheckClosedLoopCertificate(text.str(), threads);
      if (!c.ok) return rejected(c);
      std::cout << *file << ": independent check (" << c.method
                << "): V_dot + rate V < 0 on every band, over the " << c.leaves
                << " boxes of its split trees (" << c.evaluations << " enclosures, " << c.subdivided
                << " boxes bisected); the dwell and entry at every switch and the sets' "
                   "conclusions hold ("
                << c.seconds << " s on " << threads << " threads)\n";
    }
    return r.recomputed.verdict() == proofs::Verdict::kPassed ? 0 : 1;
  };
}

}  // namespace shoal::cli
