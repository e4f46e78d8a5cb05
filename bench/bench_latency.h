#pragma once
// Latency tails of a hot-path step (issue 20, part 6): a real-time loop is judged by its worst
// steps, not its mean. RunLatency times each of `steps` calls of a step with steady_clock into a
// buffer allocated before the loop, and reports, in ns:
//   p50_ns, p99_ns, p999_ns, max_ns  the distribution of one step's wall time;
//   over_10us                        how many steps took longer than 10 us;
//   timer_ns                         the median cost of an empty timed region (included above).
// The step itself must allocate nothing (tests/sim/no_allocation_test.cpp covers the steps).
//
// The p99 is asserted like a TargetCheck (bench_targets.h: SHOAL_BENCH_ASSERT and
// SHOAL_BENCH_TARGET_FACTOR). The maximum is reported, never asserted: on a shared virtual
// machine one interrupt or one steal of the CPU makes it, so it says more of the machine than of
// the code. Register with ->Iterations(1): one iteration is the whole run of `steps` calls.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench/bench_targets.h"

namespace shoal::bench {

inline constexpr long kLatencySteps = 1000000;

namespace internal {

// The nearest-rank q-quantile: the ceil(q n)-th smallest value.
inline double Percentile(std::vector<std::int64_t>& ns, double q) {
  const double rank = std::ceil(q * static_cast<double>(ns.size()));
  const std::size_t k =
      rank < 1.0 ? 0 : std::min(ns.size() - 1, static_cast<std::size_t>(rank) - 1);
  std::nth_element(ns.begin(), ns.begin() + static_cast<std::ptrdiff_t>(k), ns.end());
  return static_cast<double>(ns[k]);
}

}  // namespace internal

// `step(k)` runs step k (k = 0 .. steps - 1). `p99_target_seconds` is the asserted p99.
template <typename Step>
void RunLatency(benchmark::State& state, Step&& step, double p99_target_seconds,
                long steps = kLatencySteps) {
  using Clock = std::chrono::steady_clock;
  std::vector<std::int64_t> ns(static_cast<std::size_t>(steps));
  std::vector<std::int64_t> empty(static_cast<std::size_t>(std::min(steps, 100000L)));
  for ([[maybe_unused]] auto _ : state) {
    for (long k = 0; k < steps; ++k) {
      const Clock::time_point a = Clock::now();
      step(k);
      const Clock::time_point b = Clock::now();
      ns[static_cast<std::size_t>(k)] =
          std::chrono::duration_cast<std::chrono::nanoseconds>(b - a).count();
    }
    for (std::int64_t& e : empty) {
      const Clock::time_point a = Clock::now();
      benchmark::ClobberMemory();
      const Clock::time_point b = Clock::now();
      e = std::chrono::duration_cast<std::chrono::nanoseconds>(b - a).count();
    }
  }
  const double max = static_cast<double>(*std::max_element(ns.begin(), ns.end()));
  const double over = static_cast<double>(
      std::count_if(ns.begin(), ns.end(), [](std::int64_t x) { return x > 10000; }));
  const double p999 = internal::Percentile(ns, 0.999);
  const double p99 = internal::Percentile(ns, 0.99);
  const double p50 = internal::Percentile(ns, 0.5);
  state.counters["p50_ns"] = p50;
  state.counters["p99_ns"] = p99;
  state.counters["p999_ns"] = p999;
  state.counters["max_ns"] = max;
  state.counters["over_10us"] = over;
  state.counters["timer_ns"] = internal::Percentile(empty, 0.5);
  state.counters["target_p99_ns"] = p99_target_seconds * 1e9;
  if (!AssertEnabled()) return;
  double factor = 1.0;
  std::string raw;
  if (!ReadTargetFactor(&factor, &raw)) {
    ++g_missed_targets;
    state.SkipWithError(
        ("SHOAL_BENCH_TARGET_FACTOR=\"" + raw + "\" is not a finite number > 0").c_str());
    return;
  }
  if (p99 > p99_target_seconds * 1e9 * factor) {
    char message[160];
    std::snprintf(message, sizeof message,
                  "missed target: p99 %.4g ns > target %.4g ns x SHOAL_BENCH_TARGET_FACTOR %.4g",
                  p99, p99_target_seconds * 1e9, factor);
    ++g_missed_targets;
    state.SkipWithError(message);
  }
}

}  // namespace shoal::bench
