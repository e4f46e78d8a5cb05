// The one input-bound policy (checks/bounds/input_bounds.h): its provenance rules, its
// measurements against a recomputation from the logged columns, and the same bounds (and the
// same certified bound) from `shoal certify`, `shoal geometry` and `shoal tune` for one vehicle.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "checks/bounds/input_bounds.h"
#include "core/common/validate.h"
#include "core/sim/simulation.h"
#include "proofs/certificate.h"
#include "tests/common/files.h"
#include "tests/common/shoal_cli.h"

namespace shoal::checks {
namespace {

using proofs::Source;

// max over [from, end - 2 s] of |Gamma [u~, r~]| / |Gamma| and |v| from the logged columns.
std::pair<double, double> MaxFromColumns(const SimulationResult& r, const std::string& name,
                                         double delta, double from) {
  const auto& ut = r.Column(name + "/u_tilde");
  const auto& rt = r.Column(name + "/r_tilde");
  const auto& v = r.Column(name + "/v");
  double u = 0.0, s = 0.0;
  for (std::size_t k = 0; k < r.time.size(); ++k) {
    if (r.time[k] < from || r.time[k] > r.duration - 2.0) continue;
    u = std::max(u, std::hypot(ut[k], delta * rt[k]) / std::max(1.0, std::abs(delta)));
    s = std::max(s, std::abs(v[k]));
  }
  return {u, s};
}

TEST_CASE("InputBounds: S1's measured bounds are the window's maxima times the factor",
          "[checks][bounds]") {
  const Scenario s = MakeBuiltinScenario("S1");
  const SimulationResult r = Simulate(s);
  InputBoundOptions o;
  const InputBounds b = MeasureInputBounds(s, r, 0, o);
  const auto [u, v] = MaxFromColumns(r, s.vehicles[0].name, s.vehicles[0].outer.delta, 60.0);
  REQUIRE(u > 0.0);
  REQUIRE(v > 0.0);
  REQUIRE(b.u_tilde.value == Approx(u * kDefaultBoundFactor).epsilon(1e-12));
  REQUIRE(b.v.value == Approx(v * kDefaultBoundFactor).epsilon(1e-12));
  REQUIRE(b.u_tilde.provenance.source == Source::kMeasured);
  REQUIRE(b.v.provenance.source == Source::kMeasured);
  REQUIRE(b.u_tilde.provenance.detail.find(
              "not inflated by a proved bound on the motion between rows") != std::string::npos);
  // S1's leader is given the exact d: d~ = 0 by construction, an exogenous fact.
  REQUIRE(b.d_tilde.value == 0.0);
  REQUIRE(b.d_tilde.provenance.source == Source::kExogenous);
  // Nothing is given, so |w| is used directly, and it is no larger than the component form.
  REQUIRE(b.UsesW());
  REQUIRE(b.w.value <=
          std::max(1.0, std::abs(s.vehicles[0].outer.delta)) * b.u_tilde.value + b.v.value + 1e-12);
  // The factor scales every measured bound.
  o.factor = 2.4;
  const InputBounds twice = MeasureInputBounds(s, r, 0, o);
  REQUIRE(twice.u_tilde.value == Approx(2.0 * b.u_tilde.value).epsilon(1e-12));
  REQUIRE(twice.w.value == Approx(2.0 * b.w.value).epsilon(1e-12));
  REQUIRE(twice.d_tilde.value == 0.0);
}

TEST_CASE(
    "InputBounds: given bounds are assumed (states) or exogenous (d~), and keep the component form",
    "[checks][bounds]") {
  const Scenario s = MakeBuiltinScenario("S1");
  const SimulationResult r = Simulate(s);
  InputBoundOptions o;
  o.u_tilde.value = 0.05;
  o.d_tilde.value = 0.01;
  const InputBounds b = MeasureInputBounds(s, r, 0, o);
  REQUIRE(b.u_tilde.value == 0.05);
  REQUIRE(b.u_tilde.provenance == proofs::Provenance{Source::kAssumed, "given with --u-tilde"});
  REQUIRE(b.d_tilde.provenance == proofs::Provenance{Source::kExogenous, "given with --d-tilde"});
  REQUIRE(b.v.provenance.source == Source::kMeasured);
  REQUIRE_FALSE(b.UsesW());
  proofs::Prop42Inputs in;
  std::map<std::string, proofs::Provenance> provenance{{"bound.w", {}}};
  b.ApplyTo(&in, &provenance);
  REQUIRE(in.w < 0.0);
  REQUIRE(provenance.count("bound.w") == 0);
  REQUIRE(provenance.at("bound.u_tilde").source == Source::kAssumed);
}

TEST_CASE("InputBounds: a leader's d~ by construction covers what the run measures",
          "[checks][bounds]") {
  Scenario s = MakeBuiltinScenario("S1");
  s.current_I = Vector2<double>(0.1, -0.05);
  for (const DisturbanceSource source :
       {DisturbanceSource::kTargetVelocity, DisturbanceSource::kZero}) {
    s.vehicles[0].disturbance = source;
    const SimulationResult r = Simulate(s);
    const InputBounds b = MeasureInputBounds(s, r, 0, InputBoundOptions{});
    INFO(ToString(source));
    REQUIRE(b.d_tilde.provenance.source == Source::kExogenous);
    const double expected = source == DisturbanceSource::kZero
                                ? s.mission.speed + s.current_I.norm()
                                : s.current_I.norm();
    REQUIRE(b.d_tilde.value == Approx(expected).epsilon(1e-15));
    // What the run reached (unscaled, every row) stays within the bound by construction.
    const LoopSignals signals = CalcLoopSignals(s, r, 0);
    double reached = 0.0;
    for (std::size_t k = 0; k < signals.t.size(); ++k)
      reached = std::max(reached, (signals.d[k] - signals.d_hat[k]).norm());
    REQUIRE(reached > 0.0);
    REQUIRE(reached <= b.d_tilde.value * (1.0 + 1e-12));
  }
  // A scheduled estimate error is not fixed by the scenario's construction: measured.
  s.vehicles[0].disturbance = DisturbanceSource::kExact;
  s.vehicles[0].perturbation.kind = PerturbationSchedule::Kind::kEstimateError;
  s.vehicles[0].perturbation.start = 60.0;
  s.vehicles[0].perturbation.interval = 10.0;
  s.vehicles[0].perturbation.values = {Vector2<double>(0.02, 0.0), Vector2<double>(0.0, -0.03)};
  const InputBounds b = MeasureInputBounds(s, Simulate(s), 0, InputBoundOptions{});
  REQUIRE(b.d_tilde.provenance.source == Source::kMeasured);
  REQUIRE(b.d_tilde.value == Approx(0.03 * kDefaultBoundFactor).epsilon(1e-9));
}

TEST_CASE("InputBounds: a scheduled current is part of d, so d~ is measured, not by construction",
          "[checks][bounds]") {
  Scenario s = MakeBuiltinScenario("S1");
  s.vehicles[0].perturbation.kind = PerturbationSchedule::Kind::kCurrent;
  s.vehicles[0].perturbation.start = 60.0;
  s.vehicles[0].perturbation.interval = 10.0;
  s.vehicles[0].perturbation.values = {Vector2<double>(0.0, 0.04)};
  const InputBounds b = MeasureInputBounds(s, Simulate(s), 0, InputBoundOptions{});
  REQUIRE(b.d_tilde.provenance.source == Source::kMeasured);
  REQUIRE(b.d_tilde.value == Approx(0.04 * kDefaultBoundFactor).epsilon(1e-9));
  // The monitors' signals keep the constant current (what they assume and test).
  const LoopSignals constant = CalcLoopSignals(s, Simulate(s), 0);
  double reached = 0.0;
  for (std::size_t k = 0; k < constant.t.size(); ++k)
    reached = std::max(reached, (constant.d[k] - constant.d_hat[k]).norm());
  REQUIRE(reached == 0.0);
}

TEST_CASE(
    "InputBounds: a delta range widens u~ and |w| to every delta of it, and the realism is refused",
    "[checks][bounds]") {
  const Scenario s = MakeBuiltinScenario("S1");
  const SimulationResult r = Simulate(s);
  const InputBounds point = MeasureInputBounds(s, r, 0, InputBoundOptions{});
  InputBoundOptions o;
  o.delta_lo = -0.2;
  o.delta_hi = -0.01;
  const InputBounds range = MeasureInputBounds(s, r, 0, o);
  // The yaw-rate error weighs ten times more at delta = -0.2 than at -0.02.
  REQUIRE(range.u_tilde.value > 2.0 * point.u_tilde.value);
  REQUIRE(range.w.value > point.w.value);
  REQUIRE(range.v.value == point.v.value);
  REQUIRE(range.u_tilde.provenance.detail.find("over delta in [-0.2, -0.01]") != std::string::npos);
  o.delta_hi = 0.01;
  REQUIRE_THROWS_WITH(MeasureInputBounds(s, r, 0, o), Catch::Contains("delta range"));
  const Scenario trial = MakeBuiltinScenario("S4");
  REQUIRE_THROWS_WITH(MeasureInputBounds(trial, Simulate(trial), 0, InputBoundOptions{}),
                      Catch::Contains("realism.enabled"));
}

TEST_CASE("InputBounds: a follower's d~ is its measured estimate error", "[checks][bounds]") {
  const Scenario s = MakeBuiltinScenario("S3");
  const SimulationResult r = Simulate(s);
  const std::size_t v2 = static_cast<std::size_t>(FindVehicle(s, "v2"));
  const InputBounds b = MeasureInputBounds(s, r, v2, InputBoundOptions{});
  REQUIRE(b.d_tilde.provenance.source == Source::kMeasured);
  REQUIRE(b.d_tilde.value > 0.0);
  REQUIRE(std::isfinite(b.d_tilde.value));
}

TEST_CASE("InputBounds: bad options name the option", "[checks][bounds]") {
  const Scenario s = MakeBuiltinScenario("S1");
  const SimulationResult r = Simulate(s);
  InputBoundOptions o;
  o.factor = 0.9;
  REQUIRE_THROWS_WITH(MeasureInputBounds(s, r, 0, o), Catch::Contains("--bound-factor = 0.9"));
  o.factor = 1.2;
  o.window.from = r.duration;  // no row in the window
  REQUIRE_THROWS_AS(MeasureInputBounds(s, r, 0, o), ParameterError);
  REQUIRE_THROWS_WITH(MeasureInputBounds(s, r, 0, o), Catch::Contains("holds no row of the run"));
  o.window.from = 60.0;
  REQUIRE_THROWS_WITH(MeasureInputBounds(s, r, 5, o), Catch::Contains("vehicle index = 5"));
  o.v.value = -0.1;
  REQUIRE_THROWS_WITH(MeasureInputBounds(s, r, 0, o), Catch::Contains("--v"));
}

double JsonBound(const nlohmann::json& j) { return j.get<double>(); }

TEST_CASE(
    "InputBounds: certify, geometry and tune give one vehicle the same bounds and the same "
    "certified bound",
    "[checks][bounds][cli]") {
  namespace fs = std::filesystem;
  using shoal::testing::ReadText;
  using shoal::testing::RunShoal;
  const shoal::testing::TempDir tmp("shoal_input_bounds_test");
  const fs::path& dir = tmp.path();
  const Scenario s = MakeBuiltinScenario("S3");
  const std::size_t index = static_cast<std::size_t>(FindVehicle(s, "v1"));
  const InputBounds expected = MeasureInputBounds(s, Simulate(s), index, InputBoundOptions{});
  REQUIRE(expected.UsesW());

  REQUIRE(RunShoal("certify S3 --vehicle v1 --out '" + (dir / "cert.json").string() + "'",
                   dir / "c.log") == 0);
  const proofs::Certificate cert =
      proofs::ParseCertificateJson(ReadText(dir / "cert.json"), "cert.json");
  // theta = 0.5 in every command below, as certify's default.
  REQUIRE(RunShoal("geometry S3 --theta 0.5 --out '" + (dir / "geometry").string() + "'",
                   dir / "g.log") <= 1);
  const nlohmann::json geometry =
      nlohmann::json::parse(ReadText(dir / "geometry" / "geometry.json"));
  nlohmann::json ball;
  for (const nlohmann::json& b : geometry.at("certified_separation").at("balls")) {
    if (b.at("vehicle") == "v1") ball = b;
  }
  REQUIRE_FALSE(ball.is_null());
  // tune at the scenario's own delta (its bounds hold for every delta of the box).
  REQUIRE(
      RunShoal("tune S3 --vehicle v1 --delta=-0.02,-0.02 --divisions 1 --refinements 0 --out '" +
                   (dir / "tune").string() + "'",
               dir / "t.log") <= 1);
  const nlohmann::json tune = nlohmann::json::parse(ReadText(dir / "tune" / "tune.json"));

  for (const auto& [key, bound] :
       {std::pair<std::string, const InputBound*>{"u_tilde", &expected.u_tilde},
        {"v", &expected.v},
        {"d_tilde", &expected.d_tilde},
        {"w", &expected.w}}) {
    INFO(key);
    REQUIRE(cert.inputs.at("bound." + key).hi == bound->value);
    REQUIRE(cert.provenance.at("bound." + key).source == bound->provenance.source);
    REQUIRE(JsonBound(ball.at("bounds").at(key)) == bound->value);
    REQUIRE(ball.at("provenance").at("bound." + key).at("source") ==
            proofs::ToString(bound->provenance.source));
    REQUIRE(JsonBound(tune.at("bounds").at(key)) == bound->value);
    REQUIRE(tune.at("bounds").at("provenance").at("bound." + key).at("source") ==
            proofs::ToString(bound->provenance.source));
  }
  // One vehicle, one certified bound: certify's, the geometry ball's and tune's for the
  // scenario's gains.
  REQUIRE(cert.verdict() == proofs::Verdict::kPassed);
  const double bound_e = cert.conclusions.at("ultimate_bound_e").hi;
  REQUIRE(ball.at("ultimate_bound_e").get<double>() == bound_e);
  REQUIRE(tune.at("scenario_gains").at("bound_e").get<double>() == bound_e);
  // Conditional everywhere: the bounds are measured.
  REQUIRE(cert.standing() == proofs::Standing::kConditional);
  REQUIRE(ReadText(dir / "c.log").find("passed, conditional") != std::string::npos);
}

}  // namespace
}  // namespace shoal::checks
