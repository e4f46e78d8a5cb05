// The vehicle-model interface (core/model/vehicle_model.h) and its second model, CyberShip II
// (core/model/cybership2_model.h): the MEDUSA through the interface is the MEDUSA, bit for bit;
// CyberShip II's dynamics agree with the matrix form M nu_dot + C(nu) nu + D(nu) nu = tau written
// out independently; the laws, the scenario file and the simulation take either model; the
// certificates written for the MEDUSA refuse the other with the field named.
#include "core/model/vehicle_model.h"

#include <catch2/catch.hpp>
#include <rapidcheck/catch.h>

#include <Eigen/LU>
#include <cmath>

#include "checks/certify/certify.h"
#include "checks/closed_loop/plan.h"
#include "core/common/validate.h"
#include "core/control/inner_loop.h"
#include "core/io/scenario_yaml.h"
#include "core/sim/scenario.h"
#include "core/sim/simulation.h"
#include "proofs/interval/interval.h"
#include "tests/common/test_helpers.h"

namespace shoal {
namespace {

using Cs2 = CyberShip2Parameters<double>;

Vector3<double> RandomNu() {
  return Vector3<double>(*rc::gen::inRange(-150, 150) * 0.01, *rc::gen::inRange(-80, 80) * 0.01,
                         *rc::gen::inRange(-100, 100) * 0.01);
}

// Skjetne, Smogeli and Fossen (2004) in matrix form, written out here from the paper's
// definitions (M = M_RB + M_A, C = C_RB + C_A, D(nu)), not through the model's functions.
struct Cs2Matrices {
  Eigen::Matrix3d M, C, D;
};
Cs2Matrices Matrices(const Cs2& p, const Vector3<double>& nu) {
  const double u = nu(0), v = nu(1), r = nu(2);
  Cs2Matrices out;
  Eigen::Matrix3d m_rb, m_a, c_rb, c_a;
  m_rb << p.m, 0, 0, 0, p.m, p.m * p.x_g, 0, p.m * p.x_g, p.Iz;
  m_a << -p.X_udot, 0, 0, 0, -p.Y_vdot, -p.Y_rdot, 0, -p.N_vdot, -p.N_rdot;
  out.M = m_rb + m_a;
  c_rb << 0, 0, -p.m * (p.x_g * r + v), 0, 0, p.m * u, p.m * (p.x_g * r + v), -p.m * u, 0;
  const double a2 = p.Y_vdot * v + 0.5 * (p.N_vdot + p.Y_rdot) * r;
  c_a << 0, 0, a2, 0, 0, -p.X_udot * u, -a2, p.X_udot * u, 0;
  out.C = c_rb + c_a;
  const double au = std::abs(u), av = std::abs(v), ar = std::abs(r);
  out.D << -p.X_u - p.X_uu * au - p.X_uuu * u * u, 0, 0,                          //
      0, -p.Y_v - p.Y_vv * av - p.Y_rv * ar, -p.Y_r - p.Y_vr * av - p.Y_rr * ar,  //
      0, -p.N_v - p.N_vv * av - p.N_rv * ar, -p.N_r - p.N_vr * av - p.N_rr * ar;
  return out;
}

TEST_CASE("VehicleModel: the registry names both models, and an unknown type is refused",
          "[core][model]") {
  REQUIRE(VehicleModelNames() == "medusa, cybership2");
  REQUIRE(MakeVehicleModel("cybership2", "model.type").name() == "cybership2");
  REQUIRE(MakeVehicleModel("medusa", "model.type").medusa() != nullptr);
  REQUIRE(VehicleModel<double>().name() == "medusa");
  REQUIRE_THROWS_WITH(MakeVehicleModel("otter", "vehicles[0].model.type"),
                      "vehicles[0].model.type = otter: must be one of: medusa, cybership2");
}

TEST_CASE("VehicleModel: the MEDUSA through the interface is the MEDUSA, bit for bit",
          "[core][model]") {
  const MedusaParameters<double> p;
  const VehicleModel<double> m(p);
  rc::prop("same nu_dot, state derivative, damping, Coriolis and inertia", [&] {
    const Vector3<double> nu = RandomNu();
    const Vector2<double> tau(*rc::gen::inRange(-300, 300) * 0.1, *rc::gen::inRange(-50, 50) * 0.1);
    RC_ASSERT(CalcNuDot(m, nu, tau) == CalcNuDot(p, nu, tau));
    VehicleState<double> x;
    x << 1.0, -2.0, *rc::gen::inRange(-314, 314) * 0.01, nu;
    const Vector2<double> c(0.1, -0.05);
    RC_ASSERT(CalcStateDerivative(m, x, tau, c) == CalcStateDerivative(p, x, tau, c));
    const double w_u = *rc::gen::inRange(-100, 100) * 0.01;
    const double w_r = *rc::gen::inRange(-100, 100) * 0.01;
    const Vector3<double> d = CalcDrag(p, nu);
    RC_ASSERT(CalcSurgeYawDamping(m, nu, w_u, w_r) == Vector2<double>(d(0) * w_u, d(2) * w_r));
    RC_ASSERT(CalcSurgeYawCoriolis(m, nu, w_u, w_r) ==
              Vector2<double>(-p.m_v() * nu(1) * w_r, p.m_v() * nu(1) * w_u));
    RC_ASSERT(CalcInertiaTimes(m, nu) ==
              Vector3<double>(p.m_u() * nu(0), p.m_v() * nu(1), p.m_r() * nu(2)));
  });
}

TEST_CASE("CyberShip2: nu_dot solves M nu_dot + C(nu) nu + D(nu) nu = [tau_u, 0, tau_r]",
          "[core][model]") {
  const Cs2 identified;
  REQUIRE_NOTHROW(ValidateModel(identified));
  REQUIRE(identified.m11() == Approx(25.8));
  REQUIRE(identified.m22() == Approx(33.8));
  REQUIRE(identified.m23() == Approx(23.8 * 0.046));
  REQUIRE(identified.m33() == Approx(2.76));
  rc::prop("the residual of the matrix form is at rounding level", [&] {
    // The identified coefficients, and a coupled variant (x_g and a symmetric added mass
    // Y_rdot = N_vdot, both 0 in the paper's set, so that the terms they enter are exercised).
    Cs2 p = identified;
    if (*rc::gen::arbitrary<bool>()) {
      p.x_g = *rc::gen::inRange(0, 200) * 0.001;
      p.Y_rdot = p.N_vdot = *rc::gen::inRange(-200, 0) * 0.01;
    }
    const Vector3<double> nu = RandomNu();
    const Vector2<double> tau(*rc::gen::inRange(-200, 200) * 0.1, *rc::gen::inRange(-30, 30) * 0.1);
    const Vector3<double> nu_dot = CalcNuDot(p, nu, tau);
    const Cs2Matrices k = Matrices(p, nu);
    const Vector3<double> rhs = Vector3<double>(tau(0), 0.0, tau(1)) - (k.C + k.D) * nu;
    const Vector3<double> solved = k.M.lu().solve(rhs);
    RC_ASSERT((nu_dot - solved).norm() <= 1e-12 * (1.0 + solved.norm()));
    // The interface's rows of D(nu) w, C(nu) w (w = [w_u, 0, w_r]) and M w.
    const Vector3<double> w(*rc::gen::inRange(-100, 100) * 0.01, 0.0,
                            *rc::gen::inRange(-100, 100) * 0.01);
    const Vector3<double> dw = k.D * w, cw = k.C * w, mw = k.M * nu;
    RC_ASSERT((CalcSurgeYawDamping(p, nu, w(0), w(2)) - Vector2<double>(dw(0), dw(2))).norm() <=
              1e-12);
    RC_ASSERT((CalcSurgeYawCoriolis(p, nu, w(0), w(2)) - Vector2<double>(cw(0), cw(2))).norm() <=
              1e-12);
    RC_ASSERT((CalcInertiaTimes(p, nu) - mw).norm() <= 1e-12);
    // C(nu) is skew, so without damping or force the model's own nu_dot keeps the kinetic
    // energy: nu^T M nu_dot = -nu^T C(nu) nu = 0.
    Cs2 frictionless = p;
    for (double* d : {&frictionless.X_u, &frictionless.X_uu, &frictionless.X_uuu, &frictionless.Y_v,
                      &frictionless.Y_vv, &frictionless.Y_rv, &frictionless.Y_r, &frictionless.Y_vr,
                      &frictionless.Y_rr, &frictionless.N_v, &frictionless.N_vv, &frictionless.N_rv,
                      &frictionless.N_r, &frictionless.N_vr, &frictionless.N_rr})
      *d = 0.0;
    const Vector3<double> free_nu_dot = CalcNuDot(frictionless, nu, Vector2<double>(0.0, 0.0));
    RC_ASSERT(std::abs(nu.dot(k.M * free_nu_dot)) <= 1e-12);
  });
}

TEST_CASE("CyberShip2: the steady surge solves d11(u) u = tau_u, and is 0 on a bad force",
          "[core][model]") {
  const Cs2 p;
  for (const double tau : {0.01, 0.5, 2.0, 10.0, 100.0, -3.0}) {
    const double u = CalcSteadySurge(p, tau);
    const double d11 = -p.X_u - p.X_uu * std::abs(u) - p.X_uuu * u * u;
    REQUIRE(d11 * u == Approx(tau).epsilon(1e-12));
    REQUIRE(std::signbit(u) == std::signbit(tau));
  }
  REQUIRE(CalcSteadySurge(p, 0.0) == 0.0);
  REQUIRE(CalcSteadySurge(p, NAN) == 0.0);
  REQUIRE(CalcSteadySurge(p, INFINITY) == 0.0);
  // Increasing in the force.
  REQUIRE(CalcSteadySurge(p, 1.0) < CalcSteadySurge(p, 1.1));
  // Through the interface, the MEDUSA's closed form.
  const MedusaParameters<double> medusa;
  const double u = CalcSteadySurge(VehicleModel<double>(medusa), 12.7 * 0.5);
  REQUIRE(u == Approx(0.5).epsilon(1e-14));
}

TEST_CASE("CyberShip2: bad coefficients are refused with the field named", "[core][model]") {
  auto fails = [](void (*edit)(Cs2&), const std::string& message) {
    Cs2 p;
    edit(p);
    REQUIRE_THROWS_WITH(ValidateModel(p), message);
    REQUIRE_THROWS_WITH(ValidateModel(VehicleModel<double>(p)), message);
  };
  fails([](Cs2& p) { p.m = -1.0; }, "model.m = -1: must be finite and > 0");
  fails([](Cs2& p) { p.x_g = NAN; }, "model.x_g = nan: must be finite");
  fails([](Cs2& p) { p.X_udot = 24.8; }, "model.m11 = m - X_udot = -1: must be > 0");
  fails([](Cs2& p) { p.N_vdot = -1.0; },
        "model.N_vdot = -1: must equal model.Y_rdot = 0 (a symmetric mass matrix)");
  Cs2 coupled;
  coupled.x_g = 0.5;  // m23 = m32 = 11.9: det = 33.8 * 2.76 - 11.9^2 < 0
  REQUIRE_THROWS_WITH(ValidateModel(coupled),
                      Catch::StartsWith("model.m22 m33 - m23 m32 = -48.32") &&
                          Catch::EndsWith(": must be > 0 (a positive definite mass matrix)"));
  fails([](Cs2& p) { p.X_uuu = 1.0; },
        "model.X_uuu = 1: must be <= 0 (drag must dissipate energy)");
  // The laws check the model they are given.
  Cs2 bad;
  bad.Iz = 0.0;
  REQUIRE_THROWS_WITH(InnerLoopController<double>(bad, {}), "model.Iz = 0: must be finite and > 0");
}

TEST_CASE("CyberShip2: the full law (4.21) gives the error dynamics of its rows", "[core][model]") {
  // With tau of (4.21), M (nu_dot - nu_d_dot) = -Kd nu~ - (C(nu) + D(nu)) nu~ in the actuated rows
  // (surge, yaw), nu~ = nu - nu_d, nu_d = [u_d, 0, r_d]: the law cancels what it knows.
  const InnerLoopGains<double> gains{8.0, 3.0};
  rc::prop("the actuated rows", [&] {
    Cs2 p;
    if (*rc::gen::arbitrary<bool>()) {
      p.x_g = *rc::gen::inRange(0, 200) * 0.001;
      p.Y_rdot = p.N_vdot = *rc::gen::inRange(-200, 0) * 0.01;
    }
    const InnerLoopController<double> inner(p, gains);
    const Vector3<double> nu = RandomNu();
    const double u_d = *rc::gen::inRange(0, 100) * 0.01;
    const double r_d = *rc::gen::inRange(-50, 50) * 0.01;
    const double u_d_dot = *rc::gen::inRange(-20, 20) * 0.01;
    const double r_d_dot = *rc::gen::inRange(-20, 20) * 0.01;
    const Vector2<double> tau = inner.CalcFullControl(nu, u_d, r_d, u_d_dot, r_d_dot);
    const Vector3<double> nu_dot = CalcNuDot(p, nu, tau);
    const Cs2Matrices k = Matrices(p, nu);
    const Vector3<double> nu_tilde(nu(0) - u_d, nu(1), nu(2) - r_d);
    const Vector3<double> lhs = k.M * (nu_dot - Vector3<double>(u_d_dot, 0.0, r_d_dot));
    const Vector3<double> rhs =
        Vector3<double>(-gains.k_u * nu_tilde(0), 0.0, -gains.k_r * nu_tilde(2)) -
        (k.C + k.D) * nu_tilde;
    RC_ASSERT(std::abs(lhs(0) - rhs(0)) <= 1e-10);
    RC_ASSERT(std::abs(lhs(2) - rhs(2)) <= 1e-10);
  });
}

TEST_CASE("CyberShip2: the interval and AutoDiff scalars run the same dynamics", "[core][model]") {
  using proofs::Interval;
  const Cs2 p;
  const Vector3<double> nu(0.4, -0.07, 0.12);
  const Vector2<double> tau(2.0, -0.3);
  const Vector3<double> value = CalcNuDot(p, nu, tau);
  // An enclosure on a small box contains every point value in it.
  const VehicleModel<Interval> pi = VehicleModel<double>(p).cast<Interval>();
  const Vector3<Interval> box(Interval(0.39, 0.41), Interval(-0.08, -0.06), Interval(0.11, 0.13));
  const Vector3<Interval> enclosure =
      CalcNuDot(pi, box, Vector2<Interval>(Interval(2.0), Interval(-0.3)));
  for (int i = 0; i < 3; ++i) REQUIRE(enclosure(i).Contains(value(i)));
  // AutoDiff: the Jacobian against central differences.
  const VehicleModel<AutoDiffXd> pa = VehicleModel<double>(p).cast<AutoDiffXd>();
  Vector3<AutoDiffXd> nu_a;
  for (int i = 0; i < 3; ++i) nu_a(i) = AutoDiffXd(nu(i), Eigen::VectorXd::Unit(3, i));
  const Vector2<AutoDiffXd> tau_a(AutoDiffXd(tau(0), Eigen::VectorXd::Zero(3)),
                                  AutoDiffXd(tau(1), Eigen::VectorXd::Zero(3)));
  const Vector3<AutoDiffXd> d = CalcNuDot(pa, nu_a, tau_a);
  const double h = 1e-6;
  for (int j = 0; j < 3; ++j) {
    const Vector3<double> step = Vector3<double>::Unit(j) * h;
    const Vector3<double> up = nu + step, down = nu - step;
    const Vector3<double> fd = (CalcNuDot(p, up, tau) - CalcNuDot(p, down, tau)) / (2 * h);
    for (int i = 0; i < 3; ++i) REQUIRE(d(i).derivatives()(j) == Approx(fd(i)).margin(1e-7));
  }
}

// S1 written out with its vehicle's model map replaced by `model` (one line of YAML flow).
std::string S1WithModel(const std::string& model) {
  std::string yaml = io::EmitScenarioYaml(MakeBuiltinScenario("S1"));
  const std::size_t key = yaml.find("    model:");
  const std::size_t begin = yaml.find('\n', key) + 1;
  const std::size_t end = yaml.find('\n', begin);
  return yaml.replace(begin, end - begin, "      " + model);
}

Scenario CyberShip2OnS1() {
  Scenario s = MakeBuiltinScenario("S1");
  s.vehicles[0].name = "cybership2";
  s.vehicles[0].model = Cs2{};
  return s;
}

TEST_CASE("CyberShip2: a scenario file takes it by type, writes it back and refuses keys it lacks",
          "[core][model][io]") {
  const Scenario s = CyberShip2OnS1();
  const std::string yaml = io::EmitScenarioYaml(s);
  REQUIRE_THAT(yaml, Catch::Contains("{type: cybership2, m: 23.8, Iz: 1.76, x_g: 0.046,"));
  const Scenario back = io::ParseScenarioYaml(yaml, "test");
  REQUIRE(back.vehicles[0].model.name() == "cybership2");
  REQUIRE(io::EmitScenarioYaml(back) == yaml);
  // Given keys override the defaults; the others stay the paper's.
  const Scenario edited = io::ParseScenarioYaml(S1WithModel("{type: cybership2, m: 25}"), "test");
  const Cs2* p = edited.vehicles[0].model.get_if<Cs2>();
  REQUIRE(p != nullptr);
  REQUIRE(p->m == 25.0);
  REQUIRE(p->Y_vv == Cs2().Y_vv);
  // The MEDUSA is still the default and is written without a type (the old bytes).
  REQUIRE_THAT(io::EmitScenarioYaml(MakeBuiltinScenario("S1")),
               Catch::Contains("      {m: 17, Iz: 1, X_udot: -20,"));
  REQUIRE(io::ParseScenarioYaml(S1WithModel("{m: 20}"), "test").vehicles[0].model.medusa()->m ==
          20.0);
  REQUIRE_THROWS_WITH(io::ParseScenarioYaml(S1WithModel("{x_g: 0.1}"), "test"),
                      Catch::Contains("vehicles[0].model.x_g") && Catch::Contains("unknown key"));
  REQUIRE_THROWS_WITH(
      io::ParseScenarioYaml(S1WithModel("{type: otter}"), "test"),
      Catch::Contains("vehicles[0].model.type = otter: must be one of: medusa, cybership2"));
  REQUIRE_THROWS_WITH(io::ParseScenarioYaml(S1WithModel("{type: cybership2, X_uuu: 2}"), "test"),
                      Catch::Contains("vehicles[0].model.X_uuu = 2: must be <= 0"));
  // Only the type changed on a written MEDUSA: its eleven numbers would silently become CyberShip
  // II's (CyberShip II has all eleven keys). Refused, with the whole-map form as the advice.
  const std::string hybrid =
      "vehicles[0].model.type = cybership2: the map holds the MEDUSA's coefficients and none of "
      "cybership2's own";
  REQUIRE_THROWS_WITH(
      io::LoadScenario("S1", {"vehicles[0].model.type=cybership2"}),
      Catch::Contains(hybrid) && Catch::Contains("--set 'vehicles[0].model={type: cybership2}'"));
  // One of its own keys says the map was written for it.
  REQUIRE(io::LoadScenario("S1", {"vehicles[0].model.type=cybership2", "vehicles[0].model.x_g=0"})
              .vehicles[0]
              .model.get_if<Cs2>()
              ->x_g == 0.0);
}

TEST_CASE("CyberShip2: S1's lawnmower with the thesis's laws: the turns leave a sway-driven offset",
          "[core][model][sim]") {
  // The laws (4.11) + (4.22) at S1's gains on the other hull; the inner law takes its drag
  // feedforward D(nu) nu_d from the model.
  const SimulationResult r = Simulate(CyberShip2OnS1());
  REQUIRE_FALSE(r.diverged);
  const VehicleSummary& v = r.vehicles.at(0);
  REQUIRE(v.segments.size() == 5);
  // It closes the 10 m start on the first straight.
  REQUIRE(v.segments[0].final_e < 0.05);
  // On the 10 m arcs it holds an offset of about 1.5 m (the MEDUSA: 0.18 m). CyberShip II's sway
  // damping is weak (Y_|v|v |v| about 6 kg/s at 0.16 m/s, against the MEDUSA's Y_v = -50), so the
  // turn (m11 u r, and d23 r with Y_r = -7.25) drives |v| to about 0.18 m/s, and (4.11) sees v as
  // an input (4.12): its ultimate bound grows with it. Each straight takes the offset down in a
  // slowly decaying oscillation.
  const SimulationResult medusa = Simulate(MakeBuiltinScenario("S1"));
  for (const std::size_t k : {1u, 3u}) {
    REQUIRE(v.segments[k].max_e > 1.2);
    REQUIRE(v.segments[k].max_e < 2.0);
    REQUIRE(medusa.vehicles.at(0).segments[k].max_e < 0.3);
  }
  // The envelope over each straight's last 20 s (0.19 m), not the value at one instant.
  const std::vector<double>& e = r.Series(0, Signal::kE);
  for (const std::size_t k : {2u, 4u}) {
    double tail = 0.0;
    for (std::size_t i = 0; i < r.time.size(); ++i) {
      if (r.time[i] >= v.segments[k].t_end - 20.0 && r.time[i] <= v.segments[k].t_end)
        tail = std::max(tail, e[i]);
    }
    REQUIRE(tail > 0.1);
    REQUIRE(tail < 0.3);
  }
  double max_v = 0.0;
  for (const double x : r.Series(0, Signal::kV)) max_v = std::max(max_v, std::abs(x));
  REQUIRE(max_v > 0.15);
}

TEST_CASE("CyberShip2: docs/scenarios/S1-cybership2.yaml is S1 on CyberShip II, run for run",
          "[core][model][sim]") {
  const Scenario file =
      io::LoadScenarioFile(std::string(SHOAL_SOURCE_DIR) + "/docs/scenarios/S1-cybership2.yaml");
  REQUIRE(file.vehicles.size() == 1);
  REQUIRE(file.vehicles[0].model.name() == "cybership2");
  const SimulationResult a = Simulate(file);
  const SimulationResult b = Simulate(CyberShip2OnS1());
  REQUIRE(a.columns == b.columns);
}

TEST_CASE("CyberShip2: the certificates written for the MEDUSA refuse it, naming the field",
          "[core][model][proofs]") {
  const Scenario s = CyberShip2OnS1();
  REQUIRE_THROWS_WITH(checks::PlanClosedLoop(s, 0),
                      Catch::StartsWith("vehicles[0].model.type = cybership2: must be medusa: "
                                        "the closed-loop certificate"));
  // `--prop all` takes Prop. 4.2 (the outer loop alone, any model) and leaves Prop. 4.6 out.
  REQUIRE(checks::ApplicablePropositions(s.vehicles[0]) ==
          std::vector<proofs::Proposition>{proofs::Proposition::kProp42});
  REQUIRE(checks::ApplicablePropositions(MakeBuiltinScenario("S1").vehicles[0]).size() == 2);
}

}  // namespace
}  // namespace shoal
