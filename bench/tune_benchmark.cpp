// shoal tune (checks/tune/tune.h): candidates per second of the certified box search, on a small
// box around the thesis's gains (one coarse box and two rounds of refinement: 17 candidates, each
// a Prop. 4.2 certificate with box-valued gains, analytic by default and by the branch and bound
// for comparison), on one and on two threads; and the full
// candidate evaluation of the simulated objectives (the certificate and, for each certified box,
// a simulation of S1 with the box's centre).

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "bench/bench_targets.h"
#include "checks/tune/tune.h"
#include "core/sim/simulation.h"

namespace shoal::bench {
namespace {

tune::TuneSpec SmallBox(int threads) {
  tune::TuneSpec s;
  s.k = {0.495, 0.505};
  s.n = {4.95, 5.05};
  s.delta = {-0.0202, -0.0198};
  s.divisions = 1;
  s.refinements = 2;
  s.u_tilde = 0.05;
  s.v = 0.02;
  s.d_tilde = 0.02;
  s.threads = threads;
  return s;
}

// Runs the search once per iteration and reports candidates per second.
void RunTune(benchmark::State& state, const tune::TuneSpec& spec) {
  std::size_t candidates = 0;
  // NOLINTNEXTLINE(clang-analyzer-deadcode.DeadStores): the benchmark loop idiom
  for ([[maybe_unused]] auto _ : state) {
    const tune::TuneResult r = tune::Tune(spec);
    if (!r.found) state.SkipWithError("the small box around the thesis's gains was not certified");
    candidates += r.candidates.size();
    benchmark::DoNotOptimize(r);
  }
  state.counters["candidates_per_s"] =
      benchmark::Counter(static_cast<double>(candidates), benchmark::Counter::kIsRate);
}

// The target for the certified-bound search: at least 100 candidates per second on one
// thread, so the 17 candidates within 170 ms (the analytic candidates take microseconds; the
// branch-and-bound cross-check of the chosen box, about 30 ms, dominates).
constexpr double kSmallBoxTargetSeconds = 17.0 / 100.0;

void BM_TuneSmallBox(benchmark::State& state) {
  const tune::TuneSpec spec = SmallBox(static_cast<int>(state.range(0)));
  TargetCheck check(state, kSmallBoxTargetSeconds, benchmark::kMillisecond);
  RunTune(state, spec);
  check.Finish();
}
BENCHMARK(BM_TuneSmallBox)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->UseRealTime();

// Every candidate by the branch and bound (TuneSpec::method kBranchAndBound): the rate before
// the analytic method.
void BM_TuneSmallBoxBranchAndBound(benchmark::State& state) {
  tune::TuneSpec spec = SmallBox(1);
  spec.method = proofs::Prop42Method::kBranchAndBound;
  RunTune(state, spec);
}
BENCHMARK(BM_TuneSmallBoxBranchAndBound)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->UseRealTime();

// The tracking objective: every certified box's centre simulated on S1 (RMS |e| after 60 s).
void BM_TuneSmallBoxTracking(benchmark::State& state) {
  tune::TuneSpec spec = SmallBox(static_cast<int>(state.range(0)));
  const Scenario s1 = MakeBuiltinScenario("S1");
  spec.objective = tune::Objective::kTracking;
  spec.evaluate = [&s1](double k, double n, double delta) {
    Scenario s = s1;
    s.vehicles[0].outer.K << k, 0.0, 0.0, k;
    s.vehicles[0].outer.n = n;
    s.vehicles[0].outer.delta = delta;
    const SimulationResult r = Simulate(s);
    const std::vector<double>& e = r.Series("medusa", Signal::kE);
    double sum = 0.0;
    int count = 0;
    for (std::size_t i = 0; i < e.size(); ++i) {
      if (r.time[i] < 60.0) continue;
      sum += e[i] * e[i];
      ++count;
    }
    tune::Performance p;
    p.rms_e = std::sqrt(sum / std::max(count, 1));
    return p;
  };
  spec.reference.rms_e = 0.1;
  spec.reference.max_r_d = 1.0;
  spec.reference.max_u_d = 1.0;
  RunTune(state, spec);
}
BENCHMARK(BM_TuneSmallBoxTracking)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->UseRealTime();

}  // namespace
}  // namespace shoal::bench

SHOAL_BENCHMARK_MAIN()
