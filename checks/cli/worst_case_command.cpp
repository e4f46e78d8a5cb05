// `shoal worst-case`: Ipopt worst-case disturbance search with a random-search comparison and
// the sandwich against the Prop. 4.2 certificate (checks/worst_case/report.h, docs/worst-case.md).
#include <chrono>
#include <cmath>
#include <limits>
#include <iomanip>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "checks/cli/commands.h"
#include "checks/cli/parse.h"
#include "checks/cli/progress.h"
#include "core/io/atomic_file.h"
#include "checks/worst_case/report.h"
#include "core/common/validate.h"
#include "core/io/output_folder.h"
#include "core/io/scenario_yaml.h"

namespace shoal::cli {

namespace {

// "not given" for --intervals.
constexpr int kDefaultIntervals = std::numeric_limits<int>::min();
// The default screening: a count, so that the default run repeats bit for bit (issue 21).
constexpr long kDefaultScreenSamples = 256;

}  // namespace

Action AddWorstCaseCommand(CLI::App& app) {
  struct Options {
    std::string scenario;
    std::string out;
    std::vector<std::string> overrides;
    std::string vehicle;
    std::string signal;  // default: estimate-error (leaders), current (followers), none (followers
                         // with --manoeuvre)
    std::string objective{"peak"};
    std::string bound_kind;  // default: norm
    double bound{0.02};
    double start{NAN};                 // default: 60 s (leaders), 70 s (followers)
    double horizon{NAN};               // default: 60 s (leaders), 30 s (followers)
    int intervals{kDefaultIntervals};  // default: 40 (leaders), 10 (followers)
    std::string manoeuvre;
    std::string certificate{"measured"};
    double theta{0.5};
    double budget_s{
        0.0};  // no time limit: the iteration cap and the counted screening bound the work
    int starts{4};
    int max_iterations{200};
    double screen_fraction{0.0};
    long screen_samples{kDefaultScreenSamples};
    int vertex_steps{2};
    std::string seed = "1";
    std::vector<double> initial_box;
    bool no_random{false};
    int threads{0};
    long random_samples{0};
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("worst-case",
                                     "Search the worst disturbance with Ipopt; compare with random "
                                     "search and the Prop. 4.2 certificate");
  cmd->add_option("scenario", o->scenario, "Built-in id or name, or a YAML file")->required();
  cmd->add_option("--out", o->out, "Output folder (default: out/<scenario name>/worst-case)");
  cmd->add_option("--set", o->overrides, "Override a scenario field (repeatable), as for simulate");
  cmd->add_option(
      "--vehicle", o->vehicle,
      "The vehicle: a leader, or a strategy-3 relative-position follower (default: the first)");
  cmd->add_option("--signal", o->signal,
                  "estimate-error (d_tilde = d - d_hat; leaders), current (a time-varying current) "
                  "or none (with --manoeuvre)");
  cmd->add_option("--manoeuvre", o->manoeuvre,
                  "Bounds DV,DW of a leader manoeuvre: the virtual target's speed (m/s) and "
                  "course-rate (rad/s) "
                  "deviations (the vehicle's own target, or its leader's for a follower)");
  cmd->add_option("--certificate", o->certificate,
                  "Inputs of the sandwich's certificate: measured (along the worst trajectory) or "
                  "nominal (along the "
                  "zero-signal run, as shoal certify measures them)");
  cmd->add_option("--objective", o->objective,
                  "peak (max |e'|), final (|e'| at the end) or lyapunov-margin (min margin)");
  cmd->add_option("--bound", o->bound, "Bound on the signal per interval (m/s)");
  cmd->add_option("--bound-kind", o->bound_kind, "norm (|value| <= bound) or box (each component)");
  cmd->add_option("--start", o->start, "Window start (s; default 60, followers 70)");
  cmd->add_option("--horizon", o->horizon, "Window length (s; default 60, followers 30)");
  cmd->add_option("--intervals", o->intervals,
                  "Pieces of the signal (2 parameters each; default 40, followers 10)");
  cmd->add_option("--initial-box", o->initial_box,
                  "Six half-widths of a box of initial states [x y psi u v r] (needs --start 0)")
      ->expected(6);
  cmd->add_option("--theta", o->theta, "theta of (4.16)-(4.17), for the margin and the sandwich");
  cmd->add_option("--budget-s", o->budget_s,
                  "CPU time of the Ipopt search (s), the random search gets the same wall time; 0 "
                  "(the default): no "
                  "time limit, the work is bounded by --max-iterations and --screen-samples, the "
                  "random search gets "
                  "as many simulations as Ipopt ran, and worst.json is the same bytes on every run")
      ->capture_default_str();
  cmd->add_option("--starts", o->starts, "Seeded Ipopt starts");
  cmd->add_option("--max-iterations", o->max_iterations, "Ipopt iterations per start");
  cmd->add_option("--screen-fraction", o->screen_fraction,
                  "With --budget-s: the share of it for the seeded random screening instead of "
                  "--screen-samples "
                  "(0 to 0.9)");
  cmd->add_option("--screen-samples", o->screen_samples,
                  "Seeded random points screened before the starts; the best start the seeded "
                  "starts (0: single "
                  "random starts, or by --screen-fraction with --budget-s)")
      ->capture_default_str();
  cmd->add_option(
      "--vertex-steps", o->vertex_steps,
      "Conditional-gradient vertex steps after each start (kept only when worse; 0: none)");
  cmd->add_option("--seed", o->seed, "Seed of the starts and of the random search, in [0, 2^53]");
  cmd->add_flag("--no-random", o->no_random, "Skip the random-search comparison");
  cmd->add_option(
      "--random-samples", o->random_samples,
      "Signals of the random search (default: as many simulations as the Ipopt search ran, or with "
      "--budget-s its wall time)");
  cmd->add_option(
      "--threads", o->threads,
      "Threads of the screening, the random search and each gradient (0: the hardware's; without "
      "--budget-s the result does not depend on it)");
  return [o, cmd] {
    const Scenario scenario = io::LoadScenario(o->scenario, o->overrides);
    checks::WorstCaseRequest request;
    checks::WorstCaseConfig& c = request.config;
    c.vehicle = o->vehicle;
    // Followers' gradients cost one AutoDiff pass per 16 parameters: a shorter default window.
    const int vehicle_index = o->vehicle.empty() ? 0 : FindVehicle(scenario, o->vehicle);
    const bool follower =
        vehicle_index >= 0 && scenario.vehicles[static_cast<std::size_t>(vehicle_index)].role ==
                                  VehicleRole::kRelativePosition;
    const std::string signal = !o->signal.empty()     ? o->signal
                               : !follower            ? "estimate-error"
                               : o->manoeuvre.empty() ? "current"
                                                      : "none";
    c.signal = ParseChoice<PerturbationSchedule::Kind>(
        "--signal", signal,
        {{"estimate-error", PerturbationSchedule::Kind::kEstimateError},
         {"current", PerturbationSchedule::Kind::kCurrent},
         {"none", PerturbationSchedule::Kind::kNone}});
    c.certificate =
        ParseChoice<checks::CertificateInputs>("--certificate", o->certificate,
                                               {{"measured", checks::CertificateInputs::kMeasured},
                                                {"nominal", checks::CertificateInputs::kNominal}});
    if (!o->manoeuvre.empty()) {
      const auto [dv, dw] = ParsePair("--manoeuvre", o->manoeuvre, "DV,DW");
      const double bounds[2] = {dv, dw};
      for (std::size_t i = 0; i < 2; ++i) {
        if (!(bounds[i] > 0.0) || !std::isfinite(bounds[i])) {
          ThrowParameterError(i == 0 ? "--manoeuvre DV" : "--manoeuvre DW", FormatValue(bounds[i]),
                              i == 0 ? "must be finite and > 0 (m/s), below the mission speed"
                                     : "must be finite and > 0 (rad/s)");
        }
      }
      c.manoeuvre.speed = dv;
      c.manoeuvre.rate = dw;
    }

    c.objective = ParseChoice<checks::WorstCaseObjective>(
        "--objective", o->objective,
        {{"peak", checks::WorstCaseObjective::kPeak},
         {"final", checks::WorstCaseObjective::kFinal},
         {"lyapunov-margin", checks::WorstCaseObjective::kLyapunovMargin}});
    c.bound_kind = ParseChoice<checks::BoundKind>(
        "--bound-kind", o->bound_kind.empty() ? "norm" : o->bound_kind,
        {{"norm", checks::BoundKind::kNorm}, {"box", checks::BoundKind::kBox}});
    c.bound = o->bound;
    c.start = !std::isnan(o->start) ? o->start : (follower ? 70.0 : 60.0);
    c.horizon = !std::isnan(o->horizon) ? o->horizon : (follower ? 30.0 : 60.0);
    c.intervals = o->intervals != kDefaultIntervals ? o->intervals : (follower ? 10 : 40);
    c.theta = o->theta;
    for (std::size_t i = 0; i < o->initial_box.size() && i < 6; ++i)
      c.initial_box[i] = o->initial_box[i];
    request.search.budget_s = o->budget_s;
    request.search.starts = o->starts;
    request.search.max_iterations = o->max_iterations;
    request.search.seed = ParseSeed("--seed", o->seed);
    request.search.screening_fraction = o->screen_fraction;
    // --screen-fraction (with --budget-s) replaces the default count unless a count is given too.
    request.search.screening_samples =
        o->screen_fraction > 0.0 && cmd->count("--screen-samples") == 0 ? 0 : o->screen_samples;
    request.search.vertex_steps = o->vertex_steps;
    if (o->threads < 0)
      ThrowParameterError("--threads", std::to_string(o->threads),
                          "must be >= 1 (0: the hardware's)");
    request.search.threads = o->threads;
    request.compare_random = !o->no_random;
    if (cmd->count("--random-samples") > 0 && o->random_samples < 1) {
      ThrowParameterError("--random-samples", std::to_string(o->random_samples), "must be >= 1");
    }
    request.random_samples = o->random_samples;
    // The fraction done counts each start as the mean iterations of the finished ones (a start
    // ends at its acceptable tolerance long before the cap), the cap before the first has ended.
    struct Tally {
      ProgressLine bar{"worst-case", 1.0};
      int start{-1}, iteration{0}, finished{0};
      long finished_iterations{0};
    };
    auto tally = std::make_shared<Tally>();
    const int max_iterations = o->max_iterations;
    request.search.progress = [tally, max_iterations](const checks::SearchProgress& p) {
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
    checks::ValidateWorstCaseConfig(scenario, c);
    const int parameters = (c.signal != PerturbationSchedule::Kind::kNone ? 2 * c.intervals : 0) +
                           (c.manoeuvre.enabled() ? 2 * c.intervals : 0);
    std::cerr << "worst-case search on " << scenario.name << ": " << parameters
              << " signal parameters over " << c.horizon << " s, " << o->starts
              << " starts of at most " << o->max_iterations << " iterations"
              << (o->budget_s > 0.0 ? ", budget " + FormatValue(o->budget_s) + " s"
                                    : std::string(", no time limit"))
              << "\n";
    const std::string out = o->out.empty() ? "out/" + scenario.name + "/worst-case" : o->out;
    io::OutputFolder folder(
        out, "worst-case");  // locked and staged before the search; replaced as a whole below
    const checks::WorstCaseReport r = checks::RunWorstCase(scenario, request);
    const std::vector<std::string> files = checks::WriteWorstCaseOutputs(r, folder.staging());
    folder.Commit();
    std::cout << std::setprecision(6);
    std::cout << scenario.name << " " << r.vehicle << ": worst " << o->objective << " = "
              << r.objective << " (nominal " << r.nominal_objective << "), Ipopt "
              << r.ipopt.seconds << " s, " << r.ipopt.starts.size() << " starts\n";
    if (r.ipopt.screened > 0) {
      std::cout << "  screening: " << r.ipopt.screened << " signals, best "
                << (c.objective == checks::WorstCaseObjective::kLyapunovMargin
                        ? -r.ipopt.screened_best
                        : r.ipopt.screened_best)
                << "\n";
    }
    for (const checks::StartResult& s : r.ipopt.starts) {
      std::cout << "  start: " << s.status << ", " << s.iterations << " iterations, " << s.seconds
                << " s, objective "
                << (c.objective == checks::WorstCaseObjective::kLyapunovMargin ? -s.objective
                                                                               : s.objective);
      if (s.vertex_steps > 0) std::cout << " (" << s.vertex_steps << " vertex steps)";
      std::cout << "\n";
    }
    if (request.compare_random) {
      std::cout << "  random search: " << r.random.evaluations << " signals in " << r.random.seconds
                << " s, worst " << r.random_objective << "\n";
    }
    std::cout << "  replay through simulate: objective " << r.replay_objective << "\n";
    if (r.sandwich.available) {
      std::cout << "  sandwich (" << r.sandwich.inputs << " bounds): worst found "
                << r.sandwich.worst << " m / certified " << r.sandwich.certified << " m = ratio "
                << r.sandwich.ratio
                << (r.sandwich.counterexample
                        ? "  COUNTEREXAMPLE: the signal in worst.json breaks the certificate"
                        : "")
                << "\n";
    } else if (request.sandwich) {
      std::cout << "  sandwich: not available: " << r.sandwich.reason << "\n";
    }
    std::cout << "wrote " << files.size() << " files to " << out << "/\n";
    return r.sandwich.counterexample ? 1 : 0;
  };
}

}  // namespace shoal::cli
