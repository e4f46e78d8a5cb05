#include "checks/sampled/heading_plan.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "checks/closed_loop/linear_algebra.h"
#include "checks/closed_loop/mission_modes.h"
#include "core/common/validate.h"
#include "core/guidance/mission.h"

namespace shoal::checks {

namespace {

using Matrix9 = Eigen::Matrix<double, 9, 9>;
using Xi = HeadingSampleState<double>;

// The largest radius in (0, cap] at which the mode's contraction (and its side conditions) hold,
// by doubling then bisection on the certificate's own bound; 0 if none.
double LargestRadius(const proofs::HeadingSampledInputs& in, int m, double cap) {
  const auto holds = [&](double r) {
    const proofs::HeadingStepBound b = proofs::BoundHeadingSteps(in, m, r, m, in.steps, false);
    if (!b.flow_ok || !(b.offset + b.gain * r < r) || !(b.speed_min > in.law.hold_exit))
      return false;
    return !in.thrusters.enabled ||
           (b.force.hi < in.thrusters.max_forward && b.force.lo > -in.thrusters.max_reverse);
  };
  double lo = 0.0;
  double hi = 1e-4;
  while (holds(hi) && hi < cap) {
    lo = hi;
    hi = std::min(cap, 2.0 * hi);
  }
  if (lo == 0.0 && !holds(hi)) {
    // Below 1e-4: shrink until it holds or the offset itself does not fit.
    for (int i = 0; i < 20 && lo == 0.0; ++i) {
      hi *= 0.5;
      if (holds(hi)) lo = hi;
    }
    if (lo == 0.0) return 0.0;
    hi = 2.0 * lo;
  }
  for (int i = 0; i < 12; ++i) {
    const double mid = 0.5 * (lo + hi);
    (holds(mid) ? lo : hi) = mid;
  }
  return lo;
}

}  // namespace

proofs::HeadingSampledInputs PlanSampledHeadingSurge(const Scenario& scenario, std::size_t index,
                                                     const HeadingSampledPlanOptions& o) {
  if (!(std::isfinite(o.period) && o.period >= 0.0 && o.period <= 10.0)) {
    ThrowParameterError("sampled_heading.period", FormatValue(o.period),
                        "must be in [0, 10] s (0: the vehicle's own)");
  }
  if (!(o.rho_fraction > 0.0 && o.rho_fraction < 1.0)) {
    ThrowParameterError("sampled_heading.rho_fraction", FormatValue(o.rho_fraction),
                        "must be in (0, 1)");
  }
  if (!(o.radius_fraction > 0.0 && o.radius_fraction <= 1.0)) {
    ThrowParameterError("sampled_heading.radius_fraction", FormatValue(o.radius_fraction),
                        "must be in (0, 1]");
  }
  for (std::size_t i = 0; i < o.scale.size(); ++i)
    RequirePositive("sampled_heading.scale[" + std::to_string(i) + "]", o.scale[i]);
  std::string field;
  const VehicleConfig& v = MissionLeader(scenario, index, &field);
  if (v.controller != ControllerKind::kHeadingSurge) {
    ThrowParameterError(
        field + ".controller.type",
        v.controller == ControllerKind::kOuterInner ? "outer-inner" : "full-information",
        "must be heading-surge for this certificate (outer-inner: --prop sampled plans the (4.11) "
        "one)");
  }
  const double rate = v.control_rate > 0.0       ? v.control_rate
                      : scenario.realism.enabled ? scenario.realism.control_rate
                                                 : 0.0;
  const double period = o.period > 0.0 ? o.period : rate > 0.0 ? 1.0 / rate : 0.0;
  if (!(period > 0.0)) {
    ThrowParameterError(field + ".controller.rate", FormatValue(v.control_rate),
                        "must be > 0 (or the realism on, with its control_rate): the heading/surge "
                        "law runs sampled");
  }
  RequireNoSchedule(v, field);
  if (v.in_current && scenario.current_I.norm() > 0.0) {
    ThrowParameterError(
        "current",
        "[" + FormatValue(scenario.current_I(0)) + ", " + FormatValue(scenario.current_I(1)) + "]",
        "must be 0 for the vehicle: the heading/surge certificate covers no current so far");
  }
  proofs::HeadingSampledInputs in;
  in.law = v.heading;
  in.pid = v.pid;
  in.model = RequireMedusa(v.model, field + ".model.type",
                           "the heading/surge certificate is written for the MEDUSA's (3.13)");
  in.thrusters = v.thrusters;
  in.period = period;
  in.substeps = o.substeps;
  in.steps = o.steps;
  const Mission mission(scenario.mission);
  in.speed = mission.speed();
  SplitByCurvature(mission, &in.modes, &in.segments);
  const int rk4 = std::max(1, static_cast<int>(std::lround(period / scenario.dt)));
  Matrix9 weight = Matrix9::Zero();
  for (int i = 0; i < 9; ++i)
    weight(i, i) =
        1.0 / (o.scale[static_cast<std::size_t>(i)] * o.scale[static_cast<std::size_t>(i)]);
  for (std::size_t m = 0; m < in.modes.size(); ++m) {
    proofs::HeadingSampledMode& mode = in.modes[m];
    const auto F = [&](const Xi& xi) {
      return proofs::HeadingSampleMap(in, xi, mode.curvature, rk4);
    };
    // The target's own motion, then the loop run to its fixed point, then Newton on F(xi) = xi.
    Xi xi;
    xi << 0.0, 0.0, 0.0, in.speed, 0.0, mode.curvature * in.speed, 0.0, 0.0, 0.0;
    for (int k = 0; k < 5000 && xi.allFinite(); ++k) xi = F(xi);
    for (int k = 0; k < 20 && xi.allFinite(); ++k) {
      const Xi residual = F(xi) - xi;
      if (residual.norm() < 1e-13) break;
      const Matrix9 A = CentralDifferenceJacobian<9>(F, xi) - Matrix9::Identity();
      const Xi step = A.fullPivLu().solve(-residual);
      if (!step.allFinite()) break;
      xi += step;
    }
    const Matrix9 A1 = CentralDifferenceJacobian<9>(F, xi);
    Matrix9 A = Matrix9::Identity();
    for (int k = 0; k < in.steps; ++k) A = A1 * A;  // D(F^steps) at the fixed point
    const double radius = A.eigenvalues().cwiseAbs().maxCoeff();
    if (!xi.allFinite() || !A.allFinite()) {
      // No fixed point to centre a set on: the certificate fails at the target's own motion.
      xi << 0.0, 0.0, 0.0, in.speed, 0.0, mode.curvature * in.speed, 0.0, 0.0, 0.0;
      mode.centre = xi;
      mode.factor = Matrix9::Identity();
      mode.radius = 1e-3;
      continue;
    }
    mode.centre = xi;
    // rho0 between the spectral radius and 1 (above 1 the loop is unstable: a weight that still
    // gives a positive definite P, for the certificate to fail on).
    const double rho0 = radius < 1.0 ? radius + o.rho_fraction * (1.0 - radius) : radius * 1.01;
    const Matrix9 P = SolveDiscreteLyapunov<9>(Matrix9(A / rho0), weight);
    const Eigen::LLT<Matrix9> llt(P);
    mode.factor = llt.info() == Eigen::Success && P.allFinite() ? Matrix9(llt.matrixU())
                                                                : Matrix9::Identity();
    const double largest = LargestRadius(in, static_cast<int>(m), 10.0);
    mode.radius = largest > 0.0 ? o.radius_fraction * largest : 1e-3;
  }
  return in;
}

}  // namespace shoal::checks
