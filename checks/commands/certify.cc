// `shoal certify` as a call (checks/commands/commands.h).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <optional>
#include <ostream>
#include <string>
#include <thread>
#include <vector>

#include "checks/bounds/input_bounds.h"
#include "checks/commands/command_line.h"
#include "checks/commands/commands.h"
#include "core/io/atomic_file.h"
#include "core/io/output_folder.h"
#include "core/io/scenario_yaml.h"
#include "proofs/certificate.h"

namespace shoal::commands {

namespace {

void PrintCertificate(const proofs::Certificate& c, std::ostream& out) {
  out << "Prop. " << proofs::ToString(c.proposition) << ": " << c.title << "\n";
  for (const proofs::Obligation& o : c.obligations) {
    out << "  " << std::left << std::setw(13) << proofs::ToString(o.verdict) << std::setw(26)
        << o.name << " enclosure [" << std::setprecision(6) << o.enclosure.lo << ", "
        << o.enclosure.hi << "]  margin >= " << o.margin.lo
        << (o.detail.empty() ? "" : "  (" + o.detail + ")") << "\n";
  }
  for (const auto& [name, b] : c.conclusions)
    out << "  conclusion " << name << " in [" << b.lo << ", " << b.hi << "]\n";
  out << "  verdict: " << proofs::DescribeVerdict(c) << " (" << c.seconds << " s)\n";
}

// The options that only the sampled certificate reads, refused with any other.
void ValidateSampledOptions(const checks::CertifyRequest& r) {
  const std::string prop = proofs::ToString(r.prop);
  if (r.max_period && r.prop != proofs::Proposition::kSampled) {
    ThrowParameterError("--max-period", "true",
                        "applies to --prop sampled only (this is " + prop + ")");
  }
  if (!std::isnan(r.rate) && r.prop != proofs::Proposition::kSampled) {
    ThrowParameterError("--rate", FormatValue(r.rate),
                        "applies to --prop sampled only (this is " + prop + ")");
  }
  if (r.max_period && !std::isnan(r.rate)) {
    ThrowParameterError("--rate", FormatValue(r.rate),
                        "cannot be given with --max-period (the search chooses the period)");
  }
  if (!(r.period_tolerance > 0.0 && r.period_tolerance <= 10.0)) {
    ThrowParameterError("--period-tolerance", FormatValue(r.period_tolerance),
                        "must be in (0, 10]");
  }
}

}  // namespace

std::vector<std::string> CertifyCommandRequest::CommandLine() const {
  CommandLineBuilder line("certify", *this);
  const checks::CertifyRequest d;
  const checks::CertifyRequest& c = certify;
  if (c.prop != d.prop) line.Always("--prop", proofs::ToString(c.prop));
  line.Flag("--all", c.all);
  line.Text("--vehicle", c.vehicle);
  line.Number("--theta", c.theta, d.theta);
  line.Number("--u-tilde", c.u_tilde, d.u_tilde);
  line.Number("--v", c.v, d.v);
  line.Number("--d-tilde", c.d_tilde, d.d_tilde);
  line.Number("--d-hat", c.d_hat, d.d_hat);
  line.Number("--d-hat-lateral", c.d_hat_lateral, d.d_hat_lateral);
  line.Number("--d-hat-dot", c.d_hat_dot, d.d_hat_dot);
  line.Number("--level", c.level, d.level);
  line.Number("--level-outer", c.level_outer, d.level_outer);
  line.Number("--pd-ddot", c.pd_ddot, d.pd_ddot);
  line.Number("--from", c.from, d.from);
  line.Number("--bound-factor", c.bound_factor, d.bound_factor);
  if (c.method != d.method) line.Always("--method", c.method);
  line.Integer("--max-boxes", c.max_boxes, d.max_boxes);
  line.Integer("--threads", c.threads, 0);
  line.Number("--rate", c.rate, d.rate);
  line.Flag("--max-period", c.max_period);
  line.Number("--period-tolerance", c.period_tolerance, d.period_tolerance);
  return line.Take();
}

int RunCertify(const CertifyCommandRequest& request, const CommandIo& io) {
  const FormatGuard guard(io);
  std::ostream& out = *io.out;
  checks::CertifyRequest r = request.certify;
  ValidateSampledOptions(r);
  checks::ValidateInputBoundOptions(checks::CertifyPolicy(r, request.scenario));
  if (r.max_boxes < 0)
    ThrowParameterError("--max-boxes", std::to_string(r.max_boxes), "must be >= 1");
  if (r.threads < 0)
    ThrowParameterError("--threads", std::to_string(r.threads), "must be >= 1 (0: the hardware's)");
  if (r.threads == 0)
    r.threads = std::min(256, static_cast<int>(std::max(1U, std::thread::hardware_concurrency())));
  const Scenario scenario = io::LoadScenario(request.scenario, request.overrides);
  checks::ValidateCertifyRequest(scenario, r);
  const std::string prop = proofs::ToString(r.prop);
  const std::string folder =
      request.out.empty() ? "out/" + scenario.name + "/certificates" : request.out;
  // `all` writes a folder: locked and staged before the searches, replaced as a whole.
  std::optional<io::OutputFolder> staged;
  if (r.all) staged.emplace(folder, "certify");
  // One file: its folder must be writable before the search (Prop. 4.6's takes seconds).
  const std::string single =
      request.out.empty() ? "out/" + scenario.name + "/certificate-" + prop + ".json" : request.out;
  if (!r.all) {
    const std::string parent = std::filesystem::path(single).parent_path().string();
    io::RequireWritableFolder(parent.empty() ? "." : parent, "--out");
  }
  std::vector<std::string> written;
  bool all_passed = true;
  for (const checks::CertifiedVehicle& c : checks::CertifyScenario(scenario, r)) {
    for (const std::string& note : c.notes) out << note << "\n";
    out << "[" << c.vehicle << "] ";
    PrintCertificate(c.certificate, out);
    const std::string file =
        r.all ? staged->staging() + "/" + c.vehicle + "-" + proofs::ToString(c.prop) + ".json"
              : single;
    io::WriteFileAtomically(file, proofs::FormatCertificateJson(c.certificate));
    if (r.all) {
      written.push_back(staged->Final(file));
    } else {
      out << "wrote " << file << "\n";
    }
    all_passed =
        all_passed && c.certificate.verdict() == proofs::Verdict::kPassed && !c.counterexample;
  }
  if (staged) {
    staged->Commit();  // then say so: the files exist from here on
    for (const std::string& f : written) out << "wrote " << f << "\n";
  }
  return all_passed ? 0 : 1;
}

}  // namespace shoal::commands
