// A vehicle's main loop with shoal's laws, the pattern a FAROL or MOOS-IvP user would copy.
//
// At start-up the outer loop's gains are certified (Prop. 4.2) for the input bounds the vehicle
// is built for, and the loop refuses to start unless the certificate passes. Then every tick:
// the navigation state in, torques out, with no allocation and no exception. The outer law
// (4.11) runs at 5 Hz (the MEDUSAs' rate) and is held between ticks, the inner law (4.22) at
// 50 Hz. Here the "vehicle" is shoal's MEDUSA model (3.13) integrated at 100 Hz between ticks;
// on a real vehicle the state comes from its navigation filter and the torques go to its thruster
// allocation.
//
// The offset is delta = -0.1 m, not the thesis's -0.02 m: the sampled law holds only while the
// period is below 2 |delta| / |d| (docs/sampled.md), which is 0.08 s (12.5 Hz) at -0.02 m and
// 0.4 s (2.5 Hz) at -0.1 m for the 0.5 m/s mission. The Prop. 4.2 certificate is for the
// continuous law; the loop as sampled is checked here by its outcome (exit 1 if it loses track).
#include <cmath>
#include <cstdio>

#include "core/control/vehicle_loop.h"
#include "core/guidance/mission.h"
#include "core/model/medusa_model.h"
#include "core/sim/rk4.h"
#include "proofs/certificate.h"
#include "proofs/prop42.h"

int main() {
  using namespace shoal;
  const MedusaParameters<double> model;  // Table 3.2
  OuterLoopGains<double> gains;          // K = 0.5 I, n = 5 m (Sec. 7.1)
  gains.delta = -0.1;
  const InnerLoopGains<double> inner_gains;  // k_u = k_r = 10

  // 1. Start-up: certify the gains for the bounds this vehicle is built for. The bounds on u~
  //    and v are assumed (the certificate says "conditional"); d is known exactly here.
  proofs::Prop42Inputs in = proofs::Prop42InputsFromGains(gains, 0.5);
  in.u_tilde = 0.05;
  in.v = 0.02;
  in.d_tilde = 0.0;
  proofs::Certificate cert = proofs::CertifyProp42(in);
  cert.provenance["bound.u_tilde"] = {proofs::Source::kAssumed, "the vehicle's design bound"};
  cert.provenance["bound.v"] = {proofs::Source::kAssumed, "the vehicle's design bound"};
  cert.provenance["bound.d_tilde"] = {proofs::Source::kExogenous, "0: d is known"};
  std::printf("start-up: Prop. 4.2 %s\n", proofs::DescribeVerdict(cert).c_str());
  if (cert.verdict() != proofs::Verdict::kPassed) {
    std::printf("refusing to start: the gains are not certified\n");
    return 1;
  }
  std::printf("certified ultimate bound |e| <= %.4f m (continuous law, for the bounds above)\n",
              cert.conclusions.at("ultimate_bound_e").hi);

  // 2. The loop: the vehicle's law pair, built (and validated) once. Everything below allocates
  //    nothing. (A continuous or same-rate loop calls loop.CalcStep(inputs, &state), which returns
  //    the whole StepReport; a sampled outer law holds its command, so it calls the two halves.)
  VehicleLoopParameters<double> laws;
  laws.kind = ControllerKind::kOuterInner;
  laws.model = model;
  laws.outer = gains;
  laws.inner = inner_gains;
  const VehicleLoop<double> loop(laws);
  const Mission mission(MakeLawnmowerSpec(0.5, 40.0, 10.0));
  constexpr double kPlantDt = 0.01;  // the stand-in vehicle
  constexpr int kInnerEvery = 2;     // 50 Hz
  constexpr int kOuterEvery = 20;    // 5 Hz
  VehicleState<double> x = VehicleState<double>::Zero();
  x(2) = 1.5;  // heading roughly along the first leg (East)
  double u_d = 0.0, r_d = 0.0;
  Vector2<double> tau = Vector2<double>::Zero();
  double worst_after_transient = 0.0;
  const long steps = static_cast<long>(mission.duration() / kPlantDt);
  for (long k = 0; k < steps; ++k) {
    const double t = static_cast<double>(k) * kPlantDt;
    if (k % kOuterEvery == 0) {  // outer tick: navigation state in, references out
      const PathSample<double> target = mission.Evaluate(t);
      const OuterLoopCommand<double> cmd = loop.CalcOuter(MakeVehicleLoopInputs<double>(
          x.head<2>(), x(2), Rotation(x(2)), x.tail<3>(), target.pd_I, target.pd_dot_I));
      u_d = cmd.u_d;
      r_d = cmd.r_d;
      if (t > 60.0) worst_after_transient = std::fmax(worst_after_transient, cmd.error.e.norm());
    }
    if (k % kInnerEvery == 0) tau = loop.CalcInner(x.tail<3>(), u_d, r_d);  // torques out
    const Vector2<double> no_current = Vector2<double>::Zero();
    x = Rk4Step(
        [&](double, const VehicleState<double>& s) {
          return CalcStateDerivative(model, s, tau, no_current);
        },
        t, x, kPlantDt);
  }
  std::printf("5 Hz outer, 50 Hz inner: max |e| after 60 s = %.4f m over %.0f s\n",
              worst_after_transient, mission.duration());
  return worst_after_transient < 1.0 ? 0 : 1;
}
