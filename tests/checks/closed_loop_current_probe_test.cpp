// Why the closed-loop certificate has no room for a current (proofs/closed-loop.md, "Limits"):
// a sampled look, in double, at S1's planned bands with a current c (path frame, |c| <= R),
// with the planned centre fixed and with the centre moved to first order, x*(c) = x*_0 + J c
// (J = dx*/dc by central differences of Newton's equilibria; on an arc c turns at kappa V, so
// V_dot gets -2 z^T U J c_dot). Not a proof: the largest (V_dot + gamma V) / V over random points
// of each band and random currents in the disk.
#include <algorithm>
#include <cmath>

#include <catch2/catch.hpp>

#include "checks/closed_loop/linear_algebra.h"
#include "checks/closed_loop/plan.h"
#include "core/comms/random.h"
#include "core/control/closed_loop.h"
#include "core/sim/scenario.h"

namespace shoal {
namespace {

constexpr double kTwoPi = 6.283185307179586;

TEST_CASE(
    "ClosedLoop: on S1's plan a 5 mm/s current breaks the decrease unless the centre moves with "
    "it, and a first-order move is not enough at 3 cm/s (sampled)",
    "[closed_loop][checks]") {
  const Scenario s = MakeBuiltinScenario("S1");
  const proofs::ClosedLoopInputs in = checks::PlanClosedLoop(s, 0);
  const OuterLoopController<double> outer(in.outer);
  const InnerLoopController<double> inner(in.model, in.inner);
  double fixed_5 = -INFINITY, shifted_5 = -INFINITY, shifted_30 = -INFINITY;
  for (std::size_t m = 0; m < in.modes.size(); ++m) {
    const proofs::ClosedLoopMode& mode = in.modes[m];
    const auto field = [&](const Vector6<double>& x, const Vector2<double>& c) {
      return CalcPathFramePhysicalRates<double>(outer, inner, x, in.speed, mode.curvature, c,
                                                Vector2<double>::Zero());
    };
    const auto equilibrium = [&](const Vector2<double>& c) {
      Vector6<double> x = mode.centre;
      const auto f = [&](const Vector6<double>& y) { return field(y, c); };
      for (int it = 0; it < 50 && f(x).norm() > 1e-13; ++it)
        x += checks::CentralDifferenceJacobian<6>(f, x).fullPivLu().solve(-f(x));
      return x;
    };
    Eigen::Matrix<double, 6, 2> J;
    for (int k = 0; k < 2; ++k) {
      Vector2<double> e = Vector2<double>::Zero();
      e(k) = 1e-4;
      J.col(k) = (equilibrium(e) - equilibrium(-e)) / 2e-4;
    }
    // On the straight the equilibrium's surge takes the current along the path (du*/dc_x = -1)
    // and the heading crabs into the cross current (dphi*/dc_y = -1/V = -2).
    if (mode.curvature == 0.0) {
      REQUIRE(J(2, 0) == Approx(-1.0).margin(1e-6));
      REQUIRE(J(4, 1) == Approx(-1.0 / in.speed).margin(1e-6));
    }
    const Eigen::Matrix<double, 6, 6> U = mode.factor.triangularView<Eigen::Upper>();
    const Eigen::Matrix<double, 6, 6> U_inv = U.inverse();
    const double w = mode.curvature * in.speed;
    const auto worst = [&](double radius, bool shift) {
      Random rng(20141224);
      double out = -INFINITY;
      for (std::size_t j = 0; j + 1 < mode.levels.size(); ++j) {
        for (int k = 0; k < 4000; ++k) {
          Vector6<double> z;
          for (int i = 0; i < 6; ++i) z(i) = rng.Normal();
          const double level =
              mode.levels[j] + (mode.levels[j + 1] - mode.levels[j]) * rng.Uniform();
          z *= std::sqrt(level) / z.norm();
          const double a = kTwoPi * rng.Uniform(), r = radius * std::sqrt(rng.Uniform());
          const Vector2<double> c(r * std::cos(a), r * std::sin(a));
          const Vector2<double> c_dot(w * c(1), -w * c(0));  // c = R(chi)^T Vc, chi_dot = w
          const Vector6<double> move = shift ? Vector6<double>(J * c) : Vector6<double>::Zero();
          const Vector6<double> x = mode.centre + move + U_inv * z;
          const Vector6<double> f =
              field(x, c) - (shift ? Vector6<double>(J * c_dot) : Vector6<double>::Zero());
          out = std::max(out, (2.0 * z.dot(U * f) + mode.rates[j] * level) / level);
        }
      }
      return out;
    };
    const double f5 = worst(0.005, false), s5 = worst(0.005, true), s30 = worst(0.03, true);
    INFO("mode " << m << " (kappa " << mode.curvature << "): fixed 5 mm/s " << f5
                 << ", shifted 5 mm/s " << s5 << ", shifted 3 cm/s " << s30);
    fixed_5 = std::max(fixed_5, f5);
    shifted_5 = std::max(shifted_5, s5);
    shifted_30 = std::max(shifted_30, s30);
  }
  INFO("fixed 5 mm/s " << fixed_5 << ", shifted 5 mm/s " << shifted_5 << ", shifted 3 cm/s "
                       << shifted_30);
  REQUIRE(fixed_5 > 0.5);      // V grows at a 5 mm/s current if the centre stays put
  REQUIRE(shifted_5 < -0.03);  // moved to first order, every band still decreases
  REQUIRE(shifted_30 > 0.05);  // 3 cm/s is past the first order
}

}  // namespace
}  // namespace shoal
