// The hot path (control, guidance and model steps) allocates nothing and throws nothing.
#include <cmath>
#include <limits>

#include <catch2/catch.hpp>

#include "core/control/heading_surge.h"
#include "core/control/inner_loop.h"
#include "core/control/outer_loop.h"
#include "core/guidance/mission.h"
#include "core/model/vehicle_model.h"
#include "core/sim/rk4.h"
#include "tests/common/allocation_counter.h"

namespace shoal {
namespace {

// The thesis's loops with their default gains on a vehicle model (the MEDUSA by default, or the
// second model of core/model/vehicle_model.h), built once per test (outside any count).
struct Loops {
  explicit Loops(const VehicleModel<double>& m = {}) : model(m) {}
  VehicleModel<double> model;
  OuterLoopController<double> outer{OuterLoopGains<double>{}};
  InnerLoopController<double> inner{model, InnerLoopGains<double>{}};
  HeadingSurgeController<double> heading{HeadingSurgeGains<double>{}};
  HeadingPidController<double> pid{model, HeadingPidGains<double>{}};
  Mission mission{MakeLawnmowerSpec()};
};

TEST_CASE("NoAllocation: the allocation counter sees allocations (negative control)",
          "[core][alloc]") {
  if (!testing::AllocationCountingAvailable()) {
    WARN("allocation counting is unavailable in this build (sanitizer); skipped");
    return;
  }
  testing::AllocationCounter counter;
  std::vector<double>* v = new std::vector<double>(100);
  Eigen::VectorXd dynamic = Eigen::VectorXd::Ones(50);
  const long seen = counter.count();
  delete v;
  REQUIRE(dynamic.sum() == 50.0);
  REQUIRE(seen >= 3);  // the vector object, its buffer and Eigen's aligned buffer
}

TEST_CASE("NoAllocation: outer, inner, heading/PID, mission, model and RK4 steps allocate nothing",
          "[core][alloc]") {
  if (!testing::AllocationCountingAvailable()) {
    WARN("allocation counting is unavailable in this build (sanitizer); skipped");
    return;
  }
  const VehicleModel<double> vehicle =
      GENERATE(VehicleModel<double>(), VehicleModel<double>(CyberShip2Parameters<double>()));
  CAPTURE(vehicle.name());
  const Loops loops(vehicle);
  const auto& [model, outer, inner, heading, pid, mission] = loops;
  HeadingSurgeState<double> heading_state;
  HeadingPidState<double> pid_state;
  VehicleState<double> x;
  x << 0.0, -10.0, 1.5, 0.0, 0.0, 0.0;
  double checksum = 0.0;

  testing::AllocationCounter counter;
  for (int k = 0; k < 1000; ++k) {
    const double t = 0.37 * k;
    const PathSample<double> target = mission.Evaluate(t);
    const OuterLoopCommand<double> c =
        outer.CalcControl(x.head<2>(), x(2), target.pd_I, target.pd_dot_I);
    const OuterLoopCommand<double> f =
        outer.CalcFullInformationControl(x.head<2>(), x(2), target.pd_I, target.pd_dot_I, x(4));
    const Vector2<double> tau = inner.CalcControl(x.tail<3>(), c.u_d, c.r_d);
    const Vector2<double> tau_full = inner.CalcFullControl(x.tail<3>(), f.u_d, f.r_d, 0.0, 0.0);
    const HeadingSurgeCommand<double> h =
        heading.CalcControl(x.head<2>(), x(2), target.pd_I, target.pd_dot_I, 0.2, &heading_state);
    const Vector2<double> tau_pid =
        pid.CalcControl(x.tail<3>(), x(2), h.u_d, h.psi_d, 0.2, &pid_state);
    const VehicleState<double> x_dot =
        CalcStateDerivative(model, x, tau, Vector2<double>(0.1, 0.0));
    // The loops by name, not the structured bindings (clang 14 cannot capture those).
    x = Rk4Step(
        [&loops](double stage_t, const VehicleState<double>& s) {
          const PathSample<double> p = loops.mission.Evaluate(stage_t);
          const OuterLoopCommand<double> cmd =
              loops.outer.CalcControl(s.head<2>(), s(2), p.pd_I, p.pd_dot_I);
          return CalcStateDerivative(loops.model, s,
                                     loops.inner.CalcControl(s.tail<3>(), cmd.u_d, cmd.r_d),
                                     Vector2<double>(0.0, 0.0));
        },
        t, x, 0.01);
    // The sea-trial vehicles' RPM surge (Sec. 6.1), the model's steady surge.
    const double u_rpm = CalcSteadySurge(model, tau(0));
    checksum += tau.sum() + tau_full.sum() + tau_pid.sum() + x_dot.sum() + x.sum() + u_rpm;
  }
  const long allocations = counter.count();
  REQUIRE(std::isfinite(checksum));
  REQUIRE(allocations == 0);
}

TEST_CASE("NoAllocation: steps do not throw on non-finite inputs", "[core][alloc]") {
  const Loops loops(
      GENERATE(VehicleModel<double>(), VehicleModel<double>(CyberShip2Parameters<double>())));
  const auto& [model, outer, inner, heading, pid, mission] = loops;
  HeadingSurgeState<double> hs;
  HeadingPidState<double> ps;
  const double nan = std::nan("");
  const Vector2<double> bad(nan, INFINITY);
  REQUIRE_NOTHROW(outer.CalcControl(bad, nan, bad, bad));
  REQUIRE_NOTHROW(inner.CalcControl(Vector3<double>(nan, 0.0, INFINITY), nan, nan));
  REQUIRE_NOTHROW(heading.CalcControl(bad, nan, bad, bad, 0.2, &hs));
  REQUIRE_NOTHROW(pid.CalcControl(Vector3<double>(nan, nan, nan), nan, nan, nan, 0.2, &ps));
  REQUIRE_NOTHROW(CalcNuDot(model, Vector3<double>(nan, INFINITY, nan), bad));
  REQUIRE(CalcSteadySurge(model, nan) == 0.0);
  REQUIRE_NOTHROW(mission.Evaluate(nan));
  REQUIRE_NOTHROW(
      mission.Evaluate(std::numeric_limits<double>::infinity()));  // a double (INFINITY is a float)
}

}  // namespace
}  // namespace shoal
