// The Kalman filters of Ch. 6 (core/estimation/kalman.h): the leader's EKF step (6.16)-(6.19),
// the KF predict and update steps (6.20)-(6.26), and delayed fixes fused at their time of
// validity (a 5 s delay at 5 Hz: 25 checkpoints replayed). double only.

#include <array>
#include <cmath>
#include <memory>

#include <benchmark/benchmark.h>

#include "bench/bench_latency.h"
#include "bench/bench_targets.h"
#include "core/estimation/kalman.h"

namespace shoal::bench {
namespace {

constexpr double kStep = 0.2;  // 5 Hz
// Targets (generous: the measured figures are ~10x smaller, bench/README.md).
constexpr double kStepTargetSeconds = 2e-6;            // one predict or update
constexpr double kDelayedUpdateTargetSeconds = 20e-6;  // a 5 s delayed fix, 25 steps replayed

// A relative-position KF that has run for `steps` 5 Hz steps with a slowly turning input.
// A follower's relative position e = p - pL in a constant current, with its input z, simulated
// alongside the filter so that delayed fixes are consistent (a fix of e valid 5 s ago).
class RelativeTruth {
 public:
  static constexpr int kKept = 64;  // steps of truth kept (12.8 s)
  Vector2<double> Input(long k) const {
    return Vector2<double>(0.1 * std::cos(0.01 * static_cast<double>(k % 1000)), 0.1);
  }
  // One 5 Hz step of the truth and of the filter.
  void Step(RelativeKf* kf) {
    const Vector2<double> z = Input(k_);
    kf->Predict(kf->time(), z, kStep);
    e_ += kStep * (z + current_);
    ++k_;
    past_[static_cast<std::size_t>(k_ % kKept)] = e_;
  }
  // The true e `steps_ago` steps back, with a small deterministic "noise".
  Vector2<double> Fix(int steps_ago) const {
    const Vector2<double> noise(0.05 * static_cast<double>((k_ & 3) - 1), 0.03);
    return past_[static_cast<std::size_t>((k_ - steps_ago) % kKept)] + noise;
  }

 private:
  long k_{0};
  Vector2<double> e_{1.0, -1.0};
  Vector2<double> current_{0.1, -0.05};
  std::array<Vector2<double>, kKept> past_{};
};

// A relative-position KF and its truth after `steps` 5 Hz steps, with a fix every 25 steps.
std::unique_ptr<RelativeKf> WarmRelativeKf(int steps, RelativeTruth* truth) {
  auto kf = std::make_unique<RelativeKf>(RelativeKfConfig{});
  kf->Reset(0.0, Vector4d(1.0, -1.0, 0.0, 0.0), Matrix4d::Identity());
  for (int k = 1; k <= steps; ++k) {
    truth->Step(kf.get());
    if (k % 25 == 0 && k > 25) {
      kf->UpdatePosition(kf->time() - 5.0, truth->Fix(25), Matrix2<double>::Identity() * 0.09);
    }
  }
  return kf;
}

void BM_LeaderEkfStep(benchmark::State& state) {
  LeaderEkf ekf{LeaderEkfConfig{}};
  Vector5d x0;
  x0 << 1.0, 0.3, 0.01, 0.0, 0.0;
  ekf.Reset(x0, Matrix5d::Identity());
  TargetCheck check(state, kStepTargetSeconds);
  long k = 0;
  for ([[maybe_unused]] auto _ : state) {
    ekf.Predict(kStep);
    // A GPS fix on the filter's own track (so the gate passes), changing every step.
    const Vector2<double> xy = ekf.position() + Vector2<double>(0.1 * ((k & 3) - 1.5), 0.05);
    benchmark::DoNotOptimize(ekf.UpdateGps(xy));
    ++k;
  }
  check.Finish();
}

void BM_PathParameterKfPredict(benchmark::State& state) {
  PathParameterKf kf{PathParameterKfConfig{}};
  kf.Reset(Eigen::Vector3d(0.3, 0.0, 0.015), Eigen::Matrix3d::Identity() * 0.01);
  TargetCheck check(state, kStepTargetSeconds);
  for ([[maybe_unused]] auto _ : state) {
    kf.Predict(kStep);
    benchmark::DoNotOptimize(kf.state());
  }
  check.Finish();
}

void BM_PathParameterKfUpdate(benchmark::State& state) {
  PathParameterKf kf{PathParameterKfConfig{}};
  kf.Reset(Eigen::Vector3d(0.3, 0.0, 0.015), Eigen::Matrix3d::Identity() * 0.01);
  TargetCheck check(state, kStepTargetSeconds);
  for ([[maybe_unused]] auto _ : state) {
    benchmark::DoNotOptimize(kf.UpdateBroadcast(0.0, Eigen::Vector3d(0.3, 0.001, 0.015)));
  }
  check.Finish();
}

void BM_RelativeKfPredict(benchmark::State& state) {
  RelativeTruth truth;
  std::unique_ptr<RelativeKf> kf = WarmRelativeKf(300, &truth);
  TargetCheck check(state, kStepTargetSeconds);
  long k = 0;
  for ([[maybe_unused]] auto _ : state) {
    kf->Predict(kf->time(), truth.Input(k++), kStep);
    benchmark::DoNotOptimize(kf->state());
  }
  check.Finish();
}

void BM_RelativeKfUpdate(benchmark::State& state) {
  RelativeTruth truth;
  std::unique_ptr<RelativeKf> kf = WarmRelativeKf(300, &truth);
  const Matrix2<double> R = Matrix2<double>::Identity() * 0.09;
  TargetCheck check(state, kStepTargetSeconds);
  long k = 0;
  for ([[maybe_unused]] auto _ : state) {
    const Vector2<double> y = kf->e() + Vector2<double>(0.1 * ((k++ & 3) - 1.5), 0.05);
    benchmark::DoNotOptimize(kf->UpdatePosition(kf->time(), y, R));
  }
  check.Finish();
}

void BM_RelativeKfDvlUpdate(benchmark::State& state) {
  RelativeTruth truth;
  std::unique_ptr<RelativeKf> kf = WarmRelativeKf(300, &truth);
  const Matrix2<double> R = Matrix2<double>::Identity() * 4e-4;
  TargetCheck check(state, kStepTargetSeconds);
  for ([[maybe_unused]] auto _ : state) {
    benchmark::DoNotOptimize(kf->UpdateVelocity(kf->c() + Vector2<double>(0.001, 0.0), R));
  }
  check.Finish();
}

// One TDMA cycle of a follower: 25 predictions (5 s at 5 Hz), then a USBL fix valid 5 s ago:
// rollback to the checkpoint 25 steps back, the update there, and 25 steps replayed.
// One sea-trial filter cycle's latency tail (bench_latency.h): the relative-position KF's 5 Hz
// predict, with the delayed USBL fix every 25th step (a TDMA cycle), 10^6 steps each timed.
void BM_RelativeKfStepLatency(benchmark::State& state) {
  RelativeTruth truth;
  std::unique_ptr<RelativeKf> kf = WarmRelativeKf(300, &truth);
  const Matrix2<double> R = Matrix2<double>::Identity() * 0.09;
  RunLatency(
      state,
      [&](long k) {
        truth.Step(kf.get());
        if (k % 25 == 24)
          benchmark::DoNotOptimize(kf->UpdatePosition(kf->time() - 5.0, truth.Fix(25), R));
      },
      10e-6);
}

void BM_RelativeKfTdmaCycleWithDelayedFix(benchmark::State& state) {
  RelativeTruth truth;
  std::unique_ptr<RelativeKf> kf = WarmRelativeKf(300, &truth);
  const Matrix2<double> R = Matrix2<double>::Identity() * 0.09;
  TargetCheck check(state, kDelayedUpdateTargetSeconds + 25 * kStepTargetSeconds,
                    benchmark::kMicrosecond);
  for ([[maybe_unused]] auto _ : state) {
    for (int i = 0; i < 25; ++i) truth.Step(kf.get());
    if (kf->UpdatePosition(kf->time() - 5.0, truth.Fix(25), R) != FusionResult::kFused) {
      state.SkipWithError("the delayed fix was not fused");
      break;
    }
  }
  check.Finish();
}

// The delayed update alone: a fix valid 5 s ago after every prediction, so each replays 25
// checkpoints and re-applies the ~25 fixes logged in those 5 s (a worst case: one fix per
// step, where the thesis's TDMA cycle brings one per 25 steps).
void BM_RelativeKfDelayedUpdate5s(benchmark::State& state) {
  RelativeTruth truth;
  std::unique_ptr<RelativeKf> kf = WarmRelativeKf(300, &truth);
  const Matrix2<double> R = Matrix2<double>::Identity() * 0.09;
  TargetCheck check(state, kDelayedUpdateTargetSeconds, benchmark::kMicrosecond);
  for ([[maybe_unused]] auto _ : state) {
    truth.Step(kf.get());
    if (kf->UpdatePosition(kf->time() - 5.0, truth.Fix(25), R) != FusionResult::kFused) {
      state.SkipWithError("the delayed fix was not fused");
      break;
    }
  }
  check.Finish();
}

void BM_PathParameterKfCycleWithDelayedBroadcast(benchmark::State& state) {
  PathParameterKf kf{PathParameterKfConfig{}};
  kf.Reset(Eigen::Vector3d(0.3, 0.0, 0.015), Eigen::Matrix3d::Identity() * 0.01);
  for (int i = 0; i < 300; ++i) kf.Predict(kStep);
  TargetCheck check(state, kDelayedUpdateTargetSeconds, benchmark::kMicrosecond);
  for ([[maybe_unused]] auto _ : state) {
    for (int i = 0; i < 25; ++i) kf.Predict(kStep);
    if (kf.UpdateBroadcast(5.0, Eigen::Vector3d(0.3, kf.chi() - 0.075, 0.015)) !=
        FusionResult::kFused) {
      state.SkipWithError("the delayed broadcast was not fused");
      break;
    }
  }
  check.Finish();
}

}  // namespace

BENCHMARK(BM_LeaderEkfStep);
BENCHMARK(BM_PathParameterKfPredict);
BENCHMARK(BM_PathParameterKfUpdate);
BENCHMARK(BM_RelativeKfPredict);
BENCHMARK(BM_RelativeKfUpdate);
BENCHMARK(BM_RelativeKfDvlUpdate);
BENCHMARK(BM_RelativeKfTdmaCycleWithDelayedFix)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RelativeKfStepLatency)->Iterations(1);
BENCHMARK(BM_RelativeKfDelayedUpdate5s)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PathParameterKfCycleWithDelayedBroadcast)->Unit(benchmark::kMicrosecond);

}  // namespace shoal::bench

SHOAL_BENCHMARK_MAIN()
