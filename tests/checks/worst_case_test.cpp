// Worst-case search (checks/worst_case): the integrator against Simulate, exact gradients against
// central differences, Ipopt on a linear problem with a closed-form worst case, S1 against the
// random search and the Prop. 4.2 certificate, the replay, and bad configurations.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>
#include <unsupported/Eigen/MatrixFunctions>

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

using testing::SeededPoint;

WorstCaseConfig ShortWindow() {
  WorstCaseConfig c;
  c.start = 70.0;
  c.horizon = 20.0;
  c.intervals = 10;
  c.bound = 0.05;
  return c;
}

// x_dot = A x + w, x(0) = 0, w piecewise constant with |w_j| <= b: maximise c^T x(T).
struct LinearSystem {
  Eigen::Matrix2d A;
  Eigen::Vector2d c;
  double dt;
  int steps;
  int steps_per_interval;
  int num_steps() const { return steps; }
  int Block(int k) const { return k < steps ? k / steps_per_interval : -1; }
  template <typename S>
  Eigen::Matrix<S, 2, 1> Rate(const Eigen::Matrix<S, 2, 1>& x,
                              const Eigen::Matrix<S, 2, 1>& w) const {
    const S a = S(A(0, 0) * x(0)) + S(A(0, 1) * x(1));
    const S b = S(A(1, 0) * x(0)) + S(A(1, 1) * x(1));
    return Eigen::Matrix<S, 2, 1>(S(a + w(0)), S(b + w(1)));
  }
  template <typename S>
  Eigen::Matrix<S, 2, 1> Step(int, const Eigen::Matrix<S, 2, 1>& x,
                              const Eigen::Matrix<S, 2, 1>& w) const {
    using X = Eigen::Matrix<S, 2, 1>;
    const X k1 = Rate<S>(x, w);
    const X k2 = Rate<S>(X(x + k1 * (dt / 2)), w);
    const X k3 = Rate<S>(X(x + k2 * (dt / 2)), w);
    const X k4 = Rate<S>(X(x + k3 * dt), w);
    return X(x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6));
  }
  template <typename S>
  S Sample(int, const Eigen::Matrix<S, 2, 1>& x, const Eigen::Matrix<S, 2, 1>&) const {
    return S(c(0) * x(0)) + S(c(1) * x(1));
  }
};

class LinearProblem : public SampledProblem {
 public:
  LinearProblem(int intervals, double bound) {
    sys_.A << -0.5, 1.0, -1.0, -0.5;
    sys_.c << 1.0, 0.0;
    sys_.dt = 0.01;
    sys_.steps_per_interval = 50;
    sys_.steps = intervals * sys_.steps_per_interval;
    space_.lower = Eigen::VectorXd::Constant(2 * intervals, -bound);
    space_.upper = Eigen::VectorXd::Constant(2 * intervals, bound);
    for (int j = 0; j < intervals; ++j) space_.norm_pairs.push_back(2 * j);
    space_.norm_bound = bound;
  }
  const ParameterSpace& space() const override { return space_; }
  double sample_period() const override { return sys_.dt; }
  void Samples(const Eigen::VectorXd& p, std::vector<double>* g) const override {
    std::vector<Eigen::Vector2d> states;
    AdjointTrajectory<2, 2>::Forward(sys_, Eigen::Vector2d::Zero(), Blocks(p), &states, g);
  }
  Eigen::VectorXd WeightedGradient(const Eigen::VectorXd& p,
                                   const SampleWeights& c) const override {
    std::vector<Eigen::Vector2d> grad;
    Eigen::Vector2d grad_x0;
    AdjointTrajectory<2, 2>::Gradient(sys_, Eigen::Vector2d::Zero(), Blocks(p), c, &grad, &grad_x0);
    Eigen::VectorXd out(p.size());
    for (std::size_t j = 0; j < grad.size(); ++j) out.segment<2>(2 * static_cast<int>(j)) = grad[j];
    return out;
  }
  // The continuous-time worst case: w_j = b h_j / |h_j| with h_j = Int_{interval j} e^{A^T (T - s)}
  // c ds = A^-T (e^{A^T (T - s_j)} - e^{A^T (T - s_{j+1})}) c, and the value b sum_j |h_j|.
  double ClosedFormWorst() const {
    const double T = sys_.steps * sys_.dt;
    const double len = sys_.steps_per_interval * sys_.dt;
    const Eigen::Matrix2d At = sys_.A.transpose();
    double value = 0.0;
    for (int j = 0; j < static_cast<int>(space_.norm_pairs.size()); ++j) {
      const Eigen::Matrix2d e1 = (At * (T - j * len)).exp();
      const Eigen::Matrix2d e2 = (At * (T - (j + 1) * len)).exp();
      const Eigen::Vector2d h = At.inverse() * (e1 - e2) * sys_.c;
      value += space_.norm_bound * h.norm();
    }
    return value;
  }

 private:
  std::vector<Eigen::Vector2d> Blocks(const Eigen::VectorXd& p) const {
    std::vector<Eigen::Vector2d> w;
    w.reserve(static_cast<std::size_t>(p.size() / 2));
    for (int j = 0; j < p.size() / 2; ++j) w.emplace_back(p(2 * j), p(2 * j + 1));
    return w;
  }
  LinearSystem sys_;
  ParameterSpace space_;
};

TEST_CASE("VehicleWindowProblem: the integrator reproduces Simulate on S1",
          "[checks][worst_case]") {
  const Scenario s1 = MakeBuiltinScenario("S1");
  for (const PerturbationSchedule::Kind kind :
       {PerturbationSchedule::Kind::kEstimateError, PerturbationSchedule::Kind::kCurrent}) {
    WorstCaseConfig c = ShortWindow();
    c.signal = kind;
    const VehicleWindowProblem problem(s1, c);
    const Eigen::VectorXd p = SeededPoint(problem.space(), 7);
    const WindowTrajectory traj = problem.Trajectory(p);
    const SimulationResult sim = Simulate(problem.ReplayScenario(p));
    const std::size_t first = sim.time.size() - traj.t.size();
    REQUIRE(sim.time[first] == Approx(c.start).margin(1e-12));
    double worst = 0.0;
    static const char* kState[] = {"x", "y", "psi", "u", "v", "r"};
    for (int i = 0; i < 6; ++i) {
      const std::vector<double>& column = sim.Column(std::string("medusa/") + kState[i]);
      for (std::size_t k = 0; k < traj.t.size(); ++k)
        worst = std::max(worst, std::abs(column[first + k] - traj.x[k](i)));
    }
    REQUIRE(worst < 1e-10);
    std::vector<double> g;
    problem.Samples(p, &g);
    REQUIRE(problem.ObjectiveFromSimulation(sim) ==
            Approx(*std::max_element(g.begin(), g.end())).epsilon(1e-12));
  }
}

TEST_CASE("VehicleWindowProblem: the adjoint gradient matches central differences",
          "[checks][worst_case]") {
  const Scenario s1 = MakeBuiltinScenario("S1");
  for (const WorstCaseObjective objective : {WorstCaseObjective::kPeak, WorstCaseObjective::kFinal,
                                             WorstCaseObjective::kLyapunovMargin}) {
    WorstCaseConfig c = ShortWindow();
    c.objective = objective;
    c.signal = objective == WorstCaseObjective::kFinal ? PerturbationSchedule::Kind::kCurrent
                                                       : PerturbationSchedule::Kind::kEstimateError;
    const VehicleWindowProblem problem(s1, c);
    const Eigen::VectorXd p = SeededPoint(problem.space(), 11);
    std::vector<double> g;
    problem.Samples(p, &g);
    // A functional touching several samples: the peak interpolant at a time between steps.
    const double tau = 0.4 * c.horizon + 0.37 * s1.dt;
    double grad_tau = 0.0;
    INFO("objective " << ToString(objective));
    testing::RequirePeakGradientMatchesDifferences(
        problem, p, tau, [](int) { return 1e-6; }, &grad_tau);
    const double fd_tau = (EvaluatePeakInterpolant(problem, p, tau + 1e-5, nullptr, nullptr) -
                           EvaluatePeakInterpolant(problem, p, tau - 1e-5, nullptr, nullptr)) /
                          2e-5;
    REQUIRE(grad_tau == Approx(fd_tau).epsilon(1e-4).margin(1e-8));
  }
}

TEST_CASE("VehicleWindowProblem: gradients with respect to an initial-condition box",
          "[checks][worst_case]") {
  Scenario s1 = MakeBuiltinScenario("S1");
  WorstCaseConfig c;
  c.start = 0.0;
  c.horizon = 10.0;
  c.intervals = 5;
  c.initial_box = {0.5, 0.5, 0.1, 0.05, 0.0, 0.0};
  c.objective = WorstCaseObjective::kFinal;
  const VehicleWindowProblem problem(s1, c);
  REQUIRE(problem.num_parameters() == 14);
  const Eigen::VectorXd p = SeededPoint(problem.space(), 3);
  const Eigen::VectorXd grad = problem.WeightedGradient(p, {{problem.num_steps(), 1.0}});
  for (int i = 10; i < 14; ++i) {
    Eigen::VectorXd plus = p, minus = p;
    plus(i) += 1e-6;
    minus(i) -= 1e-6;
    const double fd = (EvaluateObjective(problem, ObjectiveForm::kFinal, plus) -
                       EvaluateObjective(problem, ObjectiveForm::kFinal, minus)) /
                      2e-6;
    REQUIRE(grad(i) == Approx(fd).epsilon(1e-5).margin(1e-8));
  }
  // The replay starts from the offset initial state.
  const Scenario replay = problem.ReplayScenario(p);
  REQUIRE(replay.vehicles[0].initial(0) == s1.vehicles[0].initial(0) + p(10));
}

TEST_CASE("CatmullRomWeights: interpolates at the samples and is C1 between them",
          "[checks][worst_case]") {
  SampleWeights c, dc;
  CatmullRomWeights(10, 3.0, &c, &dc);
  double at_knot = 0.0;
  for (const auto& [k, w] : c) at_knot += (k == 3 ? 1.0 : 0.0) * w;
  REQUIRE(at_knot == Approx(1.0));
  // Samples of a cubic are reproduced exactly in the interior (the scheme is exact for quadratics).
  auto value = [&](double u, bool slope) {
    CatmullRomWeights(10, u, &c, &dc);
    double sum = 0.0;
    for (const auto& [k, w] : (slope ? dc : c)) sum += w * (0.5 * k * k - k);
    return sum;
  };
  REQUIRE(value(4.3, false) == Approx(0.5 * 4.3 * 4.3 - 4.3));
  REQUIRE(value(5.0 - 1e-12, true) == Approx(value(5.0, true)).epsilon(1e-9));
}

TEST_CASE("SearchWithIpopt: finds the closed-form worst case of a linear problem",
          "[checks][worst_case]") {
  const LinearProblem problem(8, 1.0);
  SearchOptions options;
  options.form = ObjectiveForm::kFinal;
  options.starts = 2;
  options.budget_s = 60.0;
  options.tolerance = 1e-10;
  options.acceptable_tolerance = 1e-10;
  const SearchResult result = SearchWithIpopt(problem, options);
  REQUIRE(result.starts.size() == 2);
  REQUIRE(result.objective == Approx(problem.ClosedFormWorst()).epsilon(1e-6));
  // The worst signal is on the boundary of every interval's ball.
  for (int j = 0; j < 8; ++j)
    REQUIRE(std::hypot(result.worst(2 * j), result.worst(2 * j + 1)) == Approx(1.0).epsilon(1e-6));
  // And random search, on many more evaluations, stays below it.
  const SearchResult random = RandomSearch(problem, ObjectiveForm::kFinal, 0.0, 5, 2000);
  REQUIRE(random.objective < result.objective);
}

// Issue 15's mutation survivor: with the objective's gradient negated, Ipopt minimised and the
// vertex steps or the screening hid it. Without either, every start must climb.
TEST_CASE("SearchWithIpopt: every start climbs from its initial value without vertex steps",
          "[checks][worst_case]") {
  SearchOptions options;
  options.form = ObjectiveForm::kFinal;
  options.starts = 3;
  options.budget_s = 60.0;
  options.vertex_steps = 0;
  options.max_iterations = 30;
  const LinearProblem linear(8, 1.0);
  const SearchResult a = SearchWithIpopt(linear, options);
  REQUIRE(a.starts.size() == 3);
  for (const StartResult& start : a.starts) {
    INFO("initial " << start.initial << ", final " << start.objective);
    REQUIRE(start.objective > start.initial + 0.1 * linear.ClosedFormWorst());
  }
  WorstCaseConfig c = ShortWindow();
  c.signal = PerturbationSchedule::Kind::kEstimateError;
  c.objective = WorstCaseObjective::kFinal;
  const VehicleWindowProblem s1(MakeBuiltinScenario("S1"), c);
  const SearchResult b = SearchWithIpopt(s1, options);
  for (const StartResult& start : b.starts) {
    INFO("S1: initial " << start.initial << ", final " << start.objective);
    REQUIRE(start.objective > start.initial);
  }
}

TEST_CASE("SearchWithIpopt: a seeded screening starts the seeded starts at its best points",
          "[checks][worst_case]") {
  const LinearProblem problem(4, 1.0);
  SearchOptions options;
  options.form = ObjectiveForm::kFinal;
  options.starts = 3;
  options.budget_s = 60.0;
  options.max_iterations = 3;  // short starts: they must still begin where the screening left off
  options.screening_samples = 40;
  const SearchResult result = SearchWithIpopt(problem, options);
  REQUIRE(result.screened == 40);
  REQUIRE(result.starts.size() == 3);
  // Starts 1 and 2 begin at the best and second-best screened points; start 0 near zero.
  REQUIRE(result.starts[1].initial == result.screened_best);
  REQUIRE(result.starts[2].initial <= result.starts[1].initial);
  REQUIRE(result.starts[0].initial < result.starts[2].initial);
  // No start ends worse than it began, so the search is never worse than its screening.
  for (const StartResult& start : result.starts) REQUIRE(start.objective >= start.initial);
  REQUIRE(result.objective >= result.screened_best);
  // The screening alone, as RandomSearch would draw it, is what the ascent improves on.
  REQUIRE(result.objective > result.screened_best);
  // A fixed screening count is bit-for-bit repeatable.
  const SearchResult again = SearchWithIpopt(problem, options);
  REQUIRE(again.screened_best == result.screened_best);
  REQUIRE(again.worst == result.worst);
  // Without screening the seeded starts are single random points.
  options.screening_samples = 0;
  REQUIRE(SearchWithIpopt(problem, options).screened == 0);
  // Bad screening options name the field.
  options.screening_samples = -1;
  REQUIRE_THROWS_WITH(SearchWithIpopt(problem, options), Catch::Contains("screening_samples"));
  options.screening_samples = 0;
  options.screening_fraction = 0.95;
  REQUIRE_THROWS_WITH(SearchWithIpopt(problem, options),
                      Catch::Contains("screening_fraction = 0.95"));
  options.screening_fraction = std::nan("");
  REQUIRE_THROWS_WITH(SearchWithIpopt(problem, options), Catch::Contains("screening_fraction"));
}

TEST_CASE(
    "SearchWithIpopt: on S1 with a bound on the d-estimate error it beats random search and stays "
    "under the certificate",
    "[checks][worst_case]") {
  const Scenario s1 = MakeBuiltinScenario("S1");
  WorstCaseRequest request;
  request.config.start = 60.0;
  request.config.horizon = 30.0;
  request.config.intervals = 20;
  request.config.bound = 0.02;
  request.search.starts = 2;
  request.search.budget_s = 60.0;  // the iteration cap decides: repeatable
  request.search.max_iterations = 40;
  request.random_samples = 400;
  const WorstCaseReport r = RunWorstCase(s1, request);
  INFO("ipopt " << r.objective << " random " << r.random_objective << " nominal "
                << r.nominal_objective);
  REQUIRE(r.objective > r.nominal_objective);
  REQUIRE(r.objective >= r.random_objective);
  REQUIRE(r.sandwich.available);
  REQUIRE(r.sandwich.certificate_verdict == "passed");
  REQUIRE(r.sandwich.ratio > 0.0);
  REQUIRE(r.sandwich.ratio <= 1.0);
  REQUIRE_FALSE(r.sandwich.counterexample);
  REQUIRE(r.replay_objective == Approx(r.objective).epsilon(1e-12));
  // Every value of the worst signal respects the bound.
  for (const Vector2<double>& value : r.replay.vehicles[0].perturbation.values)
    REQUIRE(value.norm() <= 0.02);
}

// The documented run (docs/worst-case.md): 80 parameters over 60 s, 4 starts. About 20 s.
// ./shoal_tests "[.slow][worst_case]"
TEST_CASE("SearchWithIpopt: the full S1 problem, 80 parameters over 60 s",
          "[.slow][checks][worst_case]") {
  WorstCaseRequest request;
  request.search.starts = 4;
  request.search.budget_s = 120.0;
  request.search.max_iterations = 100;
  request.random_samples = 3000;
  const WorstCaseReport r = RunWorstCase(MakeBuiltinScenario("S1"), request);
  REQUIRE(r.num_parameters == 80);
  REQUIRE(r.objective >= r.random_objective);
  REQUIRE(r.sandwich.available);
  REQUIRE(r.sandwich.ratio <= 1.0);
  REQUIRE(r.replay_objective == Approx(r.objective).epsilon(1e-12));
}

TEST_CASE("CompareWithBound: a ratio above 1 is a counterexample", "[checks][worst_case]") {
  REQUIRE(CompareWithBound(1.2, 1.0).counterexample);
  REQUIRE(CompareWithBound(1.2, 1.0).ratio == Approx(1.2));
  REQUIRE_FALSE(CompareWithBound(0.3, 1.0).counterexample);
}

TEST_CASE("ValidateWorstCaseConfig: bad configurations get clear errors", "[checks][worst_case]") {
  const Scenario s1 = MakeBuiltinScenario("S1");
  auto message = [&](const WorstCaseConfig& c) {
    try {
      ValidateWorstCaseConfig(s1, c);
    } catch (const ParameterError& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  WorstCaseConfig c;
  c.horizon = 0.0;
  REQUIRE_THAT(message(c), Catch::Contains("worst_case.horizon = 0"));
  c = {};
  c.bound = -0.1;
  REQUIRE_THAT(message(c), Catch::Contains("worst_case.bound = -0.1") && Catch::Contains("> 0"));
  c = {};
  c.vehicle = "nemo";
  REQUIRE_THAT(message(c),
               Catch::Contains("worst_case.vehicle = \"nemo\"") && Catch::Contains("medusa"));
  c = {};
  c.intervals = 0;
  REQUIRE_THAT(message(c), Catch::Contains("worst_case.intervals = 0"));
  c = {};
  c.horizon = 1000.0;
  REQUIRE_THAT(message(c), Catch::Contains("past the scenario's end"));
  c = {};
  c.intervals = 7;  // 60 / 7 s is not a multiple of dt
  REQUIRE_THAT(message(c), Catch::Contains("multiple of dt"));
  c = {};
  c.initial_box[0] = 1.0;
  REQUIRE_THAT(message(c), Catch::Contains("start = 0"));
  c = {};
  c.theta = 1.0;
  REQUIRE_THAT(message(c), Catch::Contains("worst_case.theta"));
  // (worst_case_follower_test.cpp has the follower cases.)
}

TEST_CASE("PerturbationSchedule: validated, replayed and written to scenario files",
          "[checks][worst_case][sim]") {
  Scenario s = MakeBuiltinScenario("S1");
  PerturbationSchedule& p = s.vehicles[0].perturbation;
  p.kind = PerturbationSchedule::Kind::kCurrent;
  p.start = 10.0;
  p.interval = 2.5;
  p.values = {{0.1, -0.2}, {0.3, 0.0}};
  REQUIRE(p.ValueAt(9.99) == Vector2<double>::Zero());
  REQUIRE(p.ValueAt(10.0) == Vector2<double>(0.1, -0.2));
  REQUIRE(p.ValueAt(12.5) == Vector2<double>(0.3, 0.0));
  REQUIRE(p.ValueAt(15.0) == Vector2<double>::Zero());
  const Scenario round_trip = io::ParseScenarioYaml(io::EmitScenarioYaml(s), "emitted");
  REQUIRE(round_trip.vehicles[0].perturbation.values == p.values);
  REQUIRE(round_trip.vehicles[0].perturbation.kind == p.kind);
  REQUIRE(round_trip.vehicles[0].perturbation.interval == p.interval);
  Scenario bad = s;
  bad.vehicles[0].perturbation.interval = 0.015;
  REQUIRE_THROWS_WITH(ValidateScenario(bad),
                      Catch::Contains("vehicles[0].perturbation.interval = 0.015"));
  bad = s;
  bad.vehicles[0].perturbation.values = {};
  REQUIRE_THROWS_WITH(ValidateScenario(bad), Catch::Contains("vehicles[0].perturbation.values"));
  bad = s;
  bad.vehicles[0].perturbation.values[1](0) = NAN;
  REQUIRE_THROWS_WITH(ValidateScenario(bad),
                      Catch::Contains("vehicles[0].perturbation.values[1][0]"));
  REQUIRE_THROWS_WITH(
      io::ParseScenarioYaml("name: x\nmission: {segments: [{line: 10}]}\nvehicles:\n  - name: a\n"
                            "    perturbation: {kind: wind, values: [[0, 0]]}\n",
                            "bad.yaml"),
      Catch::Contains("perturbation.kind") && Catch::Contains("estimate-error"));
  // No perturbation: the run is bit for bit the nominal one.
  Scenario none = MakeBuiltinScenario("S1");
  none.duration = 20.0;
  Scenario zero = none;
  zero.vehicles[0].perturbation = {PerturbationSchedule::Kind::kEstimateError,
                                   0.0,
                                   1.0,
                                   std::vector<Vector2<double>>(20, Vector2<double>::Zero()),
                                   {}};
  REQUIRE(Simulate(none).columns == Simulate(zero).columns);
}

TEST_CASE(
    "CalcSandwich: a leader whose d_hat ignores the current is certified for the d - d_hat it has",
    "[checks][worst_case]") {
  // Issue 15's reproduction: target-velocity d_hat in a 0.1 m/s current, an estimate-error signal
  // bounded by 0.01 m/s. The certificate's d_tilde must cover the 0.1 m/s the vehicle ignores.
  Scenario s1 = MakeBuiltinScenario("S1");
  s1.vehicles[0].disturbance = DisturbanceSource::kTargetVelocity;
  s1.current_I = Vector2<double>(0.1, 0.0);
  WorstCaseConfig c = ShortWindow();
  c.signal = PerturbationSchedule::Kind::kEstimateError;
  c.bound = 0.01;
  const VehicleWindowProblem problem(s1, c);
  const WindowTrajectory zero = problem.Trajectory(Eigen::VectorXd::Zero(problem.num_parameters()));
  double worst = 0.0;
  for (double e : zero.e_prime_norm) worst = std::max(worst, e);
  const SandwichResult s = CalcSandwich(problem, zero, worst);
  INFO(s.reason << ", d_tilde bound " << s.d_tilde_bound);
  REQUIRE(s.d_tilde_bound >= 0.1);
  REQUIRE_FALSE(s.counterexample);
  // An exact d_hat keeps the signal's bound.
  Scenario exact = MakeBuiltinScenario("S1");
  const VehicleWindowProblem exact_problem(exact, c);
  const WindowTrajectory exact_zero =
      exact_problem.Trajectory(Eigen::VectorXd::Zero(exact_problem.num_parameters()));
  REQUIRE(CalcSandwich(exact_problem, exact_zero, exact_zero.e_prime_norm.back()).d_tilde_bound ==
          0.01);
}

// Issue 20, part 5: the gradient's step Jacobians, the screening and the random search run on
// threads; every result is the same bit for bit whatever the count.
TEST_CASE("VehicleWindowProblem: the gradient on two threads is the gradient on one, bit for bit",
          "[checks][worst_case]") {
  const Scenario s1 = MakeBuiltinScenario("S1");
  WorstCaseConfig c = ShortWindow();
  c.signal =
      GENERATE(PerturbationSchedule::Kind::kEstimateError, PerturbationSchedule::Kind::kCurrent);
  VehicleWindowProblem problem(s1, c);
  const Eigen::VectorXd p = SeededPoint(problem.space(), 5);
  const SampleWeights weights = {{problem.num_steps() / 3, 0.7}, {problem.num_steps(), 1.0}};
  const Eigen::VectorXd one = problem.WeightedGradient(p, weights);
  REQUIRE(one.cwiseAbs().maxCoeff() > 0.0);
  for (const int threads : {2, 3, 7}) {
    problem.set_threads(threads);
    REQUIRE(problem.threads() == threads);
    const Eigen::VectorXd many = problem.WeightedGradient(p, weights);
    INFO(threads << " threads");
    for (int i = 0; i < p.size(); ++i) REQUIRE(many(i) == one(i));
  }
  problem.set_threads(0);
  REQUIRE(problem.threads() == 1);
}

TEST_CASE(
    "RandomSearchBeside finds what RandomSearch finds for a count below or above what it "
    "evaluated beside",
    "[checks][worst_case]") {
  const Scenario s1 = MakeBuiltinScenario("S1");
  const VehicleWindowProblem problem(s1, ShortWindow());
  const auto same = [&](const SearchResult& a, long samples) {
    const SearchResult b = RandomSearch(problem, ObjectiveForm::kPeak, 0.0, 9, samples, nullptr, 2);
    REQUIRE(a.evaluations == samples);
    REQUIRE(a.objective == b.objective);
    REQUIRE(a.worst == b.worst);
    REQUIRE(a.peak_time == b.peak_time);
    REQUIRE(a.method == "random");
  };
  const auto wait_for = [](const RandomSearchBeside& r, long n) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (r.evaluated() < n && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    REQUIRE(r.evaluated() >= n);
  };
  {
    // Below: 8 or more evaluated beside, 5 asked for (the first 5, not the best of all).
    RandomSearchBeside r(problem, ObjectiveForm::kPeak, 9);
    wait_for(r, 8);
    const SearchResult a = r.Finish(5, 2);
    REQUIRE(a.evaluated_beside == 5);
    same(a, 5);
    // Once only.
    REQUIRE_THROWS_AS(r.Finish(5, 2), ParameterError);
  }
  {
    // Above: 37 asked for, the rest evaluated in batches on the threads.
    RandomSearchBeside r(problem, ObjectiveForm::kPeak, 9);
    wait_for(r, 3);
    const SearchResult a = r.Finish(37, 2);
    REQUIRE(a.evaluated_beside >= 3);
    same(a, 37);
  }
  {
    // At once (nothing beside yet, or a little), the rest on one thread.
    RandomSearchBeside r(problem, ObjectiveForm::kPeak, 9);
    const SearchResult a = r.Finish(20, 1);
    REQUIRE(a.evaluated_beside >= 0);
    same(a, 20);
  }
  {
    // Without it the count beside is -1 (timing.json leaves it out).
    REQUIRE(RandomSearch(problem, ObjectiveForm::kPeak, 0.0, 9, 3).evaluated_beside == -1);
  }
  RandomSearchBeside bad(problem, ObjectiveForm::kPeak, 9);
  REQUIRE_THROWS_AS(bad.Finish(0, 2), ParameterError);
}

TEST_CASE("RandomSearch and the screening on two threads find what they find on one",
          "[checks][worst_case]") {
  const Scenario s1 = MakeBuiltinScenario("S1");
  const VehicleWindowProblem problem(s1, ShortWindow());
  // 37 signals: batches of 16 and a partial one.
  const SearchResult one = RandomSearch(problem, ObjectiveForm::kPeak, 0.0, 9, 37, nullptr, 1);
  const SearchResult two = RandomSearch(problem, ObjectiveForm::kPeak, 0.0, 9, 37, nullptr, 2);
  REQUIRE(one.evaluations == 37);
  REQUIRE(two.evaluations == 37);
  REQUIRE(two.objective == one.objective);
  REQUIRE(two.worst == one.worst);
  SearchOptions options;
  options.budget_s = 0.0;
  options.starts = 3;
  options.max_iterations = 3;
  options.vertex_steps = 0;
  options.screening_samples = 21;
  options.threads = 1;
  const SearchResult a = SearchWithIpopt(problem, options);
  options.threads = 2;
  const SearchResult b = SearchWithIpopt(problem, options);
  REQUIRE(a.screened == 21);
  REQUIRE(b.screened == 21);
  REQUIRE(b.screened_best == a.screened_best);
  REQUIRE(b.objective == a.objective);
  REQUIRE(b.worst == a.worst);
}

}  // namespace
}  // namespace shoal::checks
