#pragma once
/// @file
/// `Jet<N>`: first-order forward-mode derivatives over the sound interval scalar, for the
/// centred (mean-value) form of the branch-and-bound certificates.
///
/// Evaluated on a box X (variables made with Jet::Variable), a Jet's `v` encloses f(X) and
/// `d[i]` encloses df/dx_i at every point of X. Then for every x in X and a point c in X,
///   f(x) in f(c) + sum_i d[i] (X_i - c_i)   (the mean-value theorem, componentwise enclosed),
/// which shrinks quadratically with the box, where the naive enclosure `v` shrinks linearly.
/// For |x| at 0 the derivative is enclosed by [-1, 1] (Lebourg's mean-value theorem for
/// Lipschitz functions), so the form stays sound through CalcDrag's |u|.
///
/// Every operation is a function of Interval operations, so soundness is inherited from
/// Interval. Its core customization (math::ScalarTraits) is found at instantiation, so this
/// header may be included in any order with the core headers.

#include <array>
#include <cmath>

#include <Eigen/Core>

#include "proofs/interval/interval.h"

namespace shoal::proofs {

template <int N>
struct Jet {
  Interval v;
  std::array<Interval, N> d{};

  Jet() = default;
  Jet(double x) : v(x) {}           // NOLINT(google-explicit-constructor): constants
  Jet(const Interval& x) : v(x) {}  // NOLINT(google-explicit-constructor)
  /// The i-th variable over the interval x: derivative e_i.
  static Jet Variable(const Interval& x, int i) {
    Jet j(x);
    j.d[static_cast<std::size_t>(i)] = Interval(1.0);
    return j;
  }
  /// A jet with value x and derivative dx times this one's (the chain rule).
  Jet Chain(const Interval& value, const Interval& derivative) const {
    Jet out(value);
    for (int i = 0; i < N; ++i)
      out.d[static_cast<std::size_t>(i)] = d[static_cast<std::size_t>(i)] * derivative;
    return out;
  }

  Jet operator-() const {
    Jet out(-v);
    for (int i = 0; i < N; ++i)
      out.d[static_cast<std::size_t>(i)] = -d[static_cast<std::size_t>(i)];
    return out;
  }
  Jet operator+() const { return *this; }
  Jet& operator+=(const Jet& b) { return *this = *this + b; }
  Jet& operator-=(const Jet& b) { return *this = *this - b; }
  Jet& operator*=(const Jet& b) { return *this = *this * b; }
  Jet& operator/=(const Jet& b) { return *this = *this / b; }

  friend Jet operator+(const Jet& a, const Jet& b) {
    Jet out(a.v + b.v);
    for (std::size_t i = 0; i < N; ++i) out.d[i] = a.d[i] + b.d[i];
    return out;
  }
  friend Jet operator-(const Jet& a, const Jet& b) {
    Jet out(a.v - b.v);
    for (std::size_t i = 0; i < N; ++i) out.d[i] = a.d[i] - b.d[i];
    return out;
  }
  friend Jet operator*(const Jet& a, const Jet& b) {
    Jet out(a.v * b.v);
    for (std::size_t i = 0; i < N; ++i) out.d[i] = a.d[i] * b.v + a.v * b.d[i];
    return out;
  }
  // (a/b)' = (a' - (a/b) b') / b.
  friend Jet operator/(const Jet& a, const Jet& b) {
    Jet out(a.v / b.v);
    for (std::size_t i = 0; i < N; ++i) out.d[i] = (a.d[i] - out.v * b.d[i]) / b.v;
    return out;
  }
};

template <int N>
Jet<N> sqrt(const Jet<N>& x) {
  const Interval s = sqrt(x.v);
  return x.Chain(s, Interval(1.0) / (s * 2.0));
}
template <int N>
Jet<N> sqr(const Jet<N>& x) {
  return x.Chain(sqr(x.v), x.v * 2.0);
}
template <int N>
Jet<N> tanh(const Jet<N>& x) {
  const Interval t = tanh(x.v);
  return x.Chain(t, Interval(1.0) - sqr(t));
}
template <int N>
Jet<N> sin(const Jet<N>& x) {
  return x.Chain(sin(x.v), cos(x.v));
}
template <int N>
Jet<N> cos(const Jet<N>& x) {
  return x.Chain(cos(x.v), -sin(x.v));
}
template <int N>
Jet<N> atanh(const Jet<N>& x) {
  return x.Chain(atanh(x.v), Interval(1.0) / (Interval(1.0) - sqr(x.v)));
}
template <int N>
Jet<N> abs(const Jet<N>& x) {
  const Interval slope = x.v.lo() >= 0.0   ? Interval(1.0)
                         : x.v.hi() <= 0.0 ? Interval(-1.0)
                                           : Interval(-1.0, 1.0);
  return x.Chain(abs(x.v), slope);
}
template <int N>
double ToDouble(const Jet<N>& x) noexcept {
  return x.v.mid();
}
template <int N>
bool isfinite(const Jet<N>& x) noexcept {
  bool finite = x.v.IsFinite();
  for (const Interval& d : x.d) finite = finite && d.IsFinite();
  return finite;
}

/// The centred form of a jet evaluated on the box X with centre c: f(c) + sum_i d_i (X_i - c_i),
/// intersected with the naive enclosure. @param at_centre an enclosure of f(c);
/// @param offsets X_i - c_i (intervals that contain 0).
template <int N, std::size_t M>
Interval CentredForm(const Jet<N>& over_box, const Interval& at_centre,
                     const std::array<Interval, M>& offsets) {
  static_assert(static_cast<std::size_t>(N) == M, "one offset per variable");
  Interval out = at_centre;
  for (std::size_t i = 0; i < M; ++i) out += over_box.d[i] * offsets[i];
  const double lo = std::fmax(out.lo(), over_box.v.lo());
  const double hi = std::fmin(out.hi(), over_box.v.hi());
  return lo <= hi ? Interval(lo, hi) : out;  // both are enclosures; they intersect unless rounding
}

/// tanh(s)/s of (4.9) as a function of s^2: h' = c / 2 with c = VectorTanhJacobianCoefficient,
/// both enclosed over the whole argument (h and c are monotone, interval.cc). Found by
/// argument-dependent lookup from core's VectorTanh and VectorTanhJacobian, and more
/// specialised than core's generic template (whose series branch is not an enclosure).
template <int N>
Jet<N> TanhOverNorm(const Jet<N>& s2) {
  return s2.Chain(math::TanhOverNorm<Interval>(s2.v),
                  math::VectorTanhJacobianCoefficient<Interval>(s2.v) * 0.5);
}
/// The Jacobian coefficient c of (4.26) as a function of s^2, with c' enclosed over the argument.
template <int N>
Jet<N> VectorTanhJacobianCoefficient(const Jet<N>& s2) {
  return s2.Chain(math::VectorTanhJacobianCoefficient<Interval>(s2.v),
                  JacobianCoefficientDerivative(s2.v));
}

}  // namespace shoal::proofs

namespace shoal::math {

/// The jet as a core scalar (core/math/scalar.h): its value's midpoint chooses discrete modes.
template <int N>
struct ScalarTraits<proofs::Jet<N>> {
  using J = proofs::Jet<N>;
  static double ToDouble(const J& x) noexcept { return x.v.mid(); }
  static J Atanh(const J& x) { return proofs::atanh(x); }
  /// atan2 with d/dy = x / (x^2 + y^2) and d/dx = -y / (x^2 + y^2), both enclosed over the box.
  static J Atan2(const J& y, const J& x) {
    J out(proofs::atan2(y.v, x.v));
    const proofs::Interval r2 = proofs::sqr(x.v) + proofs::sqr(y.v);
    // A box across the cut (x < 0, y straddling 0) or holding the origin gets the full range from
    // the interval atan2: the function jumps there, so no derivative is enclosed.
    const bool jumps =
        out.v.lo() <= -proofs::Interval::Pi().lo() && out.v.hi() >= proofs::Interval::Pi().lo();
    for (std::size_t i = 0; i < static_cast<std::size_t>(N); ++i) {
      out.d[i] = jumps ? proofs::Interval::Entire() : (x.v * y.d[i] - y.v * x.d[i]) / r2;
    }
    return out;
  }
  /// max(a, b): the branch that holds on the whole box, else the range of the max with each
  /// derivative the hull of both (Clarke's generalized gradient, so the mean-value form stays
  /// sound across the kink, as for |x| in Jet's abs).
  static J Max(const J& a, const J& b) { return Branch(a, b, true); }
  static J Min(const J& a, const J& b) { return Branch(a, b, false); }
  /// The angle less the whole turns chosen from the midpoint (as core does; the derivative
  /// passes through). If the box holds a point where the wrap jumps (an odd multiple of pi
  /// after the shift, so the function is not continuous there), the value is [-pi, pi] and
  /// every derivative the entire line: whatever uses it cannot be proved.
  static J WrapToPi(const J& angle) {
    J out = angle;
    out.v = math::WrapToPi<proofs::Interval>(angle.v);
    const double pi_hi = proofs::Interval::Pi().hi();
    const double pi_lo = proofs::Interval::Pi().lo();
    if (!(out.v.lo() > -pi_lo && out.v.hi() < pi_lo)) {
      out.v = proofs::Interval(-pi_hi, pi_hi);
      for (proofs::Interval& d : out.d) d = proofs::Interval::Entire();
    }
    return out;
  }

 private:
  static J Branch(const J& a, const J& b, bool max) {
    const bool a_below = a.v.hi() <= b.v.lo();
    const bool b_below = b.v.hi() <= a.v.lo();
    if (a_below) return max ? b : a;
    if (b_below) return max ? a : b;
    J out(max ? math::Max<proofs::Interval>(a.v, b.v) : math::Min<proofs::Interval>(a.v, b.v));
    for (std::size_t i = 0; i < static_cast<std::size_t>(N); ++i)
      out.d[i] = proofs::Interval::Hull(a.d[i], b.d[i]);
    return out;
  }
};

}  // namespace shoal::math

namespace Eigen {

template <int N>
struct NumTraits<shoal::proofs::Jet<N>> : NumTraits<shoal::proofs::Interval> {
  using Real = shoal::proofs::Jet<N>;
  using NonInteger = shoal::proofs::Jet<N>;
  using Literal = shoal::proofs::Jet<N>;
  using Nested = shoal::proofs::Jet<N>;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = 2 * (N + 1),
    AddCost = 10 * (N + 1),
    MulCost = 20 * (N + 1),
  };
  static inline Real epsilon() { return Real(NumTraits<double>::epsilon()); }
  static inline Real dummy_precision() { return Real(NumTraits<double>::dummy_precision()); }
  static inline Real highest() { return Real(NumTraits<double>::highest()); }
  static inline Real lowest() { return Real(NumTraits<double>::lowest()); }
};

namespace internal {
template <int N>
struct abs2_impl<shoal::proofs::Jet<N>> {
  static inline shoal::proofs::Jet<N> run(const shoal::proofs::Jet<N>& x) {
    return shoal::proofs::sqr(x);
  }
};
}  // namespace internal

}  // namespace Eigen
