// One vehicle's law pair (core/control/vehicle_loop.h): the laws it composes, bit for bit, its
// state, its degraded behaviour, no allocation, and the scalars it runs on.
#include "core/control/vehicle_loop.h"

#include <cmath>
#include <limits>

#include <catch2/catch.hpp>
#include <rapidcheck.h>
#include <rapidcheck/catch.h>

#include "core/common/validate.h"
#include "tests/common/allocation_counter.h"

namespace shoal {
namespace {

VehicleLoopParameters<double> Thesis(ControllerKind kind) {
  VehicleLoopParameters<double> p;
  p.kind = kind;
  return p;
}

VehicleLoopInputs<double> SomeInputs(double x, double y, double psi, double u, double v, double r) {
  return MakeVehicleLoopInputs<double>(Vector2<double>(x, y), psi, Rotation(psi),
                                       Vector3<double>(u, v, r), Vector2<double>(1.0, -2.0),
                                       Vector2<double>(0.3, 0.1));
}

TEST_CASE("VehicleLoop: outer-inner is (4.11) then (4.22), bit for bit", "[control][loop]") {
  const VehicleLoopParameters<double> p = Thesis(ControllerKind::kOuterInner);
  const VehicleLoop<double> loop(p);
  const OuterLoopController<double> outer(p.outer);
  const InnerLoopController<double> inner(p.model, p.inner);
  rc::prop("the report is the two laws' output", [&] {
    const double x = *rc::gen::inRange(-50000, 50000) / 1000.0;
    const double y = *rc::gen::inRange(-50000, 50000) / 1000.0;
    const double psi = *rc::gen::inRange(-3141, 3141) / 1000.0;
    const double u = *rc::gen::inRange(-1000, 1000) / 1000.0;
    const double v = *rc::gen::inRange(-200, 200) / 1000.0;
    const double r = *rc::gen::inRange(-500, 500) / 1000.0;
    const VehicleLoopInputs<double> in = SomeInputs(x, y, psi, u, v, r);
    const StepReport<double> step = loop.CalcStep(in, nullptr);
    const OuterLoopCommand<double> cmd = outer.CalcControl(in.p_I, psi, in.pd_I, in.d_I);
    const Vector2<double> tau = inner.CalcControl(in.nu, cmd.u_d, cmd.r_d);
    RC_ASSERT(step.u_d == cmd.u_d);
    RC_ASSERT(step.r_d == cmd.r_d);
    RC_ASSERT(step.tau == tau);
    RC_ASSERT(step.e == cmd.error.e);
    RC_ASSERT(step.e_prime == cmd.error.e_prime);
    RC_ASSERT(step.psi_d == psi);
    RC_ASSERT(step.nu_tilde == Vector3<double>(u - cmd.u_d, v, r - cmd.r_d));
    RC_ASSERT(step.status == StepStatus::kOk);
    // The same error given directly (a follower's path generator) gives the same command.
    const StepReport<double> from_error = loop.CalcStep(
        MakeVehicleLoopInputsFromError<double>(cmd.error.e, psi, in.R, in.nu, in.d_I), nullptr);
    RC_ASSERT(from_error.tau == step.tau);
  });
}

TEST_CASE("VehicleLoop: full information is (4.8) with the sway fed forward", "[control][loop]") {
  const VehicleLoopParameters<double> p = Thesis(ControllerKind::kFullInformation);
  const VehicleLoop<double> loop(p);
  const OuterLoopController<double> outer(p.outer);
  const VehicleLoopInputs<double> in = SomeInputs(3.0, -4.0, 0.4, 0.5, 0.07, -0.1);
  const StepReport<double> step = loop.CalcStep(in, nullptr);
  const OuterLoopCommand<double> cmd =
      outer.CalcFullInformationControl(in.p_I, in.psi, in.pd_I, in.d_I, 0.07);
  REQUIRE(step.u_d == cmd.u_d);
  REQUIRE(step.r_d == cmd.r_d);
  // The sway enters: another v gives another yaw-rate command, while (4.11) ignores v.
  VehicleLoopInputs<double> other = in;
  other.nu(1) = -0.07;
  REQUIRE(loop.CalcStep(other, nullptr).r_d != step.r_d);
  const VehicleLoop<double> plain(Thesis(ControllerKind::kOuterInner));
  REQUIRE(plain.CalcStep(other, nullptr).r_d == plain.CalcStep(in, nullptr).r_d);
}

TEST_CASE("VehicleLoop: heading/surge is (6.2)-(6.5) and the PID, with its state",
          "[control][loop]") {
  const VehicleLoopParameters<double> p = Thesis(ControllerKind::kHeadingSurge);
  const VehicleLoop<double> loop(p);
  const HeadingSurgeController<double> heading(p.heading);
  const HeadingPidController<double> pid(p.model, p.pid);
  VehicleLoopState<double> state;
  HeadingSurgeState<double> hs;
  HeadingPidState<double> ps;
  const double period = 0.2;
  double psi_d_before = 0.0;
  for (int k = 0; k < 50; ++k) {
    const double t = period * k;
    VehicleLoopInputs<double> in =
        SomeInputs(5.0 * std::cos(0.1 * t), 2.0 * t, 0.05 * k, 0.4, 0.01, 0.02);
    in.period = period;
    const StepReport<double> step = loop.CalcStep(in, &state);
    const bool had = hs.initialized;
    const HeadingSurgeCommand<double> cmd =
        heading.CalcControl(in.p_I, in.psi, in.pd_I, in.d_I, period, &hs);
    const Vector2<double> tau = pid.CalcControl(in.nu, in.psi, cmd.u_d, cmd.psi_d, period, &ps);
    INFO("step " << k);
    REQUIRE(step.tau == tau);
    REQUIRE(step.u_d == cmd.u_d);
    REQUIRE(step.psi_d == cmd.psi_d);
    REQUIRE(step.r_d == (had ? math::WrapToPi(cmd.psi_d - psi_d_before) / period : 0.0));
    REQUIRE(step.holding == cmd.holding);
    REQUIRE(state.heading.psi_d == hs.psi_d);
    REQUIRE(state.pid.integral_psi == ps.integral_psi);
    psi_d_before = cmd.psi_d;
  }
}

TEST_CASE("VehicleLoop: with the surge from RPM the inner loops read u = u_d (Remark 6)",
          "[control][loop]") {
  for (const ControllerKind kind : {ControllerKind::kOuterInner, ControllerKind::kHeadingSurge}) {
    const VehicleLoop<double> loop(Thesis(kind));
    VehicleLoopInputs<double> in = SomeInputs(2.0, 1.0, 0.3, 0.9, 0.0, 0.05);
    in.period = 0.2;
    in.surge_from_command = true;
    VehicleLoopState<double> a;
    const StepReport<double> rpm = loop.CalcStep(in, &a);
    // Whatever u is measured, the command is the same: the surge loop does not close on u.
    in.nu(0) = -0.4;
    VehicleLoopState<double> b;
    REQUIRE(loop.CalcStep(in, &b).tau == rpm.tau);
    in.surge_from_command = false;
    VehicleLoopState<double> c;
    REQUIRE(loop.CalcStep(in, &c).tau(0) != rpm.tau(0));
  }
}

TEST_CASE("VehicleLoop: a non-finite command is replaced by zero thrust and reported",
          "[control][loop]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const ControllerKind kind : {ControllerKind::kOuterInner, ControllerKind::kFullInformation,
                                    ControllerKind::kHeadingSurge}) {
    const VehicleLoop<double> loop(Thesis(kind));
    VehicleLoopInputs<double> in = SomeInputs(2.0, 1.0, 0.3, 0.5, 0.0, 0.05);
    in.period = 0.2;
    in.d_I(0) = nan;
    VehicleLoopState<double> state;
    const StepReport<double> step = loop.CalcStep(in, &state);
    REQUIRE(step.status == StepStatus::kInvalidCommand);
    REQUIRE(step.tau == Vector2<double>::Zero());
    REQUIRE(step.u_d == 0.0);
    REQUIRE(step.r_d == 0.0);
    REQUIRE(step.psi_d == 0.0);
    // A finite input is the law's (negative control).
    in.d_I(0) = 0.3;
    VehicleLoopState<double> fresh;
    REQUIRE(loop.CalcStep(in, &fresh).status == StepStatus::kOk);
  }
}

TEST_CASE("VehicleLoop: only the kind's gains are read and checked", "[control][loop]") {
  VehicleLoopParameters<double> p = Thesis(ControllerKind::kHeadingSurge);
  p.outer.delta = 0.5;  // invalid for (4.11), unused by heading/surge
  REQUIRE_NOTHROW(VehicleLoop<double>(p));
  p.kind = ControllerKind::kOuterInner;
  REQUIRE_THROWS_AS(VehicleLoop<double>(p), ParameterError);
  p = Thesis(ControllerKind::kOuterInner);
  p.heading.n = -1.0;  // invalid for (6.2), unused by outer-inner
  REQUIRE_NOTHROW(VehicleLoop<double>(p));
  p.kind = ControllerKind::kHeadingSurge;
  REQUIRE_THROWS_AS(VehicleLoop<double>(p), ParameterError);
}

TEST_CASE("VehicleLoop: a step allocates nothing", "[control][loop][alloc]") {
  if (!testing::AllocationCountingAvailable()) {
    WARN("allocation counting is unavailable in this build (sanitizer); skipped");
    return;
  }
  const VehicleLoop<double> outer_inner(Thesis(ControllerKind::kOuterInner));
  const VehicleLoop<double> heading(Thesis(ControllerKind::kHeadingSurge));
  VehicleLoopState<double> state;
  double checksum = 0.0;
  testing::AllocationCounter counter;
  for (int k = 0; k < 1000; ++k) {
    VehicleLoopInputs<double> in = SomeInputs(0.01 * k, -0.02 * k, 0.003 * k, 0.4, 0.0, 0.01);
    in.period = 0.2;
    checksum += outer_inner.CalcStep(in, nullptr).tau.sum();
    checksum += heading.CalcStep(in, &state).tau.sum();
    checksum += outer_inner.CalcInner(in.nu, 0.5, 0.0).sum();
  }
  REQUIRE(counter.count() == 0);
  REQUIRE(std::isfinite(checksum));
}

TEST_CASE("VehicleLoop: AutoDiff carries the derivative of the command", "[control][loop]") {
  // The same code on AutoDiff: d(tau)/d(x), checked against a central difference in double.
  const VehicleLoopParameters<double> p = Thesis(ControllerKind::kOuterInner);
  VehicleLoopParameters<AutoDiffXd> pa;
  pa.kind = p.kind;
  pa.model = p.model.cast<AutoDiffXd>();
  pa.outer = p.outer.cast<AutoDiffXd>();
  pa.inner = p.inner.cast<AutoDiffXd>();
  const VehicleLoop<AutoDiffXd> loop_a(pa);
  const VehicleLoop<double> loop_d(p);
  const double x = 3.0, y = -4.0, psi = 0.4;
  const AutoDiffXd xa(x, Eigen::VectorXd::Unit(1, 0));
  const AutoDiffXd psi_a(psi, Eigen::VectorXd::Zero(1));
  auto ad = [](double value) { return AutoDiffXd(value, Eigen::VectorXd::Zero(1)); };
  const VehicleLoopInputs<AutoDiffXd> in = MakeVehicleLoopInputs<AutoDiffXd>(
      Vector2<AutoDiffXd>(xa, ad(y)), psi_a, Rotation(psi_a),
      Vector3<AutoDiffXd>(ad(0.5), ad(0.0), ad(0.05)), Vector2<AutoDiffXd>(ad(1.0), ad(-2.0)),
      Vector2<AutoDiffXd>(ad(0.3), ad(0.1)));
  const StepReport<AutoDiffXd> step = loop_a.CalcStep(in, nullptr);
  const double h = 1e-6;
  const Vector2<double> plus =
      loop_d.CalcStep(SomeInputs(x + h, y, psi, 0.5, 0.0, 0.05), nullptr).tau;
  const Vector2<double> minus =
      loop_d.CalcStep(SomeInputs(x - h, y, psi, 0.5, 0.0, 0.05), nullptr).tau;
  for (int i = 0; i < 2; ++i) {
    INFO("tau(" << i << ")");
    REQUIRE(step.tau(i).value() ==
            Approx(loop_d.CalcStep(SomeInputs(x, y, psi, 0.5, 0.0, 0.05), nullptr).tau(i)));
    REQUIRE(step.tau(i).derivatives()(0) == Approx((plus(i) - minus(i)) / (2.0 * h)).epsilon(1e-6));
  }
}

}  // namespace
}  // namespace shoal
