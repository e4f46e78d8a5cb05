#include "checks/closed_loop/linearisation.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "checks/closed_loop/linear_algebra.h"
#include "core/comms/random.h"
#include "core/common/validate.h"
#include "core/control/closed_loop.h"

namespace shoal::checks {

namespace {

using Matrix6 = Eigen::Matrix<double, 6, 6>;

// The solution X of A X + X A^T + Q = 0: the shared solver's A^T P + P A + Q = 0 for A^T (the
// same linear system, entry for entry).
Matrix6 SolveLyapunov(const Matrix6& A, const Matrix6& Q) {
  return checks::SolveLyapunov<6>(Matrix6(A.transpose()), Q);
}

}  // namespace

PathFrameEquilibrium FindPathFrameEquilibrium(const VehicleConfig& v, double speed,
                                              double curvature, const Vector2<double>& current_P) {
  RequirePositive("speed", speed);
  RequireFinite("curvature", curvature);
  RequireFinite("current_P.x", current_P(0));
  RequireFinite("current_P.y", current_P(1));
  if (curvature != 0.0 && current_P.norm() > 0.0) {
    ThrowParameterError("current_P",
                        "[" + FormatValue(current_P(0)) + ", " + FormatValue(current_P(1)) + "]",
                        "must be 0 on an arc: the path-frame current turns with the path, so there "
                        "is no equilibrium");
  }
  const OuterLoopController<double> outer(v.outer);
  const InnerLoopController<double> inner(v.model, v.inner);
  const auto f = [&](const Vector6<double>& x) {
    return CalcPathFrameRates<double>(outer, inner, x, speed, curvature, current_P,
                                      Vector2<double>::Zero());
  };
  PathFrameEquilibrium out;
  // Newton from the origin (e' = 0, heading along the path), with a step limited to 0.5 in the
  // state's norm so that it stays in the basin of the tanh.
  Vector6<double> x = Vector6<double>::Zero();
  for (int iteration = 0; iteration < 100; ++iteration) {
    const Vector6<double> fx = f(x);
    out.residual = fx.norm();
    if (out.residual < 1e-12) {
      out.converged = true;
      break;
    }
    Vector6<double> step = CentralDifferenceJacobian<6>(f, x).fullPivLu().solve(-fx);
    if (!step.allFinite()) break;
    if (step.norm() > 0.5) step *= 0.5 / step.norm();
    x += step;
  }
  out.state = x;
  out.jacobian = CentralDifferenceJacobian<6>(f, x);
  const Eigen::EigenSolver<Matrix6> solver(out.jacobian);
  for (int i = 0; i < 6; ++i) out.eigenvalues.push_back(solver.eigenvalues()(i));
  std::sort(out.eigenvalues.begin(), out.eigenvalues.end(),
            [](const std::complex<double>& a, const std::complex<double>& b) {
              return a.real() != b.real() ? a.real() > b.real() : a.imag() > b.imag();
            });
  return out;
}

EllipsoidStudy StudyInvariantEllipsoid(const VehicleConfig& v, double speed, double kappa_max,
                                       double alpha, long samples, unsigned seed) {
  RequirePositive("kappa_max", kappa_max);
  RequirePositive("alpha", alpha);
  if (samples < 1) ThrowParameterError("samples", std::to_string(samples), "must be >= 1");
  const PathFrameEquilibrium eq = FindPathFrameEquilibrium(v, speed, 0.0, Vector2<double>::Zero());
  if (!eq.stable())
    ThrowParameterError("vehicle", v.name,
                        "its loop on a straight is not stable: no invariant set");
  const OuterLoopController<double> outer(v.outer);
  const InnerLoopController<double> inner(v.model, v.inner);
  const auto f = [&](const Vector6<double>& x, double kappa) {
    return CalcPathFrameRates<double>(outer, inner, x, speed, kappa, Vector2<double>::Zero(),
                                      Vector2<double>::Zero());
  };
  const Matrix6& A = eq.jacobian;
  const double h = 1e-6;
  const Vector6<double> B = (f(eq.state, h) - f(eq.state, -h)) / (2.0 * h);
  constexpr double kEpsilon = 1e-4;
  const Matrix6 X = SolveLyapunov(
      A + 0.5 * alpha * Matrix6::Identity(),
      kappa_max * kappa_max * (B * B.transpose() / alpha + kEpsilon * Matrix6::Identity()));
  EllipsoidStudy out;
  out.alpha = alpha;
  for (int i = 0; i < 6; ++i)
    out.extents[static_cast<std::size_t>(i)] = std::sqrt(std::max(0.0, X(i, i)));
  const Matrix6 P = X.inverse();
  const Eigen::LLT<Matrix6> llt(P);
  if (llt.info() != Eigen::Success)
    ThrowParameterError("alpha", FormatValue(alpha), "gives no positive definite ellipsoid");
  const Matrix6 U = llt.matrixU();  // P = U^T U: x = U^-1 z with |z| = 1 is on the boundary
  Random rng(seed);                 // the project's generator: the same samples on any platform
  const auto normal = [](Random& r) { return r.Normal(); };
  long linear_positive = 0, nonlinear_positive = 0;
  out.max_nonlinear_rate = -INFINITY;
  for (long t = 0; t < samples; ++t) {
    Vector6<double> z;
    for (int i = 0; i < 6; ++i) z(i) = normal(rng);
    z /= z.norm();
    const Vector6<double> dx = U.triangularView<Eigen::Upper>().solve(z);
    for (const double kappa : {-kappa_max, kappa_max}) {
      const double linear = 2.0 * dx.dot(P * (A * dx + B * kappa));
      const double nonlinear = 2.0 * dx.dot(P * f(eq.state + dx, kappa));
      linear_positive += linear >= 0.0 ? 1 : 0;
      nonlinear_positive += nonlinear >= 0.0 ? 1 : 0;
      out.max_nonlinear_rate =
          std::max(out.max_nonlinear_rate, nonlinear);  // V = 1 on the boundary
    }
  }
  out.samples = samples;
  out.linear_positive = static_cast<double>(linear_positive) / static_cast<double>(2 * samples);
  out.nonlinear_positive =
      static_cast<double>(nonlinear_positive) / static_cast<double>(2 * samples);
  return out;
}

}  // namespace shoal::checks
