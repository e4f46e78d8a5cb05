#include "core/model/medusa_model.h"

#include <catch2/catch.hpp>
#include <rapidcheck/catch.h>

#include "core/common/validate.h"
#include "tests/common/test_helpers.h"

namespace shoal {
namespace {

TEST_CASE("MedusaModel: Table 3.2 gives m_u = 37, m_v = 47, m_r = 9.69, m_uv = -10",
          "[core][model]") {
  const MedusaParameters<double> p;
  REQUIRE(p.m_u() == 37.0);
  REQUIRE(p.m_v() == 47.0);
  REQUIRE(p.m_r() == Approx(9.69).epsilon(1e-15));
  REQUIRE(p.m_uv() == -10.0);
  REQUIRE_NOTHROW(ValidateMedusaParameters(p));
}

TEST_CASE("MedusaModel: (3.12)-(3.13) term by term at a hand-computed state", "[core][model]") {
  const MedusaParameters<double> p;
  const Vector3<double> nu(0.5, -0.1, 0.2);
  const Vector2<double> tau(3.0, -0.4);
  // d_u = 0.2 + 25*0.5 = 12.7; d_v = 50 + 0.01*0.1 = 50.001; d_r = 4.14 + 6.23*0.2 = 5.386.
  const Vector3<double> d = CalcDrag(p, nu);
  REQUIRE(d(0) == Approx(12.7));
  REQUIRE(d(1) == Approx(50.001));
  REQUIRE(d(2) == Approx(5.386));
  const Vector3<double> nu_dot = CalcNuDot(p, nu, tau);
  REQUIRE(nu_dot(0) == Approx((47.0 * -0.1 * 0.2 - 12.7 * 0.5 + 3.0) / 37.0));
  REQUIRE(nu_dot(1) == Approx((-37.0 * 0.5 * 0.2 - 50.001 * -0.1) / 47.0));
  REQUIRE(nu_dot(2) == Approx((-10.0 * 0.5 * -0.1 - 5.386 * 0.2 - 0.4) / 9.69));
}

TEST_CASE("MedusaModel: kinematics (3.11) rotate body velocity into {I} and add the current",
          "[core][model]") {
  const MedusaParameters<double> p;
  VehicleState<double> x;
  x << 1.0, 2.0, math::kPi / 2.0, 0.5, 0.1, 0.05;  // heading East
  const VehicleState<double> x_dot =
      CalcStateDerivative(p, x, Vector2<double>(0.0, 0.0), Vector2<double>(0.3, 0.0));
  // Surge East, sway (starboard) South: p_dot = [0.3 - 0.1, 0.5].
  REQUIRE(x_dot(0) == Approx(0.2));
  REQUIRE(x_dot(1) == Approx(0.5));
  REQUIRE(x_dot(2) == 0.05);
}

TEST_CASE("MedusaModel: drag dissipates energy without thrust", "[core][model]") {
  // Kinetic energy 1/2 nu^T M nu decreases at rate -nu^T D nu <= 0 (C is skew-symmetric).
  const MedusaParameters<double> p;
  rc::prop("energy decreases", [&] {
    const Vector3<double> nu(*rc::gen::inRange(-100, 100) * 0.01,
                             *rc::gen::inRange(-100, 100) * 0.01,
                             *rc::gen::inRange(-100, 100) * 0.01);
    const Vector3<double> nu_dot = CalcNuDot(p, nu, Vector2<double>(0.0, 0.0));
    const Vector3<double> m(p.m_u(), p.m_v(), p.m_r());
    const double power = (m.array() * nu.array() * nu_dot.array()).sum();
    const Vector3<double> d = CalcDrag(p, nu);
    RC_ASSERT(std::abs(power + (d.array() * nu.array().square()).sum()) <= 1e-12);
    RC_ASSERT(power <= 1e-15);
  });
}

TEST_CASE("MedusaModel: AutoDiff derivative of the state derivative matches central differences",
          "[core][model]") {
  const MedusaParameters<double> p;
  const MedusaParameters<AutoDiffXd> p_ad = p.cast<AutoDiffXd>();
  Eigen::VectorXd z(10);
  z << 3.0, -1.0, 0.7, 0.45, -0.08, 0.12, 4.0, -0.6, 0.2, 0.1;  // state, tau, current
  const auto f = [&](const Eigen::VectorXd& w) -> Eigen::VectorXd {
    return CalcStateDerivative<double>(p, w.head<6>(), w.segment<2>(6), w.segment<2>(8));
  };
  const auto x = testing::MakeAutoDiffVariables(z);
  const VehicleState<AutoDiffXd> y =
      CalcStateDerivative<AutoDiffXd>(p_ad, x.head<6>(), x.segment<2>(6), x.segment<2>(8));
  const Eigen::MatrixXd jac_ad = testing::AutoDiffJacobian(y, 10);
  const Eigen::MatrixXd jac_fd = testing::CentralDifferenceJacobian(f, z, 1e-6);
  REQUIRE((jac_ad - jac_fd).cwiseAbs().maxCoeff() < 1e-8);
}

TEST_CASE("MedusaModel: invalid parameters name the field, value and rule",
          "[core][model][errors]") {
  MedusaParameters<double> p;
  p.m = -1.0;
  REQUIRE_THROWS_WITH(ValidateMedusaParameters(p), "model.m = -1: must be finite and > 0");
  p = {};
  p.X_udot = 17.0;
  REQUIRE_THROWS_WITH(ValidateMedusaParameters(p), "model.m_u = m - X_udot = 0: must be > 0");
  p = {};
  p.N_rdot = 1.0;
  REQUIRE_THROWS_WITH(ValidateMedusaParameters(p), "model.m_r = Iz - N_rdot = 0: must be > 0");
  p = {};
  p.Y_v = 5.0;
  REQUIRE_THROWS_WITH(ValidateMedusaParameters(p),
                      "model.Y_v = 5: must be <= 0 (drag must dissipate energy)");
  p = {};
  p.Iz = INFINITY;
  REQUIRE_THROWS_WITH(ValidateMedusaParameters(p), "model.Iz = inf: must be finite");
  p = {};
  p.N_rr = std::nan("");
  REQUIRE_THROWS_WITH(ValidateMedusaParameters(p), "model.N_rr = nan: must be finite");
}

}  // namespace
}  // namespace shoal
