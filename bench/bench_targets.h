#pragma once
// Speed targets for shoal's benchmarks, asserted in benchmarks only (never in unit tests).
//
// A benchmark with a target wraps its loop in a TargetCheck:
//
//   shoal::bench::TargetCheck check(state, 200e-9);  // target: 200 ns per iteration
//   for (auto _ : state) { ... }
//   check.Finish();
//
// Finish() always reports the target as a counter (target_ns, target_us or target_ms, in the
// benchmark's time unit). When SHOAL_BENCH_ASSERT is set (to anything but "" or "0") it also
// calls state.SkipWithError() if the run's mean CPU time per iteration exceeds
// target * SHOAL_BENCH_TARGET_FACTOR (default 1). The executable's main
// (SHOAL_BENCHMARK_MAIN) then exits with status 1, which is what makes ctest fail: benchmark
// 1.7.1's own BENCHMARK_MAIN returns 0 even when a benchmark reported an error.
//
// The CPU time is measured here, with the thread CPU clock, because benchmark 1.7.1's State
// does not expose the time it measured; it is the same quantity as the "CPU" column. Google
// Benchmark calls a benchmark several times with growing iteration counts (1, 10, 100, ...)
// to calibrate; those first runs are too short to judge, so a run is judged only once it
// has taken at least kMinJudgedSeconds or kMinJudgedIterations iterations. The reported run
// of any --benchmark_min_time >= 0.001 always qualifies.

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>

#include <benchmark/benchmark.h>

namespace shoal::bench {

inline constexpr double kMinJudgedSeconds = 1e-3;
inline constexpr benchmark::IterationCount kMinJudgedIterations = 1000;

// Number of runs that missed their target in this process (read by SHOAL_BENCHMARK_MAIN).
inline std::atomic<int> g_missed_targets{0};

// CPU time of the calling thread (s).
inline double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// True when SHOAL_BENCH_ASSERT is set to anything but "" or "0".
inline bool AssertEnabled() {
  const char* value = std::getenv("SHOAL_BENCH_ASSERT");
  return value != nullptr && !std::string(value).empty() && std::string(value) != "0";
}

// SHOAL_BENCH_TARGET_FACTOR, or 1 if unset. Returns false (and leaves *factor alone) if it is
// set but not a finite number > 0.
inline bool ReadTargetFactor(double* factor, std::string* raw) {
  const char* value = std::getenv("SHOAL_BENCH_TARGET_FACTOR");
  if (value == nullptr || *value == '\0') {
    *factor = 1.0;
    return true;
  }
  *raw = value;
  char* end = nullptr;
  errno = 0;
  const double parsed = std::strtod(value, &end);
  if (errno != 0 || end == value || *end != '\0' || !std::isfinite(parsed) || parsed <= 0.0) {
    return false;
  }
  *factor = parsed;
  return true;
}

struct UnitScale {
  const char* suffix;
  double per_second;
};

inline UnitScale ScaleOf(benchmark::TimeUnit unit) {
  switch (unit) {
    case benchmark::kNanosecond:
      return {"ns", 1e9};
    case benchmark::kMicrosecond:
      return {"us", 1e6};
    case benchmark::kMillisecond:
      return {"ms", 1e3};
    case benchmark::kSecond:
      return {"s", 1.0};
  }
  return {"ns", 1e9};
}

// Measures one run of a benchmark's loop and checks it against a target time per iteration.
class TargetCheck {
 public:
  // `target_seconds` is the target mean time per iteration (s); `unit` must be the unit the
  // benchmark is registered with (it names and scales the counter).
  TargetCheck(benchmark::State& state, double target_seconds,
              benchmark::TimeUnit unit = benchmark::kNanosecond)
      : state_(state),
        target_seconds_(target_seconds),
        unit_(unit),
        start_cpu_(ThreadCpuSeconds()) {}

  // Call once, right after the benchmark loop.
  void Finish() {
    const double elapsed = ThreadCpuSeconds() - start_cpu_;
    const UnitScale scale = ScaleOf(unit_);
    state_.counters[std::string("target_") + scale.suffix] =
        benchmark::Counter(target_seconds_ * scale.per_second);
    if (!AssertEnabled() || state_.error_occurred()) return;

    double factor = 1.0;
    std::string raw;
    if (!ReadTargetFactor(&factor, &raw)) {
      Fail("SHOAL_BENCH_TARGET_FACTOR=\"" + raw + "\" is not a finite number > 0");
      return;
    }
    const benchmark::IterationCount iterations = state_.iterations();
    if (iterations <= 0) return;
    if (elapsed < kMinJudgedSeconds && iterations < kMinJudgedIterations) return;  // calibration
    const double mean = elapsed / static_cast<double>(iterations);
    const double limit = target_seconds_ * factor;
    if (mean > limit) {
      char message[256];
      std::snprintf(message, sizeof message,
                    "missed target: mean CPU time %.4g %s per iteration > target %.4g %s x "
                    "SHOAL_BENCH_TARGET_FACTOR %.4g = %.4g %s",
                    mean * scale.per_second, scale.suffix, target_seconds_ * scale.per_second,
                    scale.suffix, factor, limit * scale.per_second, scale.suffix);
      Fail(message);
    }
  }

 private:
  void Fail(const std::string& message) {
    ++g_missed_targets;
    state_.SkipWithError(message.c_str());
  }

  benchmark::State& state_;
  double target_seconds_;
  benchmark::TimeUnit unit_;
  double start_cpu_;
};

// Like BENCHMARK_MAIN, but exits with 1 if a benchmark missed its target (or reported any
// error through TargetCheck).
inline int RunBenchmarksMain(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  const int missed = g_missed_targets.load();
  if (missed > 0) {
    std::fprintf(stderr,
                 "%d benchmark run(s) failed their target check (SHOAL_BENCH_ASSERT is set)\n",
                 missed);
    return 1;
  }
  return 0;
}

}  // namespace shoal::bench

#define SHOAL_BENCHMARK_MAIN() \
  int main(int argc, char** argv) { return ::shoal::bench::RunBenchmarksMain(argc, argv); }
