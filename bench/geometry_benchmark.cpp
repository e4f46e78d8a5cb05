// Geometry (checks/geometry): continuous-time footprint separation per step for N vehicles
// (kd-tree neighbours, against an all-pairs filter), and over a whole S3 run; the exact
// certified-ball proof over S3; and the formation design check of S3.
//
// The N-vehicle steps: a square grid of N MEDUSA footprints 4 m apart moving North at 0.5 m/s,
// each with its own heading wobble and a little cross-track motion, sampled at 10 Hz (the
// default output rate of a scenario). kSteps steps are precomputed and cycled. The search
// radius is 5 m, so each vehicle has its 8 grid neighbours as candidates and the work per
// vehicle is constant: the cost should grow like N log N at most (kd-tree build and queries).

#include <cmath>
#include <cstddef>
#include <optional>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench/bench_targets.h"
#include "checks/geometry/analysis.h"
#include "checks/geometry/formation_design.h"
#include "checks/geometry/neighbours.h"
#include "checks/geometry/separation.h"
#include "core/sim/scenario.h"
#include "core/sim/simulation.h"

namespace shoal::bench {
namespace {

using geometry::Footprint;
using geometry::VehiclePose;

// Targets: a whole S3 run's separation in "tens of milliseconds" like the run itself; asserted at
// 100 ms. One step of 1024 vehicles: asserted at 10 ms (100 Hz real time would need < 10 ms).
constexpr double kSeparationS3TargetSeconds = 100e-3;
constexpr double kStep1024TargetSeconds = 10e-3;
constexpr std::size_t kSteps = 16;
constexpr double kSearchRadius = 5.0;

struct Grid {
  std::vector<Footprint> footprints;
  std::vector<std::vector<VehiclePose>> poses;  // poses[k][i], k = 0..kSteps
};

Grid MakeGrid(std::size_t n) {
  Grid g;
  g.footprints.assign(n, Footprint{});
  const std::size_t side = static_cast<std::size_t>(std::ceil(std::sqrt(static_cast<double>(n))));
  std::mt19937 rng(20140107);
  std::uniform_real_distribution<double> phase(0.0, 6.283185307179586);
  std::vector<double> phases(n);
  for (double& p : phases) p = phase(rng);
  for (std::size_t k = 0; k <= kSteps; ++k) {
    const double t = 0.1 * static_cast<double>(k);
    std::vector<VehiclePose> at(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double wobble = std::sin(0.5 * t + phases[i]);
      const std::size_t row = i / side;  // a grid of side x side vehicles
      at[i].p = Vector2<double>(4.0 * static_cast<double>(row) + 0.5 * t,
                                4.0 * static_cast<double>(i % side) + 0.2 * wobble);
      at[i].psi = 0.05 * wobble;
    }
    g.poses.push_back(std::move(at));
  }
  return g;
}

// One 10 Hz step of N vehicles with the kd-tree (what CalcMissionSeparation does per step).
void BM_SeparationStep(benchmark::State& state) {
  const std::size_t n = static_cast<std::size_t>(state.range(0));
  const Grid g = MakeGrid(n);
  std::vector<geometry::PairApproach> out;
  std::size_t k = 0;
  std::size_t pairs = 0;
  std::optional<TargetCheck> check;
  if (n == 1024) check.emplace(state, kStep1024TargetSeconds, benchmark::kMicrosecond);
  for ([[maybe_unused]] auto _ : state) {
    geometry::CalcStepApproaches(g.footprints, g.poses[k], g.poses[k + 1], kSearchRadius, &out);
    pairs = out.size();
    benchmark::DoNotOptimize(out.data());
    k = (k + 1) % kSteps;
  }
  if (check) check->Finish();
  state.SetComplexityN(state.range(0));
  state.counters["pairs"] = static_cast<double>(pairs);
  state.counters["per_pair"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * static_cast<double>(pairs),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["per_vehicle"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * static_cast<double>(n),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// The kd-tree neighbour search alone (FindNeighbourPairs on the swept discs of one step).
void BM_FindNeighbourPairs(benchmark::State& state) {
  const std::size_t n = static_cast<std::size_t>(state.range(0));
  const Grid g = MakeGrid(n);
  std::vector<Vector2<double>> centres(n);
  std::vector<double> radii(n);
  for (std::size_t i = 0; i < n; ++i) {
    centres[i] = 0.5 * (g.poses[0][i].p + g.poses[1][i].p);
    radii[i] =
        0.5 * (g.poses[1][i].p - g.poses[0][i].p).norm() + geometry::Circumradius(g.footprints[i]);
  }
  std::vector<std::pair<int, int>> pairs;
  for ([[maybe_unused]] auto _ : state) {
    geometry::FindNeighbourPairs(centres, radii, kSearchRadius, &pairs);
    benchmark::DoNotOptimize(pairs.data());
  }
  state.SetComplexityN(state.range(0));
}

// The same step with an all-pairs bounding-disc filter instead of the kd-tree: O(N^2).
void BM_SeparationStepAllPairs(benchmark::State& state) {
  const std::size_t n = static_cast<std::size_t>(state.range(0));
  const Grid g = MakeGrid(n);
  std::vector<Vector2<double>> centres(n);
  std::vector<double> radii(n);
  std::size_t k = 0;
  for ([[maybe_unused]] auto _ : state) {
    const std::vector<VehiclePose>& a = g.poses[k];
    const std::vector<VehiclePose>& b = g.poses[k + 1];
    for (std::size_t i = 0; i < n; ++i) {
      centres[i] = 0.5 * (a[i].p + b[i].p);
      radii[i] = 0.5 * (b[i].p - a[i].p).norm() + geometry::Circumradius(g.footprints[i]);
    }
    double closest = 1e300;
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = i + 1; j < n; ++j) {
        const double limit = radii[i] + radii[j] + kSearchRadius;
        if ((centres[i] - centres[j]).squaredNorm() > limit * limit) continue;
        closest = std::min(closest, geometry::CalcIntervalApproach(g.footprints[i], a[i], b[i],
                                                                   g.footprints[j], a[j], b[j])
                                        .distance);
      }
    }
    benchmark::DoNotOptimize(closest);
    k = (k + 1) % kSteps;
  }
  state.SetComplexityN(state.range(0));
}

struct S3Run {
  Scenario scenario = MakeBuiltinScenario("S3");
  SimulationResult result = Simulate(scenario);
};
const S3Run& S3() {
  static const S3Run run;
  return run;
}

// Continuous-time footprint separation of every pair over a whole S3 run (3657 intervals at 10 Hz).
void BM_SeparationS3(benchmark::State& state) {
  const geometry::Tracks tracks = geometry::MakeTracks(S3().scenario, S3().result, {});
  TargetCheck check(state, kSeparationS3TargetSeconds, benchmark::kMillisecond);
  for ([[maybe_unused]] auto _ : state) {
    geometry::SeparationReport r = geometry::CalcMissionSeparation(tracks, {});
    benchmark::DoNotOptimize(r.pairs.data());
  }
  check.Finish();
}

// The exact (Epeck) ball-separation proof over S3 from t = 60 s, with balls of 1.75 to 3.7 m
// (the radii `shoal geometry S3` certifies), every pair a candidate (horizon 50 m).
void BM_BallSeparationS3(benchmark::State& state) {
  const S3Run& run = S3();
  std::vector<geometry::BallTrack> balls;
  const double radii[] = {3.67, 3.14, 3.04, 1.75, 1.75};
  for (std::size_t i = 0; i < run.scenario.vehicles.size(); ++i) {
    geometry::BallTrack b;
    b.name = run.scenario.vehicles[i].name;
    b.radius = radii[i];
    const std::vector<double>& x = run.result.Series(b.name, Signal::kPdX);
    const std::vector<double>& y = run.result.Series(b.name, Signal::kPdY);
    for (std::size_t k = 0; k < x.size(); ++k) b.centres.emplace_back(x[k], y[k]);
    balls.push_back(std::move(b));
  }
  std::size_t k_from = 0;
  while (run.result.time[k_from] < 60.0) ++k_from;
  for ([[maybe_unused]] auto _ : state) {
    geometry::BallSeparationResult r =
        geometry::CheckBallSeparation(run.result.time, balls, k_from, 50.0);
    benchmark::DoNotOptimize(r.margin);
  }
}

void BM_FormationDesignS3(benchmark::State& state) {
  const Scenario scenario = MakeBuiltinScenario("S3");
  for ([[maybe_unused]] auto _ : state) {
    geometry::FormationDesignReport r = geometry::CheckFormationDesign(scenario, 10.0);
    benchmark::DoNotOptimize(r.pairs.data());
  }
}

BENCHMARK(BM_SeparationStep)
    ->RangeMultiplier(2)
    ->Range(2, 1024)
    ->Unit(benchmark::kMicrosecond)
    ->Complexity(benchmark::oN);
BENCHMARK(BM_FindNeighbourPairs)
    ->RangeMultiplier(4)
    ->Range(2, 1024)
    ->Unit(benchmark::kMicrosecond)
    ->Complexity(benchmark::oNLogN);
BENCHMARK(BM_SeparationStepAllPairs)
    ->RangeMultiplier(4)
    ->Range(2, 1024)
    ->Unit(benchmark::kMicrosecond)
    ->Complexity(benchmark::oNSquared);
BENCHMARK(BM_SeparationS3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BallSeparationS3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FormationDesignS3)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace shoal::bench

SHOAL_BENCHMARK_MAIN()
