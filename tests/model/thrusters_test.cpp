// The MEDUSA's two thrusters (core/model/thrusters.h, thesis Sec. 3.5): the allocation and its
// inverse, the saturation, the validation, the simulation's use of them and the allocation-free
// step.
#include "core/model/thrusters.h"

#include <catch2/catch.hpp>
#include <rapidcheck/catch.h>

#include <cmath>

#include "core/common/validate.h"
#include "core/sim/simulation.h"
#include "tests/common/allocation_counter.h"

namespace shoal {
namespace {

TEST_CASE("Thrusters: tau_u = Fs + Fp and tau_r = 0.15 (Fp - Fs), and the allocation inverts it",
          "[core][model]") {
  // A turn to starboard (tau_r > 0, r > 0 clockwise from above) pushes harder on the port side.
  const Vector2<double> forces = CalcThrusterForces(Vector2<double>(10.0, 1.5), 0.15);
  REQUIRE(forces(0) == Approx(0.0).margin(1e-12));  // Fs = (10 - 1.5 / 0.15) / 2
  REQUIRE(forces(1) == Approx(10.0));               // Fp = (10 + 1.5 / 0.15) / 2
  const Vector2<double> tau = CalcThrusterTau(Vector2<double>(3.0, 1.0), 0.15);
  REQUIRE(tau(0) == 4.0);
  REQUIRE(tau(1) == Approx(-0.3));
  rc::prop("CalcThrusterTau(CalcThrusterForces(tau)) = tau", [] {
    const Vector2<double> t(*rc::gen::inRange(-5000, 5000) * 0.01,
                            *rc::gen::inRange(-1000, 1000) * 0.01);
    const Vector2<double> back = CalcThrusterTau(CalcThrusterForces(t, 0.15), 0.15);
    RC_ASSERT(std::abs(back(0) - t(0)) <= 1e-12 * (1.0 + std::abs(t(0))));
    RC_ASSERT(std::abs(back(1) - t(1)) <= 1e-12 * (1.0 + std::abs(t(1))));
  });
}

TEST_CASE(
    "Thrusters: each force is clipped to its limits, and within them the command passes bit for "
    "bit",
    "[core][model]") {
  ThrusterConfig c;
  c.enabled = true;
  c.max_forward = 20.0;
  c.max_reverse = 10.0;
  rc::prop("the delivered forces are within the limits, and equal the command when it is", [&c] {
    const Vector2<double> t(*rc::gen::inRange(-8000, 8000) * 0.01,
                            *rc::gen::inRange(-1500, 1500) * 0.01);
    const ThrusterOutput out = ApplyThrusters(c, t);
    for (int k = 0; k < 2; ++k) {
      RC_ASSERT(out.forces(k) <= c.max_forward);
      RC_ASSERT(out.forces(k) >= -c.max_reverse);
    }
    const bool within = (out.commanded.array() <= c.max_forward).all() &&
                        (out.commanded.array() >= -c.max_reverse).all();
    RC_ASSERT(out.saturated == !within);
    if (within) RC_ASSERT(out.tau == t);
    RC_ASSERT(ThrusterTau(c, t) == out.tau);
  });
  // A pure yaw command past the differential: both thrusters at their limits, the starboard one
  // in reverse.
  const ThrusterOutput yaw = ApplyThrusters(c, Vector2<double>(0.0, 6.0));
  REQUIRE(yaw.saturated);
  REQUIRE(yaw.forces(0) == -10.0);
  REQUIRE(yaw.forces(1) == 20.0);
  REQUIRE(yaw.tau(0) == 10.0);  // the clipping also changes the surge force
  REQUIRE(yaw.tau(1) == Approx(4.5));
  // Disabled: the command as it is, never saturated.
  c.enabled = false;
  const ThrusterOutput off = ApplyThrusters(c, Vector2<double>(0.0, 60.0));
  REQUIRE_FALSE(off.saturated);
  REQUIRE(off.tau == Vector2<double>(0.0, 60.0));
  REQUIRE(ThrusterTau(c, Vector2<double>(0.0, 60.0)) == Vector2<double>(0.0, 60.0));
  // A non-finite command is not a saturation (it is refused upstream: no NaN reaches a command).
  c.enabled = true;
  REQUIRE_FALSE(ApplyThrusters(c, Vector2<double>(std::nan(""), 0.0)).saturated);
  // The default is the thesis's unsaturated model.
  REQUIRE_FALSE(ThrusterConfig{}.enabled);
}

TEST_CASE("Thrusters: bad limits name the field, the value and what is allowed",
          "[core][model][errors]") {
  ThrusterConfig c;
  c.max_forward = 0.0;
  REQUIRE_THROWS_WITH(ValidateThrusterConfig(c, "vehicles[0].thrusters"),
                      Catch::Contains("vehicles[0].thrusters.max_forward = 0"));
  c = ThrusterConfig{};
  c.arm = std::nan("");
  REQUIRE_THROWS_WITH(ValidateThrusterConfig(c, "vehicles[0].thrusters"),
                      Catch::Contains("vehicles[0].thrusters.arm"));
  c = ThrusterConfig{};
  c.max_reverse = -1.0;
  REQUIRE_THROWS_AS(ValidateThrusterConfig(c, "t"), ParameterError);
  Scenario s = MakeBuiltinScenario("S4");
  s.vehicles[1].thrusters.max_reverse = INFINITY;
  REQUIRE_THROWS_WITH(ValidateScenario(s), Catch::Contains("vehicles[1].thrusters.max_reverse"));
}

TEST_CASE(
    "Thrusters: S1-S3 run as the thesis simulated them, S4-S6 on the thrusters, and S2 followers "
    "would saturate",
    "[sim][model]") {
  for (const char* key : {"S1", "S2", "S3"}) {
    for (const VehicleConfig& v : MakeBuiltinScenario(key).vehicles)
      REQUIRE_FALSE(v.thrusters.enabled);
  }
  for (const char* key : {"S4", "S4-improved", "S6"}) {
    for (const VehicleConfig& v : MakeBuiltinScenario(key).vehicles) REQUIRE(v.thrusters.enabled);
  }
  REQUIRE_FALSE(
      MakeBuiltinScenario("S5").vehicles[1].thrusters.enabled);  // the SeaCat: no actuator model
  // S2 on the thrusters: the followers' inner loops (gain 1/|delta| = 50 on the lateral error)
  // ask for hundreds of N m at each segment change; the thrusters give 6.5 N m.
  Scenario s = MakeBuiltinScenario("S2");
  const SimulationResult free = Simulate(s);
  for (VehicleConfig& v : s.vehicles) v.thrusters.enabled = true;
  const SimulationResult limited = Simulate(s);
  long saturated = 0;
  for (double x : limited.Column("follower1/saturated")) saturated += x > 0.0 ? 1 : 0;
  REQUIRE(saturated > 50);
  for (double x : free.Column("follower1/saturated")) REQUIRE(x == 0.0);
  double worst_free = 0.0, worst_limited = 0.0;
  for (std::size_t k = 0; k < free.time.size(); ++k) {
    if (free.time[k] < 60.0) continue;
    worst_free = std::max(worst_free, free.Column("follower1/e")[k]);
    worst_limited = std::max(worst_limited, limited.Column("follower1/e")[k]);
  }
  INFO("follower1 max |e| after 60 s: " << worst_free << " m unlimited, " << worst_limited
                                        << " m on the thrusters");
  REQUIRE(worst_free < 0.25);
  REQUIRE(worst_limited > 1.0);
  // The delivered forces are logged within the limits, and on a saturated row they give another
  // tau than the one commanded.
  const auto& fs = limited.Column("follower1/F_s");
  const auto& fp = limited.Column("follower1/F_p");
  const auto& sat = limited.Column("follower1/saturated");
  for (std::size_t k = 0; k < fs.size(); ++k) {
    REQUIRE(std::abs(fs[k]) <= 21.6);
    REQUIRE(std::abs(fp[k]) <= 21.6);
    if (sat[k] > 0.0) {
      const Vector2<double> commanded(limited.Column("follower1/tau_u")[k],
                                      limited.Column("follower1/tau_r")[k]);
      REQUIRE(CalcThrusterTau(Vector2<double>(fs[k], fp[k]), 0.15) != commanded);
    }
  }
}

TEST_CASE("Thrusters: ApplyThrusters allocates nothing", "[core][alloc]") {
  if (!testing::AllocationCountingAvailable()) {
    WARN("allocation counting is unavailable in this build (sanitizer); skipped");
    return;
  }
  const ThrusterConfig c;
  double sink = 0.0;
  const testing::AllocationCounter counter;
  for (int i = 0; i < 1000; ++i)
    sink += ApplyThrusters(c, Vector2<double>(0.1 * i, 0.01 * i)).tau(1);
  REQUIRE(counter.count() == 0);
  REQUIRE(std::isfinite(sink));
}

}  // namespace
}  // namespace shoal
