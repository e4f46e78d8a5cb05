// Simulation: one RK4 step of the S1 closed loop (mission, outer loop (4.11), inner loop
// (4.22) and model evaluated at every stage, as in core/sim/simulation.cc), for double and
// AutoDiffXd (6 partials: the step's state-transition Jacobian), and a whole S1 run.

#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench/bench_inputs.h"
#include "bench/bench_targets.h"
#include "core/sim/rk4.h"
#include "core/sim/scenario.h"
#include "core/common/validate.h"
#include "core/io/outputs.h"
#include "core/sim/simulation.h"

namespace shoal::bench {
namespace {

// Target of the issue: a whole S1 run at 100 Hz in a few milliseconds; asserted at 20 ms.
constexpr double kS1RunTargetSeconds = 20e-3;
// A whole S4 sea-trial run (Ch. 6): 709 s, three vehicles at 5 Hz on a 50 Hz plant, the TDMA
// network, the sensors and the filters. Issue 4 asks for the figure; asserted at 200 ms, ten
// times faster than real time by a factor of 3500.
constexpr double kS4RunTargetSeconds = 200e-3;
// One number of timeseries.csv: the printf loop took about 900 ns; asserted at 200 ns.
constexpr double kFormatValueTargetSeconds = 200e-9;

// x_dot = f(t, x) of S1's continuous closed loop (ControllerKind::kOuterInner,
// DisturbanceSource::kExact): the same composition as VehicleRunner::CalcContinuous.
template <typename T>
struct ClosedLoop {
  const Mission& mission;
  const S1Controllers<T>& c;

  VehicleState<T> operator()(const T& t, const VehicleState<T>& x) const {
    const PathSample<T> target = mission.Evaluate(t);
    const OuterLoopCommand<T> cmd = c.outer.CalcControl(Vector2<T>(x(0), x(1)), x(2), target.pd_I,
                                                        Vector2<T>(target.pd_dot_I - c.current_I));
    const Vector2<T> tau = c.inner.CalcControl(Vector3<T>(x(3), x(4), x(5)), cmd.u_d, cmd.r_d);
    return CalcStateDerivative(c.model, x, tau, c.current_I);
  }
};

template <typename T>
void BM_ClosedLoopRk4Step(benchmark::State& state) {
  const S1Controllers<T> c;
  const ClosedLoop<T> f{S1Mission(), c};
  const T h = Constant<T>(S1().dt);
  const std::vector<Sample<T>>& samples = S1Samples<T>();
  std::size_t i = 0;
  for ([[maybe_unused]] auto _ : state) {
    const Sample<T>& s = samples[i];
    VehicleState<T> x_next = Rk4Step(f, s.t, s.x, h);
    benchmark::DoNotOptimize(x_next);
    i = Next(i);
  }
}

// Everything `shoal simulate S1` computes (validation, 36,600 RK4 steps at 100 Hz, logging
// at 10 Hz, per-segment statistics), without writing files.
void BM_SimulateS1(benchmark::State& state) {
  const Scenario scenario = MakeBuiltinScenario("S1");
  TargetCheck check(state, kS1RunTargetSeconds, benchmark::kMillisecond);
  for ([[maybe_unused]] auto _ : state) {
    SimulationResult result = Simulate(scenario);
    benchmark::DoNotOptimize(result);
  }
  check.Finish();
}

// Everything `shoal simulate S4` computes, without writing files.
void BM_SimulateS4(benchmark::State& state) {
  const Scenario scenario = MakeBuiltinScenario("S4");
  TargetCheck check(state, kS4RunTargetSeconds, benchmark::kMillisecond);
  for ([[maybe_unused]] auto _ : state) {
    SimulationResult result = Simulate(scenario);
    benchmark::DoNotOptimize(result);
  }
  check.Finish();
}

// FormatValue on the numbers of an S1 run (timeseries.csv's): the shortest of %.6g .. %.17g
// that reads back, per number. Issue 20: it was a loop of up to twelve snprintf and strtod
// pairs; it is one or two std::to_chars.
void BM_FormatValueS1(benchmark::State& state) {
  const SimulationResult r = Simulate(MakeBuiltinScenario("S1"));
  std::vector<double> values;
  for (const std::vector<double>& c : r.columns) values.insert(values.end(), c.begin(), c.end());
  TargetCheck check(state, kFormatValueTargetSeconds, benchmark::kNanosecond);
  std::size_t i = 0;
  std::string out;
  out.reserve(64);
  for ([[maybe_unused]] auto _ : state) {
    out.clear();
    AppendValue(out, values[i]);
    benchmark::DoNotOptimize(out.data());
    i = i + 1 == values.size() ? 0 : i + 1;
  }
  check.Finish();
}

// timeseries.csv of an S1 run (1.4 MB): what `shoal simulate S1 --out` formats.
void BM_FormatTimeseriesCsvS1(benchmark::State& state) {
  const SimulationResult r = Simulate(MakeBuiltinScenario("S1"));
  for ([[maybe_unused]] auto _ : state) {
    std::string csv = io::FormatTimeseriesCsv(r);
    benchmark::DoNotOptimize(csv.data());
  }
}

BENCHMARK_TEMPLATE(BM_ClosedLoopRk4Step, double);
BENCHMARK_TEMPLATE(BM_ClosedLoopRk4Step, shoal::AutoDiffXd);
BENCHMARK(BM_SimulateS1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SimulateS4)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FormatValueS1);
BENCHMARK(BM_FormatTimeseriesCsvS1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace shoal::bench

SHOAL_BENCHMARK_MAIN()
