// Worst-case search for S2's followers and for leader manoeuvres
// (checks/worst_case/follower_problem.h, leader_loop.h): the windows against Simulate, the
// scalar-generic loop (the core's path generator on AutoDiff) against FollowerController, exact
// gradients against central differences, Ipopt against the random search and the certificate, a
// known-bad certificate that the search must break, and bad configurations.
#include <cmath>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "checks/worst_case/follower_problem.h"
#include "checks/worst_case/report.h"
#include "checks/worst_case/sandwich.h"
#include "checks/worst_case/search.h"
#include "checks/worst_case/vehicle_problem.h"
#include "core/common/validate.h"
#include "core/io/scenario_yaml.h"
#include "core/sim/simulation.h"
#include "tests/common/worst_case_helpers.h"

namespace shoal::checks {
namespace {

using testing::RequirePeakGradientMatchesDifferences;
using testing::SeededPoint;

// A central difference's step for parameter i: 1e-6 of its range.
double RelativeStep(const FollowerWindowProblem& problem, int i) {
  return 1e-6 * (problem.space().upper(i) - problem.space().lower(i));
}

// follower1 of S2 from t = 70 s (the leader's first turn starts at 80 s, the follower's at 100 s).
WorstCaseConfig FollowerWindow(double horizon = 20.0, int intervals = 5) {
  WorstCaseConfig c;
  c.vehicle = "follower1";
  c.signal = PerturbationSchedule::Kind::kCurrent;
  c.start = 70.0;
  c.horizon = horizon;
  c.intervals = intervals;
  c.bound = 0.05;
  return c;
}

double MaxStateDifference(const SimulationResult& sim, const std::string& name,
                          const WindowTrajectory& traj) {
  const std::size_t first = sim.time.size() - traj.t.size();
  double worst = 0.0;
  static const char* kState[] = {"x", "y", "psi", "u", "v", "r"};
  for (int i = 0; i < 6; ++i) {
    const std::vector<double>& column = sim.Column(name + "/" + kState[i]);
    for (std::size_t k = 0; k < traj.t.size(); ++k)
      worst = std::max(worst, std::abs(column[first + k] - traj.x[k](i)));
  }
  return worst;
}

TEST_CASE(
    "FollowerWindowProblem: the window reproduces Simulate on S2 (current, manoeuvre, both, "
    "estimate error)",
    "[checks][worst_case][follower]") {
  const Scenario s2 = MakeBuiltinScenario("S2");
  for (int variant = 0; variant < 5; ++variant) {
    WorstCaseConfig c = FollowerWindow();
    if (variant == 1 || variant == 2 || variant == 4) c.manoeuvre = {0.1, 0.02};
    if (variant == 1) c.signal = PerturbationSchedule::Kind::kNone;
    if (variant >= 3) c.signal = PerturbationSchedule::Kind::kEstimateError;
    const FollowerWindowProblem problem(s2, c);
    const Eigen::VectorXd p = SeededPoint(problem.space(), 5 + static_cast<unsigned>(variant));
    const WindowTrajectory traj = problem.Trajectory(p);
    const SimulationResult sim = Simulate(problem.ReplayScenario(p));
    INFO("variant " << variant);
    REQUIRE(sim.time[sim.time.size() - traj.t.size()] == Approx(c.start).margin(1e-12));
    REQUIRE(MaxStateDifference(sim, "follower1", traj) == 0.0);
    std::vector<double> g;
    problem.Samples(p, &g);
    REQUIRE(problem.ObjectiveFromSimulation(sim) ==
            Approx(*std::max_element(g.begin(), g.end())).epsilon(1e-14));
    // The scalar-generic loop the gradients come from agrees with FollowerController.
    REQUIRE(problem.MirrorDifference(p) < 1e-9);
  }
}

TEST_CASE("FollowerWindowProblem: the forward-mode gradient matches central differences",
          "[checks][worst_case][follower]") {
  const Scenario s2 = MakeBuiltinScenario("S2");
  WorstCaseConfig c = FollowerWindow(10.0, 5);
  c.manoeuvre = {0.1, 0.02};
  c.signal =
      GENERATE(PerturbationSchedule::Kind::kCurrent, PerturbationSchedule::Kind::kEstimateError);
  if (c.signal == PerturbationSchedule::Kind::kEstimateError) c.bound = 0.02;
  const FollowerWindowProblem problem(s2, c);
  REQUIRE(problem.num_parameters() == 20);
  const Eigen::VectorXd p = SeededPoint(problem.space(), 13);
  const double tau = 0.6 * c.horizon + 0.37 * s2.dt;
  const Eigen::VectorXd grad = RequirePeakGradientMatchesDifferences(
      problem, p, tau, [&](int i) { return RelativeStep(problem, i); });
  REQUIRE(grad.cwiseAbs().maxCoeff() > 0.0);
}

// follower1 of S2 with another formation strategy (Sec. 5.1): the search steps the follower's
// own strategy (BasicFormationStrategy<T>) on both scalars.
struct StrategyVariant {
  const char* name;
  PathStrategy strategy;
  bool avoid;
  DiscontinuityMethod method;
};
const StrategyVariant kStrategies[] = {
    {"strategy 1", PathStrategy::kStrategy1, false, DiscontinuityMethod::kRecordedPath},
    {"strategy 2", PathStrategy::kStrategy2, false, DiscontinuityMethod::kRecordedPath},
    {"strategy 3, raw", PathStrategy::kStrategy3, false, DiscontinuityMethod::kRecordedPath},
    {"strategy 3, recorded path", PathStrategy::kStrategy3, true,
     DiscontinuityMethod::kRecordedPath},
    {"strategy 3, the thesis's avoidance", PathStrategy::kStrategy3, true,
     DiscontinuityMethod::kThesis},
};

Scenario S2With(const StrategyVariant& v) {
  Scenario s = MakeBuiltinScenario("S2");
  for (VehicleConfig& f : s.vehicles) {
    if (f.role != VehicleRole::kRelativePosition) continue;
    f.follower.strategy = v.strategy;
    f.follower.avoid_discontinuities = v.avoid;
    f.follower.discontinuity_method = v.method;
  }
  ValidateScenario(s);
  return s;
}

TEST_CASE(
    "FollowerWindowProblem: every formation strategy reproduces Simulate, and its gradient "
    "matches central differences",
    "[checks][worst_case][follower][strategy]") {
  for (const StrategyVariant& v : kStrategies) {
    INFO(v.name);
    const Scenario s = S2With(v);
    // Over the leader's first turn (80 s to 110 s): the strategies differ there, and the
    // thesis's avoidance switches case.
    WorstCaseConfig c = FollowerWindow(30.0, 6);
    c.start = 80.0;
    c.manoeuvre = {0.1, 0.02};
    const FollowerWindowProblem problem(s, c);
    const Eigen::VectorXd p = SeededPoint(problem.space(), 31);
    const WindowTrajectory traj = problem.Trajectory(p);
    const SimulationResult sim = Simulate(problem.ReplayScenario(p));
    REQUIRE(MaxStateDifference(sim, "follower1", traj) == 0.0);
    // The AutoDiff loop the gradients come from is the follower's own strategy. (With the
    // recorded-path strategy 3 in its place, as before strategies 1 and 2 were taken, the
    // strategy-1 follower's e is 9.07 m off.)
    REQUIRE(problem.MirrorDifference(p) < 1e-9);
    const double tau = 0.55 * c.horizon + 0.37 * s.dt;
    const Eigen::VectorXd grad = RequirePeakGradientMatchesDifferences(
        problem, p, tau, [&](int i) { return RelativeStep(problem, i); });
    REQUIRE(grad.cwiseAbs().maxCoeff() > 0.0);
  }
}

TEST_CASE(
    "VehicleWindowProblem: a leader manoeuvre reproduces Simulate and its adjoint gradient is "
    "exact",
    "[checks][worst_case][follower]") {
  const Scenario s1 = MakeBuiltinScenario("S1");
  WorstCaseConfig c;
  c.start = 70.0;
  c.horizon = 20.0;
  c.intervals = 10;
  c.signal = PerturbationSchedule::Kind::kNone;
  c.manoeuvre = {0.1, 0.02};
  const VehicleWindowProblem problem(s1, c);
  REQUIRE(problem.num_parameters() == 20);
  const Eigen::VectorXd p = SeededPoint(problem.space(), 21);
  const WindowTrajectory traj = problem.Trajectory(p);
  const Scenario replay = problem.ReplayScenario(p);
  REQUIRE(replay.vehicles[0].perturbation.manoeuvre.size() == 10);
  REQUIRE(std::abs(replay.vehicles[0].perturbation.manoeuvre[3](0)) <= 0.1);
  REQUIRE(std::abs(replay.vehicles[0].perturbation.manoeuvre[3](1)) <= 0.02);
  const SimulationResult sim = Simulate(replay);
  REQUIRE(MaxStateDifference(sim, "medusa", traj) < 1e-10);
  std::vector<double> g;
  problem.Samples(p, &g);
  REQUIRE(problem.ObjectiveFromSimulation(sim) ==
          Approx(*std::max_element(g.begin(), g.end())).epsilon(1e-12));
  // The manoeuvre moves the target away from where the nominal run tracks it.
  REQUIRE(*std::max_element(g.begin(), g.end()) >
          EvaluateObjective(problem, ObjectiveForm::kPeak,
                            Eigen::VectorXd::Zero(problem.num_parameters())));
  const double tau = 0.7 * c.horizon + 0.37 * s1.dt;
  Eigen::VectorXd grad;
  double grad_tau = 0.0;
  EvaluatePeakInterpolant(problem, p, tau, &grad, &grad_tau);
  for (int i = 0; i < p.size(); ++i) {
    Eigen::VectorXd plus = p, minus = p;
    plus(i) += 1e-6;
    minus(i) -= 1e-6;
    const double fd = (EvaluatePeakInterpolant(problem, plus, tau, nullptr, nullptr) -
                       EvaluatePeakInterpolant(problem, minus, tau, nullptr, nullptr)) /
                      2e-6;
    INFO("parameter " << i);
    REQUIRE(grad(i) == Approx(fd).margin(1e-6 * (1.0 + grad.cwiseAbs().maxCoeff())).epsilon(1e-4));
  }
}

TEST_CASE(
    "SearchWithIpopt: S2's follower under a time-varying current beats random search and stays "
    "under its certificate",
    "[checks][worst_case][follower]") {
  WorstCaseRequest request;
  request.config = FollowerWindow(20.0, 5);
  request.search.starts = 2;
  request.search.budget_s = 60.0;  // the iteration cap decides: repeatable
  request.search.max_iterations = 30;
  request.random_samples = 200;
  const WorstCaseReport r = RunWorstCase(MakeBuiltinScenario("S2"), request);
  INFO("ipopt " << r.objective << " random " << r.random_objective << " nominal "
                << r.nominal_objective);
  REQUIRE(r.vehicle == "follower1");
  REQUIRE(r.objective > r.nominal_objective);
  REQUIRE(r.objective >= r.random_objective);
  REQUIRE(r.sandwich.available);
  REQUIRE(r.sandwich.certificate_verdict == "passed");
  REQUIRE(r.sandwich.w_bound > 0.0);
  REQUIRE(r.sandwich.ratio > 0.0);
  REQUIRE(r.sandwich.ratio <= 1.0);
  REQUIRE_FALSE(r.sandwich.counterexample);
  REQUIRE(r.replay_objective == Approx(r.objective).epsilon(1e-12));
  for (const Vector2<double>& value : r.replay.vehicles[1].perturbation.values)
    REQUIRE(value.norm() <= 0.05);
}

TEST_CASE(
    "SearchWithIpopt: S2's follower under its leader's manoeuvre, with a screening, beats random "
    "search",
    "[checks][worst_case][follower]") {
  // The worst manoeuvres are bang-bang, at corners of the box that a local ascent from one
  // random point rarely reaches (docs/worst-case.md, "Ipopt against the random search"): the seeded
  // starts begin at the best of a seeded screening instead.
  WorstCaseRequest request;
  request.config = FollowerWindow(20.0, 5);
  request.config.signal = PerturbationSchedule::Kind::kNone;
  request.config.manoeuvre = {0.1, 0.02};
  request.search.starts = 3;
  request.search.budget_s = 600.0;  // the iteration cap decides: repeatable
  request.search.max_iterations = 15;
  request.search.screening_samples = 60;
  request.random_samples = 240;
  const WorstCaseReport r = RunWorstCase(MakeBuiltinScenario("S2"), request);
  INFO("ipopt " << r.objective << " screened " << r.ipopt.screened_best << " random "
                << r.random_objective << " nominal " << r.nominal_objective);
  REQUIRE(r.ipopt.screened == 60);
  REQUIRE(r.objective > r.nominal_objective);
  REQUIRE(r.objective >= r.ipopt.screened_best);
  REQUIRE(r.objective >= r.random_objective);
  REQUIRE(r.replay_objective == Approx(r.objective).epsilon(1e-12));
  for (const Vector2<double>& value : r.replay.vehicles[0].perturbation.manoeuvre) {
    REQUIRE(std::abs(value(0)) <= 0.1);
    REQUIRE(std::abs(value(1)) <= 0.02);
  }
}

TEST_CASE(
    "SearchWithIpopt: S2's follower with a bounded error of its d estimate beats random search and "
    "stays under its certificate",
    "[checks][worst_case][follower]") {
  // The signal the thesis's Prop. 4.2 is stated for, on a follower: d_hat = (5.14) pd_dot -
  // Vc_hat - value, |value| <= 0.02 m/s (FollowerInputs::estimate_error).
  WorstCaseRequest request;
  request.config = FollowerWindow(20.0, 5);
  request.config.signal = PerturbationSchedule::Kind::kEstimateError;
  request.config.bound = 0.02;
  request.search.starts = 2;
  request.search.budget_s = 600.0;  // the iteration cap decides: repeatable
  request.search.max_iterations = 30;
  request.random_samples = 200;
  const WorstCaseReport r = RunWorstCase(MakeBuiltinScenario("S2"), request);
  INFO("ipopt " << r.objective << " random " << r.random_objective << " nominal "
                << r.nominal_objective << " ratio " << r.sandwich.ratio << " "
                << r.sandwich.reason);
  REQUIRE(r.objective > r.nominal_objective);
  REQUIRE(r.objective >= r.random_objective);
  REQUIRE(r.sandwich.available);
  REQUIRE(r.sandwich.ratio > 0.0);
  REQUIRE(r.sandwich.ratio <= 1.0);
  REQUIRE_FALSE(r.sandwich.counterexample);
  REQUIRE(r.replay_objective == Approx(r.objective).epsilon(1e-12));
  const PerturbationSchedule& replayed = r.replay.vehicles[1].perturbation;
  REQUIRE(replayed.kind == PerturbationSchedule::Kind::kEstimateError);
  for (const Vector2<double>& value : replayed.values) REQUIRE(value.norm() <= 0.02);
}

TEST_CASE(
    "CalcSandwich: a certificate for the nominal run's bounds is broken by a current beyond them "
    "(negative control)",
    "[checks][worst_case][follower]") {
  WorstCaseRequest request;
  request.config = FollowerWindow(20.0, 5);
  request.config.bound = 0.3;
  request.config.certificate = CertificateInputs::kNominal;
  request.search.starts = 1;
  request.search.budget_s = 60.0;
  request.search.max_iterations = 15;
  request.compare_random = false;
  const WorstCaseReport r = RunWorstCase(MakeBuiltinScenario("S2"), request);
  INFO("worst " << r.objective << " certified " << r.sandwich.certified);
  REQUIRE(r.sandwich.available);
  REQUIRE(r.sandwich.inputs == "nominal");
  REQUIRE(r.sandwich.ratio > 1.0);
  REQUIRE(r.sandwich.counterexample);
  // The same signal against a certificate for its own bounds: never a counterexample (here the
  // measured W breaks (4.16), so no certificate exists and the sandwich says why).
  request.config.certificate = CertificateInputs::kMeasured;
  const FollowerWindowProblem problem(MakeBuiltinScenario("S2"), request.config);
  const SandwichResult measured = CalcSandwich(problem, r.worst, r.objective);
  REQUIRE_FALSE(measured.counterexample);
  REQUIRE((!measured.available || measured.ratio <= 1.0));
  if (!measured.available) REQUIRE_THAT(measured.reason, Catch::Contains("did not pass"));
}

TEST_CASE("ValidateWorstCaseConfig: followers and manoeuvres get clear errors",
          "[checks][worst_case][follower]") {
  const Scenario s2 = MakeBuiltinScenario("S2");
  auto message = [](const Scenario& s, const WorstCaseConfig& c) {
    try {
      ValidateWorstCaseConfig(s, c);
    } catch (const ParameterError& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  WorstCaseConfig c = FollowerWindow();
  REQUIRE(message(s2, c) == "(accepted)");
  c.signal = PerturbationSchedule::Kind::kEstimateError;  // an error of the follower's d_hat
  REQUIRE(message(s2, c) == "(accepted)");
  c = FollowerWindow();
  c.signal = PerturbationSchedule::Kind::kNone;
  REQUIRE_THAT(message(s2, c), Catch::Contains("worst_case.signal = none"));
  c.manoeuvre = {0.5, 0.02};  // the mission speed
  REQUIRE_THAT(message(s2, c), Catch::Contains("worst_case.manoeuvre.speed = 0.5") &&
                                   Catch::Contains("mission speed"));
  c.manoeuvre = {0.1, 0.0};
  REQUIRE_THAT(message(s2, c),
               Catch::Contains("worst_case.manoeuvre") && Catch::Contains("both bounds > 0"));
  c.manoeuvre = {0.1, -0.01};
  REQUIRE_THAT(message(s2, c), Catch::Contains("worst_case.manoeuvre.rate = -0.01"));
  c = FollowerWindow();
  c.objective = WorstCaseObjective::kLyapunovMargin;
  REQUIRE_THAT(message(s2, c), Catch::Contains("worst_case.objective = lyapunov-margin"));
  // S3's v3 hears its leader through v2 (a relay): not in the search.
  const Scenario s3 = MakeBuiltinScenario("S3");
  c = FollowerWindow();
  c.vehicle = "v3";
  REQUIRE_THAT(message(s3, c),
               Catch::Contains("worst_case.vehicle = \"v3\"") && Catch::Contains("relay"));
  c.vehicle = "v4";  // ranges
  REQUIRE_THAT(message(s3, c), Catch::Contains("worst_case.vehicle = \"v4\""));
}

TEST_CASE(
    "PerturbationSchedule: a leader manoeuvre and a follower's current and estimate error are "
    "validated and written to scenario files",
    "[checks][worst_case][follower][sim]") {
  Scenario s = MakeBuiltinScenario("S2");
  PerturbationSchedule& m = s.vehicles[0].perturbation;
  m.start = 10.0;
  m.interval = 2.5;
  m.manoeuvre = {{0.1, -0.02}, {-0.05, 0.01}};
  REQUIRE(m.ManoeuvreAt(9.99) == Vector2<double>::Zero());
  REQUIRE(m.ManoeuvreAt(12.5) == Vector2<double>(-0.05, 0.01));
  REQUIRE(m.ManoeuvreAt(15.0) == Vector2<double>::Zero());
  PerturbationSchedule& f = s.vehicles[1].perturbation;
  f.kind = PerturbationSchedule::Kind::kCurrent;
  f.start = 10.0;
  f.interval = 2.5;
  f.values = {{0.1, 0.0}};
  ValidateScenario(s);
  const Scenario round_trip = io::ParseScenarioYaml(io::EmitScenarioYaml(s), "emitted");
  REQUIRE(round_trip.vehicles[0].perturbation.manoeuvre == m.manoeuvre);
  REQUIRE(round_trip.vehicles[0].perturbation.kind == PerturbationSchedule::Kind::kNone);
  REQUIRE(round_trip.vehicles[1].perturbation.values == f.values);
  Scenario bad = s;
  bad.vehicles[0].perturbation.manoeuvre[1](1) = NAN;
  REQUIRE_THROWS_WITH(ValidateScenario(bad),
                      Catch::Contains("vehicles[0].perturbation.manoeuvre[1][1]"));
  // A follower's estimate error (its d_hat) is accepted and written too; a manoeuvre is a leader's.
  Scenario estimate = s;
  estimate.vehicles[1].perturbation.kind = PerturbationSchedule::Kind::kEstimateError;
  ValidateScenario(estimate);
  REQUIRE(io::ParseScenarioYaml(io::EmitScenarioYaml(estimate), "emitted")
              .vehicles[1]
              .perturbation.kind == PerturbationSchedule::Kind::kEstimateError);
  bad = s;
  bad.vehicles[1].perturbation.manoeuvre = {{0.1, 0.0}};
  REQUIRE_THROWS_WITH(ValidateScenario(bad), Catch::Contains("vehicles[1].perturbation.kind"));
  // A zero manoeuvre is the mission, bit for bit.
  Scenario none = MakeBuiltinScenario("S2");
  none.duration = 30.0;
  Scenario zero = none;
  zero.vehicles[0].perturbation.start = 0.0;
  zero.vehicles[0].perturbation.interval = 1.0;
  zero.vehicles[0].perturbation.manoeuvre.assign(30, Vector2<double>::Zero());
  REQUIRE(Simulate(none).columns == Simulate(zero).columns);
}

TEST_CASE("FollowerWindowProblem: the gradient on two threads is the gradient on one, bit for bit",
          "[checks][worst_case][follower]") {
  const Scenario s2 = MakeBuiltinScenario("S2");
  WorstCaseConfig c = FollowerWindow(10.0, 10);
  c.manoeuvre = {0.1, 0.02};
  // 40 parameters: three AutoDiff passes of 16.
  FollowerWindowProblem problem(s2, c);
  REQUIRE(problem.num_parameters() == 40);
  const Eigen::VectorXd p = SeededPoint(problem.space(), 17);
  const SampleWeights weights = {{problem.num_steps() / 2, 0.5}, {problem.num_steps(), 1.0}};
  const Eigen::VectorXd one = problem.WeightedGradient(p, weights);
  REQUIRE(one.cwiseAbs().maxCoeff() > 0.0);
  problem.set_threads(2);
  const Eigen::VectorXd two = problem.WeightedGradient(p, weights);
  for (int i = 0; i < p.size(); ++i) REQUIRE(two(i) == one(i));
}

}  // namespace
}  // namespace shoal::checks
