#pragma once
/// @file
/// A sound interval scalar for shoal's core templates: `shoal::proofs::Interval`, a pair of
/// doubles [lo, hi] whose every operation returns an enclosure of the exact real result over
/// all points of its arguments (outward rounding; transcendental functions through Arb).
///
/// It plugs into the core through `math::ScalarTraits` (ToDouble, Atan2, Atanh) and explicit
/// specializations of core's branch helpers (`IfLess`, `Max`, `Min`, `Saturate`, `WrapToPi`,
/// `TanhOverNorm`, `VectorTanhJacobianCoefficient`). Both are found where a core template is
/// instantiated, so this header may come before or after the core headers. See
/// docs/interval-arithmetic.md.

#include <bit>
#include <cmath>
#include <cstdint>
#include <iosfwd>
#include <limits>

#include <Eigen/Core>

#include "core/math/scalar.h"

namespace shoal::proofs {

namespace internal {
[[noreturn]] void ThrowNotFinitePoint(double x);
}  // namespace internal

/// The outcome of comparing intervals: true (resp. false) for every pair of points of the
/// arguments, or undecided (some pairs compare true, some false).
enum class Certainty { kFalse, kTrue, kUndecided };

/// A closed, non-empty interval [lo, hi] of the extended reals with double bounds.
///
/// Invariants: lo <= hi, neither is NaN, lo < +inf and hi > -inf (so [-inf, x], [x, +inf] and
/// the entire line are allowed, a point at infinity is not).
///
/// Soundness: every function of Interval returns an interval containing f(x) for every real x
/// in its argument(s). The arithmetic (+ - * /, sqrt) is computed in round-to-nearest and each
/// bound is moved one ulp outward with std::nextafter unless an error-free transform (TwoSum,
/// an FMA residual) proves it exact; transcendental functions go through Arb and are rounded
/// outward (docs/interval-arithmetic.md). Requires the default rounding mode (to nearest).
///
/// There is deliberately no bool `operator<` (nor ==): core code must branch through
/// `math::IfLess`/`Max`/`Min`/`Saturate`, whose overloads return the hull of both branches;
/// proofs code uses the three-valued `Less` etc. below.
class Interval {
 public:
  /// [0, 0]. (Eigen requires a default constructor.)
  constexpr Interval() noexcept = default;

  /// The point [x, x]. Implicit, so that double constants mix with intervals (`T(0.5)`,
  /// `x * 2.0`). Note that a double literal such as 0.1 is its double value, not the real 0.1:
  /// use `Interval(lo, hi)` to enclose a real that is not a double.
  /// @throws std::invalid_argument if x is not finite.
  Interval(double x) : lo_(x), hi_(x) {  // NOLINT(google-explicit-constructor)
    if (!std::isfinite(x)) internal::ThrowNotFinitePoint(x);
  }

  /// [lo, hi]. @throws std::invalid_argument unless lo <= hi, neither is NaN, lo < +inf and
  /// hi > -inf.
  Interval(double lo, double hi);

  /// The smallest interval containing a and b.
  static Interval Hull(const Interval& a, const Interval& b) noexcept {
    return Interval(std::fmin(a.lo_, b.lo_), std::fmax(a.hi_, b.hi_), kUnchecked);
  }
  /// [-inf, +inf].
  static Interval Entire() noexcept {
    constexpr double inf = std::numeric_limits<double>::infinity();
    return Interval(-inf, inf, kUnchecked);
  }
  /// A two-ulp enclosure of pi.
  static constexpr Interval Pi() noexcept {
    // RN(pi) = 0x1.921fb54442d18p+1 < pi < its successor.
    return Interval(0x1.921fb54442d18p+1, 0x1.921fb54442d19p+1, kUnchecked);
  }

  double lo() const noexcept { return lo_; }
  double hi() const noexcept { return hi_; }
  /// A point of [lo, hi] near its centre (0 for the entire line, +-DBL_MAX for a half-line).
  double mid() const noexcept;
  /// An upper bound of the radius: [mid() - rad(), mid() + rad()] contains [lo, hi].
  double rad() const noexcept;
  /// An upper bound of hi - lo.
  double width() const noexcept;
  bool Contains(double x) const noexcept { return lo_ <= x && x <= hi_; }
  bool Contains(const Interval& x) const noexcept { return lo_ <= x.lo_ && x.hi_ <= hi_; }
  bool IsFinite() const noexcept { return std::isfinite(lo_) && std::isfinite(hi_); }
  bool IsPoint() const noexcept { return lo_ == hi_; }

  /// Exact.
  Interval operator-() const noexcept { return Interval(-hi_, -lo_, kUnchecked); }
  Interval operator+() const noexcept { return *this; }
  Interval& operator+=(const Interval& b) noexcept;
  Interval& operator-=(const Interval& b) noexcept;
  Interval& operator*=(const Interval& b) noexcept;
  /// Division by an interval containing 0 gives the entire line.
  Interval& operator/=(const Interval& b) noexcept;

  /// Tag for the internal constructor that skips the invariant check.
  struct Unchecked {};
  static constexpr Unchecked kUnchecked{};
  /// @pre the class invariants hold (not checked). For the implementation.
  constexpr Interval(double lo, double hi, Unchecked) noexcept : lo_(lo), hi_(hi) {}

 private:
  double lo_{0.0};
  double hi_{0.0};
};

// ---- Arithmetic (inline: it runs in the inner loops of certificates) ----------------------

namespace internal {

inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr double kMax = std::numeric_limits<double>::max();
// Above this magnitude the rounding error of a product (and the remainder of a quotient or a
// square root) is itself a double, so an FMA computes it exactly (no underflow).
inline constexpr double kExactResidualMin = 0x1p-960;

// std::nextafter(x, -inf) and std::nextafter(x, +inf), bit for bit, without the call into libm
// (5 % of a closed-loop certificate's time): a finite nonzero double's neighbour is the next
// integer of its bit pattern, towards or away from zero by its sign.
inline double NextDown(double x) noexcept {
  if (std::isnan(x) || x == -kInf) return x;
  if (x == 0.0) return -std::numeric_limits<double>::denorm_min();
  const auto bits = std::bit_cast<std::uint64_t>(x);
  return std::bit_cast<double>(x > 0.0 ? bits - 1 : bits + 1);
}
inline double NextUp(double x) noexcept {
  if (std::isnan(x) || x == kInf) return x;
  if (x == 0.0) return std::numeric_limits<double>::denorm_min();
  const auto bits = std::bit_cast<std::uint64_t>(x);
  return std::bit_cast<double>(x > 0.0 ? bits + 1 : bits - 1);
}

// Rounded result s of an operation on finite operands that overflowed to +-inf.
inline double OverflowDown(double s) noexcept { return s > 0 ? kMax : -kInf; }
inline double OverflowUp(double s) noexcept { return s > 0 ? kInf : -kMax; }

// Lower and upper bounds of a + b. @pre not (a, b) = (+inf, -inf) or (-inf, +inf).
inline double AddDown(double a, double b) noexcept {
  // A zero operand makes the sum exact (TwoSum's error is then 0): the same bits, sooner. The
  // derivative jets add many structural zeros (jet2.h).
  if (a == 0.0 || b == 0.0) return a + b;
  const double s = a + b;
  if (!std::isfinite(s)) return (std::isinf(a) || std::isinf(b)) ? s : OverflowDown(s);
  // TwoSum (Knuth): a + b = s + err exactly, for all finite a, b under round-to-nearest.
  const double bb = s - a;
  const double err = (a - (s - bb)) + (b - bb);
  return err >= 0.0 ? s : NextDown(s);  // NaN (spurious overflow) widens.
}
inline double AddUp(double a, double b) noexcept {
  if (a == 0.0 || b == 0.0) return a + b;
  const double s = a + b;
  if (!std::isfinite(s)) return (std::isinf(a) || std::isinf(b)) ? s : OverflowUp(s);
  const double bb = s - a;
  const double err = (a - (s - bb)) + (b - bb);
  return err <= 0.0 ? s : NextUp(s);
}

// a * b - p exactly (for |a * b| >= kExactResidualMin, where the residual is a double). A build
// for a CPU with FMA (__FMA__) has std::fma as one instruction. The portable x86-64 build calls
// libm's fma through the PLT (out of line, and the call keeps MulUp and MulDown from being
// inlined: a fifth of a closed-loop certificate's time), so there the instruction is issued
// directly when the CPU has it, chosen once at start-up; the result is the same exact value.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__FMA__)
inline const bool kCpuHasFma = [] {
  __builtin_cpu_init();
  return __builtin_cpu_supports("fma") != 0;
}();
#endif
inline double ProductResidual(double a, double b, double p) noexcept {
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__FMA__)
  if (kCpuHasFma) {
    double r = -p;
    asm("vfmadd231sd %2, %1, %0" : "+x"(r) : "x"(a), "x"(b));  // r = a * b + r, rounded once
    return r;
  }
#endif
  return std::fma(a, b, -p);
}

// Lower and upper bounds of a * b, with 0 * inf = 0 (an infinite bound is a limit, and a
// zero factor makes the product exactly 0). The common cases, a zero factor and a finite product
// of magnitude at least kExactResidualMin (so neither factor is infinite or NaN), are the inline
// part; infinities, overflow and tiny products go out of line, to the same rules as before.
[[gnu::cold, gnu::noinline]] double MulDownRare(double a, double b) noexcept;
[[gnu::cold, gnu::noinline]] double MulUpRare(double a, double b) noexcept;
// The neighbours of a finite nonzero double (NextDown and NextUp without their special cases).
inline double NextDownFinite(double x) noexcept {
  const auto bits = std::bit_cast<std::uint64_t>(x);
  return std::bit_cast<double>(x > 0.0 ? bits - 1 : bits + 1);
}
inline double NextUpFinite(double x) noexcept {
  const auto bits = std::bit_cast<std::uint64_t>(x);
  return std::bit_cast<double>(x > 0.0 ? bits + 1 : bits - 1);
}
[[gnu::always_inline]] inline double MulDown(double a, double b) noexcept {
  if (a == 0.0 || b == 0.0) return 0.0;  // common in the jets (a bound at a split plane)
  const double p = a * b;
  const double m = std::fabs(p);
  if (!(m >= kExactResidualMin && m <= kMax)) [[unlikely]]
    return MulDownRare(a, b);
  const double err = ProductResidual(a, b, p);  // a * b = p + err exactly
  return err >= 0.0 ? p : NextDownFinite(p);
}
[[gnu::always_inline]] inline double MulUp(double a, double b) noexcept {
  if (a == 0.0 || b == 0.0) return 0.0;  // common in the jets (a bound at a split plane)
  const double p = a * b;
  const double m = std::fabs(p);
  if (!(m >= kExactResidualMin && m <= kMax)) [[unlikely]]
    return MulUpRare(a, b);
  const double err = ProductResidual(a, b, p);
  return err <= 0.0 ? p : NextUpFinite(p);
}

// Lower and upper bounds of a / b. @pre b != 0; not both infinite.
inline double DivDown(double a, double b) noexcept {
  if (a == 0.0) return 0.0;
  const double q = a / b;
  if (std::isinf(a) || std::isinf(b)) return q;  // a limit: exact
  if (!std::isfinite(q)) return OverflowDown(q);
  if (std::fabs(a) < kExactResidualMin) return NextDown(q);
  // a = q b + r exactly, so a / b - q = r / b.
  const double r = std::fma(-q, b, a);
  const bool q_not_above = b > 0.0 ? r >= 0.0 : r <= 0.0;
  return q_not_above ? q : NextDown(q);
}
inline double DivUp(double a, double b) noexcept {
  if (a == 0.0) return 0.0;
  const double q = a / b;
  if (std::isinf(a) || std::isinf(b)) return q;
  if (!std::isfinite(q)) return OverflowUp(q);
  if (std::fabs(a) < kExactResidualMin) return NextUp(q);
  const double r = std::fma(-q, b, a);
  const bool q_not_below = b > 0.0 ? r <= 0.0 : r >= 0.0;
  return q_not_below ? q : NextUp(q);
}

}  // namespace internal

inline Interval operator+(const Interval& a, const Interval& b) noexcept {
  return Interval(internal::AddDown(a.lo(), b.lo()), internal::AddUp(a.hi(), b.hi()),
                  Interval::kUnchecked);
}
inline Interval operator-(const Interval& a, const Interval& b) noexcept {
  return Interval(internal::AddDown(a.lo(), -b.hi()), internal::AddUp(a.hi(), -b.lo()),
                  Interval::kUnchecked);
}
inline Interval operator*(const Interval& a, const Interval& b) noexcept {
  using internal::MulDown;
  using internal::MulUp;
  const double al = a.lo(), ah = a.hi(), bl = b.lo(), bh = b.hi();
  // The nine sign cases, so that only the products that can be extreme are formed.
  if (al >= 0.0) {
    if (bl >= 0.0) return Interval(MulDown(al, bl), MulUp(ah, bh), Interval::kUnchecked);
    if (bh <= 0.0) return Interval(MulDown(ah, bl), MulUp(al, bh), Interval::kUnchecked);
    return Interval(MulDown(ah, bl), MulUp(ah, bh), Interval::kUnchecked);
  }
  if (ah <= 0.0) {
    if (bl >= 0.0) return Interval(MulDown(al, bh), MulUp(ah, bl), Interval::kUnchecked);
    if (bh <= 0.0) return Interval(MulDown(ah, bh), MulUp(al, bl), Interval::kUnchecked);
    return Interval(MulDown(al, bh), MulUp(al, bl), Interval::kUnchecked);
  }
  if (bl >= 0.0) return Interval(MulDown(al, bh), MulUp(ah, bh), Interval::kUnchecked);
  if (bh <= 0.0) return Interval(MulDown(ah, bl), MulUp(al, bl), Interval::kUnchecked);
  return Interval(std::fmin(MulDown(al, bh), MulDown(ah, bl)),
                  std::fmax(MulUp(al, bl), MulUp(ah, bh)), Interval::kUnchecked);
}
/// Division by an interval that contains 0 (including [0, 0]) returns the entire line
/// [-inf, +inf]: it never throws and never produces NaN.
inline Interval operator/(const Interval& a, const Interval& b) noexcept {
  using internal::DivDown;
  using internal::DivUp;
  const double al = a.lo(), ah = a.hi(), bl = b.lo(), bh = b.hi();
  if (bl <= 0.0 && bh >= 0.0) return Interval::Entire();
  if (bl > 0.0) {
    if (al >= 0.0) return Interval(DivDown(al, bh), DivUp(ah, bl), Interval::kUnchecked);
    if (ah <= 0.0) return Interval(DivDown(al, bl), DivUp(ah, bh), Interval::kUnchecked);
    return Interval(DivDown(al, bl), DivUp(ah, bl), Interval::kUnchecked);
  }
  if (al >= 0.0) return Interval(DivDown(ah, bh), DivUp(al, bl), Interval::kUnchecked);
  if (ah <= 0.0) return Interval(DivDown(ah, bl), DivUp(al, bh), Interval::kUnchecked);
  return Interval(DivDown(ah, bh), DivUp(al, bh), Interval::kUnchecked);
}

inline Interval& Interval::operator+=(const Interval& b) noexcept { return *this = *this + b; }
inline Interval& Interval::operator-=(const Interval& b) noexcept { return *this = *this - b; }
inline Interval& Interval::operator*=(const Interval& b) noexcept { return *this = *this * b; }
inline Interval& Interval::operator/=(const Interval& b) noexcept { return *this = *this / b; }

/// Prints "[lo, hi]" with 17 significant digits.
std::ostream& operator<<(std::ostream& os, const Interval& x);

// ---- Three-valued comparisons --------------------------------------------------------------

/// a < b for all points: a.hi < b.lo.
inline bool CertainlyLess(const Interval& a, const Interval& b) noexcept { return a.hi() < b.lo(); }
/// a < b for some points: a.lo < b.hi.
inline bool PossiblyLess(const Interval& a, const Interval& b) noexcept { return a.lo() < b.hi(); }
inline bool CertainlyLessOrEqual(const Interval& a, const Interval& b) noexcept {
  return a.hi() <= b.lo();
}
inline bool PossiblyLessOrEqual(const Interval& a, const Interval& b) noexcept {
  return a.lo() <= b.hi();
}
inline bool CertainlyGreater(const Interval& a, const Interval& b) noexcept {
  return CertainlyLess(b, a);
}
inline bool PossiblyGreater(const Interval& a, const Interval& b) noexcept {
  return PossiblyLess(b, a);
}
inline bool CertainlyGreaterOrEqual(const Interval& a, const Interval& b) noexcept {
  return CertainlyLessOrEqual(b, a);
}
inline bool PossiblyGreaterOrEqual(const Interval& a, const Interval& b) noexcept {
  return PossiblyLessOrEqual(b, a);
}

namespace internal {
inline Certainty MakeCertainty(bool certainly, bool possibly) noexcept {
  return certainly ? Certainty::kTrue : possibly ? Certainty::kUndecided : Certainty::kFalse;
}
}  // namespace internal

/// a < b: kTrue if it holds for every pair of points, kFalse if for none, else kUndecided.
inline Certainty Less(const Interval& a, const Interval& b) noexcept {
  return internal::MakeCertainty(CertainlyLess(a, b), PossiblyLess(a, b));
}
inline Certainty LessOrEqual(const Interval& a, const Interval& b) noexcept {
  return internal::MakeCertainty(CertainlyLessOrEqual(a, b), PossiblyLessOrEqual(a, b));
}
inline Certainty Greater(const Interval& a, const Interval& b) noexcept { return Less(b, a); }
inline Certainty GreaterOrEqual(const Interval& a, const Interval& b) noexcept {
  return LessOrEqual(b, a);
}

// ---- Elementary functions (found by ADL: `using std::sin; sin(x)`) -------------------------
// Each returns an enclosure of {f(x) : x in X, x in the domain of f}. Domain errors are
// std::domain_error, thrown only when X does not meet the domain at all (or, for atanh, when
// X is not inside (-1, 1)).

/// |x|, exact.
Interval abs(const Interval& x) noexcept;
/// x^2 (tighter than x * x: non-negative when x contains 0).
Interval sqr(const Interval& x) noexcept;
/// x^n for an integer n; x^0 = 1; for n < 0, 1 / x^-n (the entire line if x contains 0).
Interval pow(const Interval& x, int n);
/// sqrt over X ∩ [0, inf). @throws std::domain_error if hi < 0.
Interval sqrt(const Interval& x);
Interval exp(const Interval& x);
/// log over X ∩ (0, inf) (lower bound -inf if lo <= 0). @throws std::domain_error if hi <= 0.
Interval log(const Interval& x);
/// Correct over any interval: a critical-point analysis (a point pi/2 + 2 k pi inside X makes
/// the upper bound 1), decided with Arb.
Interval sin(const Interval& x);
Interval cos(const Interval& x);
/// The entire line when X may contain a pole pi/2 + k pi.
Interval tan(const Interval& x);
Interval tanh(const Interval& x);
/// @throws std::domain_error unless -1 < lo and hi < 1.
Interval atanh(const Interval& x);
Interval atan(const Interval& x);
/// The angle of (x, y) in [-pi, pi] (pi on the negative x axis). [-pi, pi] when the box
/// contains the origin, crosses the branch cut (x < 0 and y takes negative values and 0), or
/// is unbounded.
Interval atan2(const Interval& y, const Interval& x);

/// The midpoint; for discrete choices only (as math::ToDouble). Found by ADL from core's
/// unqualified calls (math::Cast, math::WrapToPi).
inline double ToDouble(const Interval& x) noexcept { return x.mid(); }
/// For Eigen's numext::isfinite.
inline bool isfinite(const Interval& x) noexcept { return x.IsFinite(); }

/// An enclosure of 2 pi k (k an integer-valued double).
Interval TwoPiTimes(double k);

/// d/du of VectorTanhJacobianCoefficient at u = s^2, i.e. 2 h''(u) for h(u) = tanh(s)/s:
/// positive and decreasing on [0, inf), 8/15 at 0; a rigorous enclosure over s2 ∩ [0, inf).
/// (For the derivatives of Jet.) @throws std::domain_error if s2.hi < 0.
Interval JacobianCoefficientDerivative(const Interval& s2);

}  // namespace shoal::proofs

// ---- The shoal::math helpers for Interval ---------------------------------------------------

namespace shoal::math {

/// The interval as a core scalar (core/math/scalar.h). ToDouble is the midpoint: core uses it
/// only to choose discrete modes (a mission segment, a hysteresis state, gain validation), so
/// with intervals a mode is chosen from the midpoint, and code that does so is not an enclosure
/// over boxes that straddle a mode boundary.
template <>
struct ScalarTraits<proofs::Interval> {
  static double ToDouble(const proofs::Interval& x) noexcept { return x.mid(); }
  static proofs::Interval Atan2(const proofs::Interval& y, const proofs::Interval& x) {
    return proofs::atan2(y, x);
  }
  /// @throws std::domain_error unless x is inside (-1, 1).
  static proofs::Interval Atanh(const proofs::Interval& x) { return proofs::atanh(x); }
};

// Explicit specializations of core's branch templates: a qualified call such as
// math::Max(a, b) finds the template wherever it is defined, and the specialization is then
// used, so these work in any include order (as ScalarTraits above).

/// if_less when a < b for all points, otherwise when for none, else the hull of both.
template <>
inline proofs::Interval IfLess<proofs::Interval>(const proofs::Interval& a,
                                                 const proofs::Interval& b,
                                                 const proofs::Interval& if_less,
                                                 const proofs::Interval& otherwise) {
  switch (proofs::Less(a, b)) {
    case proofs::Certainty::kTrue:
      return if_less;
    case proofs::Certainty::kFalse:
      return otherwise;
    case proofs::Certainty::kUndecided:
      break;
  }
  return proofs::Interval::Hull(if_less, otherwise);
}
/// The exact range {max(x, y)}: [max(a.lo, b.lo), max(a.hi, b.hi)] (within the hull of a, b).
template <>
inline proofs::Interval Max<proofs::Interval>(const proofs::Interval& a,
                                              const proofs::Interval& b) {
  return proofs::Interval(std::fmax(a.lo(), b.lo()), std::fmax(a.hi(), b.hi()),
                          proofs::Interval::kUnchecked);
}
/// The exact range {min(x, y)}: [min(a.lo, b.lo), min(a.hi, b.hi)].
template <>
inline proofs::Interval Min<proofs::Interval>(const proofs::Interval& a,
                                              const proofs::Interval& b) {
  return proofs::Interval(std::fmin(a.lo(), b.lo()), std::fmin(a.hi(), b.hi()),
                          proofs::Interval::kUnchecked);
}
/// The exact range of min(max(x, lo), hi) (monotone in each argument, so it is evaluated at
/// the bounds). @pre lo <= hi pointwise, as for double.
template <>
inline proofs::Interval Saturate<proofs::Interval>(const proofs::Interval& x,
                                                   const proofs::Interval& lo,
                                                   const proofs::Interval& hi) {
  return Min<proofs::Interval>(Max<proofs::Interval>(x, lo), hi);
}
/// x - 2 pi k with k = floor((mid(x) + pi) / (2 pi)) chosen from the midpoint, as core does,
/// and 2 pi k enclosed rigorously (not rounded to a double). In [-pi, pi) only if x is
/// narrower than 2 pi.
template <>
proofs::Interval WrapToPi<proofs::Interval>(const proofs::Interval& angle);
/// tanh(s)/s over all s^2 in s2 ∩ [0, inf), 1 at s = 0: a rigorous enclosure everywhere,
/// including intervals that contain 0 (tanh(s)/s is decreasing in s^2).
/// @throws std::domain_error if s2.hi < 0.
template <>
proofs::Interval TanhOverNorm<proofs::Interval>(const proofs::Interval& s2);
/// (sech^2 s - tanh(s)/s) / s^2 over all s^2 in s2 ∩ [0, inf), -2/3 at s = 0: rigorous
/// everywhere (it is increasing in s^2; docs/interval-arithmetic.md).
/// @throws std::domain_error if s2.hi < 0.
template <>
proofs::Interval VectorTanhJacobianCoefficient<proofs::Interval>(const proofs::Interval& s2);

}  // namespace shoal::math

// ---- Eigen ---------------------------------------------------------------------------------

namespace Eigen {

template <>
struct NumTraits<shoal::proofs::Interval> {
  using Real = shoal::proofs::Interval;
  using NonInteger = shoal::proofs::Interval;
  using Literal = shoal::proofs::Interval;
  using Nested = shoal::proofs::Interval;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = 2,
    AddCost = 10,
    MulCost = 20,
  };
  static inline Real epsilon() { return Real(NumTraits<double>::epsilon()); }
  static inline Real dummy_precision() { return Real(NumTraits<double>::dummy_precision()); }
  static inline Real highest() { return Real(NumTraits<double>::highest()); }
  static inline Real lowest() { return Real(NumTraits<double>::lowest()); }
  static inline int digits10() { return NumTraits<double>::digits10(); }
  static inline int digits() { return NumTraits<double>::digits(); }
};

namespace internal {
// |x|^2 for squaredNorm(): the non-negative square, not x * x (which for x = [-1, 1] would
// give [-1, 1]).
template <>
struct abs2_impl<shoal::proofs::Interval> {
  static inline shoal::proofs::Interval run(const shoal::proofs::Interval& x) {
    return shoal::proofs::sqr(x);
  }
};
}  // namespace internal

}  // namespace Eigen
