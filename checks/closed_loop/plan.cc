#include "checks/closed_loop/plan.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "checks/closed_loop/linear_algebra.h"
#include "checks/closed_loop/mission_modes.h"
#include "core/comms/random.h"
#include "core/common/validate.h"
#include "core/control/closed_loop.h"
#include "core/guidance/mission.h"

namespace shoal::checks {

namespace {

using Matrix6 = Eigen::Matrix<double, 6, 6>;

}  // namespace

Vector6<double> ClosedLoopStateAt(const proofs::ClosedLoopMode& mode, const Vector6<double>& z) {
  const Matrix6 U = mode.factor.triangularView<Eigen::Upper>();
  return mode.centre + U.triangularView<Eigen::Upper>().solve(z);
}

LevelSetAscent AscendRelativeRate(const proofs::ClosedLoopInputs& in, int m, double level,
                                  Vector6<double> z) {
  const proofs::ClosedLoopMode& mode = in.modes.at(static_cast<std::size_t>(m));
  const double radius = std::sqrt(level);
  const auto rate = [&](const Vector6<double>& y) {
    return proofs::ClosedLoopLyapunovRate(in, m, ClosedLoopStateAt(mode, y)) / level;
  };
  z *= radius / z.norm();
  double value = rate(z);
  double step = 0.2 * radius;
  // Projected gradient ascent on the sphere, the gradient by central differences.
  for (int it = 0; it < 80 && step > 1e-6 * radius; ++it) {
    Vector6<double> g;
    const double h = 1e-6 * radius;
    for (int i = 0; i < 6; ++i) {
      Vector6<double> a = z;
      Vector6<double> b = z;
      a(i) += h;
      b(i) -= h;
      g(i) = (rate(a) - rate(b)) / (2.0 * h);
    }
    g -= g.dot(z) / z.squaredNorm() * z;  // tangent to the sphere
    if (!(g.norm() > 0.0)) break;
    Vector6<double> trial = z + step * g / g.norm();
    trial *= radius / trial.norm();
    const double next = rate(trial);
    if (next > value) {
      z = trial;
      value = next;
      step *= 1.2;
    } else {
      step *= 0.5;
    }
  }
  return {ClosedLoopStateAt(mode, z), value};
}

double MaxRelativeRate(const proofs::ClosedLoopInputs& in, int m, double level, int starts) {
  // The project's own generator (core/comms/random.h): std::normal_distribution's algorithm is
  // the standard library's choice, so the planned rates could differ with another one.
  Random rng(20140101);
  double best = -INFINITY;
  for (int s = 0; s < starts; ++s) {
    Vector6<double> z;
    for (int i = 0; i < 6; ++i) z(i) = rng.Normal();
    const double value = AscendRelativeRate(in, m, level, z).rate;
    best = std::isnan(value) ? INFINITY : std::max(best, value);
  }
  return best;
}

void ValidateClosedLoopVehicle(const Scenario& scenario, std::size_t index,
                               const ClosedLoopPlanOptions& o) {
  RequirePositive("closed_loop.alpha", o.alpha);
  for (std::size_t i = 0; i < o.scale.size(); ++i)
    RequirePositive("closed_loop.scale[" + std::to_string(i) + "]", o.scale[i]);
  if (o.levels.size() < 2) {
    ThrowParameterError("closed_loop.levels", std::to_string(o.levels.size()) + " levels",
                        "must hold at least two");
  }
  for (std::size_t j = 0; j < o.levels.size(); ++j) {
    RequirePositive("closed_loop.levels[" + std::to_string(j) + "]", o.levels[j]);
    if (j > 0 && !(o.levels[j] > o.levels[j - 1])) {
      ThrowParameterError("closed_loop.levels[" + std::to_string(j) + "]", FormatValue(o.levels[j]),
                          "must increase");
    }
  }
  if (!(o.rate_fraction > 0.0 && o.rate_fraction < 1.0)) {
    ThrowParameterError("closed_loop.rate_fraction", FormatValue(o.rate_fraction),
                        "must be in (0, 1)");
  }
  if (!(std::isfinite(o.period) && o.period >= 0.0 && o.period <= 10.0)) {
    ThrowParameterError("closed_loop.period", FormatValue(o.period), "must be in [0, 10] s");
  }
  if (!(o.hold_margin > 0.0 && o.hold_margin <= 1.0)) {
    ThrowParameterError("closed_loop.hold_margin", FormatValue(o.hold_margin), "must be in (0, 1]");
  }
  if (o.ascent_starts < 1)
    ThrowParameterError("closed_loop.ascent_starts", std::to_string(o.ascent_starts),
                        "must be >= 1");
  std::string field;
  const VehicleConfig& v = MissionLeader(scenario, index, &field);
  RequireMedusa(v.model, field + ".model.type",
                "the closed-loop certificate is written for the MEDUSA's (3.13)");
  if (scenario.realism.enabled) {
    ThrowParameterError(
        "realism.enabled", "true",
        "the closed-loop certificate is for the continuous loop of Ch. 4, not the Ch. 6 realism");
  }
  if (v.controller != ControllerKind::kOuterInner) {
    ThrowParameterError(
        field + ".controller.type",
        v.controller == ControllerKind::kHeadingSurge ? "heading-surge" : "full-information",
        "must be outer-inner: the certificate is for (4.11) with (4.22)");
  }
  if (v.control_rate > 0.0 && !(o.period > 0.0)) {
    ThrowParameterError(field + ".controller.rate", FormatValue(v.control_rate),
                        "must be 0 (continuous): the sampled law needs the sampled certificate "
                        "(--prop sampled, docs/sampled.md)");
  }
  if (v.inner_rate > 0.0) {
    ThrowParameterError(
        field + ".controller.inner_rate", FormatValue(v.inner_rate),
        "must be 0: the certificates take (4.22) continuous (a sampled inner loop is not covered)");
  }
  RequireNoSchedule(v, field);
  if (v.disturbance == DisturbanceSource::kZero) {
    ThrowParameterError(field + ".controller.disturbance", "zero",
                        "must be exact or target-velocity: d_hat = 0 leaves |d - d_hat| = |pd_dot "
                        "- Vc|, about the speed, "
                        "which no set of this certificate holds");
  }
}

proofs::ClosedLoopInputs PlanClosedLoop(const Scenario& scenario, std::size_t index,
                                        const ClosedLoopPlanOptions& o) {
  ValidateClosedLoopVehicle(scenario, index, o);
  const VehicleConfig& v = scenario.vehicles[index];
  const std::string field = "vehicles[" + std::to_string(index) + "]";
  // The exogenous inputs: the current's magnitude and the estimate error the vehicle's d source
  // leaves (exact: none; target-velocity ignores the current, so d - d_hat = -Vc).
  const double current = v.in_current ? scenario.current_I.norm() : 0.0;
  proofs::ClosedLoopInputs in;
  in.outer = v.outer;
  in.inner = v.inner;
  in.model = RequireMedusa(v.model, field + ".model.type",
                           "the closed-loop certificate is written for the MEDUSA's (3.13)");
  in.current = current;
  in.d_tilde = v.disturbance == DisturbanceSource::kExact ? 0.0 : current;
  in.thrusters = v.thrusters;  // enabled: the certificate proves them unsaturated on its sets
  in.max_boxes = o.max_boxes;
  const Mission mission(scenario.mission);
  in.speed = mission.speed();
  // One mode per curvature, in order of first use.
  SplitByCurvature(mission, &in.modes, &in.segments);
  const OuterLoopController<double> outer(v.outer);
  const InnerLoopController<double> inner(v.model, v.inner);
  Matrix6 weight = Matrix6::Zero();
  for (int i = 0; i < 6; ++i)
    weight(i, i) =
        1.0 / (o.scale[static_cast<std::size_t>(i)] * o.scale[static_cast<std::size_t>(i)]);
  for (std::size_t m = 0; m < in.modes.size(); ++m) {
    proofs::ClosedLoopMode& mode = in.modes[m];
    const auto f = [&](const Vector6<double>& x) {
      return CalcPathFramePhysicalRates<double>(outer, inner, x, in.speed, mode.curvature,
                                                Vector2<double>::Zero(), Vector2<double>::Zero());
    };
    // Newton from the target's own motion (e' = 0, u = V, heading along the path, r = kappa V),
    // the step limited to 0.5 in norm.
    Vector6<double> x;
    x << 0.0, 0.0, in.speed, 0.0, 0.0, mode.curvature * in.speed;
    double residual = INFINITY;
    for (int iteration = 0; iteration < 100 && residual > 1e-12; ++iteration) {
      const Vector6<double> fx = f(x);
      residual = fx.norm();
      Vector6<double> step = CentralDifferenceJacobian<6>(f, x).fullPivLu().solve(-fx);
      if (!step.allFinite()) break;
      if (step.norm() > 0.5) step *= 0.5 / step.norm();
      x += step;
    }
    const Matrix6 A = CentralDifferenceJacobian<6>(f, x);
    const double slowest = A.eigenvalues().real().maxCoeff();
    if (!(residual <= 1e-9) || !(slowest < 0.0)) {
      ThrowParameterError(field + ".controller", "(gains)",
                          "give a loop with no stable equilibrium on curvature " +
                              FormatValue(mode.curvature) + " (residual " + FormatValue(residual) +
                              ", max Re eig " + FormatValue(slowest) +
                              "): there is no invariant set to certify");
    }
    const Matrix6 P = SolveLyapunov<6>(A + 0.5 * o.alpha * Matrix6::Identity(), weight);
    const Eigen::LLT<Matrix6> llt(P);
    if (llt.info() != Eigen::Success) {
      ThrowParameterError("closed_loop.alpha", FormatValue(o.alpha),
                          "gives no positive definite V on curvature " +
                              FormatValue(mode.curvature) +
                              ": it must be below twice the slowest decay of the loop (" +
                              FormatValue(-slowest) + " 1/s)");
    }
    mode.centre = x;
    mode.factor = Matrix6(llt.matrixU());
    mode.levels = o.levels;
    mode.rates.clear();
    for (std::size_t j = 0; j + 1 < o.levels.size(); ++j) {
      const double decay =
          -MaxRelativeRate(in, static_cast<int>(m), o.levels[j + 1], o.ascent_starts);
      // A band that does not decrease gets a small positive rate: the certificate then fails there.
      mode.rates.push_back(decay > 0.0 ? o.rate_fraction * decay : 1e-6);
    }
  }
  if (o.period > 0.0) {
    // The hold's bounds: the command rate's enclosure first (it does not depend on the hold), then
    // the state rate's, which does (through period * command_rate_bound).
    in.period = o.period;
    in.command_rate_bound = {1.0, 1.0};
    in.state_rate_bound = {1.0, 1.0, 1.0, 1.0, 1.0, 1.0};
    const proofs::ClosedLoopHoldRates command = proofs::EncloseClosedLoopHoldRates(in);
    for (std::size_t i = 0; i < 2; ++i)
      in.command_rate_bound[i] = (1.0 + o.hold_margin) * command.command[i] + 1e-9;
    const proofs::ClosedLoopHoldRates state = proofs::EncloseClosedLoopHoldRates(in);
    for (std::size_t i = 0; i < 6; ++i)
      in.state_rate_bound[i] = (1.0 + o.hold_margin) * state.state[i] + 1e-9;
  }
  return in;
}

}  // namespace shoal::checks
