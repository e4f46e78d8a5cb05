// The worst-case search's sandwich against a leader's whole closed-loop certificate
// (CertificateInputs::kClosedLoop, checks/worst_case/sandwich.h, issue 15): the certificate for the
// signal's bound with nothing measured, when its claim covers the window, and a counterexample when
// a trajectory leaves its sets. On a one-straight mission with one band, so that the certificate
// takes a second or two; S1's whole mission is the CLI's (docs/worst-case.md).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "checks/closed_loop/plan.h"
#include "checks/worst_case/report.h"
#include "checks/worst_case/sandwich.h"
#include "checks/worst_case/vehicle_problem.h"
#include "core/common/validate.h"
#include "core/sim/scenario.h"
#include "proofs/certificate.h"
#include "proofs/closed_loop.h"
#include "proofs/checker/checker.h"
#include "proofs/recheck.h"
#include "tests/common/files.h"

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

WindowTrajectory ZeroSignal(const WindowProblem& problem) {
  return problem.Trajectory(Eigen::VectorXd::Zero(problem.num_parameters()));
}

TEST_CASE("Worst case: the closed-loop sandwich certifies the signal's bound, nothing measured",
          "[checks][worst_case][closed_loop]") {
  const Scenario s = OneStraight();
  WorstCaseRequest request;
  request.config = Window(100.0);
  request.search.starts = 1;
  request.search.max_iterations = 3;
  request.search.screening_samples = 4;
  request.search.vertex_steps = 0;
  request.compare_random = false;
  request.closed_loop_plan = OneBand();
  const WorstCaseReport report = RunWorstCase(s, request);
  const SandwichResult& r = report.sandwich;
  INFO(r.reason);
  REQUIRE(r.closed_loop.has_value());
  REQUIRE(r.certificate_verdict == "passed");
  REQUIRE(r.closed_loop->standing == "proved");
  REQUIRE_FALSE(r.closed_loop->screen_only);
  REQUIRE(r.available);
  // The signal's bound is the certificate's input: S1 has no current and an exact d estimate.
  REQUIRE(r.closed_loop->current == 0.0);
  REQUIRE(r.closed_loop->d_tilde == 1e-5);
  // By t = 100 s the run is deep in the straight's set, and stays.
  REQUIRE(r.closed_loop->start_level < 0.5);
  REQUIRE(r.closed_loop->max_level <= 1.0);
  REQUIRE(r.worst == report.objective);
  REQUIRE(r.ratio == report.objective / r.certified);
  REQUIRE(r.ratio < 1.0);
  REQUIRE_FALSE(r.counterexample);

  // The files: worst.json's sandwich and the certificate beside it, which rechecks.
  testing::TempDir dir("shoal_worst_case_closed_loop");
  WriteWorstCaseOutputs(report, dir / "out");
  const nlohmann::json j = nlohmann::json::parse(testing::ReadText(dir / "out/worst.json"));
  const nlohmann::json& c = j.at("sandwich").at("certificate");
  REQUIRE(c.at("proposition") == "closed-loop");
  REQUIRE(c.at("standing") == "proved");
  REQUIRE(c.at("file") == kClosedLoopCertificateFile);
  REQUIRE(c.at("d_tilde") == 1e-5);
  REQUIRE(c.at("bound_e_prime") == r.certified);
  REQUIRE(c.at("screen_only") == false);
  REQUIRE(j.at("sandwich").at("ratio") == r.ratio);
  const proofs::Certificate cert = proofs::ParseCertificateJson(
      testing::ReadText(dir / ("out/" + std::string(kClosedLoopCertificateFile))), "sandwich");
  REQUIRE(cert.inputs.at("bound.d_tilde").hi == 1e-5);
  REQUIRE(cert.conclusions.at("bound.e_prime").hi == r.certified);
  REQUIRE(proofs::RecheckCertificate(cert, "sandwich").ok);
  // The independent checker accepts it too, with the search's d~ as an input box.
  const checker::CheckResult independent = checker::CheckClosedLoopCertificate(
      testing::ReadText(dir / ("out/" + std::string(kClosedLoopCertificateFile))), 2);
  INFO((independent.failures.empty() ? std::string() : independent.failures.front()));
  REQUIRE(independent.ok);
  // It says what it was made from, and that its d~ bound is the search's.
  REQUIRE(cert.evidence.at("scenario") == s.name);
  REQUIRE(cert.evidence.at("worst_case.bound") == "1e-05");
  REQUIRE(cert.evidence.count("scenario_sha256") == 1);
  REQUIRE(cert.provenance.at("bound.d_tilde").detail.find("worst_case.bound 1e-05, norm") !=
          std::string::npos);
  REQUIRE(cert.standing() == proofs::Standing::kProved);

  // The comparison can fail: a trajectory that leaves the set, a worst value above the bound.
  const std::unique_ptr<WindowProblem> problem = MakeWindowProblem(s, request.config);
  const proofs::ClosedLoopInputs in = ClosedLoopSandwichInputs(*problem, OneBand());
  WindowTrajectory left = report.worst;
  left.e_prime[left.t.size() / 2] += Vector2<double>(0.0, 1.0);  // 1 m across the path
  const SandwichResult out = CompareWithClosedLoop(*problem, left, r.worst, in, cert);
  REQUIRE(out.available);
  REQUIRE(out.closed_loop->max_level > 1.0);
  REQUIRE(out.ratio < 1.0);  // the |e'| compared is the worst value given, still below
  REQUIRE(out.counterexample);
  const SandwichResult above =
      CompareWithClosedLoop(*problem, report.worst, 2.0 * r.certified, in, cert);
  REQUIRE(above.ratio == 2.0);
  REQUIRE(above.counterexample);
  // The bound compared is the visited mode's own, mode[0].bound.e_prime, not the union's; the
  // union's only where the file has no mode bound.
  proofs::Certificate loose = cert;
  loose.conclusions.at("bound.e_prime").hi = 10.0;
  REQUIRE(CompareWithClosedLoop(*problem, report.worst, r.worst, in, loose).certified ==
          cert.conclusions.at("mode[0].bound.e_prime").hi);
  loose.conclusions.erase("mode[0].bound.e_prime");
  REQUIRE(CompareWithClosedLoop(*problem, report.worst, r.worst, in, loose).certified == 10.0);
  // Across a switch: each mode's own bound while its segment lasts, and at the switch instant the
  // smaller of the two. Two straights as two modes (the second's bound set to 10 m): a window that
  // ends at the switch keeps the first's bound, one past it takes the second's.
  Scenario two = s;
  two.mission.segments = {SegmentSpec::Line(60.0), SegmentSpec::Line(140.0)};  // switch at 120 s
  proofs::ClosedLoopInputs in2 = in;
  in2.modes.push_back(in.modes[0]);
  in2.segments = {{0, 120.0}, {1, 280.0}};
  proofs::Certificate cert2 = cert;
  cert2.conclusions["mode[1].bound.e_prime"] = {0.0, 10.0};
  const double first = cert.conclusions.at("mode[0].bound.e_prime").hi;
  for (const auto& [start, horizon, expected] :
       {std::tuple{100.0, 20.0, first}, std::tuple{100.0, 25.0, 10.0}}) {
    WorstCaseConfig window = request.config;
    window.start = start;
    window.horizon = horizon;
    const std::unique_ptr<WindowProblem> across = MakeWindowProblem(two, window);
    const WindowTrajectory w = ZeroSignal(*across);
    INFO("window ends at " << w.t.back());
    REQUIRE(CompareWithClosedLoop(*across, w, 0.01, in2, cert2).certified == expected);
  }
  // The same comparison, for the search's own trajectory, is the report's.
  const SandwichResult same = CompareWithClosedLoop(*problem, report.worst, r.worst, in, cert);
  REQUIRE(same.ratio == r.ratio);
  REQUIRE(same.closed_loop->max_level == r.closed_loop->max_level);
}

TEST_CASE("Worst case: the closed-loop sandwich says why it is not available",
          "[checks][worst_case][closed_loop]") {
  const Scenario s = OneStraight();
  SECTION("the window starts outside the set (S1 starts 10 m off its target): nothing certified") {
    const std::unique_ptr<WindowProblem> problem = MakeWindowProblem(s, Window(0.0));
    const SandwichResult r =
        CalcClosedLoopSandwich(*problem, ZeroSignal(*problem), 10.0, 1, OneBand());
    INFO(r.reason);
    REQUIRE(r.certificate_verdict == "not made");
    REQUIRE_FALSE(r.available);
    REQUIRE_FALSE(r.counterexample);
    REQUIRE(r.closed_loop->start_level > 1.0);
    REQUIRE(r.closed_loop->certificate_json.empty());
    REQUIRE(r.reason.find("would not cover the window, so it was not made") != std::string::npos);
    REQUIRE(r.reason.find("outside segment 0's set") != std::string::npos);
  }
  SECTION("the window runs past the mission's end") {
    Scenario short_mission = s;
    short_mission.mission.segments = {SegmentSpec::Line(52.0)};  // 104 s
    const std::unique_ptr<WindowProblem> problem = MakeWindowProblem(short_mission, Window(100.0));
    const proofs::ClosedLoopInputs in = ClosedLoopSandwichInputs(*problem, OneBand());
    REQUIRE(in.segments.size() == 1);
    REQUIRE(in.segments[0].duration == 104.0);
    const ClosedLoopCoverage c = CheckClosedLoopCoverage(*problem, ZeroSignal(*problem), in);
    INFO(c.uncovered);
    REQUIRE(c.uncovered.find("after the mission (104 s)") != std::string::npos);
  }
  SECTION("a window across a switch needs the time to reach the inner set before it") {
    // Two straights (one mode, two segments): the switch at 120 s.
    Scenario two = s;
    two.mission.segments = {SegmentSpec::Line(60.0), SegmentSpec::Line(140.0)};
    ClosedLoopPlanOptions deep = OneBand();
    deep.levels = {1e-12, 0.02};  // an inner set far below the start's level
    const std::unique_ptr<WindowProblem> across = MakeWindowProblem(two, Window(115.0));
    const WindowTrajectory w = ZeroSignal(*across);
    const proofs::ClosedLoopInputs in = ClosedLoopSandwichInputs(*across, deep);
    REQUIRE(in.segments.size() == 2);
    const ClosedLoopCoverage c = CheckClosedLoopCoverage(*across, w, in);
    INFO(c.uncovered << ", start level " << c.start_level);
    REQUIRE(c.start_level * 0.02 > 1e-12);  // above the inner level, inside the set
    REQUIRE(c.start_level < 1.0);
    REQUIRE(c.uncovered.find("the inner set may take") != std::string::npos);
    REQUIRE(c.uncovered.find("has 5 s left before the window's switch") != std::string::npos);
    // The same start with the inner set above its level needs no time: covered.
    const proofs::ClosedLoopInputs shallow = ClosedLoopSandwichInputs(*across, OneBand());
    REQUIRE(c.start_level * 0.02 < 0.012);
    REQUIRE(CheckClosedLoopCoverage(*across, w, shallow).uncovered.empty());
    // And a window that ends before the switch needs no entry at all.
    const std::unique_ptr<WindowProblem> before = MakeWindowProblem(two, Window(100.0));
    REQUIRE(CheckClosedLoopCoverage(*before, ZeroSignal(*before),
                                    ClosedLoopSandwichInputs(*before, deep))
                .uncovered.empty());
  }
  SECTION("the certificate does not pass for a bound far past the plan's room") {
    WorstCaseConfig config = Window(100.0);
    config.bound = 0.05;
    const std::unique_ptr<WindowProblem> problem = MakeWindowProblem(s, config);
    ClosedLoopPlanOptions o = OneBand();
    o.max_boxes = 2000;
    const SandwichResult r = CalcClosedLoopSandwich(*problem, ZeroSignal(*problem), 0.1, 1, o);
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
    REQUIRE(r.closed_loop->screen_only);
    REQUIRE(r.closed_loop->certificate_json.empty());
  }
  SECTION("the screen is the first segment's innermost band") {
    const std::unique_ptr<WindowProblem> problem = MakeWindowProblem(s, Window(100.0));
    proofs::ClosedLoopInputs in = ClosedLoopSandwichInputs(*problem, OneBand());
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

TEST_CASE("Worst case: the closed-loop certificate's inputs are the plan's plus the signal's bound",
          "[checks][worst_case][closed_loop]") {
  const Scenario s = OneStraight();
  const auto inputs = [](const Scenario& scenario, const WorstCaseConfig& c) {
    return ClosedLoopSandwichInputs(*MakeWindowProblem(scenario, c), OneBand());
  };
  WorstCaseConfig c = Window(100.0);
  c.bound = 0.001;
  proofs::ClosedLoopInputs in = inputs(s, c);  // estimate error, exact d: d~ only
  REQUIRE(in.current == 0.0);
  REQUIRE(in.d_tilde == 0.001);
  c.signal = PerturbationSchedule::Kind::kCurrent;  // a current it does not know: both
  in = inputs(s, c);
  REQUIRE(in.current == 0.001);
  REQUIRE(in.d_tilde == 0.001);
  c.bound_kind = BoundKind::kBox;  // |value_x|, |value_y| <= B: the norm up to sqrt(2) B
  in = inputs(s, c);
  REQUIRE(in.current == 0.001 * std::sqrt(2.0));
  REQUIRE(in.d_tilde == 0.001 * std::sqrt(2.0));
  // A target-velocity d source in a current of 0.1 m/s carries |Vc| in d~ already.
  Scenario drift = s;
  drift.current_I = Vector2<double>(0.1, 0.0);
  drift.vehicles[0].disturbance = DisturbanceSource::kTargetVelocity;
  c = Window(100.0);
  c.bound = 0.001;
  in = inputs(drift, c);
  REQUIRE(in.current == 0.1);
  REQUIRE(in.d_tilde == 0.1 + 0.001);
}

TEST_CASE("Worst case: a closed-loop certificate is refused where it cannot apply",
          "[checks][worst_case][closed_loop]") {
  const Scenario s = OneStraight();
  const auto refused = [&](const Scenario& scenario, const WorstCaseConfig& c,
                           const std::string& message) {
    try {
      ValidateWorstCaseConfig(scenario, c);
    } catch (const ParameterError& e) {
      INFO(e.what());
      REQUIRE(std::string(e.what()).find(message) != std::string::npos);
      return true;
    }
    return false;
  };
  WorstCaseConfig c = Window(100.0);
  ValidateWorstCaseConfig(s, c);  // the window above is accepted
  c.objective = WorstCaseObjective::kLyapunovMargin;
  REQUIRE(refused(s, c, "worst_case.objective = lyapunov-margin: must be peak or final"));
  c = Window(100.0);
  c.manoeuvre = {0.05, 0.01};
  REQUIRE(refused(s, c, "worst_case.manoeuvre = enabled: is not covered with certificate"));
  c = Window(0.0);
  c.initial_box = {1.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  REQUIRE(refused(s, c, "worst_case.initial_box = nonzero: is not covered with certificate"));
  // A follower (S2's): its target is another vehicle.
  c = Window(70.0);
  c.vehicle = "follower1";
  c.signal = PerturbationSchedule::Kind::kCurrent;
  REQUIRE(refused(MakeBuiltinScenario("S2"), c,
                  "worst_case.vehicle = \"follower1\": must be a "
                  "mission leader with certificate = closed-loop"));
  // The planner's own refusals, which the search itself would accept: no d estimate at all.
  Scenario blind = s;
  blind.vehicles[0].disturbance = DisturbanceSource::kZero;
  WorstCaseConfig measured = Window(100.0);
  measured.certificate = CertificateInputs::kMeasured;
  ValidateWorstCaseConfig(blind, measured);
  REQUIRE(refused(blind, Window(100.0), "vehicles[0].controller.disturbance = zero"));
}

}  // namespace
}  // namespace shoal::checks
