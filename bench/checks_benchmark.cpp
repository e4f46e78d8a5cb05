// Checks: the Ipopt worst-case search of checks/worst_case on S1 (the d-estimate error,
// |d_tilde| <= 0.02 m/s per interval, 40 intervals = 80 parameters over the 60 s window from
// t = 60 s): one objective evaluation (a double forward pass), one objective-and-gradient
// evaluation (the epigraph's G(p, tau) with the discrete adjoint, AutoDiff step Jacobians),
// a whole one-start Ipopt search (target: a couple of seconds), the random search on the
// same budget for the comparison, and the monitors on a whole S1 run.

#include <benchmark/benchmark.h>

#include "bench/bench_targets.h"
#include "checks/monitors/monitors.h"
#include "checks/worst_case/search.h"
#include "checks/worst_case/vehicle_problem.h"
#include "core/sim/simulation.h"

namespace shoal::bench {
namespace {

const checks::VehicleWindowProblem& S1Problem() {
  static const checks::VehicleWindowProblem problem(MakeBuiltinScenario("S1"),
                                                    checks::WorstCaseConfig{});
  return problem;
}

Eigen::VectorXd SomeSignal(const checks::ParameterSpace& space) {
  Eigen::VectorXd p(space.lower.size());
  for (int i = 0; i < p.size(); ++i) p(i) = 0.01 * ((i * 7919) % 13 - 6) / 6.0;
  return checks::ProjectToSpace(space, p);
}

void BM_WorstCaseObjective(benchmark::State& state) {
  const checks::VehicleWindowProblem& problem = S1Problem();
  const Eigen::VectorXd p = SomeSignal(problem.space());
  for ([[maybe_unused]] auto _ : state)
    benchmark::DoNotOptimize(checks::EvaluateObjective(problem, checks::ObjectiveForm::kPeak, p));
}
BENCHMARK(BM_WorstCaseObjective)->Unit(benchmark::kMillisecond);

void BM_WorstCaseObjectiveAndGradient(benchmark::State& state) {
  const checks::VehicleWindowProblem& problem = S1Problem();
  const Eigen::VectorXd p = SomeSignal(problem.space());
  Eigen::VectorXd grad;
  double grad_tau = 0.0;
  TargetCheck check(state, 50e-3, benchmark::kMillisecond);
  for ([[maybe_unused]] auto _ : state) {
    benchmark::DoNotOptimize(checks::EvaluatePeakInterpolant(problem, p, 59.3, &grad, &grad_tau));
  }
  check.Finish();
}
BENCHMARK(BM_WorstCaseObjectiveAndGradient)->Unit(benchmark::kMillisecond);

void BM_WorstCaseSearchS1(benchmark::State& state) {
  const checks::VehicleWindowProblem& problem = S1Problem();
  checks::SearchOptions options;
  options.starts = 1;
  options.budget_s = 20.0;
  checks::SearchResult result;
  TargetCheck check(state, 3.0, benchmark::kSecond);
  for ([[maybe_unused]] auto _ : state) {
    result = checks::SearchWithIpopt(problem, options);
    benchmark::DoNotOptimize(result);
  }
  check.Finish();
  state.counters["objective_m"] = result.objective;
  state.counters["iterations"] = result.starts.empty() ? 0 : result.starts[0].iterations;
  state.counters["gradients"] = result.gradients;
}
BENCHMARK(BM_WorstCaseSearchS1)->Unit(benchmark::kSecond)->Iterations(1);

void BM_RandomSearchS1SameBudget(benchmark::State& state) {
  const checks::VehicleWindowProblem& problem = S1Problem();
  checks::SearchOptions options;
  options.starts = 1;
  options.budget_s = 20.0;
  const double budget = checks::SearchWithIpopt(problem, options).seconds;
  checks::SearchResult result;
  for ([[maybe_unused]] auto _ : state) {
    result = checks::RandomSearch(problem, checks::ObjectiveForm::kPeak, budget, 2);
    benchmark::DoNotOptimize(result);
  }
  state.counters["objective_m"] = result.objective;
  state.counters["signals"] = result.evaluations;
  state.counters["budget_s"] = budget;
}
BENCHMARK(BM_RandomSearchS1SameBudget)->Unit(benchmark::kSecond)->Iterations(1);

void BM_MonitorsS1(benchmark::State& state) {
  const Scenario s1 = MakeBuiltinScenario("S1");
  const SimulationResult result = Simulate(s1);
  for ([[maybe_unused]] auto _ : state) benchmark::DoNotOptimize(checks::RunMonitors(s1, result));
}
BENCHMARK(BM_MonitorsS1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace shoal::bench

SHOAL_BENCHMARK_MAIN();
