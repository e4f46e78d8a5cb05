// `shoal worst-case`: Ipopt worst-case disturbance search with a random-search comparison and
// the sandwich against the Prop. 4.2 certificate (checks/worst_case/report.h, docs/worst-case.md).
#include <cmath>
#include <iostream>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "checks/cli/commands.h"
#include "checks/cli/parse.h"
#include "checks/commands/commands.h"
#include "core/common/validate.h"

namespace shoal::cli {

namespace {

// "not given" for --intervals.
constexpr int kDefaultIntervals = std::numeric_limits<int>::min();

}  // namespace

Action AddWorstCaseCommand(CLI::App& app) {
  struct Options {
    commands::WorstCaseCommandRequest
        request;         // the numbers bind to it: its defaults are the tool's
    std::string signal;  // default: estimate-error (leaders), current (followers), none (followers
                         // with --manoeuvre)
    std::string objective{"peak"};
    std::string bound_kind{"norm"};
    double start{NAN};                 // default: 60 s (leaders), 70 s (followers)
    double horizon{NAN};               // default: 60 s (leaders), 30 s (followers)
    int intervals{kDefaultIntervals};  // default: 40 (leaders), 10 (followers)
    std::string manoeuvre;
    std::string certificate{"measured"};
    std::string seed = "1";
    std::vector<double> initial_box;
    bool no_random{false};
  };
  auto o = std::make_shared<Options>();
  commands::WorstCaseCommandRequest& r = o->request;
  checks::WorstCaseConfig& config = r.search.config;
  checks::SearchOptions& search = r.search.search;
  CLI::App* cmd = app.add_subcommand("worst-case",
                                     "Search the worst disturbance with Ipopt; compare with random "
                                     "search and the Prop. 4.2 certificate");
  cmd->add_option("scenario", r.scenario, "Built-in id or name, or a YAML file")->required();
  cmd->add_option("--out", r.out, "Output folder (default: out/<scenario name>/worst-case)");
  cmd->add_option("--set", r.overrides, "Override a scenario field (repeatable), as for simulate");
  cmd->add_option("--vehicle", config.vehicle,
                  "The vehicle: a leader, or a relative-position follower (default: the first)");
  cmd->add_option("--signal", o->signal,
                  "estimate-error (d_tilde = d - d_hat; leaders), current (a time-varying current) "
                  "or none (with --manoeuvre)");
  cmd->add_option("--manoeuvre", o->manoeuvre,
                  "Bounds DV,DW of a leader manoeuvre: the virtual target's speed (m/s) and "
                  "course-rate (rad/s) "
                  "deviations (the vehicle's own target, or its leader's for a follower)");
  cmd->add_option("--certificate", o->certificate,
                  "The sandwich's certificate: Prop. 4.2 on bounds measured (along the worst "
                  "trajectory) or nominal (along the zero-signal run, as shoal certify measures "
                  "them), or closed-loop (a leader's whole loop for the signal's bound, nothing "
                  "measured; a minute or more)");
  cmd->add_option("--objective", o->objective,
                  "peak (max |e'|), final (|e'| at the end) or lyapunov-margin (min margin)");
  cmd->add_option("--bound", config.bound, "Bound on the signal per interval (m/s)");
  cmd->add_option("--bound-kind", o->bound_kind, "norm (|value| <= bound) or box (each component)");
  cmd->add_option("--start", o->start, "Window start (s; default 60, followers 70)");
  cmd->add_option("--horizon", o->horizon, "Window length (s; default 60, followers 30)");
  cmd->add_option("--intervals", o->intervals,
                  "Pieces of the signal (2 parameters each; default 40, followers 10)");
  cmd->add_option("--initial-box", o->initial_box,
                  "Six half-widths of a box of initial states [x y psi u v r] (needs --start 0)")
      ->expected(6);
  cmd->add_option("--theta", config.theta,
                  "theta of (4.16)-(4.17), for the margin and the sandwich");
  cmd->add_option("--budget-s", search.budget_s,
                  "CPU time of the Ipopt search (s), the random search gets the same wall time; 0 "
                  "(the default): no "
                  "time limit, the work is bounded by --max-iterations and --screen-samples, the "
                  "random search gets "
                  "as many simulations as Ipopt ran, and worst.json is the same bytes on every run")
      ->capture_default_str();
  cmd->add_option("--starts", search.starts, "Seeded Ipopt starts");
  cmd->add_option("--max-iterations", search.max_iterations, "Ipopt iterations per start");
  cmd->add_option("--screen-fraction", search.screening_fraction,
                  "With --budget-s: the share of it for the seeded random screening instead of "
                  "--screen-samples "
                  "(0 to 0.9)");
  cmd->add_option("--screen-samples", search.screening_samples,
                  "Seeded random points screened before the starts; the best start the seeded "
                  "starts (0: single "
                  "random starts, or by --screen-fraction with --budget-s)")
      ->capture_default_str();
  cmd->add_option(
      "--vertex-steps", search.vertex_steps,
      "Conditional-gradient vertex steps after each start (kept only when worse; 0: none)");
  cmd->add_option("--seed", o->seed, "Seed of the starts and of the random search, in [0, 2^53]");
  cmd->add_flag("--no-random", o->no_random, "Skip the random-search comparison");
  cmd->add_option(
      "--random-samples", r.search.random_samples,
      "Signals of the random search (default: as many simulations as the Ipopt search ran, or with "
      "--budget-s its wall time)");
  cmd->add_option(
      "--threads", search.threads,
      "Threads of the screening, the random search and each gradient (0: the hardware's; without "
      "--budget-s the result does not depend on it)");
  return [o, cmd] {
    commands::WorstCaseCommandRequest request = o->request;
    checks::WorstCaseConfig& c = request.search.config;
    if (!o->signal.empty()) {
      request.signal = ParseChoice<PerturbationSchedule::Kind>(
          "--signal", o->signal,
          {{"estimate-error", PerturbationSchedule::Kind::kEstimateError},
           {"current", PerturbationSchedule::Kind::kCurrent},
           {"none", PerturbationSchedule::Kind::kNone}});
    }
    c.certificate = checks::ParseCertificateInputs(o->certificate, "--certificate");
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
        "--bound-kind", o->bound_kind,
        {{"norm", checks::BoundKind::kNorm}, {"box", checks::BoundKind::kBox}});
    if (!std::isnan(o->start)) request.start = o->start;
    if (!std::isnan(o->horizon)) request.horizon = o->horizon;
    if (o->intervals != kDefaultIntervals) request.intervals = o->intervals;
    for (std::size_t i = 0; i < o->initial_box.size() && i < 6; ++i)
      c.initial_box[i] = o->initial_box[i];
    checks::SearchOptions& options = request.search.search;
    options.seed = ParseSeed("--seed", o->seed);
    // --screen-fraction (with --budget-s) replaces the default count unless a count is given too.
    if (options.screening_fraction > 0.0 && cmd->count("--screen-samples") == 0)
      options.screening_samples = 0;
    request.search.compare_random = !o->no_random;
    if (cmd->count("--random-samples") > 0 && request.search.random_samples < 1) {
      ThrowParameterError("--random-samples", std::to_string(request.search.random_samples),
                          "must be >= 1");
    }
    return commands::RunWorstCase(request, {&std::cout, &std::cerr});
  };
}

}  // namespace shoal::cli
