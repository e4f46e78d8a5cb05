// A sampled outer-inner law (controller.rate, controller.inner_rate): (4.11) sampled and held at
// its rate, the inner loop (4.22) continuous or at its own rate (docs/scenario-files.md,
// docs/sampled.md). Before, `rate > 0` on an outer-inner vehicle silently ran (6.2)-(6.5).
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "checks/monitors/monitors.h"
#include "checks/sampled/period_map.h"
#include "core/common/validate.h"
#include "core/sim/simulation.h"

namespace shoal {
namespace {

Scenario S1At(double rate, double inner_rate = 0.0, double duration = 0.0) {
  Scenario s = MakeBuiltinScenario("S1");
  s.vehicles[0].control_rate = rate;
  s.vehicles[0].inner_rate = inner_rate;
  if (duration > 0.0) s.duration = duration;
  return s;
}

// max over the rows of |p_a - p_b| (m), both runs on the same time grid.
double MaxPositionGap(const SimulationResult& a, const SimulationResult& b) {
  REQUIRE(a.time.size() == b.time.size());
  const std::vector<double>& xa = a.Column("medusa/x");
  const std::vector<double>& ya = a.Column("medusa/y");
  const std::vector<double>& xb = b.Column("medusa/x");
  const std::vector<double>& yb = b.Column("medusa/y");
  double out = 0.0;
  for (std::size_t k = 0; k < a.time.size(); ++k)
    out = std::max(out, std::hypot(xa[k] - xb[k], ya[k] - yb[k]));
  return out;
}

TEST_CASE("Sampled: rate on an outer-inner leader runs (4.11) sampled, not the heading-surge law",
          "[core][sim][sampled]") {
  const Scenario sampled = S1At(20.0);
  Scenario heading = MakeBuiltinScenario("S1");
  heading.vehicles[0].controller = ControllerKind::kHeadingSurge;
  heading.vehicles[0].control_rate = 20.0;
  const SimulationResult a = Simulate(sampled);
  const SimulationResult b = Simulate(heading);
  REQUIRE(a.time.size() == b.time.size());
  // Not the same trajectory (it was bit-identical before): metres apart, not rounding.
  REQUIRE(MaxPositionGap(a, b) > 0.1);
  // The heading-surge law logs its psi_d; (4.11) logs the heading itself.
  REQUIRE(a.Column("medusa/psi_d") == a.Column("medusa/psi"));
  REQUIRE(b.Column("medusa/psi_d") != b.Column("medusa/psi"));
  // Labelled as what it is.
  REQUIRE(a.vehicles[0].controller == "outer-inner");
  REQUIRE(a.vehicles[0].outer_loop == "(4.11) sampled at 20 Hz, zero-order hold");
  REQUIRE(a.vehicles[0].inner_loop == "(4.22) continuous, on the held u_d, r_d");
  REQUIRE(b.vehicles[0].outer_loop == "(6.2)-(6.5) at 20 Hz, zero-order hold");
  REQUIRE(Simulate(MakeBuiltinScenario("S1")).vehicles[0].outer_loop == "(4.11) continuous");
  REQUIRE(Simulate(S1At(20.0, 100.0, 10.0)).vehicles[0].inner_loop ==
          "(4.22) sampled at 100 Hz, zero-order hold");
}

TEST_CASE("Sampled: u_d and r_d are held between the outer ticks, u_tilde is against the law now",
          "[core][sim][sampled]") {
  Scenario s = S1At(10.0, 0.0, 30.0);
  s.output_rate = 100.0;  // every integration step: ten rows per outer period
  const SimulationResult r = Simulate(s);
  const std::vector<double>& u = r.Column("medusa/u");
  const std::vector<double>& u_d = r.Column("medusa/u_d");
  const std::vector<double>& r_d = r.Column("medusa/r_d");
  const std::vector<double>& u_tilde = r.Column("medusa/u_tilde");
  long held_rows = 0, differing_rows = 0;
  for (std::size_t k = 0; k < r.time.size(); ++k) {
    const bool tick = k % 10 == 0;
    if (!tick) {
      // Held from the last tick.
      REQUIRE(u_d[k] == u_d[k - 1]);
      REQUIRE(r_d[k] == r_d[k - 1]);
      ++held_rows;
      if (u_tilde[k] != u[k] - u_d[k]) ++differing_rows;
    } else {
      // At a tick the held command is the law now.
      REQUIRE(u_tilde[k] == u[k] - u_d[k]);
    }
  }
  REQUIRE(held_rows > 2000);
  REQUIRE(differing_rows > held_rows / 2);
}

TEST_CASE("Sampled: a sampled inner loop holds its torques between its own ticks",
          "[core][sim][sampled]") {
  Scenario s = S1At(25.0, 50.0, 20.0);
  s.output_rate = 100.0;
  const SimulationResult r = Simulate(s);
  const std::vector<double>& tau_r = r.Column("medusa/tau_r");
  for (std::size_t k = 1; k < r.time.size(); ++k) {
    if (k % 2 != 0) REQUIRE(tau_r[k] == tau_r[k - 1]);
  }
  // With the inner loop continuous the torque moves at every step.
  const SimulationResult c = Simulate([&] {
    Scenario x = s;
    x.vehicles[0].inner_rate = 0.0;
    return x;
  }());
  const std::vector<double>& tau_c = c.Column("medusa/tau_r");
  long moved = 0;
  for (std::size_t k = 1; k < c.time.size(); ++k) moved += tau_c[k] != tau_c[k - 1] ? 1 : 0;
  REQUIRE(moved > static_cast<long>(c.time.size()) * 9 / 10);
}

TEST_CASE("Sampled: the sampled law converges to the continuous one at first order in h",
          "[core][sim][sampled]") {
  // The zero-order hold delays the command by h/2 on average: the gap to the continuous
  // trajectory is O(h). Measured on S1's first 100 s (two straights and a turn).
  const SimulationResult continuous = Simulate(S1At(0.0, 0.0, 100.0));
  const double rates[] = {12.5, 25.0, 50.0, 100.0};  // h = 8, 4, 2, 1 integration steps
  std::vector<double> gaps;
  for (double f : rates) gaps.push_back(MaxPositionGap(Simulate(S1At(f, 0.0, 100.0)), continuous));
  for (std::size_t i = 0; i + 1 < gaps.size(); ++i) {
    const double order = std::log2(gaps[i] / gaps[i + 1]);
    INFO("h = " << 1.0 / rates[i] << " s: gap " << gaps[i] << " m, next " << gaps[i + 1]
                << " m, order " << order);
    REQUIRE(order > 0.8);
    REQUIRE(order < 1.2);
  }
  REQUIRE(gaps.back() > 0.0);
}

TEST_CASE("Sampled: the monitors judge the sampled law, the hold's error inside w",
          "[checks][monitors][sampled]") {
  Scenario s = S1At(20.0, 0.0, 100.0);
  s.output_rate = 100.0;
  const SimulationResult r = Simulate(s);
  const checks::MonitorReport report = checks::RunMonitors(s, r);
  REQUIRE(report.vehicles.size() == 1);
  const checks::VehicleMonitor& m = report.vehicles[0];
  REQUIRE(m.applicable);
  REQUIRE(m.sampled_outer_rate == 20.0);
  REQUIRE(m.max_hold_error > 0.0);
  // The same mission continuous: no hold.
  const Scenario c = S1At(0.0, 0.0, 100.0);
  const checks::VehicleMonitor mc = checks::RunMonitors(c, Simulate(c)).vehicles[0];
  REQUIRE(mc.applicable);
  REQUIRE(mc.sampled_outer_rate == 0.0);
  REQUIRE(mc.max_hold_error == 0.0);
}

TEST_CASE("Sampled: rate and inner_rate that cannot be run are refused, naming the field",
          "[core][sim][sampled]") {
  auto refused = [](const Scenario& s, const std::string& text) {
    INFO(text);
    REQUIRE_THROWS_WITH(ValidateScenario(s), Catch::Contains(text));
  };
  refused(S1At(30.0),
          "vehicles[0].controller.rate = 30: its period must be a whole multiple of dt");
  refused(
      S1At(0.0, 50.0),
      "vehicles[0].controller.inner_rate = 50: a sampled inner loop needs a sampled outer loop");
  refused(S1At(10.0, 30.0),
          "vehicles[0].controller.inner_rate = 30: its period must be a whole multiple of dt");
  refused(S1At(20.0, 25.0),
          "vehicles[0].controller.inner_rate = 25: must be a whole multiple of rate = 20 Hz");
  refused(S1At(20.0, 10.0),
          "vehicles[0].controller.inner_rate = 10: must be a whole multiple of rate = 20 Hz");
  refused(S1At(10.0, -1.0), "vehicles[0].controller.inner_rate");
  Scenario h = S1At(10.0, 50.0);
  h.vehicles[0].controller = ControllerKind::kHeadingSurge;
  refused(h,
          "vehicles[0].controller.inner_rate = 50: the heading-surge PID runs at the controller's "
          "rate");
  REQUIRE_NOTHROW(ValidateScenario(S1At(10.0, 100.0)));
  REQUIRE_NOTHROW(ValidateScenario(S1At(10.0, 10.0)));
}

}  // namespace
}  // namespace shoal

namespace shoal {
namespace {

// The continuous S1 run's state at t (every step logged).
VehicleState<double> S1StateAt(const SimulationResult& r, double t) {
  const std::size_t k = static_cast<std::size_t>(std::lround(t / r.dt));
  VehicleState<double> x;
  int i = 0;
  for (const char* s : {"x", "y", "psi", "u", "v", "r"})
    x(i++) = r.Column(std::string("medusa/") + s)[k];
  return x;
}

// The linearised one-period map about S1's settled straight (t = 70 s) and turn (t = 130 s):
// the heading mode of (4.11) + (4.22) (about -0.72 +- 6i rad/s, damping about 0.12) loses its
// damping to the hold's delay at h = 2 |delta| / |d| (docs/sampled.md).
TEST_CASE("Sampled: the linearised period map loses stability at h = 2 |delta| / |d|",
          "[checks][sampled]") {
  for (double delta : {-0.01, -0.02, -0.05}) {
    Scenario s = MakeBuiltinScenario("S1");
    s.output_rate = 100.0;
    s.vehicles[0].outer.delta = delta;
    const SimulationResult r = Simulate(s);
    const Mission mission(s.mission);
    const double predicted = 2.0 * std::abs(delta) / s.mission.speed;
    for (double t : {70.0, 130.0}) {
      const VehicleState<double> x = S1StateAt(r, t);
      const double h_c =
          checks::FindCriticalPeriod(s.vehicles[0], mission, s.current_I, t, x, 0.2 * predicted,
                                     3.0 * predicted, 0.1 * predicted);
      INFO("delta " << delta << ", t " << t << ": critical period " << h_c
                    << " s, 2|delta|/|d| = " << predicted);
      REQUIRE(std::abs(h_c / predicted - 1.0) < 0.05);
      // Either side of it: a stable and an unstable oscillatory mode near 6 rad/s.
      const checks::PeriodMapLinearisation below =
          checks::LinearisePeriodMap(s.vehicles[0], mission, s.current_I, t, x, 0.9 * h_c);
      const checks::PeriodMapLinearisation above =
          checks::LinearisePeriodMap(s.vehicles[0], mission, s.current_I, t, x, 1.1 * h_c);
      REQUIRE(below.spectral_radius < 1.0);
      REQUIRE(above.spectral_radius > 1.0);
      // The heading mode: yaw-rate lag a = (k_r - N_r) / (Iz - N_rdot) of (4.22) closed through the
      // heading gain |d| / |delta| of R(psi)^T d_hat in (4.11): omega = sqrt(a |d| / |delta|).
      const MedusaParameters<double>& m = *s.vehicles[0].model.medusa();
      const double a = (s.vehicles[0].inner.k_r - m.N_r) / (m.Iz - m.N_rdot);
      const double omega = std::sqrt(a * s.mission.speed / std::abs(delta));
      REQUIRE(std::abs(std::abs(above.dominant_rate.imag()) / omega - 1.0) < 0.1);
      REQUIRE(above.residual < 1e-3);
    }
  }
}

TEST_CASE("Sampled: the simulation agrees with the linearised critical period", "[sim][sampled]") {
  // S1 (delta = -0.02 m, 0.5 m/s): h_c = 0.08 s. At 20 Hz the sampled law keeps the continuous
  // law's 0.18 m in the turns; at 10 Hz it loses the track in the first turn.
  auto worst_after_first_straight = [](const Scenario& s) {
    const SimulationResult r = Simulate(s);
    REQUIRE_FALSE(r.diverged);
    double worst = 0.0;
    for (const SegmentSummary& seg : r.vehicles[0].segments) {
      if (seg.segment > 0) worst = std::max(worst, seg.max_e);
    }
    return worst;
  };
  REQUIRE(worst_after_first_straight(S1At(20.0)) < 0.2);
  REQUIRE(worst_after_first_straight(S1At(10.0)) > 5.0);
  // The rule's remedy: |delta| = 0.1 m puts h_c near 0.4 s, and the MEDUSAs' 5 Hz holds.
  Scenario far = S1At(5.0);
  far.vehicles[0].outer.delta = -0.1;
  REQUIRE(worst_after_first_straight(far) < 0.5);
  Scenario near = S1At(5.0);
  near.vehicles[0].outer.delta = -0.02;
  REQUIRE(worst_after_first_straight(near) > 5.0);
}

TEST_CASE("Sampled: LinearisePeriodMap refuses what it cannot linearise", "[checks][sampled]") {
  const Scenario s = MakeBuiltinScenario("S1");
  const Mission mission(s.mission);
  const VehicleState<double> x = s.vehicles[0].initial;
  REQUIRE_THROWS_WITH(checks::LinearisePeriodMap(s.vehicles[0], mission, s.current_I, 0.0, x, 0.0),
                      Catch::Contains("period = 0: must be finite and > 0 s"));
  REQUIRE_THROWS_WITH(
      checks::LinearisePeriodMap(s.vehicles[0], mission, s.current_I, 0.0, x, 0.1, 0),
      Catch::Contains("substeps = 0"));
  REQUIRE_THROWS_WITH(checks::LinearisePeriodMap(s.vehicles[0], mission, s.current_I, NAN, x, 0.1),
                      Catch::Contains("t_eq = nan"));
  VehicleState<double> bad = x;
  bad(2) = INFINITY;
  REQUIRE_THROWS_WITH(
      checks::LinearisePeriodMap(s.vehicles[0], mission, s.current_I, 0.0, bad, 0.1),
      Catch::Contains("x_eq[2] = inf"));
  REQUIRE_THROWS_WITH(
      checks::FindCriticalPeriod(s.vehicles[0], mission, s.current_I, 0.0, x, 0.01, 0.3, 0.0),
      Catch::Contains("step = 0: must be finite and > 0 s"));
  REQUIRE_THROWS_WITH(
      checks::FindCriticalPeriod(s.vehicles[0], mission, s.current_I, 0.0, x, 0.01, 0.005, 0.01),
      Catch::Contains("h_max = 0.005: must be finite and >= h_min = 0.01 s"));
  REQUIRE_THROWS_WITH(
      checks::FindCriticalPeriod(s.vehicles[0], mission, s.current_I, 0.0, x, -1.0, 0.3, 0.01),
      Catch::Contains("h_min = -1"));
  REQUIRE_THROWS_WITH(
      checks::FindCriticalPeriod(s.vehicles[0], mission, s.current_I, 0.0, x, 0.01, 0.3, 0.01, NAN),
      Catch::Contains("tolerance = nan"));
  VehicleConfig h = s.vehicles[0];
  h.controller = ControllerKind::kHeadingSurge;
  REQUIRE_THROWS_WITH(checks::LinearisePeriodMap(h, mission, s.current_I, 0.0, x, 0.1),
                      Catch::Contains("outer-inner or full-information"));
}

}  // namespace
}  // namespace shoal

namespace shoal {
namespace {

TEST_CASE(
    "Sampled: a sampled leader's scheduled manoeuvre moves its target, whatever the inner rate",
    "[core][sim][sampled]") {
  auto final_target = [](double inner_rate) {
    Scenario s = S1At(20.0, inner_rate, 30.0);
    s.vehicles[0].perturbation.start = 10.0;
    s.vehicles[0].perturbation.interval = 5.0;
    s.vehicles[0].perturbation.manoeuvre = {Vector2<double>(0.1, 0.0), Vector2<double>(0.1, 0.0)};
    const SimulationResult r = Simulate(s);
    return Vector2<double>(r.Column("medusa/pd_x").back(), r.Column("medusa/pd_y").back());
  };
  const SimulationResult nominal = Simulate(S1At(20.0, 0.0, 30.0));
  const Vector2<double> p0(nominal.Column("medusa/pd_x").back(),
                           nominal.Column("medusa/pd_y").back());
  // 10 s at +0.1 m/s along a straight: the target is 1 m further on, for both inner loops.
  for (double inner : {0.0, 100.0}) {
    INFO("inner_rate " << inner);
    REQUIRE((final_target(inner) - p0).norm() == Approx(1.0).margin(1e-6));
  }
}

}  // namespace
}  // namespace shoal
