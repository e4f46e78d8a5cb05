#include "core/control/outer_loop.h"

#include <catch2/catch.hpp>
#include <rapidcheck/catch.h>

#include "core/common/validate.h"
#include "tests/common/test_helpers.h"

namespace shoal {
namespace {

rc::Gen<double> GenReal(double lo, double hi) {
  return rc::gen::map(rc::gen::inRange(0, 1000001),
                      [lo, hi](int k) { return lo + (hi - lo) * (k / 1000000.0); });
}

// d/dt of e' along the closed loop, at t = 0, computed from the kinematics (3.11) alone:
// p(t) = p + (R(psi) [u, v] + Vc) t, psi(t) = psi + r t, pd(t) = pd + pd_dot t, and
// e'(t) = R(psi(t))^T (p(t) - pd(t)) - [delta, 0]. Independent of the law's formula.
Vector2<double> EPrimeRateFromKinematics(const Vector2<double>& p, double psi, double u, double v,
                                         double r, const Vector2<double>& current,
                                         const Vector2<double>& pd, const Vector2<double>& pd_dot,
                                         double delta) {
  const AutoDiffXd t(0.0, Eigen::VectorXd::Ones(1));
  const Vector2<double> p_dot = Rotation(psi) * Vector2<double>(u, v) + current;
  const Vector2<AutoDiffXd> p_t = p.cast<AutoDiffXd>() + p_dot.cast<AutoDiffXd>() * t;
  const Vector2<AutoDiffXd> pd_t = pd.cast<AutoDiffXd>() + pd_dot.cast<AutoDiffXd>() * t;
  const AutoDiffXd psi_t = AutoDiffXd(psi) + AutoDiffXd(r) * t;
  const TrackingError<AutoDiffXd> err =
      CalcTrackingError<AutoDiffXd>(p_t, psi_t, pd_t, AutoDiffXd(delta));
  return Vector2<double>(err.e_prime(0).derivatives()(0), err.e_prime(1).derivatives()(0));
}

TEST_CASE("OuterLoop: Prop. 4.1, V_dot = -e'^T K e' tanh(|e'|/n)/|e'| < 0 with an ideal inner loop",
          "[core][control]") {
  rc::prop("V decreases", [] {
    OuterLoopGains<double> g;
    const double k1 = *GenReal(0.05, 3.0), k2 = *GenReal(0.05, 3.0), c = *GenReal(-0.9, 0.9);
    g.K << k1, c * std::sqrt(k1 * k2), c * std::sqrt(k1 * k2), k2;
    g.n = *GenReal(0.5, 10.0);
    g.delta = -*GenReal(0.01, 1.0);
    const OuterLoopController<double> ctrl(g);
    const Vector2<double> p(*GenReal(-50, 50), *GenReal(-50, 50));
    const Vector2<double> pd(*GenReal(-50, 50), *GenReal(-50, 50));
    const Vector2<double> pd_dot(*GenReal(-1, 1), *GenReal(-1, 1));
    const Vector2<double> current(*GenReal(-0.5, 0.5), *GenReal(-0.5, 0.5));
    const double psi = *GenReal(-4, 4), v = *GenReal(-0.3, 0.3);
    const Vector2<double> d = pd_dot - current;
    // Full information (4.8): the true d and v; the ideal inner loop gives u = u_d, r = r_d.
    const OuterLoopCommand<double> full = ctrl.CalcFullInformationControl(p, psi, pd, d, v);
    const Vector2<double> ep = full.error.e_prime;
    RC_PRE(ep.norm() > 1e-6);
    const Vector2<double> rate =
        EPrimeRateFromKinematics(p, psi, full.u_d, v, full.r_d, current, pd, pd_dot, g.delta);
    const double v_dot = ep.dot(rate);
    const double expected = -ep.dot(g.K * ep) * std::tanh(ep.norm() / g.n) / ep.norm();
    RC_ASSERT(std::abs(v_dot - expected) <= 1e-9 * (1.0 + std::abs(expected)));
    RC_ASSERT(v_dot < 0.0);
    // The implementable law (4.11) with d_hat = d and no sway is the same law.
    const OuterLoopCommand<double> impl = ctrl.CalcControl(p, psi, pd, d);
    const Vector2<double> rate_impl =
        EPrimeRateFromKinematics(p, psi, impl.u_d, 0.0, impl.r_d, current, pd, pd_dot, g.delta);
    RC_ASSERT(std::abs(ep.dot(rate_impl) - expected) <= 1e-9 * (1.0 + std::abs(expected)));
  });
}

TEST_CASE("OuterLoop: a wrong sign in the law breaks Prop. 4.1 (the property test can fail)",
          "[core][control]") {
  // Negative control for the test above: with K replaced by -K the same computation gives
  // V_dot > 0, so the property checks the law rather than passing vacuously.
  OuterLoopGains<double> g;
  const OuterLoopController<double> ctrl(g);
  const Vector2<double> p(3.0, -2.0), pd(0.0, 0.0), pd_dot(0.5, 0.0), current(0.0, 0.0);
  const double psi = 0.3;
  const OuterLoopCommand<double> cmd = ctrl.CalcFullInformationControl(p, psi, pd, pd_dot, 0.0);
  // u_bar_d' = Gamma^-1 (R^T d + K tanh(e'/n)): flip the feedback term by hand.
  const Vector2<double> ep = cmd.error.e_prime;
  const Vector2<double> ff = Rotation(psi).transpose() * pd_dot;
  const Vector2<double> fb = g.K * VectorTanh<double>(ep / g.n);
  const double u_bad = ff(0) + fb(0);
  const double r_bad = -(ff(1) + fb(1)) / g.delta;
  const Vector2<double> rate =
      EPrimeRateFromKinematics(p, psi, u_bad, 0.0, r_bad, current, pd, pd_dot, g.delta);
  REQUIRE(ep.dot(rate) > 0.0);
  const Vector2<double> good =
      EPrimeRateFromKinematics(p, psi, cmd.u_d, 0.0, cmd.r_d, current, pd, pd_dot, g.delta);
  REQUIRE(ep.dot(good) < 0.0);
}

TEST_CASE("OuterLoop: AutoDiff derivatives of (4.11) agree with central differences",
          "[core][control]") {
  const OuterLoopController<double> ctrl_d(OuterLoopGains<double>{});
  const OuterLoopController<AutoDiffXd> ctrl_ad(OuterLoopGains<double>{}.cast<AutoDiffXd>());
  // Inputs z = [p_x, p_y, psi, pd_x, pd_y, d_x, d_y]; outputs [u_d, r_d].
  const auto f = [&](const Eigen::VectorXd& z) -> Eigen::VectorXd {
    const OuterLoopCommand<double> c =
        ctrl_d.CalcControl(z.segment<2>(0), z(2), z.segment<2>(3), z.segment<2>(5));
    return Eigen::Vector2d(c.u_d, c.r_d);
  };
  for (const Eigen::VectorXd& z :
       {Eigen::VectorXd((Eigen::VectorXd(7) << 1.0, -2.0, 0.4, 0.5, 0.3, 0.5, 0.1).finished()),
        Eigen::VectorXd((Eigen::VectorXd(7) << 10.0, 4.0, -2.0, 0.0, 0.0, -0.2, 0.4).finished()),
        Eigen::VectorXd((Eigen::VectorXd(7) << 0.02, 0.0, 0.0, 0.0, 0.0, 0.5, 0.0).finished())}) {
    const auto x = testing::MakeAutoDiffVariables(z);
    const OuterLoopCommand<AutoDiffXd> c =
        ctrl_ad.CalcControl(Vector2<AutoDiffXd>(x(0), x(1)), x(2), Vector2<AutoDiffXd>(x(3), x(4)),
                            Vector2<AutoDiffXd>(x(5), x(6)));
    Eigen::Matrix<AutoDiffXd, Eigen::Dynamic, 1> y(2);
    y << c.u_d, c.r_d;
    const Eigen::MatrixXd jac_ad = testing::AutoDiffJacobian(y, 7);
    const Eigen::MatrixXd jac_fd = testing::CentralDifferenceJacobian(f, z, 1e-6);
    INFO("z = " << z.transpose());
    REQUIRE((jac_ad - jac_fd).cwiseAbs().maxCoeff() <= 1e-6 * (1.0 + jac_fd.cwiseAbs().maxCoeff()));
    REQUIRE(c.u_d.value() == Approx(f(z)(0)).epsilon(1e-14));
  }
}

TEST_CASE("OuterLoop: bad gains are rejected with the field, the value and what is allowed",
          "[core][control][errors]") {
  OuterLoopGains<double> g;
  g.delta = 0.0;
  REQUIRE_THROWS_WITH(
      OuterLoopController<double>(g),
      "controller.delta = 0: makes Gamma = diag(1, -delta) singular; delta must be finite and < 0");
  g.delta = 0.1;
  REQUIRE_THROWS_WITH(OuterLoopController<double>(g),
                      Catch::Contains("controller.delta = 0.1: must be finite and < 0"));
  g = {};
  g.n = 0.0;
  REQUIRE_THROWS_WITH(OuterLoopController<double>(g), "controller.n = 0: must be finite and > 0");
  g.n = -1.0;
  REQUIRE_THROWS_WITH(OuterLoopController<double>(g), "controller.n = -1: must be finite and > 0");
  g.n = std::nan("");
  REQUIRE_THROWS_WITH(OuterLoopController<double>(g), "controller.n = nan: must be finite and > 0");
  g = {};
  g.K << 1.0, 0.0, 0.0, -1.0;
  REQUIRE_THROWS_WITH(OuterLoopController<double>(g),
                      "controller.K = [[1, 0], [0, -1]]: must be positive definite");
  g.K << 1.0, 2.0, 2.0, 1.0;  // symmetric, indefinite (eigenvalues 3 and -1)
  REQUIRE_THROWS_WITH(OuterLoopController<double>(g), Catch::Contains("must be positive definite"));
  g.K << 1.0, 0.5, 0.0, 1.0;
  REQUIRE_THROWS_WITH(OuterLoopController<double>(g),
                      "controller.K = [[1, 0.5], [0, 1]]: must be symmetric (K = K^T)");
  g.K << 1.0, 0.0, 0.0, INFINITY;
  REQUIRE_THROWS_WITH(OuterLoopController<double>(g),
                      "controller.K = [[1, 0], [0, inf]]: must be finite");
  g = {};
  g.delta = std::nan("");
  REQUIRE_THROWS_AS(OuterLoopController<double>(g), ParameterError);
  // The prefix names the owner.
  g = {};
  g.n = -2.0;
  REQUIRE_THROWS_WITH(ValidateOuterLoopGains(g, "vehicles[1].controller"),
                      "vehicles[1].controller.n = -2: must be finite and > 0");
  REQUIRE_NOTHROW(OuterLoopController<double>(OuterLoopGains<double>{}));
}

TEST_CASE("OuterLoop: Gamma = diag(1, -delta) and u_bar_d = Gamma^-1 (...) (4.7), (4.11)",
          "[core][control]") {
  OuterLoopGains<double> g;
  g.delta = -0.5;
  const OuterLoopController<double> ctrl(g);
  REQUIRE(ctrl.Gamma()(1, 1) == 0.5);
  // On the target, heading along d: e = 0, e' = [-delta, 0]; the feedback is along x only.
  const OuterLoopCommand<double> c = ctrl.CalcControl({0.0, 0.0}, 0.0, {0.0, 0.0}, {0.5, 0.0});
  REQUIRE(c.error.e_prime(0) == 0.5);
  REQUIRE(c.u_d == Approx(0.5 - 0.5 * std::tanh(0.5 / 5.0)));
  REQUIRE(c.r_d == 0.0);
}

}  // namespace
}  // namespace shoal
