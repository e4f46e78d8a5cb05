// The plant side of the closed loop: one MEDUSA state derivative (3.11)-(3.13) and one
// evaluation of the virtual target on the S1 lawnmower mission. Each for double and
// AutoDiffXd (6 partials).

#include <benchmark/benchmark.h>

#include "bench/bench_inputs.h"
#include "bench/bench_targets.h"
#include "core/guidance/mission.h"
#include "core/model/medusa_model.h"

namespace shoal::bench {
namespace {

template <typename T>
void BM_MedusaModelStateDerivative(benchmark::State& state) {
  const S1Controllers<T> c;
  const std::vector<Sample<T>>& samples = S1Samples<T>();
  std::size_t i = 0;
  for ([[maybe_unused]] auto _ : state) {
    const Sample<T>& s = samples[i];
    VehicleState<T> x_dot = CalcStateDerivative(c.model, s.x, s.tau, c.current_I);
    benchmark::DoNotOptimize(x_dot);
    i = Next(i);
  }
}

// Times spread evenly over the mission, so lines and arcs alternate as in a run. For
// AutoDiffXd, t carries kNumPartials partials (one seeded) like the other AutoDiff inputs.
template <typename T>
void BM_MissionEvaluate(benchmark::State& state) {
  const Mission& mission = S1Mission();
  std::vector<T> times;
  times.reserve(kNumSamples);
  for (std::size_t k = 0; k < kNumSamples; ++k) {
    times.push_back(Seed<T>(mission.duration() * static_cast<double>(k) / kNumSamples, 0));
  }
  std::size_t i = 0;
  for ([[maybe_unused]] auto _ : state) {
    PathSample<T> target = mission.Evaluate(times[i]);
    benchmark::DoNotOptimize(target);
    i = Next(i);
  }
}

BENCHMARK_TEMPLATE(BM_MedusaModelStateDerivative, double);
BENCHMARK_TEMPLATE(BM_MedusaModelStateDerivative, shoal::AutoDiffXd);
BENCHMARK_TEMPLATE(BM_MissionEvaluate, double);
BENCHMARK_TEMPLATE(BM_MissionEvaluate, shoal::AutoDiffXd);

}  // namespace
}  // namespace shoal::bench

SHOAL_BENCHMARK_MAIN()
