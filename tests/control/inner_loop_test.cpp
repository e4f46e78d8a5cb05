#include "core/control/inner_loop.h"

#include <catch2/catch.hpp>
#include <rapidcheck/catch.h>

#include "core/common/validate.h"
#include "core/sim/rk4.h"
#include "tests/common/test_helpers.h"

namespace shoal {
namespace {

TEST_CASE("InnerLoop: (4.22) holds nu = nu_d as an equilibrium of the surge and yaw dynamics",
          "[core][control]") {
  const MedusaParameters<double> model;
  const InnerLoopController<double> ctrl(model, InnerLoopGains<double>{});
  rc::prop("equilibrium", [&] {
    const double u_d = *rc::gen::inRange(-100, 100) * 0.01;
    const double r_d = *rc::gen::inRange(-100, 100) * 0.005;
    // With v = 0, tau = D(nu) nu_d cancels the drag exactly; only the Coriolis terms remain.
    const Vector3<double> nu(u_d, 0.0, r_d);
    const Vector3<double> nu_dot = CalcNuDot(model, nu, ctrl.CalcControl(nu, u_d, r_d));
    RC_ASSERT(std::abs(nu_dot(0)) <= 1e-12);
    RC_ASSERT(std::abs(nu_dot(2)) <= 1e-12);
  });
}

TEST_CASE("InnerLoop: (4.22) settles where the gains balance the uncompensated Coriolis terms",
          "[core][control]") {
  const MedusaParameters<double> model;
  const InnerLoopGains<double> gains;
  const InnerLoopController<double> ctrl(model, gains);
  Vector3<double> nu(0.0, 0.0, 0.0);
  const double u_d = 0.5, r_d = 0.05;
  for (int k = 0; k < 6000; ++k) {  // 60 s at 100 Hz
    nu = Rk4Step(
        [&](double, const Vector3<double>& x) {
          return CalcNuDot(model, x, ctrl.CalcControl(x, u_d, r_d));
        },
        0.0, nu, 0.01);
  }
  // (4.22) leaves the sway coupling uncompensated, so at steady state
  // (k_u + d_u(u)) (u - u_d) = m_v v r  and  (k_r + d_r(r)) (r - r_d) = m_uv u v.
  const Vector3<double> d = CalcDrag(model, nu);
  REQUIRE((gains.k_u + d(0)) * (nu(0) - u_d) == Approx(model.m_v() * nu(1) * nu(2)).margin(1e-9));
  REQUIRE((gains.k_r + d(2)) * (nu(2) - r_d) == Approx(model.m_uv() * nu(0) * nu(1)).margin(1e-9));
  // The residual errors are small but not zero: the turn induces sway.
  REQUIRE(std::abs(nu(1)) > 1e-3);
  REQUIRE(std::abs(nu(0) - u_d) < 5e-3);
  REQUIRE(std::abs(nu(2) - r_d) < 1e-2);
}

TEST_CASE(
    "InnerLoop: under the full law (4.21), M nu_tilde_dot = -(C + D + Kd) nu_tilde in surge and "
    "yaw",
    "[core][control]") {
  const MedusaParameters<double> model;
  const InnerLoopGains<double> gains;
  const InnerLoopController<double> ctrl(model, gains);
  rc::prop("closed-loop error dynamics", [&] {
    const auto gen = [] { return *rc::gen::inRange(-1000, 1000) * 1e-3; };
    const Vector3<double> nu(gen(), 0.3 * gen(), 0.5 * gen());
    const double u_d = gen(), r_d = 0.5 * gen(), u_d_dot = 0.1 * gen(), r_d_dot = 0.1 * gen();
    const Vector3<double> nu_dot =
        CalcNuDot(model, nu, ctrl.CalcFullControl(nu, u_d, r_d, u_d_dot, r_d_dot));
    const Vector3<double> nu_tilde(nu(0) - u_d, nu(1), nu(2) - r_d);
    const Vector3<double> d = CalcDrag(model, nu);
    Matrix3<double> C;
    C << 0, 0, -model.m_v() * nu(1), 0, 0, model.m_u() * nu(0), model.m_v() * nu(1),
        -model.m_u() * nu(0), 0;
    const Vector3<double> rhs =
        -(C * nu_tilde) -
        Vector3<double>(d(0) + gains.k_u, d(1), d(2) + gains.k_r).cwiseProduct(nu_tilde);
    RC_ASSERT(std::abs(model.m_u() * (nu_dot(0) - u_d_dot) - rhs(0)) <= 1e-12);
    RC_ASSERT(std::abs(model.m_r() * (nu_dot(2) - r_d_dot) - rhs(2)) <= 1e-12);
  });
}

TEST_CASE("InnerLoop: AutoDiff derivatives of (4.22) agree with central differences",
          "[core][control]") {
  const MedusaParameters<double> model;
  const InnerLoopController<double> ctrl(model, InnerLoopGains<double>{});
  const InnerLoopController<AutoDiffXd> ctrl_ad(model.cast<AutoDiffXd>(),
                                                InnerLoopGains<double>{}.cast<AutoDiffXd>());
  Eigen::VectorXd z(5);
  z << 0.4, -0.05, 0.1, 0.5, -0.02;  // u, v, r, u_d, r_d
  const auto f = [&](const Eigen::VectorXd& w) -> Eigen::VectorXd {
    return ctrl.CalcControl(w.head<3>(), w(3), w(4));
  };
  const auto x = testing::MakeAutoDiffVariables(z);
  const Vector2<AutoDiffXd> tau = ctrl_ad.CalcControl(x.head<3>(), x(3), x(4));
  Eigen::Matrix<AutoDiffXd, Eigen::Dynamic, 1> y(2);
  y << tau(0), tau(1);
  REQUIRE((testing::AutoDiffJacobian(y, 5) - testing::CentralDifferenceJacobian(f, z))
              .cwiseAbs()
              .maxCoeff() < 1e-7);
}

TEST_CASE("InnerLoop: bad gains and models are rejected with their field",
          "[core][control][errors]") {
  const MedusaParameters<double> model;
  REQUIRE_THROWS_WITH(InnerLoopController<double>(model, {0.0, 10.0}),
                      "controller.k_u = 0: must be finite and > 0");
  REQUIRE_THROWS_WITH(InnerLoopController<double>(model, {10.0, -1.0}),
                      "controller.k_r = -1: must be finite and > 0");
  REQUIRE_THROWS_WITH(InnerLoopController<double>(model, {std::nan(""), 10.0}),
                      "controller.k_u = nan: must be finite and > 0");
  MedusaParameters<double> bad = model;
  bad.m = 0.0;
  REQUIRE_THROWS_WITH(InnerLoopController<double>(bad, {}), "model.m = 0: must be finite and > 0");
}

}  // namespace
}  // namespace shoal
