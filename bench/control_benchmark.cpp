// Control steps: the outer loop (4.11), the inner loop (4.22), both together (one follower
// step without path generator and observer), and the heading/surge law (6.2)-(6.5) with its
// PID heading and surge inner loop. Each for double and AutoDiffXd (6 partials).

#include <optional>
#include <type_traits>

#include <benchmark/benchmark.h>

#include "bench/bench_inputs.h"
#include "bench/bench_latency.h"
#include "bench/bench_targets.h"
#include "core/control/heading_surge.h"
#include "core/control/inner_loop.h"
#include "core/control/outer_loop.h"

namespace shoal::bench {
namespace {

// Target of the issue: outer plus inner step (double) well under 200 ns.
constexpr double kOuterInnerTargetSeconds = 200e-9;

template <typename T>
void BM_OuterLoopStep(benchmark::State& state) {
  const S1Controllers<T> c;
  const std::vector<Sample<T>>& samples = S1Samples<T>();
  std::size_t i = 0;
  for ([[maybe_unused]] auto _ : state) {
    const Sample<T>& s = samples[i];
    OuterLoopCommand<T> cmd =
        c.outer.CalcControl(Vector2<T>(s.x(0), s.x(1)), s.x(2), s.pd_I, s.d_hat_I);
    benchmark::DoNotOptimize(cmd);
    i = Next(i);
  }
}

template <typename T>
void BM_InnerLoopStep(benchmark::State& state) {
  const S1Controllers<T> c;
  const std::vector<Sample<T>>& samples = S1Samples<T>();
  std::size_t i = 0;
  for ([[maybe_unused]] auto _ : state) {
    const Sample<T>& s = samples[i];
    Vector2<T> tau = c.inner.CalcControl(Vector3<T>(s.x(3), s.x(4), s.x(5)), s.u_d, s.r_d);
    benchmark::DoNotOptimize(tau);
    i = Next(i);
  }
}

// One outer (4.11) plus inner (4.22) tick along S1's samples: what BM_OuterInnerStep and its
// latency run call.
template <typename T>
struct OuterInnerTick {
  const S1Controllers<T> c{};
  const std::vector<Sample<T>>& samples = S1Samples<T>();
  std::size_t i = 0;

  void operator()() {
    const Sample<T>& s = samples[i];
    const OuterLoopCommand<T> cmd =
        c.outer.CalcControl(Vector2<T>(s.x(0), s.x(1)), s.x(2), s.pd_I, s.d_hat_I);
    Vector2<T> tau = c.inner.CalcControl(Vector3<T>(s.x(3), s.x(4), s.x(5)), cmd.u_d, cmd.r_d);
    benchmark::DoNotOptimize(tau);
    i = Next(i);
  }
};

template <typename T>
void BM_OuterInnerStep(benchmark::State& state) {
  OuterInnerTick<T> tick;
  std::optional<TargetCheck> check;
  if constexpr (std::is_same_v<T, double>) check.emplace(state, kOuterInnerTargetSeconds);
  for ([[maybe_unused]] auto _ : state) tick();
  if (check) check->Finish();
}

// One tick of the discrete heading/surge controller at 10 Hz: (6.2)-(6.5) with the psi_d hold
// and slew, then the PID heading and surge loop. Both carry state from tick to tick.
template <typename T>
struct HeadingSurgePidTick {
  const HeadingSurgeController<T> heading{ToScalar<T>(S1Vehicle().heading)};
  const HeadingPidController<T> pid{ToScalar<T>(*S1Vehicle().model.medusa()),
                                    ToScalar<T>(S1Vehicle().pid)};
  HeadingSurgeState<T> heading_state;
  HeadingPidState<T> pid_state;
  const T dt = Constant<T>(0.1);
  const std::vector<Sample<T>>& samples = S1Samples<T>();
  std::size_t i = 0;

  HeadingSurgePidTick() {
    heading_state.psi_d = Constant<T>(0.0);
    pid_state.psi_d_previous = Constant<T>(0.0);
    pid_state.integral_psi = Constant<T>(0.0);
    pid_state.integral_u = Constant<T>(0.0);
  }
  void operator()() {
    const Sample<T>& s = samples[i];
    const HeadingSurgeCommand<T> cmd = heading.CalcControl(Vector2<T>(s.x(0), s.x(1)), s.x(2),
                                                           s.pd_I, s.d_hat_I, dt, &heading_state);
    Vector2<T> tau = pid.CalcControl(Vector3<T>(s.x(3), s.x(4), s.x(5)), s.x(2), cmd.u_d, cmd.psi_d,
                                     dt, &pid_state);
    benchmark::DoNotOptimize(tau);
    i = Next(i);
  }
};

template <typename T>
void BM_HeadingSurgePidStep(benchmark::State& state) {
  HeadingSurgePidTick<T> tick;
  for ([[maybe_unused]] auto _ : state) tick();
}

// Latency tails (bench_latency.h): 10^6 ticks, each timed, along S1's samples. The p99 is
// asserted at 10 us (a 5 Hz loop has 200 ms).
constexpr double kStepP99TargetSeconds = 10e-6;

void BM_OuterInnerStepLatency(benchmark::State& state) {
  OuterInnerTick<double> tick;
  RunLatency(
      state, [&](long) { tick(); }, kStepP99TargetSeconds);
}

void BM_HeadingSurgePidStepLatency(benchmark::State& state) {
  HeadingSurgePidTick<double> tick;
  RunLatency(
      state, [&](long) { tick(); }, kStepP99TargetSeconds);
}

BENCHMARK_TEMPLATE(BM_OuterLoopStep, double);
BENCHMARK_TEMPLATE(BM_OuterLoopStep, shoal::AutoDiffXd);
BENCHMARK_TEMPLATE(BM_InnerLoopStep, double);
BENCHMARK_TEMPLATE(BM_InnerLoopStep, shoal::AutoDiffXd);
BENCHMARK_TEMPLATE(BM_OuterInnerStep, double);
BENCHMARK_TEMPLATE(BM_OuterInnerStep, shoal::AutoDiffXd);
BENCHMARK_TEMPLATE(BM_HeadingSurgePidStep, double);
BENCHMARK_TEMPLATE(BM_HeadingSurgePidStep, shoal::AutoDiffXd);
BENCHMARK(BM_OuterInnerStepLatency)->Iterations(1);
BENCHMARK(BM_HeadingSurgePidStepLatency)->Iterations(1);

}  // namespace
}  // namespace shoal::bench

SHOAL_BENCHMARK_MAIN()
