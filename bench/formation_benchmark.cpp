// Formation: the strategy-3 path generator (5.4)/(5.7)/(5.11)/(5.14) with its history and raw,
// the observers (5.20)/(5.43) discretised and continuous, the range localisation
// (5.33)-(5.34) and range-only error (5.37), one follower's whole on-board step
// (FollowerController::Step), N followers' steps, and whole S2 and S3 runs, and a whole run of
// 100 vehicles (20 copies of S3).
//
// Inputs come from the built-in scenarios, simulated once with a row at every integration step
// (100 Hz): the relative-position follower is S2's follower1, the ranges follower S3's v4, and
// their FollowerInputs are rebuilt from the logged true states exactly as the Network of
// core/sim/simulation.cc builds them. Stateful benchmarks (path generator, observer, follower)
// walk those inputs in time order, at increasing t; stateless ones cycle through kNumSamples
// samples spread over the run, as in bench_inputs.h.

#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench/bench_inputs.h"
#include "bench/bench_latency.h"
#include "bench/bench_targets.h"
#include "core/estimation/observer.h"
#include "core/guidance/formation_path.h"
#include "core/guidance/mission.h"
#include "core/guidance/range_only.h"
#include "core/sim/follower.h"
#include "core/sim/scenario.h"
#include "core/sim/simulation.h"

namespace shoal::bench {
namespace {

// Target of the issue: one follower's step (path generator + observer + outer + inner loop)
// "well under 1 microsecond"; asserted at 1 us.
constexpr double kFollowerStepTargetSeconds = 1000e-9;
// Target of the issue: a whole S3 run in "tens of milliseconds"; asserted at 100 ms.
constexpr double kS3RunTargetSeconds = 100e-3;

// Steps a stateful benchmark's objects are advanced before timing (25 s at 100 Hz, more than
// dx / V_L = 20 s), so the path generator holds a full dx of recorded path, as in a run.
constexpr std::size_t kWarmupSteps = 2500;
// Largest N of BM_FormationStep.
constexpr std::size_t kMaxFollowers = 1024;

// One follower's inputs at every step of a built-in scenario.
struct FollowerRun {
  VehicleConfig config;
  double dt{0.01};
  std::vector<FollowerInputs> inputs;  // inputs[k] at t = k dt
};

// Simulates the scenario with a row at every step and rebuilds what reached `follower` (the
// MORPH network of simulation.cc: broadcast from the mission, USBL fix from the true states;
// ranges, baseline, psi_M and the disambiguation bit from the true geometry).
FollowerRun MakeFollowerRun(std::string_view scenario_id, std::string_view follower) {
  Scenario scenario = MakeBuiltinScenario(scenario_id);
  scenario.output_rate = 1.0 / scenario.dt;
  const SimulationResult result = Simulate(scenario);
  const Mission mission(scenario.mission);
  const int index = FindVehicle(scenario, follower);
  if (index < 0) {
    throw std::runtime_error("formation_benchmark: no vehicle " + std::string(follower));
  }
  const VehicleConfig& v = scenario.vehicles[static_cast<std::size_t>(index)];
  auto column = [&](const std::string& vehicle, Signal signal) -> const std::vector<double>& {
    return result.Series(vehicle, signal);
  };
  const std::string name(follower);
  const std::vector<double>& x = column(name, Signal::kX);
  const std::vector<double>& y = column(name, Signal::kY);
  const std::vector<double>& psi = column(name, Signal::kPsi);
  const std::vector<double>& u = column(name, Signal::kU);
  const std::vector<double>& vv = column(name, Signal::kV);
  const std::vector<double>& r = column(name, Signal::kR);
  const std::vector<double>& x1 = column(v.follower.follows.at(0), Signal::kX);
  const std::vector<double>& y1 = column(v.follower.follows.at(0), Signal::kY);
  FollowerRun run;
  run.config = v;
  run.dt = scenario.dt;
  run.inputs.reserve(result.time.size());
  for (std::size_t k = 0; k < result.time.size(); ++k) {
    FollowerInputs in;
    in.psi = psi[k];
    in.nu = Vector3<double>(u[k], vv[k], r[k]);
    const Vector2<double> p(x[k], y[k]);
    const Vector2<double> p1(x1[k], y1[k]);
    if (v.role == VehicleRole::kRelativePosition) {
      const PathSample<double> target = mission.Evaluate(result.time[k]);
      in.broadcast = {target.pd_dot_I.norm(), target.chi, target.chi_dot};
      in.usbl_B = Rotation(in.psi).transpose() * Vector2<double>(p1 - p);
    } else {
      const std::vector<double>& x2 = column(v.follower.follows.at(1), Signal::kX);
      const std::vector<double>& y2 = column(v.follower.follows.at(1), Signal::kY);
      const Vector2<double> p2(x2[k], y2[k]);
      const Vector2<double> baseline = p1 - p2;
      in.range1 = (p - p1).norm();
      in.range2 = (p - p2).norm();
      in.baseline = baseline.norm();
      in.psi_M = std::atan2(baseline(1), baseline(0));
      in.side = CalcDisambiguationSide(p1, p2, p);
    }
    run.inputs.push_back(in);
  }
  return run;
}

// S2's follower1: relative position, strategy 3 with history, (dx, dy) = (10, 2).
const FollowerRun& RelativeRun() {
  static const FollowerRun run = MakeFollowerRun("S2", "follower1");
  return run;
}
// S3's v4: ranges to v2 and v3, target (0, -2) in {M}.
const FollowerRun& RangesRun() {
  static const FollowerRun run = MakeFollowerRun("S3", "v4");
  return run;
}

// kNumSamples rows evenly spread over a run, transient and tail included.
std::vector<std::size_t> SampleRows(std::size_t rows) {
  std::vector<std::size_t> out(kNumSamples);
  for (std::size_t k = 0; k < kNumSamples; ++k) out[k] = k * (rows - 1) / (kNumSamples - 1);
  return out;
}

// ------------------------------------------------------------------------------------------
// Strategy 3 path generator.

// What the generator is fed at one 100 Hz step.
struct GeneratorInput {
  LeaderBroadcast<double> broadcast;
  Vector2<double> usbl_B;
  double psi;
};

// The lawnmower leader's broadcast at every 100 Hz step of Mission(MakeLawnmowerSpec()), with
// S2 follower1's USBL fix and heading at the same instant.
const std::vector<GeneratorInput>& GeneratorInputs() {
  static const std::vector<GeneratorInput> inputs = [] {
    const Mission mission(MakeLawnmowerSpec());
    const FollowerRun& run = RelativeRun();
    std::vector<GeneratorInput> out;
    out.reserve(run.inputs.size());
    for (std::size_t k = 0; k < run.inputs.size(); ++k) {
      const PathSample<double> s = mission.Evaluate(static_cast<double>(k) * run.dt);
      const FollowerInputs& in = run.inputs[k];
      out.push_back({{s.pd_dot_I.norm(), s.chi, s.chi_dot}, in.usbl_B, in.psi});
    }
    return out;
  }();
  return inputs;
}

// AddBroadcast + CalcTarget (avoid_discontinuities = true), one 100 Hz step along the lawnmower,
// after kWarmupSteps steps.
void BM_Strategy3PathGeneratorStep(benchmark::State& state) {
  const std::vector<GeneratorInput>& inputs = GeneratorInputs();
  const double dt = RelativeRun().dt;
  const FollowerConfig& f = RelativeRun().config.follower;
  Strategy3PathGenerator generator(f.dx, f.dy);
  std::size_t k = 0;
  for (; k < kWarmupSteps; ++k) {
    generator.AddBroadcast(static_cast<double>(k) * dt, inputs[k].broadcast);
  }
  std::size_t i = k;
  for ([[maybe_unused]] auto _ : state) {
    const GeneratorInput& in = inputs[i];
    generator.AddBroadcast(static_cast<double>(k) * dt, in.broadcast);
    FormationTarget<double> target = generator.CalcTarget(in.usbl_B, in.psi);
    benchmark::DoNotOptimize(target);
    ++k;
    if (++i == inputs.size()) i = 0;
  }
}

// CalcStrategy3Target's inputs at one sample. AutoDiff: partials with respect to
// [V_L, chi_L, w_L, usbl_x, usbl_y, psi]; dx, dy constants.
template <typename T>
struct Strategy3Sample {
  LeaderBroadcast<T> broadcast;
  Vector2<T> usbl_B;
  T psi;
};

template <typename T>
const std::vector<Strategy3Sample<T>>& Strategy3Samples() {
  static const std::vector<Strategy3Sample<T>> samples = [] {
    const std::vector<GeneratorInput>& inputs = GeneratorInputs();
    std::vector<Strategy3Sample<T>> out;
    out.reserve(kNumSamples);
    for (std::size_t row : SampleRows(inputs.size())) {
      const GeneratorInput& in = inputs[row];
      out.push_back({{Seed<T>(in.broadcast.V_L, 0), Seed<T>(in.broadcast.chi_L, 1),
                      Seed<T>(in.broadcast.w_L, 2)},
                     Vector2<T>(Seed<T>(in.usbl_B(0), 3), Seed<T>(in.usbl_B(1), 4)),
                     Seed<T>(in.psi, 5)});
    }
    return out;
  }();
  return samples;
}

// The raw strategy-3 target (present broadcast only, constant curvature back to the target).
template <typename T>
void BM_Strategy3TargetRaw(benchmark::State& state) {
  const FollowerConfig& f = RelativeRun().config.follower;
  const T dx = Constant<T>(f.dx);
  const T dy = Constant<T>(f.dy);
  const Strategy3Options options;
  const std::vector<Strategy3Sample<T>>& samples = Strategy3Samples<T>();
  std::size_t i = 0;
  for ([[maybe_unused]] auto _ : state) {
    const Strategy3Sample<T>& s = samples[i];
    FormationTarget<T> target = CalcStrategy3Target(s.broadcast, s.usbl_B, s.psi, dx, dy, options);
    benchmark::DoNotOptimize(target);
    i = Next(i);
  }
}

// ------------------------------------------------------------------------------------------
// Observers.

// The upper-segment observer of S2's follower1 (damping 0.7 at 0.7 and 1.4 rad/s).
ObserverDesign UpperDesign() {
  const ObserverConfig& o = RelativeRun().config.follower.observer;
  return PlaceObserverPoles(ObserverKind::kUpperCurrent, MakeDampedPoles(o.damping, o.w1, o.w2));
}

// The observer's input and measurement at one step of S2 follower1: y = e_U = p - pL (5.15),
// z_U = R(psi) [u, 0] - pL_dot (5.18), as FollowerController builds them; x_hat is the
// discrete observer's estimate at that step.
struct ObserverInput {
  Vector2<double> z;
  Vector2<double> y;
  Eigen::Matrix<double, 4, 1> x_hat;
};

const std::vector<ObserverInput>& ObserverInputs() {
  static const std::vector<ObserverInput> inputs = [] {
    const FollowerRun& run = RelativeRun();
    DiscreteObserver observer(UpperDesign(), run.dt);
    std::vector<ObserverInput> out;
    out.reserve(run.inputs.size());
    for (std::size_t k = 0; k < run.inputs.size(); ++k) {
      const FollowerInputs& in = run.inputs[k];
      const Matrix2<double> R = Rotation(in.psi);
      const Vector2<double> y = -(R * in.usbl_B);
      const Vector2<double> pL_dot =
          Rotation(in.broadcast.chi_L) * Vector2<double>(in.broadcast.V_L, 0.0);
      const Vector2<double> z = R * Vector2<double>(in.nu(0), 0.0) - pL_dot;
      if (k == 0) {
        Eigen::Matrix<double, 4, 1> x0;
        x0 << y, 0.0, 0.0;
        observer.Reset(x0);
      }
      out.push_back({z, y, observer.state()});
      observer.Step(z, y);
    }
    return out;
  }();
  return inputs;
}

// DiscreteObserver::Step (x_hat <- Phi x_hat + Gz z + Gy y, with the finiteness check), in
// time order from the start of the run.
void BM_ObserverStep(benchmark::State& state) {
  const std::vector<ObserverInput>& inputs = ObserverInputs();
  DiscreteObserver observer(UpperDesign(), RelativeRun().dt);
  observer.Reset(inputs.front().x_hat);
  std::size_t i = 0;
  for ([[maybe_unused]] auto _ : state) {
    observer.Step(inputs[i].z, inputs[i].y);
    benchmark::DoNotOptimize(observer.state());
    if (++i == inputs.size()) i = 0;
  }
}

// CalcObserverDerivative's inputs at one sample. AutoDiff: partials with respect to
// [x_hat (4), y (2)]; z constant.
template <typename T>
struct ObserverSample {
  Eigen::Matrix<T, 4, 1> x_hat;
  Vector2<T> z;
  Vector2<T> y;
};

template <typename T>
const std::vector<ObserverSample<T>>& ObserverSamples() {
  static const std::vector<ObserverSample<T>> samples = [] {
    const std::vector<ObserverInput>& inputs = ObserverInputs();
    std::vector<ObserverSample<T>> out;
    out.reserve(kNumSamples);
    for (std::size_t row : SampleRows(inputs.size())) {
      const ObserverInput& in = inputs[row];
      ObserverSample<T> s;
      for (int j = 0; j < 4; ++j) s.x_hat(j) = Seed<T>(in.x_hat(j), j);
      s.z = Constant<T>(in.z);
      s.y = Vector2<T>(Seed<T>(in.y(0), 4), Seed<T>(in.y(1), 5));
      out.push_back(s);
    }
    return out;
  }();
  return samples;
}

// The continuous-time upper observer (5.20), x_hat_dot.
template <typename T>
void BM_ObserverDerivative(benchmark::State& state) {
  const ObserverGain Ko = UpperDesign().Ko;
  const std::vector<ObserverSample<T>>& samples = ObserverSamples<T>();
  std::size_t i = 0;
  for ([[maybe_unused]] auto _ : state) {
    const ObserverSample<T>& s = samples[i];
    Eigen::Matrix<T, 4, 1> x_hat_dot =
        CalcObserverDerivative(ObserverKind::kUpperCurrent, Ko, s.x_hat, s.z, s.y);
    benchmark::DoNotOptimize(x_hat_dot);
    i = Next(i);
  }
}

// ------------------------------------------------------------------------------------------
// Range-only localisation and error.

// LocaliseFromRanges (5.33)-(5.34) with its status checks, on S3 v4's ranges.
void BM_LocaliseFromRanges(benchmark::State& state) {
  const FollowerRun& run = RangesRun();
  const double min_baseline = run.config.follower.min_baseline;
  std::vector<FollowerInputs> samples;
  for (std::size_t row : SampleRows(run.inputs.size())) samples.push_back(run.inputs[row]);
  std::size_t i = 0;
  for ([[maybe_unused]] auto _ : state) {
    const FollowerInputs& in = samples[i];
    Localisation loc = LocaliseFromRanges(in.baseline, in.range1, in.range2, in.side, min_baseline);
    benchmark::DoNotOptimize(loc);
    i = Next(i);
  }
}

// CalcRangeOnlyError's inputs at one sample of S3 v4 (Mp from LocaliseFromRanges). AutoDiff:
// partials with respect to [Mp (2), psi_M, psi, Mpd (2)].
template <typename T>
struct RangeErrorSample {
  Vector2<T> Mp;
  Vector2<T> Mpd;
  T psi_M;
  T psi;
};

template <typename T>
const std::vector<RangeErrorSample<T>>& RangeErrorSamples() {
  static const std::vector<RangeErrorSample<T>> samples = [] {
    const FollowerRun& run = RangesRun();
    const FollowerConfig& f = run.config.follower;
    std::vector<RangeErrorSample<T>> out;
    out.reserve(kNumSamples);
    for (std::size_t row : SampleRows(run.inputs.size())) {
      const FollowerInputs& in = run.inputs[row];
      const Localisation loc =
          LocaliseFromRanges(in.baseline, in.range1, in.range2, in.side, f.min_baseline);
      out.push_back({Vector2<T>(Seed<T>(loc.Mp(0), 0), Seed<T>(loc.Mp(1), 1)),
                     Vector2<T>(Seed<T>(f.target_M(0), 4), Seed<T>(f.target_M(1), 5)),
                     Seed<T>(in.psi_M, 2), Seed<T>(in.psi, 3)});
    }
    return out;
  }();
  return samples;
}

// The range-only body-frame error (5.37), e = R(psi_M - psi) (Mp - Mpd).
template <typename T>
void BM_RangeOnlyError(benchmark::State& state) {
  const std::vector<RangeErrorSample<T>>& samples = RangeErrorSamples<T>();
  std::size_t i = 0;
  for ([[maybe_unused]] auto _ : state) {
    const RangeErrorSample<T>& s = samples[i];
    Vector2<T> e = CalcRangeOnlyError(s.Mp, s.Mpd, s.psi_M, s.psi);
    benchmark::DoNotOptimize(e);
    i = Next(i);
  }
}

// ------------------------------------------------------------------------------------------
// Followers.

// A follower's controller on a cyclic stretch of its inputs, advanced by kWarmupSteps from
// `offset`, and where it continues.
struct Member {
  FollowerController controller;
  const FollowerInputs* inputs;  // inputs[0, size), walked cyclically
  std::size_t size;
  std::size_t index;

  const FollowerInputs& Next() {
    const FollowerInputs& in = inputs[index];
    if (++index == size) index = 0;
    return in;
  }
};

Member MakeWarmMember(const FollowerRun& run, std::size_t begin, std::size_t size,
                      std::size_t offset) {
  Member m{FollowerController(run.config, run.dt), run.inputs.data() + begin, size, offset % size};
  for (std::size_t k = 0; k < kWarmupSteps; ++k) {
    m.controller.Step(static_cast<double>(k) * run.dt, m.Next());
  }
  return m;
}

// One follower's FollowerController::Step (path generator or localisation, observer step, outer
// and inner loop), in time order at 100 Hz over its whole run, from where the warm-up left it.
void BM_FollowerStep(benchmark::State& state, VehicleRole role) {
  const FollowerRun& run = role == VehicleRole::kRelativePosition ? RelativeRun() : RangesRun();
  Member m = MakeWarmMember(run, 0, run.inputs.size(), 0);
  std::size_t k = kWarmupSteps;
  TargetCheck check(state, kFollowerStepTargetSeconds);
  for ([[maybe_unused]] auto _ : state) {
    FollowerOutput out = m.controller.Step(static_cast<double>(k) * run.dt, m.Next());
    benchmark::DoNotOptimize(out);
    ++k;
  }
  check.Finish();
}

// The same step's latency tail (bench_latency.h): 10^6 steps, each timed, cycling over the run.
void BM_FollowerStepLatency(benchmark::State& state, VehicleRole role) {
  const FollowerRun& run = role == VehicleRole::kRelativePosition ? RelativeRun() : RangesRun();
  Member m = MakeWarmMember(run, 0, run.inputs.size(), 0);
  RunLatency(
      state,
      [&](long k) {
        FollowerOutput out = m.controller.Step(
            static_cast<double>(kWarmupSteps + static_cast<std::size_t>(k)) * run.dt, m.Next());
        benchmark::DoNotOptimize(out);
      },
      10e-6);
}

// The N followers of BM_FormationStep walk a kWindowSteps stretch of their run (from
// kWindowBegin: the end of the first leg and the start of the first arc), each from its own
// point of it. The stretch of both runs (2 x 4096 x 128 B = 1 MiB) stays in L2, so the
// benchmark measures the steps, not N streams of inputs fetched from memory (each over 4 MB;
// beyond ~16 followers the prefetchers lose track and each step waits for its inputs). In a
// simulation the inputs are computed from the states just before the step.
constexpr std::size_t kWindowBegin = 6000;  // t = 60 s; the first arc starts at 80 s
constexpr std::size_t kWindowSteps = 4096;  // 41 s

// kMaxFollowers warmed followers: even j relative position (S2 follower1), odd j ranges (S3 v4),
// follower j starting at its own point of the stretch (phases spread by the golden ratio, so
// any first N are spread too). Copied by each benchmark run, so every run starts warm.
const std::vector<Member>& WarmMembers() {
  static const std::vector<Member> members = [] {
    std::vector<Member> out;
    out.reserve(kMaxFollowers);
    for (std::size_t j = 0; j < kMaxFollowers; ++j) {
      const FollowerRun& run = j % 2 == 0 ? RelativeRun() : RangesRun();
      if (run.inputs.size() < kWindowBegin + kWindowSteps) {
        throw std::runtime_error("formation_benchmark: run shorter than the inputs' stretch");
      }
      const std::size_t pair = j / 2;  // the two strategies of one pair share a phase
      const double phase = std::fmod(0.6180339887498949 * static_cast<double>(pair), 1.0);
      const auto offset = static_cast<std::size_t>(phase * static_cast<double>(kWindowSteps));
      out.push_back(MakeWarmMember(run, kWindowBegin, kWindowSteps, offset));
    }
    return out;
  }();
  return members;
}

// One 100 Hz step of N followers (half relative position, half ranges, each on its own inputs),
// as Simulate steps them: the cost per follower is the fitted BigO coefficient.
void BM_FormationStep(benchmark::State& state) {
  const std::size_t n = static_cast<std::size_t>(state.range(0));
  const std::vector<Member>& warm = WarmMembers();
  std::vector<Member> members(warm.begin(), warm.begin() + static_cast<std::ptrdiff_t>(n));
  const double dt = RelativeRun().dt;
  std::size_t k = kWarmupSteps;
  for ([[maybe_unused]] auto _ : state) {
    const double t = static_cast<double>(k) * dt;
    for (Member& m : members) {
      FollowerOutput out = m.controller.Step(t, m.Next());
      benchmark::DoNotOptimize(out);
    }
    ++k;
  }
  state.SetComplexityN(state.range(0));
  state.counters["per_follower"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * static_cast<double>(n),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// ------------------------------------------------------------------------------------------
// Whole runs: everything `shoal simulate S2` / `S3` computes, without writing files.

void BM_SimulateS2(benchmark::State& state) {
  const Scenario scenario = MakeBuiltinScenario("S2");
  for ([[maybe_unused]] auto _ : state) {
    SimulationResult result = Simulate(scenario);
    benchmark::DoNotOptimize(result);
  }
}

void BM_SimulateS3(benchmark::State& state) {
  const Scenario scenario = MakeBuiltinScenario("S3");
  TargetCheck check(state, kS3RunTargetSeconds, benchmark::kMillisecond);
  for ([[maybe_unused]] auto _ : state) {
    SimulationResult result = Simulate(scenario);
    benchmark::DoNotOptimize(result);
  }
  check.Finish();
}

// kCopies copies of S3's five vehicles, as bench/big_formation.py writes them (issue 20, part 7;
// part 8 runs 200 copies through the tool): copy k's names get the prefix "c<k>_", its follows
// and relay name the vehicles of the same copy, and its starts are S3's shifted on a grid of
// kColumns columns, 7 m apart North and 9.75 m West, centred on S3's starts. The copies track the
// one mission and do not interact, so the run is the work of kCopies S3 formations.
constexpr int kCopies = 20;
constexpr int kColumns = 5;
Scenario MakeS3Copies() {
  const Scenario s3 = MakeBuiltinScenario("S3");
  Scenario out = s3;
  out.name = s3.name + "-x" + std::to_string(kCopies);
  out.vehicles.clear();
  constexpr int kRows = (kCopies + kColumns - 1) / kColumns;
  for (int k = 0; k < kCopies; ++k) {
    const std::string prefix = "c" + std::to_string(100 + k).substr(1) + "_";
    const int row = k / kColumns;  // the copy's row of the grid
    const double north = 7.0 * (row - (kRows - 1) / 2.0);
    const double east = -9.75 * (k % kColumns);
    for (VehicleConfig v : s3.vehicles) {
      v.name = prefix + v.name;
      for (std::string& f : v.follower.follows) f = prefix + f;
      if (!v.follower.relay.empty()) v.follower.relay = prefix + v.follower.relay;
      v.initial(0) += north;
      v.initial(1) += east;
      out.vehicles.push_back(std::move(v));
    }
  }
  ValidateScenario(out);
  return out;
}

// A whole 100-vehicle run (366 s at 100 Hz: 20 S3 formations), everything `shoal simulate`
// computes without writing files; per_vehicle_step is the cost of one vehicle's 10 ms step.
void BM_SimulateS3Copies(benchmark::State& state) {
  const Scenario scenario = MakeS3Copies();
  double steps = 0.0;
  for ([[maybe_unused]] auto _ : state) {
    SimulationResult result = Simulate(scenario);
    steps = result.duration / scenario.dt * static_cast<double>(scenario.vehicles.size());
    benchmark::DoNotOptimize(result);
  }
  state.counters["vehicles"] = static_cast<double>(scenario.vehicles.size());
  state.counters["per_vehicle_step"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * steps,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

BENCHMARK(BM_Strategy3PathGeneratorStep);
BENCHMARK_TEMPLATE(BM_Strategy3TargetRaw, double);
BENCHMARK_TEMPLATE(BM_Strategy3TargetRaw, shoal::AutoDiffXd);
BENCHMARK(BM_ObserverStep);
BENCHMARK_TEMPLATE(BM_ObserverDerivative, double);
BENCHMARK_TEMPLATE(BM_ObserverDerivative, shoal::AutoDiffXd);
BENCHMARK(BM_LocaliseFromRanges);
BENCHMARK_TEMPLATE(BM_RangeOnlyError, double);
BENCHMARK_TEMPLATE(BM_RangeOnlyError, shoal::AutoDiffXd);
BENCHMARK_CAPTURE(BM_FollowerStep, relative_position, VehicleRole::kRelativePosition);
BENCHMARK_CAPTURE(BM_FollowerStep, ranges, VehicleRole::kRanges);
BENCHMARK_CAPTURE(BM_FollowerStepLatency, relative_position, VehicleRole::kRelativePosition)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_FollowerStepLatency, ranges, VehicleRole::kRanges)->Iterations(1);
BENCHMARK(BM_FormationStep)->RangeMultiplier(4)->Range(1, 1024)->Complexity(benchmark::oN);
BENCHMARK(BM_SimulateS2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SimulateS3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SimulateS3Copies)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace shoal::bench

SHOAL_BENCHMARK_MAIN()
