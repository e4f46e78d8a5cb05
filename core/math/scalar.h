#pragma once
/// @file
/// The closed set of scalars shoal's core maths is written for, and the scalar-generic
/// helpers every core formula goes through, so that one source runs with `double`,
/// Eigen's AutoDiffScalar and (in proofs/) a sound interval type.
///
/// Branches on a scalar never use `if (a < b)` on `T` directly: they use `IfLess`, `Max`,
/// `Min` and `Saturate`, which an interval type overloads to return the hull of both branches.

#include <cmath>
#include <numbers>
#include <type_traits>

#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

namespace shoal {

template <typename T>
using Vector2 = Eigen::Matrix<T, 2, 1>;
template <typename T>
using Vector3 = Eigen::Matrix<T, 3, 1>;
template <typename T>
using Vector6 = Eigen::Matrix<T, 6, 1>;
template <typename T>
using Matrix2 = Eigen::Matrix<T, 2, 2>;
template <typename T>
using Matrix3 = Eigen::Matrix<T, 3, 3>;

/// Forward-mode automatic differentiation with a dynamic number of partials.
using AutoDiffXd = Eigen::AutoDiffScalar<Eigen::VectorXd>;

namespace math {

inline constexpr double kPi = std::numbers::pi;

template <typename T>
struct IsAutoDiff : std::false_type {};
template <typename D>
struct IsAutoDiff<Eigen::AutoDiffScalar<D>> : std::true_type {};

/// The customization point of a scalar type: its value as a double, and the functions Eigen 3.4's
/// AutoDiff lacks (atan2, atanh). Specialized here for double and AutoDiffScalar, and in
/// proofs/interval/ for the sound interval and its jets. A class template is looked up where a
/// core template is instantiated, not where it is defined, so the headers of a scalar type may be
/// included before or after the core headers (docs/scalars.md).
template <typename T>
struct ScalarTraits;

template <>
struct ScalarTraits<double> {
  static double ToDouble(double x) { return x; }
  static double Atan2(double y, double x) { return std::atan2(y, x); }
  static double Atanh(double x) { return std::atanh(x); }
};

template <typename D>
struct ScalarTraits<Eigen::AutoDiffScalar<D>> {
  using Scalar = Eigen::AutoDiffScalar<D>;
  static double ToDouble(const Scalar& x) { return x.value(); }
  static Scalar Atan2(const Scalar& y, const Scalar& x) {
    const double r2 = x.value() * x.value() + y.value() * y.value();
    const double value = std::atan2(y.value(), x.value());
    if (r2 == 0.0) return Scalar(value, 0.0 * x.derivatives());
    return Scalar(value, (x.value() * y.derivatives() - y.value() * x.derivatives()) / r2);
  }
  static Scalar Atanh(const Scalar& x) {
    return Scalar(std::atanh(x.value()), x.derivatives() / (1.0 - x.value() * x.value()));
  }
};

/// The value of a scalar as a double (the value part of an AutoDiff scalar, the midpoint of an
/// interval). Used only to choose discrete modes (a mission segment, a hysteresis state), never
/// inside a formula.
template <typename T>
double ToDouble(const T& x) {
  return ScalarTraits<T>::ToDouble(x);
}

/// Converts between scalars: to double takes the value, otherwise constructs U from x.
template <typename U, typename T>
U Cast(const T& x) {
  if constexpr (std::is_same_v<U, double>) {
    return ToDouble(x);
  } else {
    return U(x);
  }
}

/// Scalar-generic branch: `a < b ? if_less : otherwise`. Interval overloads return the hull
/// of both branches when the comparison is undecided.
/// A scalar type whose ScalarTraits supplies Max, Min and WrapToPi (the jets of proofs/, a
/// family of types that a function template cannot be specialized for one at a time) has them
/// used by the helpers below; other types take the plain branch.
template <typename T>
T IfLess(const T& a, const T& b, const T& if_less, const T& otherwise) {
  return a < b ? if_less : otherwise;
}
template <typename T>
T Max(const T& a, const T& b) {
  if constexpr (requires { ScalarTraits<T>::Max(a, b); }) {
    return ScalarTraits<T>::Max(a, b);
  } else {
    return a < b ? b : a;
  }
}
template <typename T>
T Min(const T& a, const T& b) {
  if constexpr (requires { ScalarTraits<T>::Min(a, b); }) {
    return ScalarTraits<T>::Min(a, b);
  } else {
    return b < a ? b : a;
  }
}
/// Clamps x to [lo, hi]. @pre lo <= hi.
template <typename T>
T Saturate(const T& x, const T& lo, const T& hi) {
  return Min(Max(x, lo), hi);
}

/// atan2 on any scalar (ScalarTraits; Eigen 3.4 has no AutoDiff atan2).
template <typename T>
T Atan2(const T& y, const T& x) {
  return ScalarTraits<T>::Atan2(y, x);
}

/// artanh on any scalar (ScalarTraits; Eigen 3.4 has no AutoDiff atanh).
template <typename T>
T Atanh(const T& x) {
  return ScalarTraits<T>::Atanh(x);
}

/// Wraps an angle to [-pi, pi). The number of turns removed is chosen from the value, so the
/// derivative passes through unchanged.
template <typename T>
T WrapToPi(const T& angle) {
  if constexpr (requires { ScalarTraits<T>::WrapToPi(angle); }) {
    return ScalarTraits<T>::WrapToPi(angle);
  } else {
    const double turns = std::floor((ToDouble(angle) + kPi) / (2.0 * kPi));
    return angle - T(2.0 * kPi * turns);
  }
}

/// tanh(s)/s as a function of s^2 = |x|^2, smooth at 0 (a series below 1e-4, where its
/// truncation error is below 1e-17), so AutoDiff derivatives are exact at x = 0 too.
template <typename T>
T TanhOverNorm(const T& s2) {
  using std::sqrt;
  using std::tanh;
  if (ToDouble(s2) < 1e-4) {
    return T(1.0) + s2 * (T(-1.0 / 3.0) + s2 * (T(2.0 / 15.0) + s2 * T(-17.0 / 315.0)));
  }
  const T s = sqrt(s2);
  return tanh(s) / s;
}

/// (sech^2 s - tanh(s)/s) / s^2 as a function of s^2, smooth at 0 (series below 1e-4).
/// The second coefficient of the Jacobian of the vector tanh.
template <typename T>
T VectorTanhJacobianCoefficient(const T& s2) {
  using std::sqrt;
  using std::tanh;
  if (ToDouble(s2) < 1e-4) {
    return T(-2.0 / 3.0) + s2 * (T(8.0 / 15.0) + s2 * T(-34.0 / 105.0));
  }
  const T s = sqrt(s2);
  const T th = tanh(s);
  return ((T(1.0) - th * th) - th / s) / s2;
}

}  // namespace math

/// Vector saturation (4.9): tanh(x) := x tanh(|x|)/|x|, and 0 at x = 0. It keeps the
/// direction of x and maps its norm into [0, 1).
template <typename T>
Vector2<T> VectorTanh(const Vector2<T>& x) {
  // Unqualified, so that a scalar type may supply an overload in its own namespace (found by
  // argument-dependent lookup where the template is instantiated; proofs/interval/jet.h).
  using math::TanhOverNorm;
  const T s2 = x.squaredNorm();
  const T factor = TanhOverNorm(s2);
  return x * factor;
}

/// Jacobian B(x) of the vector tanh (4.9), used in (4.26)-(4.27):
/// B(x) = (tanh s / s) I + (sech^2 s - tanh s / s) x x^T / s^2, s = |x|.
/// It satisfies |B(x)| <= 1 and |B(x)| |x| <= 1.
template <typename T>
Matrix2<T> VectorTanhJacobian(const Vector2<T>& x) {
  const T s2 = x.squaredNorm();
  using math::TanhOverNorm;  // unqualified calls: see VectorTanh
  using math::VectorTanhJacobianCoefficient;
  const T a = TanhOverNorm(s2);
  const T b = VectorTanhJacobianCoefficient(s2);
  Matrix2<T> jac = x * x.transpose() * b;
  jac(0, 0) += a;
  jac(1, 1) += a;
  return jac;
}

/// Planar rotation R(a) = [[cos a, -sin a], [sin a, cos a]] (Sec. 1 of EQUATIONS.md).
/// In NED with headings clockwise from North, R(psi) maps {B} vectors to {I}.
template <typename T>
Matrix2<T> Rotation(const T& a) {
  using std::cos;
  using std::sin;
  const T c = cos(a);
  const T s = sin(a);
  Matrix2<T> rot;
  rot << c, -s, s, c;
  return rot;
}

/// Skew matrix S(r) = [[0, -r], [r, 0]], so that d/dt R(psi) = R(psi) S(r).
template <typename T>
Matrix2<T> Skew(const T& r) {
  Matrix2<T> s;
  s << T(0.0), -r, r, T(0.0);
  return s;
}

}  // namespace shoal

/// The default scalars of the core, listed once: `double` (simulation, vehicles) and
/// `shoal::AutoDiffXd` (gradients). The core's templates are compiled once for each, in their
/// `.cc` files; the headers declare them `extern` so other translation units do not compile them
/// again. proofs/ instantiates the same definitions for its own interval scalars in its own files.
///
/// A header lists its templates once, as a macro of (PREFIX, T) that writes one declaration per
/// template for the scalar T after PREFIX:
///
///     #define SHOAL_OUTER_LOOP_TEMPLATES(PREFIX, T) PREFIX class OuterLoopController<T>;
///     SHOAL_DECLARE_TEMPLATES_ON_DEFAULT_SCALARS(SHOAL_OUTER_LOOP_TEMPLATES)   // in the header
///     SHOAL_DEFINE_TEMPLATES_ON_DEFAULT_SCALARS(SHOAL_OUTER_LOOP_TEMPLATES)    // in the .cc
///
/// (Drake's DRAKE_DEFINE_CLASS_TEMPLATE_INSTANTIATIONS_ON_DEFAULT_SCALARS is the model.)
// NOLINTBEGIN(bugprone-macro-parentheses): TEMPLATES is a macro, PREFIX a keyword
#define SHOAL_DECLARE_TEMPLATES_ON_DEFAULT_SCALARS(TEMPLATES) \
  TEMPLATES(extern template, double)                          \
  TEMPLATES(extern template, ::shoal::AutoDiffXd)
#define SHOAL_DEFINE_TEMPLATES_ON_DEFAULT_SCALARS(TEMPLATES) \
  TEMPLATES(template, double)                                \
  TEMPLATES(template, ::shoal::AutoDiffXd)
// NOLINTEND(bugprone-macro-parentheses)
