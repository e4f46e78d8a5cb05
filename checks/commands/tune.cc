// `shoal tune` as a call (checks/commands/commands.h).
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "checks/commands/command_line.h"
#include "checks/commands/commands.h"
#include "checks/commands/progress.h"
#include "checks/parallel/mpi_shard.h"
#include "core/common/validate.h"
#include "core/io/atomic_file.h"
#include "core/io/output_folder.h"
#include "core/io/scenario_yaml.h"
#include "proofs/certificate.h"

namespace shoal::commands {

namespace {

void Range(CommandLineBuilder* line, const char* option, const std::optional<tune::Range>& r) {
  if (r) line->Always(option, FormatValue(r->lo) + "," + FormatValue(r->hi));
}

}  // namespace

std::vector<std::string> TuneCommandRequest::CommandLine() const {
  CommandLineBuilder line("tune", *this);
  const tune::ScenarioTuneOptions d;
  const tune::ScenarioTuneOptions& t = options;
  line.Text("--vehicle", t.vehicle);
  Range(&line, "--k", t.k);
  Range(&line, "--n", t.n);
  Range(&line, "--delta", t.delta);
  line.Integer("--divisions", t.divisions, d.divisions);
  line.Integer("--refinements", t.refinements, d.refinements);
  line.Integer("--threads", t.threads, 0);
  line.Number("--theta", t.theta, d.theta);
  line.Number("--u-tilde", t.u_tilde, d.u_tilde);
  line.Number("--v", t.v, d.v);
  line.Number("--d-tilde", t.d_tilde, d.d_tilde);
  line.Number("--bound-factor", t.bound_factor, d.bound_factor);
  line.Number("--from", t.from, d.from);
  line.Integer("--max-boxes", t.max_boxes, d.max_boxes);
  if (t.method != d.method) line.Always("--method", t.method);
  if (t.objective != d.objective) line.Always("--objective", t.objective);
  if (!t.weights.empty()) {
    std::vector<std::string> w;
    for (const double x : t.weights) w.push_back(FormatValue(x));
    line.List("--weights", w);
  }
  line.Number("--max-r-d", t.max_r_d, d.max_r_d);
  line.Number("--max-u-d", t.max_u_d, d.max_u_d);
  line.Number("--safety-radius", t.safety_radius, d.safety_radius);
  line.Number("--acoustic-range", t.acoustic_range, d.acoustic_range);
  Range(&line, "--k-u", t.k_u);
  Range(&line, "--k-r", t.k_r);
  line.Integer("--inner-divisions", t.inner_divisions, d.inner_divisions);
  line.Number("--max-tau-u", t.max_tau_u, d.max_tau_u);
  line.Number("--max-tau-r", t.max_tau_r, d.max_tau_r);
  Range(&line, "--observer-damping", t.damping);
  Range(&line, "--observer-w1", t.w1);
  Range(&line, "--observer-w2", t.w2);
  line.Integer("--observer-divisions", t.observer_divisions, d.observer_divisions);
  line.Integer("--worst-case-iterations", t.worst_case_iterations, d.worst_case_iterations);
  line.Number("--worst-case-bound", t.worst_case_bound, d.worst_case_bound);
  line.Number("--rate", t.rate, d.rate);
  line.Integer("--rate-max-boxes", t.rate_max_boxes, d.rate_max_boxes);
  line.Integer("--rate-tries", t.rate_tries, d.rate_tries);
  return line.Take();
}

int RunTune(const TuneCommandRequest& request, const CommandIo& io) {
  const FormatGuard guard(io);
  std::ostream& out = *io.out;
  RequireNonNegative("--from", request.options.from);
  const Scenario scenario = io::LoadScenario(request.scenario, request.overrides);
  const std::string dir = request.out.empty() ? "out/" + scenario.name + "/tune" : request.out;
  // Locked and staged before the search, replaced as a whole at the end; under MPI rank 0 alone
  // writes (the other ranks would find the folder locked).
  std::optional<io::OutputFolder> folder;
  std::string folder_error;
  if (parallel::IsRoot()) {
    try {
      folder.emplace(dir, "tune");
    } catch (const std::exception& e) {  // any error: every rank must hear of it
      folder_error = e.what();
    }
  }
  // Every rank stops when rank 0 cannot write (a collective call: no rank waits for the others).
  if (parallel::AnyRank(!folder_error.empty())) {
    if (parallel::IsRoot()) throw io::FileError(folder_error);
    return 2;
  }
  tune::ScenarioTuneResult r;
  {
    // The search's scope for the caller (the tool's Ctrl-C handler), closed however it ends.
    struct Searching {
      const CommandIo& io;
      explicit Searching(const CommandIo& i) : io(i) {
        if (io.around_search) io.around_search(true);
      }
      ~Searching() {
        if (io.around_search) io.around_search(false);
      }
      Searching(const Searching&) = delete;
      Searching& operator=(const Searching&) = delete;
    } const searching(io);
    ProgressLine bar("tune", 0.0, io.progress ? io.err : nullptr);
    r = tune::TuneScenario(
        scenario, request.options,
        [&bar](int done, int total, int round, double /*elapsed*/, double remaining) {
          bar.Count(done, total, "round " + std::to_string(round), remaining);
        },
        io.interrupt, [&out](const std::string& line) { out << line << "\n"; });
  }
  if (!folder) return 0;  // another MPI rank: rank 0 writes
  const std::string staging = folder->staging();
  if (r.found) {
    io::WriteFileAtomically(staging + "/certificate.json",
                            proofs::FormatCertificateJson(*r.certificate));
    io::WriteFileAtomically(staging + "/tuned-scenario.yaml",
                            io::EmitScenarioYaml(*r.tuned_scenario));
    if (r.sampled_certificate) {
      io::WriteFileAtomically(staging + "/sampled-certificate.json",
                              proofs::FormatCertificateJson(*r.sampled_certificate));
    }
  }
  io::WriteFileAtomically(staging + "/tune.json", r.json);
  folder->Commit();
  if (r.found) {
    out << "wrote " << dir << "/certificate.json (shoal recheck accepts it) and " << dir
        << "/tuned-scenario.yaml\n";
    if (r.sampled_certificate) {
      out << "wrote " << dir << "/sampled-certificate.json (shoal recheck accepts it; --scenario "
          << dir << "/tuned-scenario.yaml checks its binding)\n";
    }
  }
  if (r.searched) {
    out << "wrote " << dir << "/tune.json (" << r.candidates << " candidates, " << r.seconds
        << " s)\n";
  }
  return r.code;
}

}  // namespace shoal::commands
