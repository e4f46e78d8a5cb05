#include "core/control/closed_loop.h"

#include <catch2/catch.hpp>
#include <rapidcheck/catch.h>

#include "tests/common/test_helpers.h"

namespace shoal {
namespace {

rc::Gen<double> GenReal(double lo, double hi) {
  return rc::gen::map(rc::gen::inRange(0, 1000001),
                      [lo, hi](int k) { return lo + (hi - lo) * (k / 1000000.0); });
}

// A random point of the closed loop in {I}: the vehicle state, the target and the estimate, with
// their inertial rates.
struct InertialPoint {
  Vector2<double> p, pd, pd_dot, current, d_hat, d_hat_dot;
  double psi;
  Vector3<double> nu;
};

InertialPoint GenPoint() {
  InertialPoint x;
  x.p = Vector2<double>(*GenReal(-20, 20), *GenReal(-20, 20));
  x.pd = Vector2<double>(*GenReal(-20, 20), *GenReal(-20, 20));
  x.pd_dot = Vector2<double>(*GenReal(-1, 1), *GenReal(-1, 1));
  x.current = Vector2<double>(*GenReal(-0.5, 0.5), *GenReal(-0.5, 0.5));
  x.d_hat = Vector2<double>(*GenReal(-1, 1), *GenReal(-1, 1));
  x.d_hat_dot = Vector2<double>(*GenReal(-0.2, 0.2), *GenReal(-0.2, 0.2));
  x.psi = *GenReal(-3.1, 3.1);
  x.nu = Vector3<double>(*GenReal(-1, 2), *GenReal(-0.5, 0.5), *GenReal(-1, 1));
  return x;
}

OuterLoopGains<double> GenGains() {
  OuterLoopGains<double> g;
  const double k1 = *GenReal(0.05, 2.0), k2 = *GenReal(0.05, 2.0), c = *GenReal(-0.9, 0.9);
  g.K << k1, c * std::sqrt(k1 * k2), c * std::sqrt(k1 * k2), k2;
  g.n = *GenReal(0.5, 10.0);
  g.delta = -*GenReal(0.01, 0.5);
  return g;
}

TEST_CASE(
    "ClosedLoop: the error rates (4.7), (4.23), (4.24) and V_dot (4.30) are the time derivatives "
    "along the vehicle's motion",
    "[core][control][closed_loop]") {
  // Independent of the closed-loop formulas: differentiate e' (4.6), nu_tilde = nu - nu_d with
  // nu_d from (4.11), and V (4.29) in time with AutoDiff, along p_dot = R(psi)[u, v] + Vc (3.11),
  // psi_dot = r, nu_dot from (3.13) under (4.22), pd(t), d_hat(t) moving at their rates.
  rc::prop("AutoDiff in time agrees", [] {
    const OuterLoopGains<double> g = GenGains();
    const InertialPoint x = GenPoint();
    const MedusaParameters<double> model;
    const OuterLoopController<double> outer(g);
    const InnerLoopController<double> inner(
        model, InnerLoopGains<double>{*GenReal(1, 20), *GenReal(1, 20)});
    const OuterLoopCommand<double> cmd = outer.CalcControl(x.p, x.psi, x.pd, x.d_hat);
    const Vector3<double> nu_dot =
        CalcNuDot(model, x.nu, inner.CalcControl(x.nu, cmd.u_d, cmd.r_d));

    const AutoDiffXd t(0.0, Eigen::VectorXd::Ones(1));
    auto moving = [&](const Vector2<double>& a, const Vector2<double>& a_dot) {
      return Vector2<AutoDiffXd>(a.cast<AutoDiffXd>() + a_dot.cast<AutoDiffXd>() * t);
    };
    const Vector2<double> p_dot = Rotation(x.psi) * x.nu.head<2>() + x.current;
    const AutoDiffXd psi_t = AutoDiffXd(x.psi) + AutoDiffXd(x.nu(2)) * t;
    const OuterLoopController<AutoDiffXd> outer_ad(g.cast<AutoDiffXd>());
    const OuterLoopCommand<AutoDiffXd> cmd_t = outer_ad.CalcControl(
        moving(x.p, p_dot), psi_t, moving(x.pd, x.pd_dot), moving(x.d_hat, x.d_hat_dot));
    const Vector3<AutoDiffXd> nu_t(AutoDiffXd(x.nu(0)) + AutoDiffXd(nu_dot(0)) * t,
                                   AutoDiffXd(x.nu(1)) + AutoDiffXd(nu_dot(1)) * t,
                                   AutoDiffXd(x.nu(2)) + AutoDiffXd(nu_dot(2)) * t);
    const AutoDiffXd u_tilde_t = nu_t(0) - cmd_t.u_d;
    const AutoDiffXd r_tilde_t = nu_t(2) - cmd_t.r_d;

    const Matrix2<double> Rt = Rotation(x.psi).transpose();
    const Vector2<double> d = x.pd_dot - x.current;  // d = pd_dot - Vc
    const Vector2<double> e_prime = cmd.error.e_prime;
    const Vector3<double> nu_tilde(x.nu(0) - cmd.u_d, x.nu(1), x.nu(2) - cmd.r_d);
    const ClosedLoopRates<double> rates =
        CalcClosedLoopRates(outer, inner, e_prime, nu_tilde, Vector2<double>(Rt * x.d_hat),
                            Vector2<double>(Rt * (d - x.d_hat)), Vector2<double>(Rt * x.d_hat_dot));
    const double tol = 1e-9;
    RC_ASSERT(std::abs(rates.command(0) - cmd.u_d) <= tol * (1 + std::abs(cmd.u_d)));
    RC_ASSERT(std::abs(rates.command(1) - cmd.r_d) <= tol * (1 + std::abs(cmd.r_d)));
    for (int i = 0; i < 2; ++i) {
      const double expected = testing::Partial(cmd_t.error.e_prime(i), 0);
      RC_ASSERT(std::abs(rates.e_prime_dot(i) - expected) <= tol * (1 + std::abs(expected)));
    }
    const double ud_dot = testing::Partial(cmd_t.u_d, 0), rd_dot = testing::Partial(cmd_t.r_d, 0);
    RC_ASSERT(std::abs(rates.command_rate(0) - ud_dot) <= tol * (1 + std::abs(ud_dot)));
    RC_ASSERT(std::abs(rates.command_rate(1) - rd_dot) <= tol * (1 + std::abs(rd_dot)));
    const double nu_tilde_dot[] = {testing::Partial(u_tilde_t, 0), nu_dot(1),
                                   testing::Partial(r_tilde_t, 0)};
    for (int i = 0; i < 3; ++i) {
      RC_ASSERT(std::abs(rates.nu_tilde_dot(i) - nu_tilde_dot[i]) <=
                tol * (1 + std::abs(nu_tilde_dot[i])));
    }
    const AutoDiffXd v_t = AutoDiffXd(x.nu(1)) + AutoDiffXd(nu_dot(1)) * t;
    const AutoDiffXd V_t =
        0.5 * (cmd_t.error.e_prime.squaredNorm() + model.m_u() * u_tilde_t * u_tilde_t +
               model.m_v() * v_t * v_t + model.m_r() * r_tilde_t * r_tilde_t);
    RC_ASSERT(std::abs(rates.lyapunov - V_t.value()) <= tol * (1 + V_t.value()));
    const double V_dot = testing::Partial(V_t, 0);
    RC_ASSERT(std::abs(rates.lyapunov_rate - V_dot) <= tol * (1 + std::abs(V_dot)));
  });
}

TEST_CASE("ClosedLoop: V_dot is affine in R^T d_tilde and R^T d_hat_dot, with the stated gradients",
          "[core][control][closed_loop]") {
  rc::prop("gradients agree with AutoDiff and the affine form is exact", [] {
    const OuterLoopGains<double> g = GenGains();
    const MedusaParameters<double> model;
    const InnerLoopGains<double> kd{*GenReal(1, 20), *GenReal(1, 20)};
    const Vector2<double> e_prime(*GenReal(-15, 15), *GenReal(-15, 15));
    const Vector3<double> nu_tilde(*GenReal(-1, 1), *GenReal(-0.5, 0.5), *GenReal(-1, 1));
    const Vector2<double> d_hat(*GenReal(-1, 1), *GenReal(-1, 1));
    Eigen::VectorXd inputs(4);
    inputs << *GenReal(-0.3, 0.3), *GenReal(-0.3, 0.3), *GenReal(-0.1, 0.1), *GenReal(-0.1, 0.1);
    const auto z = testing::MakeAutoDiffVariables(inputs);
    const OuterLoopController<AutoDiffXd> outer_ad(g.cast<AutoDiffXd>());
    const InnerLoopController<AutoDiffXd> inner_ad(model.cast<AutoDiffXd>(), kd.cast<AutoDiffXd>());
    const ClosedLoopRates<AutoDiffXd> ad = CalcClosedLoopRates<AutoDiffXd>(
        outer_ad, inner_ad, e_prime.cast<AutoDiffXd>(), nu_tilde.cast<AutoDiffXd>(),
        d_hat.cast<AutoDiffXd>(), Vector2<AutoDiffXd>(z(0), z(1)), Vector2<AutoDiffXd>(z(2), z(3)));
    const double tol = 1e-9;
    for (int i = 0; i < 2; ++i) {
      const double gt = ad.lyapunov_rate_d_tilde(i).value(),
                   gh = ad.lyapunov_rate_d_hat_dot(i).value();
      RC_ASSERT(std::abs(testing::Partial(ad.lyapunov_rate, i) - gt) <= tol * (1 + std::abs(gt)));
      RC_ASSERT(std::abs(testing::Partial(ad.lyapunov_rate, 2 + i) - gh) <=
                tol * (1 + std::abs(gh)));
    }
    // Affine: V_dot(inputs) = V_dot(0) + gradients . inputs.
    const OuterLoopController<double> outer(g);
    const InnerLoopController<double> inner(model, kd);
    const ClosedLoopRates<double> at0 = CalcClosedLoopRates<double>(
        outer, inner, e_prime, nu_tilde, d_hat, Vector2<double>::Zero(), Vector2<double>::Zero());
    const double affine = at0.lyapunov_rate + at0.lyapunov_rate_d_tilde.dot(inputs.head<2>()) +
                          at0.lyapunov_rate_d_hat_dot.dot(inputs.tail<2>());
    RC_ASSERT(std::abs(affine - ad.lyapunov_rate.value()) <= tol * (1 + std::abs(affine)));
  });
}

TEST_CASE("ClosedLoop: at the origin with exact inputs the errors stay at rest",
          "[core][control][closed_loop]") {
  // e' = 0, nu_tilde = 0, d_tilde = 0 and a constant d_hat with no lateral part: an equilibrium
  // of the error dynamics (the vehicle moves straight at u_d = |d_hat|).
  const OuterLoopController<double> outer(OuterLoopGains<double>{});
  const InnerLoopController<double> inner(MedusaParameters<double>{}, InnerLoopGains<double>{});
  const ClosedLoopRates<double> r = CalcClosedLoopRates<double>(
      outer, inner, Vector2<double>::Zero(), Vector3<double>::Zero(), Vector2<double>(0.5, 0.0),
      Vector2<double>::Zero(), Vector2<double>::Zero());
  REQUIRE(r.command(0) == 0.5);
  REQUIRE(r.command(1) == 0.0);
  REQUIRE(r.e_prime_dot.norm() == 0.0);
  REQUIRE(r.nu_tilde_dot.norm() < 1e-15);
  REQUIRE(r.lyapunov == 0.0);
  REQUIRE(r.lyapunov_rate == 0.0);
}

}  // namespace
}  // namespace shoal
