// Monitors (checks/monitors): quiet on runs where no claim can fail, loud on runs built to
// violate one (a time-varying current, a slow inner loop, a controller that is not (4.11)),
// and rapidcheck properties over random missions, currents and gains in a certified box.
#include <cmath>
#include <string>

#include <catch2/catch.hpp>
#include <rapidcheck.h>
#include <rapidcheck/catch.h>

#include "checks/monitors/monitors.h"
#include "core/common/validate.h"
#include "core/io/outputs.h"
#include "core/sim/simulation.h"
#include "core/io/atomic_file.h"
#include "proofs/certificate.h"
#include "proofs/prop42.h"
#include "tests/common/files.h"

namespace shoal::checks {
namespace {

long Count(const VehicleMonitor& m, const std::string& check) {
  long n = 0;
  for (const MonitorEvent& e : m.events) n += e.check == check ? 1 : 0;
  return n;
}

TEST_CASE("Monitors: the thesis scenarios S1 and S2 violate no claim", "[checks][monitors]") {
  for (const char* key : {"S1", "S2"}) {
    const Scenario s = MakeBuiltinScenario(key);
    const MonitorReport report = RunMonitors(s, Simulate(s));
    for (const VehicleMonitor& m : report.vehicles) {
      INFO(key << " " << m.vehicle << ": decrease " << m.decrease_violations << " model "
               << m.model_violations << " (max mismatch " << m.max_model_mismatch << ") observer "
               << m.observer_violations);
      REQUIRE(m.applicable);
      REQUIRE_FALSE(m.violated());
      REQUIRE(m.decrease_checked > 0);  // the check was exercised, not vacuous
      REQUIRE(m.input_restriction_fraction > 0.5);
      REQUIRE(m.input_restriction_fraction <= 1.0);
    }
    // The analytic and the trajectory V_dot agree (the largest gap is in the initial transient,
    // where V_dot is about -2 m^2/s).
    REQUIRE(report.vehicles[0].max_model_mismatch < 1e-2);
  }
}

TEST_CASE("Monitors: S3 with a row at every step violates no claim", "[checks][monitors]") {
  // At the default 10 Hz rows a ranges follower's true target velocity (a difference of the
  // logged target) is too coarse in the first second, while the leaders' transients move the
  // range target fast: the model check flags it (docs/monitors.md). At 100 Hz it is exact enough.
  Scenario s = MakeBuiltinScenario("S3");
  s.output_rate = 1.0 / s.dt;
  const MonitorReport report = RunMonitors(s, Simulate(s));
  for (const VehicleMonitor& m : report.vehicles) {
    INFO(m.vehicle << ": decrease " << m.decrease_violations << " model " << m.model_violations);
    REQUIRE_FALSE(m.violated());
  }
}

TEST_CASE("Monitors: the observer's x_tilde^T P x_tilde against (5.27), replayed from the rows",
          "[checks][monitors]") {
  Scenario s = MakeBuiltinScenario("S2");
  s.duration = 60.0;
  s.output_rate = 1.0 / s.dt;
  const SimulationResult run = Simulate(s);
  const VehicleMonitor m = RunMonitors(s, run).vehicles[1];
  REQUIRE(m.observer_lyapunov_checked);
  REQUIRE(m.observer_replay_error < 1e-12);
  REQUIRE(m.observer_decrease_checked > 0);
  REQUIRE(m.observer_decrease_violations == 0);
  // Told the wrong (constant) current, the monitor sees an estimate error that does not decay.
  Scenario wrong = s;
  wrong.current_I = Vector2<double>(0.3, 0.0);
  const VehicleMonitor bad = RunMonitors(wrong, run).vehicles[1];
  REQUIRE(bad.observer_decrease_violations > 0);
  REQUIRE(Count(bad, "observer_decrease_5_27") > 0);
  REQUIRE(m.observer_violations == 0);
  REQUIRE(m.observer_max_error < m.observer_ultimate_bound);
  // The ultimate bound of (5.27) is loose (docs/monitors.md): only an error larger than it, a
  // current told 4 m/s wrong, breaks it.
  Scenario far = s;
  far.current_I = s.current_I + Vector2<double>(4.0, 0.0);
  const VehicleMonitor beyond = RunMonitors(far, run).vehicles[1];
  REQUIRE(beyond.observer_violations > 0);
  REQUIRE(Count(beyond, "observer_5_27") > 0);
  // At 10 Hz rows the observer cannot be replayed: said, not guessed.
  s.output_rate = 10.0;
  const VehicleMonitor coarse = RunMonitors(s, Simulate(s)).vehicles[1];
  REQUIRE_FALSE(coarse.observer_lyapunov_checked);
  REQUIRE_THAT(coarse.observer_lyapunov_reason, Catch::Contains("a row at every step"));
}

TEST_CASE("Monitors: a time-varying current breaks the constant-current assumption and is reported",
          "[checks][monitors]") {
  Scenario s = MakeBuiltinScenario("S1");
  s.duration = 120.0;
  PerturbationSchedule& p = s.vehicles[0].perturbation;
  p.kind = PerturbationSchedule::Kind::kCurrent;
  p.start = 50.0;
  p.interval = 5.0;
  for (int j = 0; j < 12; ++j)
    p.values.emplace_back(j % 2 == 0 ? 0.2 : -0.2, j % 3 == 0 ? 0.15 : -0.1);
  const MonitorReport report = RunMonitors(s, Simulate(s));
  const VehicleMonitor& m = report.vehicles[0];
  REQUIRE(m.violated());
  REQUIRE(m.model_violations > 0);
  REQUIRE(Count(m, "model") > 0);
  // Every event carries a time inside the perturbed window and the state there.
  for (const MonitorEvent& e : m.events) {
    if (e.check != "model") continue;
    REQUIRE(e.t_worst >= 50.0);
    REQUIRE(e.t_worst <= 110.0 + 1e-9);
    REQUIRE(e.state.allFinite());
  }
  // The same schedule as a known estimate error is inside the theory: no model violation.
  p.kind = PerturbationSchedule::Kind::kEstimateError;
  p.values.assign(12, Vector2<double>(0.01, -0.01));
  const VehicleMonitor known = RunMonitors(s, Simulate(s)).vehicles[0];
  REQUIRE(known.model_violations == 0);
  REQUIRE(known.decrease_violations == 0);
}

TEST_CASE(
    "Monitors: a leader manoeuvre is a known input, for the leader and its followers' observers",
    "[checks][monitors]") {
  // S2's leader's virtual target manoeuvres (speed and course-rate steps every 5 s from 50 s,
  // what the worst-case search varies): its velocity is known to the leader (d_hat = d) and is
  // what the followers receive, so no claim can fail and the monitors must stay quiet; told
  // the nominal mission instead, they must see the mismatch.
  Scenario s = MakeBuiltinScenario("S2");
  s.duration = 110.0;
  s.output_rate = 1.0 / s.dt;
  PerturbationSchedule& p = s.vehicles[0].perturbation;
  p.start = 50.0;
  p.interval = 5.0;
  for (int j = 0; j < 10; ++j)
    p.manoeuvre.emplace_back(j % 2 == 0 ? 0.1 : -0.08, j % 3 == 0 ? 0.02 : -0.015);
  const SimulationResult run = Simulate(s);
  const MonitorReport report = RunMonitors(s, run);
  for (const VehicleMonitor& m : report.vehicles) {
    INFO(m.vehicle << ": decrease " << m.decrease_violations << " model " << m.model_violations
                   << " (max mismatch " << m.max_model_mismatch << ") observer "
                   << m.observer_violations << " replay " << m.observer_replay_error
                   << " observer decrease " << m.observer_decrease_violations << " of "
                   << m.observer_decrease_checked);
    REQUIRE(m.applicable);
    REQUIRE_FALSE(m.violated());
  }
  REQUIRE(report.vehicles[0].max_model_mismatch < 1e-2);
  const VehicleMonitor& follower = report.vehicles[1];
  REQUIRE(follower.observer_lyapunov_checked);
  REQUIRE(follower.observer_replay_error <
          1e-12);  // the broadcasts it replays are the manoeuvred ones
  REQUIRE(follower.observer_decrease_checked > 0);
  // Negative control: the same run judged against the unmanoeuvred mission.
  Scenario nominal = s;
  nominal.vehicles[0].perturbation.manoeuvre.clear();
  const MonitorReport blind = RunMonitors(nominal, run);
  REQUIRE(blind.vehicles[0].model_violations > 0);
  REQUIRE(Count(blind.vehicles[0], "model") > 0);
  REQUIRE(blind.vehicles[1].observer_replay_error > 1e-6);
}

TEST_CASE("Monitors: a slow inner loop breaks (4.16) and the certificate's hypotheses",
          "[checks][monitors]") {
  Scenario s = MakeBuiltinScenario("S1");
  s.duration = 200.0;
  const VehicleMonitor nominal = RunMonitors(s, Simulate(s)).vehicles[0];
  // A certificate's bounds that the nominal run meets after its transient: 10 % above what it
  // measures from t = 60 s on (|Gamma u_tilde| / |Gamma| as the monitors check it, and |v|).
  const SimulationResult run = Simulate(s);
  double gamma_u = 0.0, v_max = 0.0;
  for (std::size_t k = 0; k < run.time.size(); ++k) {
    if (run.time[k] < 60.0) continue;
    gamma_u = std::max(gamma_u, std::hypot(run.Column("medusa/u_tilde")[k],
                                           0.02 * run.Column("medusa/r_tilde")[k]));
    v_max = std::max(v_max, std::abs(run.Column("medusa/v")[k]));
  }
  MonitorOptions options;
  options.has_certificate = true;
  options.certificate = {60.0, 1.1 * gamma_u, 1.1 * v_max, 0.0, 2.0};
  REQUIRE(RunMonitors(s, run, options).vehicles[0].certificate_violations == 0);
  s.vehicles[0].inner.k_u = 0.3;
  s.vehicles[0].inner.k_r = 0.3;
  const VehicleMonitor slow = RunMonitors(s, Simulate(s), options).vehicles[0];
  REQUIRE(slow.input_restriction_fraction < nominal.input_restriction_fraction);
  REQUIRE(slow.input_restriction_violations > 0);
  REQUIRE(Count(slow, "input_restriction_4_16") > 0);
  REQUIRE(slow.certificate_violations > 0);
  REQUIRE(Count(slow, "certificate_u_tilde") > 0);
  REQUIRE(slow.violated());
}

// A vehicle whose controller is not the law the monitor is told about: it runs with
// K_actual = factor * K but the monitor checks K (the deliberately broken controller).
Scenario BrokenController(double factor, double speed, double radius, int legs) {
  Scenario s = MakeBuiltinScenario("S1");
  s.mission = MakeLawnmowerSpec(speed, 30.0, radius);
  s.mission.segments.resize(static_cast<std::size_t>(std::max(1, 2 * legs - 1)));
  s.duration = 40.0;
  s.vehicles[0].outer.K *= factor;
  return s;
}

TEST_CASE(
    "Monitors: a broken controller is caught and rapidcheck shrinks it to a readable "
    "counterexample",
    "[checks][monitors]") {
  // The property "the monitors report no decrease violation" over random controller factors
  // and missions; for the broken controller it must fail, and shrinking must end at the
  // simplest failing case.
  const auto property = []() {
    const double factor = *rc::gen::map(rc::gen::inRange(1, 100), [](int i) { return i / 100.0; });
    const int legs = *rc::gen::inRange(1, 4);
    const Scenario broken = BrokenController(factor, 0.5, 10.0, legs);
    Scenario claimed = broken;
    claimed.vehicles[0].outer.K = MakeBuiltinScenario("S1").vehicles[0].outer.K;
    const VehicleMonitor m = RunMonitors(claimed, Simulate(broken)).vehicles[0];
    RC_ASSERT(m.decrease_violations == 0L);
  };
  rc::detail::TestParams params;
  params.seed = 20140101;
  params.maxSuccess = 30;
  const rc::detail::TestResult result =
      rc::detail::checkTestable(property, rc::detail::TestMetadata{}, params);
  REQUIRE(result.template is<rc::detail::FailureResult>());
  const rc::detail::FailureResult& failure = result.template get<rc::detail::FailureResult>();
  std::string example;
  for (const auto& [type, value] : failure.counterExample) example += type + " = " + value + "; ";
  INFO("counterexample: " << example);
  // Shrunk: one leg, and the factor at the largest value that still fails (no random digits).
  REQUIRE(failure.counterExample.size() == 2);
  REQUIRE(failure.counterExample[1].second == "1");
  // The correct controller passes for the same property.
  Scenario ok = BrokenController(1.0, 0.5, 10.0, 1);
  REQUIRE(RunMonitors(ok, Simulate(ok)).vehicles[0].decrease_violations == 0);
}

TEST_CASE(
    "Monitors: random missions, currents and gains in a certified box violate no certified claim",
    "[checks][monitors]") {
  rc::prop("no decrease or model violation", [] {
    Scenario s = MakeBuiltinScenario("S1");
    const double speed = *rc::gen::inRange(2, 8) / 10.0;
    const double radius = *rc::gen::inRange(6, 20);
    const double leg = *rc::gen::inRange(10, 40);
    s.mission = MakeLawnmowerSpec(speed, leg, radius);
    s.mission.segments.resize(static_cast<std::size_t>(*rc::gen::inRange(1, 6)));
    s.current_I = Vector2<double>(*rc::gen::inRange(-3, 4) / 10.0, *rc::gen::inRange(-3, 4) / 10.0);
    // The box of gains: K = diag(k, k) with k in [0.3, 0.7], n in [3, 7], k_u = k_r in [5, 15].
    const double k = *rc::gen::inRange(30, 71) / 100.0;
    s.vehicles[0].outer.K = Matrix2<double>::Identity() * k;
    s.vehicles[0].outer.n = *rc::gen::inRange(3, 8);
    s.vehicles[0].inner.k_u = s.vehicles[0].inner.k_r = *rc::gen::inRange(5, 16);
    s.duration = 60.0;
    s.output_rate = 1.0 / s.dt;  // the trajectory's V_dot at every step
    const VehicleMonitor m = RunMonitors(s, Simulate(s)).vehicles[0];
    RC_ASSERT(m.decrease_violations == 0L);
    RC_ASSERT(m.model_violations == 0L);
  });
}

TEST_CASE("Monitors: summary.json gets a monitors section", "[checks][monitors][io]") {
  Scenario s = MakeBuiltinScenario("S1");
  s.duration = 30.0;
  const SimulationResult r = Simulate(s);
  const std::string json =
      io::FormatSummaryJson(s, r, {{"monitors", FormatMonitorsJson(RunMonitors(s, r))}});
  REQUIRE_THAT(json, Catch::Contains("\"monitors\"") &&
                         Catch::Contains("input_restriction_4_16_fraction") &&
                         Catch::Contains("decrease_violations"));
}

TEST_CASE("Monitors: bad options get clear errors", "[checks][monitors]") {
  MonitorOptions o;
  o.theta = 1.5;
  REQUIRE_THROWS_WITH(ValidateMonitorOptions(o), Catch::Contains("monitors.theta = 1.5"));
  o = {};
  o.decrease_tolerance = -1.0;
  REQUIRE_THROWS_WITH(ValidateMonitorOptions(o), Catch::Contains("monitors.decrease_tolerance"));
  REQUIRE_THROWS_WITH(LoadCertifiedBounds("/nonexistent/cert.json", 0.0),
                      Catch::Contains("cannot read the certificate of --certificate"));
}

TEST_CASE(
    "Monitors: a certificate is rechecked before its bounds are used, a forged one is refused",
    "[checks][monitors][certificate]") {
  proofs::Prop42Inputs in;  // the thesis's S1 gains
  in.u_tilde = 0.05;
  in.v = 0.02;
  in.d_tilde = 0.02;
  const proofs::Certificate good = proofs::CertifyProp42(in);
  REQUIRE(good.verdict() == proofs::Verdict::kPassed);
  const testing::TempDir dir("monitors_certificate");
  const std::string good_path = dir / "good.json";
  io::WriteFileAtomically(good_path, proofs::FormatCertificateJson(good));
  const CertifiedBounds b = LoadCertifiedBounds(good_path, 0.0);
  REQUIRE(b.e_prime_bound == good.conclusions.at("ultimate_bound_e_prime").hi);
  // The bound claimed as 100 m: the file is self-consistent, only the recomputation sees it.
  proofs::Certificate forged = good;
  forged.conclusions["ultimate_bound_e_prime"] = {0.0, 100.0};
  const std::string forged_path = dir / "forged.json";
  io::WriteFileAtomically(forged_path, proofs::FormatCertificateJson(forged));
  REQUIRE_THROWS_WITH(LoadCertifiedBounds(forged_path, 0.0),
                      Catch::Contains("forged.json: rejected by recheck, 1 claim(s) do not hold: "
                                      "conclusions.ultimate_bound_e_prime"));
}

}  // namespace
}  // namespace shoal::checks
