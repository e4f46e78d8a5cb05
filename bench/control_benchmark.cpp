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

template <typename T>
void BM_OuterInnerStep(benchmark::State& state) {
  const S1Controllers<T> c;
  const std::vector<Sample<T>>& samples = S1Samples<T>();
  std::optional<TargetCheck> check;
  if constexpr (std::is_same_v<T, double>) check.emplace(state, kOuterInnerTargetSeconds);
  std::size_t i = 0;
  for ([[maybe_unused]] auto _ : state) {
    const Sample<T>& s = samples[i];
    const OuterLoopCommand<T> cmd =
        c.outer.CalcControl(Vector2<T>(s.x(0), s.x(1)), s.x(2), s.pd_I, s.d_hat_I);
    Vector2<T> tau = c.inner.CalcControl(Vector3<T>(s.x(3), s.x(4), s.x(5)), cmd.u_d, cmd.r_d);
    benchmark::DoNotOptimize(tau);
    i = Next(i);
  }
  if (check) check->Finish();
}

// One tick of the discrete heading/surge controller at 10 Hz: (6.2)-(6.5) with the psi_d hold
// and slew, then the PID heading and surge loop. Both carry state from tick to tick.
template <typename T>
void BM_HeadingSurgePidStep(benchmark::State& state) {
  const VehicleConfig& v = S1Vehicle();
  const HeadingSurgeController<T> heading(ToScalar<T>(v.heading));
  const HeadingPidController<T> pid(ToScalar<T>(v.model), ToScalar<T>(v.pid));
  HeadingSurgeState<T> heading_state;
  heading_state.psi_d = Constant<T>(0.0);
  HeadingPidState<T> pid_state;
  pid_state.psi_d_previous = Constant<T>(0.0);
  pid_state.integral_psi = Constant<T>(0.0);
  pid_state.integral_u = Constant<T>(0.0);
  const T dt = Constant<T>(0.1);
  const std::vector<Sample<T>>& samples = S1Samples<T>();
  std::size_t i = 0;
  for ([[maybe_unused]] auto _ : state) {
    const Sample<T>& s = samples[i];
    const HeadingSurgeCommand<T> cmd = heading.CalcControl(
        Vector2<T>(s.x(0), s.x(1)), s.x(2), s.pd_I, s.d_hat_I, dt, &heading_state);
    Vector2<T> tau = pid.CalcControl(Vector3<T>(s.x(3), s.x(4), s.x(5)), s.x(2), cmd.u_d,
                                     cmd.psi_d, dt, &pid_state);
    benchmark::DoNotOptimize(tau);
    i = Next(i);
  }
}

// Latency tails (bench_latency.h): 10^6 steps, each timed, along S1's samples. The p99 is
// asserted at 10 us (a 5 Hz loop has 200 ms).
constexpr double kStepP99TargetSeconds = 10e-6;

void BM_OuterInnerStepLatency(benchmark::State& state) {
  const S1Controllers<double> c;
  const std::vector<Sample<double>>& samples = S1Samples<double>();
  std::size_t i = 0;
  RunLatency(
      state,
      [&](long) {
        const Sample<double>& s = samples[i];
        const OuterLoopCommand<double> cmd = c.outer.CalcControl(Vector2<double>(s.x(0), s.x(1)), s.x(2), s.pd_I, s.d_hat_I);
        Vector2<double> tau = c.inner.CalcControl(Vector3<double>(s.x(3), s.x(4), s.x(5)), cmd.u_d, cmd.r_d);
        benchmark::DoNotOptimize(tau);
        i = Next(i);
      },
      kStepP99TargetSeconds);
}

void BM_HeadingSurgePidStepLatency(benchmark::State& state) {
  const VehicleConfig& v = S1Vehicle();
  const HeadingSurgeController<double> heading(v.heading);
  const HeadingPidController<double> pid(v.model, v.pid);
  HeadingSurgeState<double> heading_state;
  HeadingPidState<double> pid_state;
  const std::vector<Sample<double>>& samples = S1Samples<double>();
  std::size_t i = 0;
  RunLatency(
      state,
      [&](long) {
        const Sample<double>& s = samples[i];
        const HeadingSurgeCommand<double> cmd =
            heading.CalcControl(Vector2<double>(s.x(0), s.x(1)), s.x(2), s.pd_I, s.d_hat_I, 0.2, &heading_state);
        Vector2<double> tau = pid.CalcControl(Vector3<double>(s.x(3), s.x(4), s.x(5)), s.x(2), cmd.u_d, cmd.psi_d, 0.2, &pid_state);
        benchmark::DoNotOptimize(tau);
        i = Next(i);
      },
      kStepP99TargetSeconds);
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
