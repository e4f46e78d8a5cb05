// `shoal worst-case` as a call (checks/commands/commands.h).
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <memory>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "checks/commands/command_line.h"
#include "checks/commands/commands.h"
#include "checks/commands/progress.h"
#include "core/common/validate.h"
#include "core/io/output_folder.h"
#include "core/io/scenario_yaml.h"

namespace shoal::commands {

namespace {

// The default screening: a count, so that the default run repeats bit for bit (issue 21).
constexpr long kDefaultScreenSamples = 256;

// The progress line of the search: the fraction done counts each start as the mean iterations
// of the finished ones (a start ends at its acceptable tolerance long before the cap), the cap
// before the first has ended.
std::function<void(const checks::SearchProgress&)> SearchProgressLine(int max_iterations,
                                                                      std::ostream* err) {
  struct Tally {
    explicit Tally(std::ostream* e) : bar("worst-case", 1.0, e) {}
    ProgressLine bar;
    int start{-1}, iteration{0}, finished{0};
    long finished_iterations{0};
  };
  auto tally = std::make_shared<Tally>(err);
  return [tally, max_iterations](const checks::SearchProgress& p) {
    Tally& s = *tally;
    if (p.start != s.start && s.start >= 0) {
      s.finished_iterations += s.iteration;
      ++s.finished;
    }
    s.start = p.start;
    s.iteration = p.iteration;
    const double expected =
        s.finished > 0 ? std::max(1.0, static_cast<double>(s.finished_iterations) / s.finished)
                       : std::max(1, max_iterations);
    std::ostringstream label;
    label << "start " << (p.start + 1) << "/" << p.starts << ", iteration " << p.iteration
          << ", objective " << std::setprecision(5) << p.objective;
    const double within = std::min(0.95, static_cast<double>(p.iteration) / expected);
    s.bar.Fraction((p.start + within) / std::max(1, p.starts), label.str());
  };
}

void PrintReport(const Scenario& scenario, const WorstCaseCommandRequest& request,
                 const checks::WorstCaseReport& r, std::ostream& out) {
  const checks::WorstCaseObjective objective = r.request.config.objective;
  // The search maximises; the margin's minimum is reported with its sign.
  const double sign = objective == checks::WorstCaseObjective::kLyapunovMargin ? -1.0 : 1.0;
  out << std::setprecision(6);
  out << scenario.name << " " << r.vehicle << ": worst " << checks::ToString(objective) << " = "
      << r.objective << " (nominal " << r.nominal_objective << "), Ipopt " << r.ipopt.seconds
      << " s, " << r.ipopt.starts.size() << " starts\n";
  if (r.ipopt.screened > 0) {
    out << "  screening: " << r.ipopt.screened << " signals, best " << sign * r.ipopt.screened_best
        << "\n";
  }
  for (const checks::StartResult& s : r.ipopt.starts) {
    out << "  start: " << s.status << ", " << s.iterations << " iterations, " << s.seconds
        << " s, objective " << sign * s.objective;
    if (s.vertex_steps > 0) out << " (" << s.vertex_steps << " vertex steps)";
    out << "\n";
  }
  if (request.search.compare_random) {
    out << "  random search: " << r.random.evaluations << " signals in " << r.random.seconds
        << " s";
    if (r.random.evaluated_beside >= 0) {
      out << " since Ipopt's start (" << r.random.evaluated_beside << " of them beside Ipopt)";
    }
    out << ", worst " << r.random_objective << "\n";
  }
  out << "  replay through simulate: objective " << r.replay_objective << "\n";
  if (r.sandwich.available) {
    out << "  sandwich (" << r.sandwich.inputs << " bounds): worst found " << r.sandwich.worst
        << " m / certified " << r.sandwich.certified << " m = ratio " << r.sandwich.ratio
        << (r.sandwich.counterexample
                ? "  COUNTEREXAMPLE: the signal in worst.json breaks the certificate"
                : "")
        << "\n";
    if (r.sandwich.closed_loop) {
      out << "    " << r.sandwich.reason << "; max V / level along the worst trajectory "
          << r.sandwich.closed_loop->max_level << "\n";
    }
  } else if (request.search.sandwich) {
    out << "  sandwich: not available: " << r.sandwich.reason << "\n";
  }
}

}  // namespace

checks::WorstCaseConfig ResolveWorstCaseDefaults(const Scenario& scenario,
                                                 const WorstCaseCommandRequest& request) {
  checks::WorstCaseConfig c = request.search.config;
  // A relative-position follower's gradients cost one AutoDiff pass per 16 parameters: a shorter
  // default window.
  const int index = c.vehicle.empty() ? 0 : FindVehicle(scenario, c.vehicle);
  const bool follower =
      index >= 0 && static_cast<std::size_t>(index) < scenario.vehicles.size() &&
      scenario.vehicles[static_cast<std::size_t>(index)].role == VehicleRole::kRelativePosition;
  c.signal = request.signal          ? *request.signal
             : !follower             ? PerturbationSchedule::Kind::kEstimateError
             : c.manoeuvre.enabled() ? PerturbationSchedule::Kind::kNone
                                     : PerturbationSchedule::Kind::kCurrent;
  c.start = request.start.value_or(follower ? 70.0 : 60.0);
  c.horizon = request.horizon.value_or(follower ? 30.0 : 60.0);
  c.intervals = request.intervals.value_or(follower ? 10 : 40);
  return c;
}

WorstCaseCommandRequest::WorstCaseCommandRequest() {
  // The tool's defaults: no time limit (the iteration cap and the counted screening bound the
  // work, so that worst.json repeats bit for bit, issue 21), the hardware's threads.
  search.search.budget_s = 0.0;
  search.search.screening_samples = kDefaultScreenSamples;
  search.search.threads = 0;
}

std::vector<std::string> WorstCaseCommandRequest::CommandLine() const {
  CommandLineBuilder line("worst-case", *this);
  const WorstCaseCommandRequest defaults;
  const checks::WorstCaseConfig& c = search.config;
  const checks::WorstCaseConfig& dc = defaults.search.config;
  const checks::SearchOptions& s = search.search;
  const checks::SearchOptions& ds = defaults.search.search;
  line.Text("--vehicle", c.vehicle);
  if (signal) line.Always("--signal", std::string(ToString(*signal)));
  if (c.objective != dc.objective) line.Always("--objective", std::string(ToString(c.objective)));
  if (c.bound_kind != dc.bound_kind)
    line.Always("--bound-kind", std::string(ToString(c.bound_kind)));
  line.Number("--bound", c.bound, dc.bound);
  if (start) line.Always("--start", FormatValue(*start));
  if (horizon) line.Always("--horizon", FormatValue(*horizon));
  if (intervals) line.Always("--intervals", std::to_string(*intervals));
  if (c.manoeuvre.enabled()) {
    line.Always("--manoeuvre",
                FormatValue(c.manoeuvre.speed) + "," + FormatValue(c.manoeuvre.rate));
  }
  if (c.certificate != dc.certificate)
    line.Always("--certificate", std::string(ToString(c.certificate)));
  line.Number("--theta", c.theta, dc.theta);
  if (c.initial_box != dc.initial_box) {
    std::vector<std::string> box;
    for (const double h : c.initial_box) box.push_back(FormatValue(h));
    line.List("--initial-box", box);
  }
  line.Number("--budget-s", s.budget_s, ds.budget_s);
  line.Integer("--starts", s.starts, ds.starts);
  line.Integer("--max-iterations", s.max_iterations, ds.max_iterations);
  line.Number("--screen-fraction", s.screening_fraction, ds.screening_fraction);
  // With --screen-fraction the tool screens by the fraction unless a count is given too.
  if (s.screening_fraction > 0.0 && s.screening_samples > 0) {
    line.Always("--screen-samples", std::to_string(s.screening_samples));
  } else {
    line.Integer("--screen-samples", s.screening_samples, ds.screening_samples);
  }
  line.Integer("--vertex-steps", s.vertex_steps, ds.vertex_steps);
  if (s.seed != ds.seed) line.Always("--seed", std::to_string(s.seed));
  line.Flag("--no-random", !search.compare_random);
  line.Integer("--threads", s.threads, ds.threads);
  line.Integer("--random-samples", search.random_samples, defaults.search.random_samples);
  return line.Take();
}

int RunWorstCase(const WorstCaseCommandRequest& request, const CommandIo& io) {
  const FormatGuard guard(io);
  const Scenario scenario = io::LoadScenario(request.scenario, request.overrides);
  checks::WorstCaseRequest search = request.search;
  search.config = ResolveWorstCaseDefaults(scenario, request);
  const checks::WorstCaseConfig& c = search.config;
  if (search.search.threads < 0) {
    ThrowParameterError("--threads", std::to_string(search.search.threads),
                        "must be >= 1 (0: the hardware's)");
  }
  if (search.random_samples < 0) {
    ThrowParameterError("--random-samples", std::to_string(search.random_samples),
                        "must be >= 1 (0: as many as the Ipopt search ran)");
  }
  if (io.progress && !search.search.progress) {
    search.search.progress = SearchProgressLine(search.search.max_iterations, io.err);
  }
  checks::ValidateWorstCaseConfig(scenario, c);
  const int parameters = (c.signal != PerturbationSchedule::Kind::kNone ? 2 * c.intervals : 0) +
                         (c.manoeuvre.enabled() ? 2 * c.intervals : 0);
  *io.err << "worst-case search on " << scenario.name << ": " << parameters
          << " signal parameters over " << c.horizon << " s, " << search.search.starts
          << " starts of at most " << search.search.max_iterations << " iterations"
          << (search.search.budget_s > 0.0
                  ? ", budget " + FormatValue(search.search.budget_s) + " s"
                  : std::string(", no time limit"))
          << "\n";
  if (c.certificate == checks::CertificateInputs::kClosedLoop && search.sandwich) {
    *io.err << "then, if its claim covers the window, the sandwich certifies the whole closed "
               "loop for the signal's bound (proofs/closed-loop.md; about a minute on 2 threads "
               "for S1)\n";
  }
  const std::string dir =
      request.out.empty() ? "out/" + scenario.name + "/worst-case" : request.out;
  io::OutputFolder folder(dir, "worst-case");  // locked and staged before the search
  const checks::WorstCaseReport r = checks::RunWorstCase(scenario, search);
  const std::vector<std::string> files = checks::WriteWorstCaseOutputs(r, folder.staging());
  folder.Commit();
  PrintReport(scenario, request, r, *io.out);
  *io.out << "wrote " << files.size() << " files to " << dir << "/\n";
  return r.sandwich.counterexample ? 1 : 0;
}

}  // namespace shoal::commands
