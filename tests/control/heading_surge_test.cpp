#include "core/control/heading_surge.h"

#include <catch2/catch.hpp>

#include "core/common/validate.h"
#include "core/sim/rk4.h"
#include "core/sim/simulation.h"
#include "tests/common/test_helpers.h"

namespace shoal {
namespace {

TEST_CASE("HeadingSurge: (6.2)-(6.5) points psi_d along V_d with u_d = |V_d| once aligned",
          "[core][control][heading]") {
  const HeadingSurgeController<double> ctrl(HeadingSurgeGains<double>{});
  HeadingSurgeState<double> state;
  // On the target (e = 0): V_d = d_hat.
  const Vector2<double> d_hat(0.3, 0.4);
  const HeadingSurgeCommand<double> c =
      ctrl.CalcControl({1.0, 2.0}, 0.2, {1.0, 2.0}, d_hat, 0.2, &state);
  REQUIRE(c.psi_d == Approx(std::atan2(0.4, 0.3)));
  REQUIRE(c.u_d == Approx(0.5));
  REQUIRE_FALSE(c.holding);
  // Off target: V_d = d_hat - R(psi) K tanh(e/n) (6.2).
  HeadingSurgeState<double> s2;
  const Vector2<double> p(3.0, -1.0), pd(0.0, 0.0);
  const double psi = 0.4;
  const HeadingSurgeCommand<double> c2 = ctrl.CalcControl(p, psi, pd, d_hat, 0.2, &s2);
  const Vector2<double> e = Rotation(psi).transpose() * (p - pd);
  const Vector2<double> V_d =
      d_hat - Rotation(psi) * (Matrix2<double>::Identity() * 0.5 * VectorTanh<double>(e / 5.0));
  REQUIRE((c2.V_d - V_d).norm() < 1e-15);
  REQUIRE(c2.psi_d == Approx(std::atan2(V_d(1), V_d(0))));
}

TEST_CASE("HeadingSurge: psi_d never jumps when V_d passes through zero",
          "[core][control][heading]") {
  const HeadingSurgeGains<double> gains;
  const HeadingSurgeController<double> ctrl(gains);
  HeadingSurgeState<double> state;
  const double dt = 0.2;
  double previous = 0.0;
  bool held = false;
  double raw_jump = 0.0;
  double raw_previous = 0.0;
  // V_d = d_hat sweeps from 0.3 North through 0 to 0.3 South (e = 0): its direction flips by pi.
  for (int k = 0; k <= 120; ++k) {
    const double north = 0.3 - 0.0051 * k;  // skips 0 exactly
    const Vector2<double> d_hat(north, 0.0);
    const HeadingSurgeCommand<double> c =
        ctrl.CalcControl({0.0, 0.0}, 0.0, {0.0, 0.0}, d_hat, dt, &state);
    const double raw = std::atan2(d_hat(1), d_hat(0));
    if (k > 0) {
      INFO("step " << k << ": psi_d " << previous << " -> " << c.psi_d);
      REQUIRE(std::abs(math::WrapToPi(c.psi_d - previous)) <= gains.max_heading_rate * dt + 1e-12);
      raw_jump = std::max(raw_jump, std::abs(math::WrapToPi(raw - raw_previous)));
    }
    REQUIRE(std::isfinite(c.psi_d));
    REQUIRE(c.u_d >= 0.0);
    held = held || c.holding;
    previous = c.psi_d;
    raw_previous = raw;
  }
  REQUIRE(held);
  // Without the hold and slew limit, atan2(V_d) itself jumps by almost pi in one step.
  REQUIRE(raw_jump > 2.5);
  // In the end psi_d has turned to the new direction of V_d.
  REQUIRE(std::abs(math::WrapToPi(previous - math::kPi)) < 1e-9);
}

TEST_CASE("HeadingSurge: the hold has hysteresis between hold_enter and hold_exit",
          "[core][control][heading]") {
  HeadingSurgeGains<double> gains;
  gains.hold_enter = 0.02;
  gains.hold_exit = 0.05;
  const HeadingSurgeController<double> ctrl(gains);
  HeadingSurgeState<double> state;
  auto step = [&](double speed) {
    return ctrl.CalcControl({0.0, 0.0}, 0.0, {0.0, 0.0}, Vector2<double>(speed, 0.0), 0.2, &state)
        .holding;
  };
  REQUIRE_FALSE(step(0.1));
  REQUIRE_FALSE(step(0.03));  // between the thresholds, not yet holding
  REQUIRE(step(0.01));        // below hold_enter: hold
  REQUIRE(step(0.04));        // between the thresholds: still holding
  REQUIRE_FALSE(step(0.06));  // above hold_exit: released
}

TEST_CASE("HeadingPid: the heading feedforward tracks a ramp with zero steady-state error",
          "[core][control][heading]") {
  const MedusaParameters<double> model;
  const HeadingPidController<double> pid(model, HeadingPidGains<double>{});
  HeadingPidState<double> state;
  VehicleState<double> x = VehicleState<double>::Zero();
  x(3) = 0.5;
  const double dt = 0.2, omega = 0.05, h = 0.01;
  double max_late_error = 0.0;
  for (int k = 0; k < 1500; ++k) {  // 300 s at 5 Hz
    const double t = k * dt;
    const Vector2<double> tau =
        pid.CalcControl(x.tail<3>(), x(2), 0.5, math::WrapToPi(omega * t), dt, &state);
    for (int i = 0; i < 20; ++i) {
      x = Rk4Step(
          [&](double, const VehicleState<double>& s) {
            return CalcStateDerivative(model, s, tau, Vector2<double>(0.0, 0.0));
          },
          0.0, x, h);
    }
    if (t > 200.0) {
      max_late_error = std::max(max_late_error, std::abs(math::WrapToPi(omega * (t + dt) - x(2))));
    }
  }
  // The ramp's discrete feedforward lags by at most one controller period.
  REQUIRE(max_late_error < omega * dt * 1.5);
  REQUIRE(x(3) == Approx(0.5).margin(5e-3));
}

TEST_CASE("HeadingSurge: the heading-surge variant tracks the S1 mission at 5 Hz",
          "[core][control][heading][sim]") {
  Scenario s = MakeBuiltinScenario("S1");
  s.vehicles[0].controller = ControllerKind::kHeadingSurge;
  s.vehicles[0].control_rate = 5.0;
  s.output_rate = 5.0;
  const SimulationResult r = Simulate(s);
  const std::vector<double>& e = r.Column("medusa/e");
  const std::vector<double>& psi_d = r.Column("medusa/psi_d");
  const std::vector<double>& seg = r.Column("medusa/segment");
  double worst_straight = 0.0, worst_turn = 0.0, max_psi_step = 0.0;
  for (std::size_t k = 1; k < r.time.size(); ++k) {
    REQUIRE(std::isfinite(e[k]));
    max_psi_step = std::max(max_psi_step, std::abs(math::WrapToPi(psi_d[k] - psi_d[k - 1])));
    if (r.time[k] < 60.0) continue;  // initial transient
    if (static_cast<int>(seg[k]) % 2 == 0)
      worst_straight = std::max(worst_straight, e[k]);
    else
      worst_turn = std::max(worst_turn, e[k]);
  }
  INFO("straights " << worst_straight << " m, turns " << worst_turn << " m");
  REQUIRE(worst_straight < 0.5);
  REQUIRE(worst_turn < 1.0);
  REQUIRE(max_psi_step <= s.vehicles[0].heading.max_heading_rate / 5.0 + 1e-12);
}

TEST_CASE("HeadingSurge: a target placed so that V_d crosses zero does not make psi_d jump",
          "[core][control][heading][sim]") {
  // The vehicle starts 10 m ahead of the target, facing along the path: with K = I the
  // feedback -K tanh(e/n) overpowers the feedforward, V_d points back, and as the target
  // catches up V_d passes through zero and turns forward again.
  Scenario s = MakeBuiltinScenario("S1");
  s.duration = 80.0;
  s.output_rate = 5.0;
  VehicleConfig& v = s.vehicles[0];
  v.controller = ControllerKind::kHeadingSurge;
  v.control_rate = 5.0;
  v.heading.K = Matrix2<double>::Identity();
  v.initial << 0.0, 10.0, math::kPi / 2.0, 0.0, 0.0, 0.0;
  const SimulationResult r = Simulate(s);
  const std::vector<double>& psi_d = r.Column("medusa/psi_d");
  const std::vector<double>& u_d = r.Column("medusa/u_d");
  double max_step = 0.0, total_turn = 0.0;
  for (std::size_t k = 1; k < psi_d.size(); ++k) {
    const double step = std::abs(math::WrapToPi(psi_d[k] - psi_d[k - 1]));
    max_step = std::max(max_step, step);
    total_turn += step;
    REQUIRE(std::isfinite(u_d[k]));
  }
  REQUIRE(max_step <= v.heading.max_heading_rate / 5.0 + 1e-12);
  REQUIRE(total_turn > 2.0);  // psi_d really did turn round, twice-ish
  REQUIRE(r.Column("medusa/e").back() < 1.0);
}

TEST_CASE("HeadingSurge: AutoDiff derivatives of the PID step agree with central differences",
          "[core][control][heading]") {
  const MedusaParameters<double> model;
  const HeadingPidController<double> pid(model, HeadingPidGains<double>{});
  const HeadingPidController<AutoDiffXd> pid_ad(model.cast<AutoDiffXd>(),
                                                HeadingPidGains<AutoDiffXd>{});
  Eigen::VectorXd z(6);
  z << 0.4, -0.05, 0.1, 0.3, 0.5, 0.45;  // u, v, r, psi, u_d, psi_d
  const auto f = [&](const Eigen::VectorXd& w) -> Eigen::VectorXd {
    HeadingPidState<double> st;
    st.initialized = true;
    st.psi_d_previous = 0.4;
    return pid.CalcControl(w.head<3>(), w(3), w(4), w(5), 0.2, &st);
  };
  const auto x = testing::MakeAutoDiffVariables(z);
  HeadingPidState<AutoDiffXd> st;
  st.initialized = true;
  st.psi_d_previous = 0.4;
  const Vector2<AutoDiffXd> tau =
      pid_ad.CalcControl(x.head<3>(), x(3), x(4), x(5), AutoDiffXd(0.2), &st);
  Eigen::Matrix<AutoDiffXd, Eigen::Dynamic, 1> y(2);
  y << tau(0), tau(1);
  REQUIRE((testing::AutoDiffJacobian(y, 6) - testing::CentralDifferenceJacobian(f, z))
              .cwiseAbs()
              .maxCoeff() < 1e-6);
}

TEST_CASE("HeadingSurge: bad gains are rejected with their field",
          "[core][control][heading][errors]") {
  HeadingSurgeGains<double> g;
  g.hold_exit = 0.01;
  REQUIRE_THROWS_WITH(HeadingSurgeController<double>(g),
                      "controller.hold_exit = 0.01: must be > hold_enter = 0.02 (hysteresis)");
  g = {};
  g.max_heading_rate = 0.0;
  REQUIRE_THROWS_WITH(HeadingSurgeController<double>(g),
                      "controller.max_heading_rate = 0: must be finite and > 0");
  g = {};
  g.n = -1.0;
  REQUIRE_THROWS_WITH(HeadingSurgeController<double>(g),
                      "controller.n = -1: must be finite and > 0");
  g = {};
  g.K << -1.0, 0.0, 0.0, 1.0;
  REQUIRE_THROWS_WITH(HeadingSurgeController<double>(g),
                      Catch::Contains("must be positive definite"));
  HeadingPidGains<double> p;
  p.kp_psi = 0.0;
  REQUIRE_THROWS_WITH(HeadingPidController<double>(MedusaParameters<double>{}, p),
                      "controller.pid.kp_psi = 0: must be finite and > 0");
  p = {};
  p.ki_u = -1.0;
  REQUIRE_THROWS_WITH(HeadingPidController<double>(MedusaParameters<double>{}, p),
                      "controller.pid.ki_u = -1: must be finite and >= 0");
}

}  // namespace
}  // namespace shoal
