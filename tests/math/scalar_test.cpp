#include "core/math/scalar.h"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <catch2/catch.hpp>
#include <rapidcheck/catch.h>

#include "tests/common/test_helpers.h"

namespace shoal {
namespace {

// Random 2-vectors spanning tiny (series branch), moderate and huge norms.
rc::Gen<Vector2<double>> GenVector2() {
  return rc::gen::map(rc::gen::tuple(rc::gen::inRange(-1000000, 1000000),
                                     rc::gen::inRange(-1000000, 1000000), rc::gen::inRange(-8, 3)),
                      [](const std::tuple<int, int, int>& t) {
                        const double scale = std::pow(10.0, std::get<2>(t)) / 1e6;
                        return Vector2<double>(std::get<0>(t) * scale, std::get<1>(t) * scale);
                      });
}

TEST_CASE("VectorTanh: keeps direction, maps the norm below 1 (4.9)", "[core][math]") {
  rc::prop("direction and norm", [] {
    const Vector2<double> x = *GenVector2();
    const Vector2<double> y = VectorTanh(x);
    // tanh(s) rounds to 1 in double for s > ~19; below that the norm is strictly < 1.
    RC_ASSERT(y.norm() <= 1.0);
    if (x.norm() < 18.0) RC_ASSERT(y.norm() < 1.0);
    RC_ASSERT(std::abs(y.norm() - std::tanh(x.norm())) <= 1e-15 + 1e-14 * y.norm());
    // Same direction: the cross product vanishes and the dot product is non-negative.
    RC_ASSERT(std::abs(x(0) * y(1) - x(1) * y(0)) <= 1e-14 * x.norm() * std::max(1.0, y.norm()));
    RC_ASSERT(x.dot(y) >= 0.0);
  });
  REQUIRE(VectorTanh(Vector2<double>(0.0, 0.0)).norm() == 0.0);
}

TEST_CASE("VectorTanh: Jacobian bounds |B(x)| <= 1 and |B(x)| |x| <= 1 (4.26)-(4.27)",
          "[core][math]") {
  rc::prop("Jacobian bounds", [] {
    const Vector2<double> x = *GenVector2();
    const Matrix2<double> B = VectorTanhJacobian(x);
    const double norm = Eigen::JacobiSVD<Matrix2<double>>(B).singularValues()(0);
    RC_ASSERT(norm <= 1.0 + 1e-12);
    RC_ASSERT(norm * x.norm() <= 1.0 + 1e-12);
  });
}

TEST_CASE("VectorTanh: the Jacobian formula matches AutoDiff and central differences",
          "[core][math]") {
  rc::prop("Jacobian", [] {
    const Vector2<double> x = *GenVector2();
    const auto ad = testing::MakeAutoDiffVariables(Eigen::Vector2d(x));
    const Vector2<AutoDiffXd> y = VectorTanh(Vector2<AutoDiffXd>(ad(0), ad(1)));
    Eigen::Matrix2d jac_ad;
    jac_ad.row(0) = y(0).derivatives().transpose();
    jac_ad.row(1) = y(1).derivatives().transpose();
    const Matrix2<double> B = VectorTanhJacobian(x);
    RC_ASSERT((jac_ad - B).cwiseAbs().maxCoeff() <= 1e-12);
    if (x.norm() > 1e-3 && x.norm() < 50.0) {
      const Eigen::MatrixXd fd = testing::CentralDifferenceJacobian(
          [](const Eigen::VectorXd& z) -> Eigen::VectorXd {
            return VectorTanh(Vector2<double>(z));
          },
          x, 1e-6 * std::max(1.0, x.norm()));
      RC_ASSERT((fd - B).cwiseAbs().maxCoeff() <= 1e-7);
    }
  });
}

TEST_CASE("VectorTanh: the series and closed-form branches agree at the switch", "[core][math]") {
  // s^2 = 1e-4 is where TanhOverNorm switches; both sides agree to rounding.
  for (double s2 : {0.99e-4, 1e-4, 1.01e-4}) {
    const double s = std::sqrt(s2);
    REQUIRE(math::TanhOverNorm(s2) == Approx(std::tanh(s) / s).epsilon(1e-15));
    const double th = std::tanh(s);
    REQUIRE(math::VectorTanhJacobianCoefficient(s2) ==
            Approx(((1.0 - th * th) - th / s) / s2).epsilon(1e-7));
  }
}

TEST_CASE("Rotation: R(psi) is orthonormal with determinant 1, and R(a)^T R(b) = R(b - a)",
          "[core][math]") {
  rc::prop("orthonormal", [] {
    const double a = *rc::gen::inRange(-100000, 100000) * 1e-3;
    const double b = *rc::gen::inRange(-100000, 100000) * 1e-3;
    const Matrix2<double> R = Rotation(a);
    RC_ASSERT((R.transpose() * R - Matrix2<double>::Identity()).cwiseAbs().maxCoeff() <= 1e-15);
    RC_ASSERT(std::abs(R.determinant() - 1.0) <= 1e-15);
    RC_ASSERT((Rotation(a).transpose() * Rotation(b) - Rotation(b - a)).cwiseAbs().maxCoeff() <=
              1e-12);
  });
  // R(chi) [0, dy] points to the right (East) of a North course.
  REQUIRE((Rotation(0.0) * Vector2<double>(0.0, 1.0) - Vector2<double>(0.0, 1.0)).norm() < 1e-15);
  REQUIRE((Rotation(math::kPi / 2) * Vector2<double>(1.0, 0.0) - Vector2<double>(0.0, 1.0)).norm() <
          1e-15);
}

TEST_CASE("Rotation: d/dt R(psi) = R(psi) S(r)", "[core][math]") {
  const double psi = 0.7, r = -0.3;
  const AutoDiffXd t(0.0, Eigen::VectorXd::Ones(1));
  const Matrix2<AutoDiffXd> R = Rotation<AutoDiffXd>(AutoDiffXd(psi) + AutoDiffXd(r) * t);
  const Matrix2<double> expected = Rotation(psi) * Skew(r);
  for (int i = 0; i < 4; ++i) REQUIRE(R(i).derivatives()(0) == Approx(expected(i)).margin(1e-15));
}

TEST_CASE("Scalar shims: Atan2 and Atanh match std and have exact derivatives", "[core][math]") {
  rc::prop("atan2", [] {
    const double y = *rc::gen::inRange(-1000, 1000) * 0.01 + 1e-3;
    const double x = *rc::gen::inRange(-1000, 1000) * 0.01 + 2e-3;
    const auto v = testing::MakeAutoDiffVariables(Eigen::Vector2d(y, x));
    const AutoDiffXd a = math::Atan2(v(0), v(1));
    RC_ASSERT(a.value() == std::atan2(y, x));
    const double r2 = x * x + y * y;
    RC_ASSERT(std::abs(a.derivatives()(0) - x / r2) <= 1e-12 * (1.0 + std::abs(x / r2)));
    RC_ASSERT(std::abs(a.derivatives()(1) + y / r2) <= 1e-12 * (1.0 + std::abs(y / r2)));
  });
  rc::prop("atanh", [] {
    const double x = *rc::gen::inRange(-999, 999) * 1e-3;
    const AutoDiffXd a = math::Atanh(AutoDiffXd(x, Eigen::VectorXd::Ones(1)));
    RC_ASSERT(a.value() == std::atanh(x));
    RC_ASSERT(std::abs(a.derivatives()(0) - 1.0 / (1.0 - x * x)) <= 1e-12 / (1.0 - x * x));
  });
}

TEST_CASE("Scalar shims: WrapToPi maps into -pi..pi and keeps the derivative", "[core][math]") {
  rc::prop("wrap", [] {
    const double a = *rc::gen::inRange(-100000, 100000) * 1e-3;
    const double w = math::WrapToPi(a);
    RC_ASSERT(w >= -math::kPi);
    RC_ASSERT(w < math::kPi);
    RC_ASSERT(std::abs(std::remainder(a - w, 2.0 * math::kPi)) <= 1e-12);
  });
  const AutoDiffXd a(7.0, Eigen::VectorXd::Constant(1, 2.5));
  REQUIRE(math::WrapToPi(a).derivatives()(0) == 2.5);
  REQUIRE(math::WrapToPi(a).value() == Approx(7.0 - 2.0 * math::kPi));
}

TEST_CASE("Scalar shims: IfLess, Max, Min and Saturate pick the right branch", "[core][math]") {
  REQUIRE(math::IfLess(1.0, 2.0, 10.0, 20.0) == 10.0);
  REQUIRE(math::IfLess(2.0, 1.0, 10.0, 20.0) == 20.0);
  REQUIRE(math::Max(-1.0, 3.0) == 3.0);
  REQUIRE(math::Min(-1.0, 3.0) == -1.0);
  REQUIRE(math::Saturate(5.0, -1.0, 2.0) == 2.0);
  REQUIRE(math::Saturate(-5.0, -1.0, 2.0) == -1.0);
  REQUIRE(math::Saturate(0.5, -1.0, 2.0) == 0.5);
}

}  // namespace
}  // namespace shoal
