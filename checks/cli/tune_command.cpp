// `shoal tune`: certified selection of the outer-loop gains (checks/tune/scenario_tune.h does the
// work, checks/commands/tune.cc writes the files; this file parses the options and handles Ctrl-C).
#include <cmath>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>

#include "checks/bounds/input_bounds.h"
#include "checks/cli/commands.h"
#include "checks/cli/interrupt.h"
#include "checks/cli/parse.h"
#include "checks/commands/commands.h"
#include "checks/parallel/thread_pool.h"
#include "checks/tune/scenario_tune.h"

namespace shoal::cli {

namespace {

// "lo,hi" -> Range.
tune::Range ParseRange(const std::string& text, const std::string& option) {
  const auto [lo, hi] = ParsePair(option, text, "LO,HI");
  return {lo, hi};
}

}  // namespace

Action AddTuneCommand(CLI::App& app) {
  struct Options {
    std::string scenario, out, vehicle, k, n, delta;  // default: around the scenario's gains
    std::vector<std::string> overrides;
    int divisions = 3, refinements = 3, threads = 0, max_boxes = 20000;
    double theta = 0.5, from = 60.0, u_tilde = NAN, v = NAN, d_tilde = NAN,
           bound_factor = checks::kDefaultBoundFactor;
    std::string objective = "bound", method = "analytic";
    std::vector<double> weights;
    double max_r_d = INFINITY, max_u_d = INFINITY, safety_radius = NAN, acoustic_range = NAN;
    std::string k_u, k_r, damping, w1, w2;
    int inner_divisions = 3, observer_divisions = 3;
    double max_tau_u = INFINITY, max_tau_r = INFINITY;
    int worst_case_iterations = 0;
    double worst_case_bound = 0.02;
    double rate = NAN;
    long rate_max_boxes = 400000;
    int rate_tries = 3;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd =
      app.add_subcommand("tune", "Choose certified outer-loop gains (Prop. 4.2) within bounds");
  cmd->add_option("scenario", o->scenario, "Built-in scenario or YAML file")->required();
  cmd->add_option("--out", o->out, "Output folder (default: out/<scenario name>/tune)");
  cmd->add_option("--vehicle", o->vehicle, "Vehicle whose gains are tuned (default: the first)");
  cmd->add_option("--set", o->overrides, "Override a scenario field (repeatable)");
  cmd->add_option("--k", o->k,
                  "Range of k in K = diag(k, k), LO,HI (1/s) (default: k0/2,2k0 around the "
                  "scenario's k0; 0.2,1 when "
                  "its K is not diag(k, k))");
  cmd->add_option("--n", o->n,
                  "Range of n, LO,HI (m) (default: n0/2,2n0 around the scenario's n0)");
  cmd->add_option("--delta", o->delta,
                  "Range of delta, LO,HI (m), < 0 (default: 2delta0,delta0/2 around the scenario's "
                  "delta0); the "
                  "+-0.5 % box around the scenario's gains is the first candidate when they lie in "
                  "the ranges and "
                  "K = diag(k, k)");
  cmd->add_option("--divisions", o->divisions, "Coarse grid: boxes per dimension");
  cmd->add_option("--refinements", o->refinements, "Rounds of refinement of the best box");
  cmd->add_option("--threads", o->threads,
                  "Threads (0: the hardware's; the result does not depend on it)");
  cmd->add_option("--theta", o->theta, "theta of Prop. 4.2, in (0, 1)");
  cmd->add_option("--u-tilde", o->u_tilde,
                  "Bound on |[u - u_d, r - r_d]| (default: measured with the scenario's gains)");
  cmd->add_option("--v", o->v, "Bound on |v| (default: measured with the scenario's gains)");
  cmd->add_option("--d-tilde", o->d_tilde,
                  "Bound on |d - d_hat| (default: by construction for a leader, else measured)");
  cmd->add_option("--bound-factor", o->bound_factor,
                  "Measured bounds are multiplied by this (>= 1)");
  cmd->add_option("--from", o->from, "Measure after this time (s)");
  cmd->add_option("--max-boxes", o->max_boxes,
                  "Branch-and-bound budget of each certificate (--method bnb)");
  cmd->add_option("--method", o->method,
                  "analytic: each candidate by the algebra of (4.11), the chosen box then by the "
                  "branch and bound "
                  "(default); bnb: every candidate by the branch and bound")
      ->check(CLI::IsMember({"analytic", "bnb"}));
  cmd->add_option("--objective", o->objective,
                  "bound (certified |e| bound), tracking (simulated RMS |e|), effort (peak |r_d|, "
                  "|u_d|) or mix");
  cmd->add_option("--weights", o->weights,
                  "mix: weights of bound, tracking, effort (each relative to the scenario's gains)")
      ->expected(3);
  cmd->add_option("--max-r-d", o->max_r_d, "Actuator limit on the simulated |r_d| (rad/s)");
  cmd->add_option("--max-u-d", o->max_u_d, "Actuator limit on the simulated |u_d| (m/s)");
  cmd->add_option("--safety-radius", o->safety_radius,
                  "Constraint: the formation's certified separation margin (shoal geometry) is at "
                  "least this (m)");
  cmd->add_option("--acoustic-range", o->acoustic_range,
                  "Constraint: every vehicle the GCV serves stays within this range of it (m)");
  cmd->add_option("--k-u", o->k_u, "Inner-loop stage: range of k_u, LO,HI (kg/s)");
  cmd->add_option("--k-r", o->k_r, "Inner-loop stage: range of k_r, LO,HI (kg m^2/s)");
  cmd->add_option("--inner-divisions", o->inner_divisions,
                  "Inner-loop stage: grid points per gain");
  cmd->add_option("--max-tau-u", o->max_tau_u,
                  "Inner-loop stage: limit on the simulated |tau_u| (N)");
  cmd->add_option("--max-tau-r", o->max_tau_r,
                  "Inner-loop stage: limit on the simulated |tau_r| (N m)");
  cmd->add_option("--observer-damping", o->damping,
                  "Observer stage (relative-position followers): range of the damping");
  cmd->add_option("--observer-w1", o->w1, "Observer stage: range of w1 (rad/s)");
  cmd->add_option("--observer-w2", o->w2, "Observer stage: range of w2 (rad/s)");
  cmd->add_option("--observer-divisions", o->observer_divisions,
                  "Observer stage: grid points per parameter");
  cmd->add_option("--worst-case-iterations", o->worst_case_iterations,
                  "Constraint: a worst-case search of this many Ipopt iterations per start on the "
                  "chosen gains must "
                  "stay under their certified bound (0: off)");
  cmd->add_option("--worst-case-bound", o->worst_case_bound,
                  "The worst-case search's bound on the d-estimate error (m/s)");
  cmd->add_option("--rate", o->rate,
                  "Constraint: the chosen box's centre gains must pass the sampled-data "
                  "certificate of (4.11) sampled at this rate (Hz; proofs/sampled.md): the "
                  "certified boxes are tried in score order (a mission leader only)");
  cmd->add_option("--rate-max-boxes", o->rate_max_boxes,
                  "--rate: the sampled certificate's branch-and-bound budget per band")
      ->capture_default_str();
  cmd->add_option("--rate-tries", o->rate_tries,
                  "--rate: the most certified boxes whose sampled certificate is tried")
      ->capture_default_str();
  return [o, cmd] {
    tune::ScenarioTuneOptions t;
    t.vehicle = o->vehicle;
    const auto range = [](const std::string& text, const char* option) {
      return text.empty() ? std::nullopt : std::optional<tune::Range>(ParseRange(text, option));
    };
    t.k = range(o->k, "--k");
    t.n = range(o->n, "--n");
    t.delta = range(o->delta, "--delta");
    t.k_u = range(o->k_u, "--k-u");
    t.k_r = range(o->k_r, "--k-r");
    t.damping = range(o->damping, "--observer-damping");
    t.w1 = range(o->w1, "--observer-w1");
    t.w2 = range(o->w2, "--observer-w2");
    t.divisions = o->divisions;
    t.refinements = o->refinements;
    if (o->threads < 0)
      ThrowParameterError("--threads", std::to_string(o->threads),
                          "must be >= 1 (0: the hardware's)");
    t.threads = std::min(parallel::ThreadCount(o->threads), 256);  // tune's most
    t.max_boxes = o->max_boxes;
    t.theta = o->theta;
    t.from = o->from;
    t.u_tilde = o->u_tilde;
    t.v = o->v;
    t.d_tilde = o->d_tilde;
    t.bound_factor = o->bound_factor;
    t.objective = o->objective;
    t.method = o->method;
    t.weights = o->weights;
    t.max_r_d = o->max_r_d;
    t.max_u_d = o->max_u_d;
    t.safety_radius = o->safety_radius;
    t.acoustic_range = o->acoustic_range;
    t.inner_divisions = o->inner_divisions;
    t.observer_divisions = o->observer_divisions;
    t.max_tau_u = o->max_tau_u;
    t.max_tau_r = o->max_tau_r;
    t.worst_case_iterations = o->worst_case_iterations;
    t.worst_case_bound = o->worst_case_bound;
    if (cmd->count("--rate") > 0 && !std::isfinite(o->rate))
      ThrowParameterError("--rate", FormatValue(o->rate), "must be finite and > 0 (Hz)");
    t.rate = o->rate;
    t.rate_max_boxes = o->rate_max_boxes;
    t.rate_tries = o->rate_tries;
    commands::TuneCommandRequest request;
    request.scenario = o->scenario;
    request.overrides = o->overrides;
    request.out = o->out;
    request.options = t;
    return commands::RunTune(
        request, {&std::cout, &std::cerr, true, SearchInterruptFlag(), InterruptDuringSearch});
  };
}

}  // namespace shoal::cli
