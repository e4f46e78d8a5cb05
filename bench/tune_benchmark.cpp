// shoal tune (checks/tune/tune.h): candidates per second of the certified box search, on a small
// box around the thesis's gains (one coarse box and two rounds of refinement: 17 candidates, each
// a Prop. 4.2 certificate with box-valued gains), on one and on two threads.

#include <benchmark/benchmark.h>

#include "bench/bench_targets.h"
#include "checks/tune/tune.h"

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

void BM_TuneSmallBox(benchmark::State& state) {
  const tune::TuneSpec spec = SmallBox(static_cast<int>(state.range(0)));
  std::size_t candidates = 0;
  for (auto _ : state) {
    const tune::TuneResult r = tune::Tune(spec);
    if (!r.found) state.SkipWithError("the small box around the thesis's gains was not certified");
    candidates += r.candidates.size();
    benchmark::DoNotOptimize(r);
  }
  state.counters["candidates_per_s"] =
      benchmark::Counter(static_cast<double>(candidates), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_TuneSmallBox)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();

}  // namespace
}  // namespace shoal::bench

SHOAL_BENCHMARK_MAIN()
