// Proofs: the Prop. 4.2 certificate ((4.16), (4.17) and the branch and bound of the decrease
// on an annulus) for one gain set and for a +-1 % box of gains, and its recheck from JSON.
// The target is milliseconds: asserted at 50 ms per certificate, one gain set or a +-1 %
// box (about 25-35 ms here, the first run in a process included: proofs/prop42.md); with the
// analytic method at 5 ms and 10 ms.
// The observer chain ((5.20)/(5.43) pole placement, then the certificate of (5.24)-(5.27)) has
// a target of 10 ms per run, asserted through TargetCheck.
// The closed-loop certificate of Prop. 4.6 (station keeping, delta = -0.5, K = I, level 0.05:
// about 0.37 M boxes) has the target of one minute on one core; the S1 gains, which fail
// with a certified point, take well under a millisecond.

#include <benchmark/benchmark.h>

#include "bench/bench_targets.h"
#include "checks/closed_loop/plan.h"
#include "checks/sampled/heading_plan.h"
#include "proofs/checker/checker.h"
#include "proofs/closed_loop.h"
#include "proofs/observer_cert.h"
#include "proofs/prop42.h"
#include "proofs/prop46.h"
#include "proofs/recheck.h"

namespace shoal::bench {
namespace {

proofs::Prop42Inputs ThesisInputs() {
  proofs::Prop42Inputs in;  // K = diag(0.5, 0.5), n = 5, delta = -0.02, theta = 0.5
  in.u_tilde = 0.05;
  in.v = 0.02;
  in.d_tilde = 0.02;
  return in;
}

constexpr double kProp42TargetSeconds = 50e-3;

void RunCertify(benchmark::State& state, const proofs::Prop42Inputs& in) {
  for ([[maybe_unused]] auto _ : state) {  // NOLINT(clang-analyzer-deadcode.DeadStores)
    proofs::Certificate c = proofs::CertifyProp42(in);
    benchmark::DoNotOptimize(c);
  }
}

void RunCertifyWithTarget(benchmark::State& state, const proofs::Prop42Inputs& in) {
  TargetCheck check(state, kProp42TargetSeconds, benchmark::kMillisecond);
  RunCertify(state, in);
  check.Finish();
}

// One run each: the first certificate of a process, before Arb's point evaluations are cached
// (interval.cc), is the one a `shoal certify` call pays.
void BM_CertifyProp42OneGainSet(benchmark::State& state) {
  RunCertifyWithTarget(state, ThesisInputs());
}
BENCHMARK(BM_CertifyProp42OneGainSet)->Unit(benchmark::kMillisecond)->Iterations(1);

// A +-1 % box of gains around the thesis's.
proofs::Prop42Inputs GainBoxInputs() {
  proofs::Prop42Inputs in = ThesisInputs();
  in.u_tilde = 0.02;
  in.d_tilde = 0.0;
  in.k11 = {0.495, 0.505};
  in.k22 = {0.495, 0.505};
  in.n = {4.95, 5.05};
  return in;
}

void BM_CertifyProp42GainBox(benchmark::State& state) {
  RunCertifyWithTarget(state, GainBoxInputs());
}
BENCHMARK(BM_CertifyProp42GainBox)->Unit(benchmark::kMillisecond)->Iterations(1);

// The analytic method (Prop42Method::kAnalytic, tune's candidates): the targets, 5 ms
// for one gain set and 10 ms for a +-1 % box, asserted; one run each, the first of the process
// included, as for the branch and bound.
constexpr double kAnalyticOneTargetSeconds = 5e-3;
constexpr double kAnalyticBoxTargetSeconds = 10e-3;

void RunAnalytic(benchmark::State& state, proofs::Prop42Inputs in, double target) {
  in.method = proofs::Prop42Method::kAnalytic;
  TargetCheck check(state, target, benchmark::kMillisecond);
  RunCertify(state, in);
  check.Finish();
}

void BM_CertifyProp42AnalyticOneGainSet(benchmark::State& state) {
  RunAnalytic(state, ThesisInputs(), kAnalyticOneTargetSeconds);
}
BENCHMARK(BM_CertifyProp42AnalyticOneGainSet)->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_CertifyProp42AnalyticGainBox(benchmark::State& state) {
  RunAnalytic(state, GainBoxInputs(), kAnalyticBoxTargetSeconds);
}
BENCHMARK(BM_CertifyProp42AnalyticGainBox)->Unit(benchmark::kMillisecond)->Iterations(1);

// Steady state (many runs): what a tune candidate costs.
void BM_CertifyProp42AnalyticRepeated(benchmark::State& state) {
  proofs::Prop42Inputs in = ThesisInputs();
  in.method = proofs::Prop42Method::kAnalytic;
  RunCertify(state, in);
}
BENCHMARK(BM_CertifyProp42AnalyticRepeated)->Unit(benchmark::kMicrosecond);

// The obligations without the branch and bound (a budget of one box): what (4.16)-(4.17) cost.
void BM_CertifyProp42ClosedFormOnly(benchmark::State& state) {
  proofs::Prop42Inputs in = ThesisInputs();
  in.max_boxes = 1;
  RunCertify(state, in);
}
BENCHMARK(BM_CertifyProp42ClosedFormOnly)->Unit(benchmark::kMicrosecond);

void BM_RecheckProp42(benchmark::State& state) {
  const std::string text = proofs::FormatCertificateJson(proofs::CertifyProp42(ThesisInputs()));
  for ([[maybe_unused]] auto _ : state) {  // NOLINT(clang-analyzer-deadcode.DeadStores)
    const proofs::RecheckResult r =
        proofs::RecheckCertificate(proofs::ParseCertificateJson(text, "bench.json"), "bench.json");
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_RecheckProp42)->Unit(benchmark::kMillisecond)->Iterations(1);

// The independent checker (proofs/checker, MPFI) on the same certificate: its own reading of
// the file, every leaf of the cover re-enclosed and the cover of the annulus checked. A target
// of 0.5 s (about 0.05 s here for S1's 1744 leaves: proofs/prop42.md).
void BM_CheckProp42Independently(benchmark::State& state) {
  const std::string text = proofs::FormatCertificateJson(proofs::CertifyProp42(ThesisInputs()));
  TargetCheck check(state, 0.5, benchmark::kMillisecond);
  for ([[maybe_unused]] auto _ : state) {  // NOLINT(clang-analyzer-deadcode.DeadStores)
    const checker::CheckResult r = checker::CheckProp42Certificate(text);
    if (!r.ok) state.SkipWithError("the independent checker rejected the certificate");
    benchmark::DoNotOptimize(r);
  }
  check.Finish();
}
BENCHMARK(BM_CheckProp42Independently)->Unit(benchmark::kMillisecond)->Iterations(1);

// The observer chain: place the thesis's poles (Sec. 7.2) and certify (5.24)-(5.27): eig(L),
// the exact Lyapunov solution P, lambda(P), lambda_min(Q), the radius and the ultimate bound.
constexpr double kObserverChainTargetSeconds = 10e-3;

void BM_CertifyObserverChain(benchmark::State& state, ObserverKind kind) {
  TargetCheck check(state, kObserverChainTargetSeconds, benchmark::kMillisecond);
  for ([[maybe_unused]] auto _ : state) {  // NOLINT(clang-analyzer-deadcode.DeadStores)
    proofs::ObserverCertInputs in = proofs::MakeObserverCertInputs(kind, 0.7, 0.7, 1.4);
    in.v = 0.2;
    in.pd_ddot = 0.05;
    proofs::Certificate c = proofs::CertifyObserver(in);
    benchmark::DoNotOptimize(c);
  }
  check.Finish();
}
BENCHMARK_CAPTURE(BM_CertifyObserverChain, upper, ObserverKind::kUpperCurrent)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_CertifyObserverChain, lower, ObserverKind::kLowerDisturbance)
    ->Unit(benchmark::kMillisecond);

// Prop. 4.6: what dominates is the interval evaluation of the exact V_dot per box (about 16 us:
// the closed loop through the core's templates, with Arb's tanh), times the number of boxes.
constexpr double kClosedLoopTargetSeconds = 60.0;

void BM_CertifyProp46StationKeeping(benchmark::State& state) {
  TargetCheck check(state, kClosedLoopTargetSeconds, benchmark::kSecond);
  proofs::Prop46Inputs in;
  in.k11 = in.k22 = 1.0;
  in.delta = -0.5;
  in.d_hat = in.d_hat_lateral = in.d_tilde = in.d_hat_dot = 0.0;
  in.level = in.level_outer = 0.05;
  for ([[maybe_unused]] auto _ : state) {  // NOLINT(clang-analyzer-deadcode.DeadStores)
    proofs::Certificate c = proofs::CertifyProp46(in);
    if (c.verdict() != proofs::Verdict::kPassed)
      state.SkipWithError("the station-keeping certificate did not pass");
    benchmark::DoNotOptimize(c);
  }
  check.Finish();
}
BENCHMARK(BM_CertifyProp46StationKeeping)->Unit(benchmark::kSecond)->Iterations(1);

// The closed-loop certificate (proofs/closed_loop.h): one band of S1's straight, 0.0003 <= V <=
// 0.001 (a few thousand boxes of the second-order form), target 10 s. The whole S1 certificate
// is BM_CertifyClosedLoopS1 below.
void BM_CertifyClosedLoopBandS1(benchmark::State& state) {
  proofs::ClosedLoopInputs in = checks::PlanClosedLoop(MakeBuiltinScenario("S1"), 0);
  in.modes = {in.modes[0]};
  in.modes[0].levels = {0.0003, 0.001};
  in.modes[0].rates = {0.0388};
  in.segments = {{0, 80.0}};
  TargetCheck check(state, 10.0, benchmark::kSecond);
  for ([[maybe_unused]] auto _ : state) {  // NOLINT(clang-analyzer-deadcode.DeadStores)
    proofs::Certificate c = proofs::CertifyClosedLoop(in);
    if (c.verdict() != proofs::Verdict::kPassed) state.SkipWithError("the band did not pass");
    benchmark::DoNotOptimize(c);
  }
  check.Finish();
}
BENCHMARK(BM_CertifyClosedLoopBandS1)->Unit(benchmark::kSecond)->Iterations(1);

// The whole S1 certificate at the thesis's gains on one thread (12 bands, about 430 000 boxes),
// the target 60 s. Left out of make test's smoke run (bench/CMakeLists.txt):
// `build/bin/proofs_benchmark --benchmark_filter=BM_CertifyClosedLoopS1/`.
void BM_CertifyClosedLoopS1(benchmark::State& state) {
  const proofs::ClosedLoopInputs in = checks::PlanClosedLoop(MakeBuiltinScenario("S1"), 0);
  TargetCheck check(state, 60.0, benchmark::kSecond);
  for ([[maybe_unused]] auto _ : state) {  // NOLINT(clang-analyzer-deadcode.DeadStores)
    proofs::Certificate c = proofs::CertifyClosedLoop(in);
    if (c.verdict() != proofs::Verdict::kPassed)
      state.SkipWithError("the S1 closed-loop certificate did not pass");
    benchmark::DoNotOptimize(c);
  }
  check.Finish();
}
BENCHMARK(BM_CertifyClosedLoopS1)->Unit(benchmark::kSecond)->Iterations(1);

// The same band for (4.11) sampled and held at 500 Hz (proofs/sampled.md): the hold's offset on
// every box, the command- and state-rate bounds on the set.
void BM_CertifySampledBandS1(benchmark::State& state) {
  checks::ClosedLoopPlanOptions plan;
  plan.period = 0.002;
  proofs::ClosedLoopInputs in = checks::PlanClosedLoop(MakeBuiltinScenario("S1"), 0, plan);
  in.modes = {in.modes[0]};
  in.modes[0].levels = {0.0003, 0.001};
  in.modes[0].rates = {0.0388};
  in.segments = {{0, 80.0}};
  TargetCheck check(state, 20.0, benchmark::kSecond);
  for ([[maybe_unused]] auto _ : state) {  // NOLINT(clang-analyzer-deadcode.DeadStores)
    proofs::Certificate c = proofs::CertifyClosedLoop(in);
    if (c.verdict() != proofs::Verdict::kPassed) state.SkipWithError("the band did not pass");
    benchmark::DoNotOptimize(c);
  }
  check.Finish();
}
BENCHMARK(BM_CertifySampledBandS1)->Unit(benchmark::kSecond)->Iterations(1);

// The MEDUSAs' 5 Hz heading/surge law on S4's SSV (proofs/sampled.md, "The heading/surge law
// flown at sea"): the planned sets' obligations and both switches' entries, each a validated flow
// on Jet<9> through the core's law, PID and model. The plan (fixed points, Lyapunov, the radius
// bisection) is outside the timing.
void BM_CertifySampledHeadingS4(benchmark::State& state) {
  const proofs::HeadingSampledInputs in =
      checks::PlanSampledHeadingSurge(MakeBuiltinScenario("S4"), 0);
  TargetCheck check(state, 0.2, benchmark::kMillisecond);
  for ([[maybe_unused]] auto _ : state) {  // NOLINT(clang-analyzer-deadcode.DeadStores)
    proofs::Certificate c = proofs::CertifySampledHeadingSurge(in);
    if (c.verdict() != proofs::Verdict::kFailed)
      state.SkipWithError("S4's switches should fail at certified points");
    benchmark::DoNotOptimize(c);
  }
  check.Finish();
}
BENCHMARK(BM_CertifySampledHeadingS4)->Unit(benchmark::kMillisecond);

void BM_CertifyProp46ThesisGainsFail(benchmark::State& state) {
  proofs::Prop46Inputs in;  // S1: the search stops at its first certified point with V_dot > 0
  in.d_hat_dot = 0.025;
  for ([[maybe_unused]] auto _ : state) {  // NOLINT(clang-analyzer-deadcode.DeadStores)
    proofs::Certificate c = proofs::CertifyProp46(in);
    benchmark::DoNotOptimize(c);
  }
}
BENCHMARK(BM_CertifyProp46ThesisGainsFail)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace shoal::bench

SHOAL_BENCHMARK_MAIN()
