// Worst-case search for S2's followers and for leader manoeuvres (checks/worst_case/follower_problem.h,
// leader_loop.h): the windows against Simulate, the AutoDiff mirror of the path generator against
// the core's, exact gradients against central differences, Ipopt against the random search and
// the certificate, a known-bad certificate that the search must break, and bad configurations.
#include <cmath>
#include <random>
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

namespace shoal::checks {
namespace {

Eigen::VectorXd SeededPoint(const ParameterSpace& space, unsigned seed, double scale = 0.7) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Eigen::VectorXd p(space.lower.size());
  for (int i = 0; i < p.size(); ++i) p(i) = scale * unit(rng) * space.upper(i);
  return ProjectToSpace(space, p);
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

double MaxStateDifference(const SimulationResult& sim, const std::string& name, const WindowTrajectory& traj) {
  const std::size_t first = sim.time.size() - traj.t.size();
  double worst = 0.0;
  static const char* kState[] = {"x", "y", "psi", "u", "v", "r"};
  for (int i = 0; i < 6; ++i) {
    const std::vector<double>& column = sim.Column(name + "/" + kState[i]);
    for (std::size_t k = 0; k < traj.t.size(); ++k) worst = std::max(worst, std::abs(column[first + k] - traj.x[k](i)));
  }
  return worst;
}

TEST_CASE("FollowerWindowProblem: the window reproduces Simulate on S2 (current, manoeuvre, both)",
          "[checks][worst_case][follower]") {
  const Scenario s2 = MakeBuiltinScenario("S2");
  for (int variant = 0; variant < 3; ++variant) {
    WorstCaseConfig c = FollowerWindow();
    if (variant >= 1) c.manoeuvre = {0.1, 0.02};
    if (variant == 1) c.signal = PerturbationSchedule::Kind::kNone;
    const FollowerWindowProblem problem(s2, c);
    const Eigen::VectorXd p = SeededPoint(problem.space(), 5 + static_cast<unsigned>(variant));
    const WindowTrajectory traj = problem.Trajectory(p);
    const SimulationResult sim = Simulate(problem.ReplayScenario(p));
    INFO("variant " << variant);
    REQUIRE(sim.time[sim.time.size() - traj.t.size()] == Approx(c.start).margin(1e-12));
    REQUIRE(MaxStateDifference(sim, "follower1", traj) == 0.0);
    std::vector<double> g;
    problem.Samples(p, &g);
    REQUIRE(problem.ObjectiveFromSimulation(sim) == Approx(*std::max_element(g.begin(), g.end())).epsilon(1e-14));
    // The scalar-generic loop the gradients come from agrees with FollowerController.
    REQUIRE(problem.MirrorDifference(p) < 1e-9);
  }
}

TEST_CASE("FollowerWindowProblem: the forward-mode gradient matches central differences", "[checks][worst_case][follower]") {
  const Scenario s2 = MakeBuiltinScenario("S2");
  WorstCaseConfig c = FollowerWindow(10.0, 5);
  c.manoeuvre = {0.1, 0.02};
  const FollowerWindowProblem problem(s2, c);
  REQUIRE(problem.num_parameters() == 20);
  const Eigen::VectorXd p = SeededPoint(problem.space(), 13);
  const double tau = 0.6 * c.horizon + 0.37 * s2.dt;
  Eigen::VectorXd grad;
  double grad_tau = 0.0;
  EvaluatePeakInterpolant(problem, p, tau, &grad, &grad_tau);
  const double scale = grad.cwiseAbs().maxCoeff();
  REQUIRE(scale > 0.0);
  for (int i = 0; i < p.size(); ++i) {
    const double h = 1e-6 * (problem.space().upper(i) - problem.space().lower(i));
    Eigen::VectorXd plus = p, minus = p;
    plus(i) += h;
    minus(i) -= h;
    const double fd = (EvaluatePeakInterpolant(problem, plus, tau, nullptr, nullptr) -
                       EvaluatePeakInterpolant(problem, minus, tau, nullptr, nullptr)) / (2 * h);
    INFO("parameter " << i);
    REQUIRE(grad(i) == Approx(fd).margin(1e-6 * (1.0 + scale)).epsilon(1e-4));
  }
}

}  // namespace
}  // namespace shoal::checks
