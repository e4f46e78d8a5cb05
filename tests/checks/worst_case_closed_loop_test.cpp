// The worst-case search's sandwich against a leader's whole closed-loop certificate
// (CertificateInputs::kClosedLoop, checks/worst_case/sandwich.h, issue 15): the certificate for the
// signal's bound with nothing measured, when it covers the window, and a counterexample when a
// trajectory leaves its sets. On a one-straight mission with one band, so that the certificate
// takes seconds; S1's whole mission is the CLI's (docs/worst-case.md).
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "checks/closed_loop/plan.h"
#include "checks/worst_case/report.h"
#include "checks/worst_case/sandwich.h"
#include "checks/worst_case/vehicle_problem.h"
#include "core/common/validate.h"
#include "core/sim/scenario.h"
#include "proofs/certificate.h"
#include "proofs/closed_loop.h"
#include "proofs/recheck.h"

namespace shoal::checks {
namespace {

// S1's leader on one straight of 200 m (400 s at 0.5 m/s): one mode, no switch.
Scenario OneStraight() {
  Scenario s = MakeBuiltinScenario("S1");
  s.mission.segments = {SegmentSpec::Line(200.0)};
  s.duration = 150.0;
  return s;
}

// One band [0.012, 0.02] of the straight's V: a few thousand boxes.
ClosedLoopPlanOptions OneBand() {
  ClosedLoopPlanOptions o;
  o.levels = {0.012, 0.02};
  return o;
}

WorstCaseConfig Window(double start) {
  WorstCaseConfig c;
  c.start = start;
  c.horizon = 10.0;
  c.intervals = 5;
  c.bound = 1e-5;
  c.certificate = CertificateInputs::kClosedLoop;
  return c;
}

// The one-straight, one-band certificate for Window's bound, made once for the cases below.
struct Certified {
  proofs::ClosedLoopInputs inputs;
  proofs::Certificate certificate;
};
const Certified& OneStraightCertificate() {
  static const Certified c = [] {
    const std::unique_ptr<WindowProblem> problem = MakeWindowProblem(OneStraight(), Window(100.0));
    Certified out;
    out.inputs = ClosedLoopSandwichInputs(*problem, OneBand());
    out.certificate = proofs::CertifyClosedLoop(out.inputs);
    return out;
  }();
  return c;
}

TEST_CASE("Worst case: the closed-loop sandwich certifies the signal's bound, nothing measured",
          "[checks][worst_case][closed_loop]") {
  const Scenario s = OneStraight();
  const std::unique_ptr<WindowProblem> problem = MakeWindowProblem(s, Window(100.0));
  Eigen::VectorXd p = Eigen::VectorXd::Zero(problem->num_parameters());
  for (int i = 0; i < p.size(); i += 2) p(i) = 1e-5;  // a signal at its bound, along North
  const WindowTrajectory w = problem->Trajectory(p);
  double peak = 0.0;
  for (double e : w.e_prime_norm) peak = std::max(peak, e);
  const Certified& c = OneStraightCertificate();
  // The signal's bound is the certificate's input: S1 has no current and an exact d estimate.
  REQUIRE(c.inputs.current == 0.0);
  REQUIRE(c.inputs.d_tilde == 1e-5);
  const SandwichResult r = CompareWithClosedLoop(*problem, w, peak, c.inputs, c.certificate);
  INFO(r.reason);
  REQUIRE(r.closed_loop.has_value());
  REQUIRE(r.certificate_verdict == "passed");
  REQUIRE(r.closed_loop->standing == "proved");
  REQUIRE(r.available);
  REQUIRE(r.closed_loop->d_tilde == 1e-5);
  // By t = 100 s the run is deep in the straight's set, and stays: the worst trajectory's V.
  REQUIRE(r.closed_loop->start_level < 1.0);
  REQUIRE(r.closed_loop->max_level <= 1.0);
  REQUIRE(r.closed_loop->max_level >= r.closed_loop->start_level);
  REQUIRE(r.worst == peak);
  REQUIRE(r.certified == c.certificate.conclusions.at("bound.e_prime").hi);
  REQUIRE(r.ratio == peak / r.certified);
  REQUIRE(r.ratio < 1.0);
  REQUIRE_FALSE(r.counterexample);
  // The file is the certificate, and rechecks (recheck reruns the band's search).
  const proofs::Certificate read =
      proofs::ParseCertificateJson(r.closed_loop->certificate_json, "sandwich");
  REQUIRE(read.inputs.at("bound.d_tilde").hi == 1e-5);
  REQUIRE(proofs::RecheckCertificate(read, "sandwich").ok);

  // The comparison can fail: a trajectory that leaves the set, a worst value above the bound.
  WindowTrajectory left = w;
  left.e_prime[left.t.size() / 2] += Vector2<double>(0.0, 1.0);  // 1 m across the path
  const SandwichResult out = CompareWithClosedLoop(*problem, left, peak, c.inputs, c.certificate);
  REQUIRE(out.available);
  REQUIRE(out.closed_loop->max_level > 1.0);
  REQUIRE(out.ratio < 1.0);  // the |e'| compared is the worst value given, still below
  REQUIRE(out.counterexample);
  const SandwichResult above =
      CompareWithClosedLoop(*problem, w, 2.0 * r.certified, c.inputs, c.certificate);
  REQUIRE(above.ratio == 2.0);
  REQUIRE(above.counterexample);
}

TEST_CASE("Worst case: the closed-loop sandwich says why it is not available",
          "[checks][worst_case][closed_loop]") {
  const Scenario s = OneStraight();
  const Certified& c = OneStraightCertificate();
  SECTION("the window starts outside the set (S1 starts 10 m off its target)") {
    const std::unique_ptr<WindowProblem> problem = MakeWindowProblem(s, Window(0.0));
    const WindowTrajectory w =
        problem->Trajectory(Eigen::VectorXd::Zero(problem->num_parameters()));
    const SandwichResult r = CompareWithClosedLoop(*problem, w, 10.0, c.inputs, c.certificate);
    INFO(r.reason);
    REQUIRE(r.certificate_verdict == "passed");
    REQUIRE_FALSE(r.available);
    REQUIRE_FALSE(r.counterexample);
    REQUIRE(r.closed_loop->start_level > 1.0);
    REQUIRE(r.reason.find("does not cover the window") != std::string::npos);
    REQUIRE(r.reason.find("outside segment 0's set") != std::string::npos);
  }
  SECTION("the window runs past the mission's end") {
    Scenario short_mission = s;
    short_mission.mission.segments = {SegmentSpec::Line(52.0)};  // 104 s
    const std::unique_ptr<WindowProblem> problem = MakeWindowProblem(short_mission, Window(100.0));
    const WindowTrajectory w =
        problem->Trajectory(Eigen::VectorXd::Zero(problem->num_parameters()));
    // The same band; the plan's one segment now lasts 104 s.
    const proofs::ClosedLoopInputs in = ClosedLoopSandwichInputs(*problem, OneBand());
    REQUIRE(in.segments.size() == 1);
    REQUIRE(in.segments[0].duration == 104.0);
    const SandwichResult r = CompareWithClosedLoop(*problem, w, 0.1, in, c.certificate);
    INFO(r.reason);
    REQUIRE_FALSE(r.available);
    REQUIRE(r.reason.find("after the mission (104 s)") != std::string::npos);
  }
  SECTION("the certificate does not pass for a bound far past the plan's room") {
    WorstCaseConfig config = Window(100.0);
    config.bound = 0.05;
    const std::unique_ptr<WindowProblem> problem = MakeWindowProblem(s, config);
    const WindowTrajectory w =
        problem->Trajectory(Eigen::VectorXd::Zero(problem->num_parameters()));
    ClosedLoopPlanOptions o = OneBand();
    o.max_boxes = 2000;
    const SandwichResult r = CalcClosedLoopSandwich(*problem, w, 0.1, 1, o);
    INFO(r.reason);
    REQUIRE(r.certificate_verdict != "passed");
    REQUIRE_FALSE(r.available);
    REQUIRE_FALSE(r.counterexample);
    REQUIRE(r.reason.find("did not pass") != std::string::npos);
    REQUIRE(r.reason.find("mode[0].band[0].decrease_bnb") != std::string::npos);
    REQUIRE(r.closed_loop->d_tilde == 0.05);
    // The screen stopped it: its one band within the budget, and no file.
    REQUIRE(
        r.reason.find("the screen (the first segment's band [0.012, 0.02] within 2000 boxes)") !=
        std::string::npos);
    REQUIRE(r.closed_loop->certificate_json.empty());
  }
  SECTION("the screen is the first segment's innermost band") {
    proofs::ClosedLoopInputs in = c.inputs;
    in.modes.push_back(in.modes[0]);
    in.modes[1].curvature = 0.1;
    in.modes[1].levels = {0.01, 0.05, 0.1};
    in.modes[1].rates = {0.02, 0.03};
    in.segments = {{1, 62.8}, {0, 80.0}};
    const proofs::ClosedLoopInputs screen = ClosedLoopScreenInputs(in);
    REQUIRE(screen.modes.size() == 1);
    REQUIRE(screen.modes[0].curvature == 0.1);
    REQUIRE(screen.modes[0].levels == std::vector<double>{0.01, 0.05});
    REQUIRE(screen.modes[0].rates == std::vector<double>{0.02});
    REQUIRE(screen.segments.size() == 1);
    REQUIRE(screen.segments[0].mode == 0);
    REQUIRE(screen.segments[0].duration == 62.8);
    REQUIRE(screen.max_boxes == kClosedLoopScreenBoxes);
    in.max_boxes = 1000;
    REQUIRE(ClosedLoopScreenInputs(in).max_boxes == 1000);
  }
}

TEST_CASE("Worst case: a closed-loop certificate is refused where it cannot apply",
          "[checks][worst_case][closed_loop]") {
  const Scenario s = OneStraight();
  const auto refused = [&](const WorstCaseConfig& c, const std::string& field) {
    try {
      ValidateWorstCaseConfig(s, c);
    } catch (const ParameterError& e) {
      INFO(e.what());
      REQUIRE(std::string(e.what()).find(field) != std::string::npos);
      REQUIRE(std::string(e.what()).find("closed-loop") != std::string::npos);
      return true;
    }
    return false;
  };
  WorstCaseConfig c = Window(100.0);
  ValidateWorstCaseConfig(s, c);  // the window above is accepted
  c.objective = WorstCaseObjective::kLyapunovMargin;
  REQUIRE(refused(c, "worst_case.objective"));
  c = Window(100.0);
  c.manoeuvre = {0.05, 0.01};
  REQUIRE(refused(c, "worst_case.manoeuvre"));
  c = Window(0.0);
  c.initial_box = {1.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  REQUIRE(refused(c, "worst_case.initial_box"));
  // A follower (S2's): its target is another vehicle.
  const Scenario s2 = MakeBuiltinScenario("S2");
  c = Window(70.0);
  c.vehicle = "follower1";
  c.signal = PerturbationSchedule::Kind::kCurrent;
  REQUIRE_THROWS_WITH(ValidateWorstCaseConfig(s2, c),
                      Catch::Contains("worst_case.vehicle") && Catch::Contains("closed-loop"));
  // The plan's own refusals: a sampled outer loop.
  Scenario sampled = s;
  sampled.vehicles[0].control_rate = 5.0;
  REQUIRE_THROWS_WITH(ValidateWorstCaseConfig(sampled, Window(100.0)),
                      Catch::Contains("controller.rate"));
}

}  // namespace
}  // namespace shoal::checks
