#include "proofs/interval/interval.h"

#include <arb.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <climits>
#include <cmath>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace shoal::proofs {

using internal::kInf;
using internal::kMax;

namespace internal {

void ThrowNotFinitePoint(double x) {
  std::ostringstream msg;
  msg << "Interval: a point must be finite, got " << x;
  throw std::invalid_argument(msg.str());
}

// The cases MulDown and MulUp take out of line: a zero factor, an infinite or NaN one, an
// overflow, and a product below kExactResidualMin, where the FMA's residual may underflow.
double MulDownRare(double a, double b) noexcept {
  if (a == 0.0 || b == 0.0) return 0.0;
  const double p = a * b;
  if (!std::isfinite(p)) return (std::isinf(a) || std::isinf(b)) ? p : OverflowDown(p);
  if (std::fabs(p) < kExactResidualMin) return NextDown(p);
  const double err = ProductResidual(a, b, p);  // not reached: the inline path's case
  return err >= 0.0 ? p : NextDown(p);
}
double MulUpRare(double a, double b) noexcept {
  if (a == 0.0 || b == 0.0) return 0.0;
  const double p = a * b;
  if (!std::isfinite(p)) return (std::isinf(a) || std::isinf(b)) ? p : OverflowUp(p);
  if (std::fabs(p) < kExactResidualMin) return NextUp(p);
  const double err = ProductResidual(a, b, p);
  return err <= 0.0 ? p : NextUp(p);
}

}  // namespace internal

namespace {

std::string Describe(double lo, double hi) {
  std::ostringstream out;
  out.precision(17);
  out << "[" << lo << ", " << hi << "]";
  return out.str();
}

[[noreturn]] void ThrowDomain(const char* function, const Interval& x, const char* allowed) {
  throw std::domain_error(std::string("Interval: ") + function + " of " + Describe(x.lo(), x.hi()) +
                          ": the argument must " + allowed);
}

// ---- Arb plumbing ----------------------------------------------------------------------------

// Working precision (bits) for point evaluations: 128 bits give a ball far narrower than a
// double ulp; the outward conversion below makes the result rigorous at any precision.
constexpr slong kPrec = 128;

class Ball {
 public:
  Ball() { arb_init(b_); }
  explicit Ball(double x) {
    arb_init(b_);
    arb_set_d(b_, x);  // exact
  }
  ~Ball() { arb_clear(b_); }
  Ball(const Ball&) = delete;
  Ball& operator=(const Ball&) = delete;
  arb_ptr get() { return b_; }
  arb_srcptr get() const { return b_; }

 private:
  arb_t b_;
};

class Float {
 public:
  Float() { arf_init(f_); }
  ~Float() { arf_clear(f_); }
  Float(const Float&) = delete;
  Float& operator=(const Float&) = delete;
  arf_ptr get() { return f_; }
  arf_srcptr get() const { return f_; }

 private:
  arf_t f_;
};

// A double lower (upper) bound of every point of the ball; -inf (+inf) if it is not finite.
double Down(arb_srcptr x) {
  if (!arb_is_finite(x)) return -kInf;
  Float bound;
  arb_get_lbound_arf(bound.get(), x, kPrec);  // rounded down
  return arf_get_d(bound.get(), ARF_RND_FLOOR);
}
double Up(arb_srcptr x) {
  if (!arb_is_finite(x)) return kInf;
  Float bound;
  arb_get_ubound_arf(bound.get(), x, kPrec);  // rounded up
  return arf_get_d(bound.get(), ARF_RND_CEIL);
}

// 128 bits plus the binary exponent of the largest magnitude, so that reductions modulo pi
// of huge arguments keep 128 bits.
slong ReductionPrecision(double a, double b) {
  const double m = std::max(std::fabs(a), std::fabs(b));
  if (m < 2.0) return kPrec;
  return kPrec + std::ilogb(m);
}

using ArbFunction = void (*)(arb_ptr, arb_srcptr, slong);

struct Bounds {
  double down;
  double up;
};

// Rigorous bounds of f at the double x (finite). Below |x| = 2^-60 Arb bounds the series of
// sin, tan, atan, tanh, ... after its first term (sin x in [x -+ x^3]), which straddles x;
// 2 log2(1/|x|) more bits keep the second term, so the bounds stay one ulp apart.
//
// Memoised per thread: a branch and bound evaluates the same points over and over (a box's
// endpoints are its parent's and its neighbours'), and an Arb evaluation costs about a
// microsecond. The cache holds exactly what the evaluation returns (the key is the function,
// the bits of x and the precision), so results, soundness and bit-for-bit repeatability are
// unchanged; it is direct-mapped, fixed-size and allocation-free (a collision evicts).
struct PointCacheEntry {
  ArbFunction f{nullptr};  // nullptr: empty
  std::uint64_t x_bits{0};
  slong prec{0};
  Bounds bounds{0.0, 0.0};
};
constexpr std::size_t kPointCacheSize = 4096;  // a power of two; 160 KiB per thread
thread_local std::array<PointCacheEntry, kPointCacheSize> point_cache{};

Bounds EvalPointUncached(ArbFunction f, double x, slong prec) {
  const Ball in(x);
  Ball out;
  f(out.get(), in.get(), prec);
  return {Down(out.get()), Up(out.get())};
}

Bounds EvalPoint(ArbFunction f, double x, slong prec = kPrec) {
  if (x != 0.0 && std::fabs(x) < 0x1p-60) prec = std::max<slong>(prec, kPrec - 2 * std::ilogb(x));
  std::uint64_t bits = 0;
  std::memcpy(&bits, &x, sizeof bits);
  // splitmix64's finaliser over the key: neighbouring doubles spread over the table.
  std::uint64_t h = bits ^ (reinterpret_cast<std::uintptr_t>(f) * 0x9e3779b97f4a7c15ULL) ^
                    static_cast<std::uint64_t>(prec);
  h = (h ^ (h >> 30)) * 0xbf58476d1ce4e5b9ULL;
  h = (h ^ (h >> 27)) * 0x94d049bb133111ebULL;
  h ^= h >> 31;
  PointCacheEntry& entry = point_cache[h & (kPointCacheSize - 1)];
  if (entry.f == f && entry.x_bits == bits && entry.prec == prec) return entry.bounds;
  const Bounds b = EvalPointUncached(f, x, prec);
  entry = {f, bits, prec, b};
  return b;
}

Interval Make(double lo, double hi, double range_lo, double range_hi) {
  // A non-finite Arb result (Down = -inf, Up = +inf) falls back on the range of f.
  return Interval(std::max(lo, range_lo), std::min(hi, range_hi), Interval::kUnchecked);
}

// f increasing on [x.lo, x.hi]: [f(lo), f(hi)]; at an infinite bound, the limit.
Interval Increasing(ArbFunction f, const Interval& x, double at_minus_inf, double at_plus_inf,
                    double range_lo, double range_hi, slong prec = kPrec) {
  if (x.IsPoint()) {
    const Bounds b = EvalPoint(f, x.lo(), prec);
    return Make(b.down, b.up, range_lo, range_hi);
  }
  const double lo = x.lo() == -kInf ? at_minus_inf : EvalPoint(f, x.lo(), prec).down;
  const double hi = x.hi() == kInf ? at_plus_inf : EvalPoint(f, x.hi(), prec).up;
  return Make(lo, hi, range_lo, range_hi);
}

// Whether the finite [lo, hi] may contain a point (phase_quarters pi/2) + k (period_pis pi)
// for an integer k: with t(x) = (x - phase) / period, whether [t(lo), t(hi)] contains an
// integer. Bounds of t are rigorous, so a "false" is certain; an undecided case says "true".
bool MayContainLattice(double lo, double hi, int phase_quarters, int period_pis) {
  // A certain "no" first, in double, for |lo|, |hi| <= 2^30 (phase_quarters in [-2, 2], period_pis
  // 1 or 2, so |phase / period| <= 1): with pi's double pi_d = pi (1 + d0), |d0| <= 2^-53, the
  // phase and period as exact multiples of pi_d, one rounded subtraction and one rounded
  // division, t_d = (t - q d0 / (2 p)) (1 + d1) (1 + d2) / (1 + d0), so
  // |t_d - t| <= (|t| + 1) 2^-51 <= (|t_d| + 2) 2^-51. With the margin (|t_d| + 2) 2^-40, an
  // interval [t_d(lo) - m, t_d(hi) + m] free of integers proves [t(lo), t(hi)] free of them. Arb
  // below is undecided only within its precision of a lattice point, so where this says "no" it
  // says "no" too: the same answers, sooner (most sin and cos boxes are far from an extremum).
  if (std::fabs(lo) <= 0x1p30 && std::fabs(hi) <= 0x1p30 && std::abs(phase_quarters) <= 2 &&
      (period_pis == 1 || period_pis == 2)) {
    const double pi_d = Interval::Pi().lo();  // the double nearest pi (below it)
    const double phase = phase_quarters * (pi_d * 0.5);
    const double period = period_pis * pi_d;
    const double t_lo = (lo - phase) / period;
    const double t_hi = (hi - phase) / period;
    const double below = t_lo - (std::fabs(t_lo) + 2.0) * 0x1p-40;
    const double above = t_hi + (std::fabs(t_hi) + 2.0) * 0x1p-40;
    if (std::floor(above) < below) return false;
  }
  const slong prec = ReductionPrecision(lo, hi) + 32;
  Ball pi, phase, period;
  arb_const_pi(pi.get(), prec);
  arb_mul_si(phase.get(), pi.get(), phase_quarters, prec);
  arb_mul_2exp_si(phase.get(), phase.get(), -1);
  arb_mul_si(period.get(), pi.get(), period_pis, prec);
  Ball t_lo(lo), t_hi(hi);
  arb_sub(t_lo.get(), t_lo.get(), phase.get(), prec);
  arb_div(t_lo.get(), t_lo.get(), period.get(), prec);
  arb_sub(t_hi.get(), t_hi.get(), phase.get(), prec);
  arb_div(t_hi.get(), t_hi.get(), period.get(), prec);
  if (!arb_is_finite(t_lo.get()) || !arb_is_finite(t_hi.get())) return true;
  Float low, high, floor_high;
  arb_get_lbound_arf(low.get(), t_lo.get(), prec);
  arb_get_ubound_arf(high.get(), t_hi.get(), prec);
  arf_floor(floor_high.get(), high.get());
  return arf_cmp(floor_high.get(), low.get()) >= 0;
}

// sin or cos over a finite interval narrower than 2 pi: the bounds at the end points, or
// +-1 where a maximum (minimum) of the function may lie inside.
Interval Periodic(ArbFunction f, const Interval& x, int max_phase_quarters,
                  int min_phase_quarters) {
  if (!x.IsFinite() || x.width() >= 2.0 * Interval::Pi().lo()) return Interval(-1.0, 1.0);
  const slong prec = ReductionPrecision(x.lo(), x.hi());
  const Bounds at_lo = EvalPoint(f, x.lo(), prec);
  if (x.IsPoint()) return Make(at_lo.down, at_lo.up, -1.0, 1.0);
  const Bounds at_hi = EvalPoint(f, x.hi(), prec);
  const double hi =
      MayContainLattice(x.lo(), x.hi(), max_phase_quarters, 2) ? 1.0 : std::max(at_lo.up, at_hi.up);
  const double lo = MayContainLattice(x.lo(), x.hi(), min_phase_quarters, 2)
                        ? -1.0
                        : std::min(at_lo.down, at_hi.down);
  return Make(lo, hi, -1.0, 1.0);
}

double HalfPiUp() { return Interval::Pi().hi() * 0.5; }

// ---- TanhOverNorm and the Jacobian coefficient, at a point u = s^2 > 0 -----------------------

// h(u) = tanh(s) / s.
void ArbTanhOverNorm(arb_ptr out, arb_srcptr u, slong prec) {
  Ball s;
  arb_sqrt(s.get(), u, prec);
  arb_tanh(out, s.get(), prec);
  arb_div(out, out, s.get(), prec);
}

// c(u) = (sech^2 s - tanh(s)/s) / s^2. Near 0 the difference cancels: it is about -2/3 u, so
// the caller adds log2(1/u) bits.
void ArbJacobianCoefficient(arb_ptr out, arb_srcptr u, slong prec) {
  Ball s, sech, tanh_over_s;
  arb_sqrt(s.get(), u, prec);
  arb_sech(sech.get(), s.get(), prec);  // no cancellation for large s (unlike 1 - tanh^2)
  arb_sqr(sech.get(), sech.get(), prec);
  arb_tanh(tanh_over_s.get(), s.get(), prec);
  arb_div(tanh_over_s.get(), tanh_over_s.get(), s.get(), prec);
  arb_sub(out, sech.get(), tanh_over_s.get(), prec);
  arb_div(out, out, u, prec);
}

// c'(u) = 2 h''(u) = (3 T - 3 s S - 2 s^2 T S) / (2 s^5), T = tanh s, S = sech^2 s. The
// numerator cancels to about (8/15) s^5 near 0, so the caller adds about 2.5 log2(1/u) bits.
void ArbJacobianCoefficientDerivative(arb_ptr out, arb_srcptr u, slong prec) {
  Ball s, t, sech2, tmp, num;
  arb_sqrt(s.get(), u, prec);
  arb_tanh(t.get(), s.get(), prec);
  arb_sech(sech2.get(), s.get(), prec);
  arb_sqr(sech2.get(), sech2.get(), prec);
  arb_mul_ui(num.get(), t.get(), 3, prec);
  arb_mul(tmp.get(), s.get(), sech2.get(), prec);
  arb_mul_ui(tmp.get(), tmp.get(), 3, prec);
  arb_sub(num.get(), num.get(), tmp.get(), prec);
  arb_mul(tmp.get(), u, t.get(), prec);
  arb_mul(tmp.get(), tmp.get(), sech2.get(), prec);
  arb_mul_ui(tmp.get(), tmp.get(), 2, prec);
  arb_sub(num.get(), num.get(), tmp.get(), prec);
  arb_sqr(tmp.get(), u, prec);
  arb_mul(tmp.get(), tmp.get(), s.get(), prec);
  arb_mul_ui(tmp.get(), tmp.get(), 2, prec);
  arb_div(out, num.get(), tmp.get(), prec);
}

slong CancellationPrecision(double u) {
  if (u >= 1.0) return kPrec;
  return kPrec + 8 - std::ilogb(u);  // ilogb(u) >= -1074 for u > 0
}

void CheckSquaredNorm(const char* function, const Interval& s2) {
  if (s2.hi() < 0.0) ThrowDomain(function, s2, "meet [0, inf) (it is a squared norm)");
}

}  // namespace

// ---- Interval members ------------------------------------------------------------------------

Interval::Interval(double lo, double hi) : lo_(lo), hi_(hi) {
  if (!(lo <= hi) || lo == kInf || hi == -kInf) {
    throw std::invalid_argument("Interval: " + Describe(lo, hi) +
                                " is not an interval (need lo <= hi, no NaN, lo < +inf, "
                                "hi > -inf)");
  }
}

double Interval::mid() const noexcept {
  if (lo_ == -kInf) return hi_ == kInf ? 0.0 : -kMax;
  if (hi_ == kInf) return kMax;
  const double sum = lo_ + hi_;
  const double m = std::isfinite(sum) ? sum * 0.5 : lo_ * 0.5 + hi_ * 0.5;
  return std::clamp(m, lo_, hi_);
}

double Interval::rad() const noexcept {
  if (!IsFinite()) return kInf;
  const double m = mid();
  return std::max(internal::AddUp(m, -lo_), internal::AddUp(hi_, -m));
}

double Interval::width() const noexcept { return internal::AddUp(hi_, -lo_); }

std::ostream& operator<<(std::ostream& os, const Interval& x) {
  return os << Describe(x.lo(), x.hi());
}

// ---- Elementary functions ----------------------------------------------------------------------

Interval abs(const Interval& x) noexcept {
  if (x.lo() >= 0.0) return x;
  if (x.hi() <= 0.0) return -x;
  return Interval(0.0, std::max(-x.lo(), x.hi()), Interval::kUnchecked);
}

Interval sqr(const Interval& x) noexcept {
  using internal::MulDown;
  using internal::MulUp;
  const double lo = x.lo(), hi = x.hi();
  // A square is >= 0 also where a tiny product is widened below 0.
  if (lo >= 0.0)
    return Interval(std::max(0.0, MulDown(lo, lo)), MulUp(hi, hi), Interval::kUnchecked);
  if (hi <= 0.0)
    return Interval(std::max(0.0, MulDown(hi, hi)), MulUp(lo, lo), Interval::kUnchecked);
  return Interval(0.0, std::max(MulUp(lo, lo), MulUp(hi, hi)), Interval::kUnchecked);
}

namespace {

void ArbPow(arb_ptr out, arb_srcptr x, ulong n, slong prec) { arb_pow_ui(out, x, n, prec); }

// x^n for n >= 1.
Interval PowPositive(const Interval& x, unsigned long long n) {
  if (n == 1) return x;
  if (n == 2) return sqr(x);
  const auto eval = [n](double v) {
    const Ball in(v);
    Ball out;
    ArbPow(out.get(), in.get(), static_cast<ulong>(n), kPrec);
    return Bounds{Down(out.get()), Up(out.get())};
  };
  const bool odd = (n % 2) == 1;
  // Odd powers increase on the line; even powers increase on [0, inf) as functions of |x|.
  const Interval base = odd ? x : abs(x);
  const double range_lo = odd ? -kInf : 0.0;
  const double lo = base.lo() == -kInf ? -kInf : eval(base.lo()).down;
  const double hi = base.hi() == kInf ? kInf : eval(base.hi()).up;
  return Make(lo, hi, range_lo, kInf);
}

}  // namespace

Interval pow(const Interval& x, int n) {
  if (n == 0) return Interval(1.0);
  if (n > 0) return PowPositive(x, static_cast<unsigned long long>(n));
  const unsigned long long m = static_cast<unsigned long long>(-static_cast<long long>(n));
  return Interval(1.0) / PowPositive(x, m);
}

namespace {

// Bounds of sqrt(v) for v >= 0. IEEE 754 square roots are correctly rounded; the residual
// v - s^2 (exact by FMA for v >= kExactResidualMin) tells on which side of sqrt(v) the rounded
// s lies. Tiny v are scaled by 2^1000 first (exact both ways, and the scaled result is normal).
Bounds SqrtBounds(double v) {
  if (v == 0.0) return {0.0, 0.0};
  if (std::isinf(v)) return {kInf, kInf};
  if (v < internal::kExactResidualMin) {
    const Bounds scaled = SqrtBounds(std::ldexp(v, 1000));
    return {std::ldexp(scaled.down, -500), std::ldexp(scaled.up, -500)};
  }
  const double s = std::sqrt(v);
  const double residual = std::fma(-s, s, v);  // v - s^2
  return {residual >= 0.0 ? s : internal::NextDown(s), residual <= 0.0 ? s : internal::NextUp(s)};
}

}  // namespace

Interval sqrt(const Interval& x) {
  if (x.hi() < 0.0) ThrowDomain("sqrt", x, "meet [0, inf)");
  const double lo = std::max(x.lo(), 0.0);
  if (lo == x.hi()) {
    const Bounds b = SqrtBounds(lo);
    return Interval(b.down, b.up, Interval::kUnchecked);
  }
  return Interval(SqrtBounds(lo).down, SqrtBounds(x.hi()).up, Interval::kUnchecked);
}

Interval exp(const Interval& x) {
  // Outside (-746, 710) the result is below the least subnormal or above DBL_MAX; Arb is
  // not asked (it may return an unbounded ball for huge arguments).
  constexpr double kOverflow = 710.0;    // exp(710) > DBL_MAX
  constexpr double kUnderflow = -746.0;  // exp(-746) < 2^-1075
  const auto down = [&](double v) {
    if (v >= kOverflow) return kMax;
    if (v <= kUnderflow) return 0.0;
    return EvalPoint(arb_exp, v).down;
  };
  const auto up = [&](double v) {
    if (v >= kOverflow) return kInf;
    if (v <= kUnderflow) return std::numeric_limits<double>::denorm_min();
    return EvalPoint(arb_exp, v).up;
  };
  return Make(down(x.lo()), up(x.hi()), 0.0, kInf);
}

Interval log(const Interval& x) {
  if (x.hi() <= 0.0) ThrowDomain("log", x, "meet (0, inf)");
  const double lo = x.lo() <= 0.0 ? -kInf : EvalPoint(arb_log, x.lo()).down;
  const double hi = x.hi() == kInf ? kInf : EvalPoint(arb_log, x.hi()).up;
  return Make(lo, hi, -kInf, kInf);
}

Interval sin(const Interval& x) {
  // Maxima at pi/2 + 2 k pi, minima at -pi/2 + 2 k pi.
  return Periodic(arb_sin, x, 1, -1);
}

Interval cos(const Interval& x) {
  // Maxima at 2 k pi, minima at pi + 2 k pi.
  return Periodic(arb_cos, x, 0, 2);
}

Interval tan(const Interval& x) {
  if (!x.IsFinite() || x.width() >= Interval::Pi().lo()) return Interval::Entire();
  if (!x.IsPoint() && MayContainLattice(x.lo(), x.hi(), 1, 1)) return Interval::Entire();
  // Increasing between consecutive poles.
  return Increasing(arb_tan, x, -kInf, kInf, -kInf, kInf, ReductionPrecision(x.lo(), x.hi()));
}

Interval tanh(const Interval& x) { return Increasing(arb_tanh, x, -1.0, 1.0, -1.0, 1.0); }

Interval atanh(const Interval& x) {
  if (!(x.lo() > -1.0 && x.hi() < 1.0)) ThrowDomain("atanh", x, "lie inside (-1, 1)");
  return Increasing(arb_atanh, x, -kInf, kInf, -kInf, kInf);
}

Interval atan(const Interval& x) {
  const double half_pi = HalfPiUp();
  return Increasing(arb_atan, x, -half_pi, half_pi, -half_pi, half_pi);
}

Interval atan2(const Interval& y, const Interval& x) {
  const double pi = Interval::Pi().hi();
  const Interval full(-pi, pi, Interval::kUnchecked);
  if (!x.IsFinite() || !y.IsFinite()) return full;
  const bool x_has_zero = x.lo() <= 0.0 && x.hi() >= 0.0;
  const bool y_has_zero = y.lo() <= 0.0 && y.hi() >= 0.0;
  if (x_has_zero && y_has_zero) return full;                       // the origin
  if (x.lo() < 0.0 && y.lo() < 0.0 && y.hi() >= 0.0) return full;  // across the cut
  // atan2 is continuous on the box and the box, a convex set that misses the origin, spans
  // less than pi of angle: the extremes are at the corners.
  double lo = kInf, hi = -kInf;
  for (const double yc : {y.lo(), y.hi()}) {
    for (const double xc : {x.lo(), x.hi()}) {
      const Ball by(yc), bx(xc);
      Ball out;
      arb_atan2(out.get(), by.get(), bx.get(), kPrec);
      lo = std::min(lo, Down(out.get()));
      hi = std::max(hi, Up(out.get()));
    }
  }
  return Make(lo, hi, -pi, pi);
}

Interval TwoPiTimes(double k) {
  if (k == 0.0) return Interval(0.0);
  const slong prec = ReductionPrecision(k, 0.0);
  Ball out, factor(k);
  arb_const_pi(out.get(), prec);
  arb_mul(out.get(), out.get(), factor.get(), prec);
  arb_mul_2exp_si(out.get(), out.get(), 1);
  return Interval(Down(out.get()), Up(out.get()), Interval::kUnchecked);
}

}  // namespace shoal::proofs

namespace shoal::math {

using proofs::Interval;

template <>
Interval WrapToPi<Interval>(const Interval& angle) {
  const double turns = std::floor((angle.mid() + kPi) / (2.0 * kPi));
  if (turns == 0.0) return angle;
  return angle - proofs::TwoPiTimes(turns);
}

// h(u) = tanh(s)/s with u = s^2 is decreasing on [0, inf) (docs/interval-arithmetic.md:
// h(u) = sum_k 2 / (u + a_k^2), a_k = (k + 1/2) pi), with h(0) = 1 and h(inf) = 0.
template <>
Interval TanhOverNorm<Interval>(const Interval& s2) {
  proofs::CheckSquaredNorm("TanhOverNorm", s2);
  const double a = std::max(s2.lo(), 0.0);
  const double b = s2.hi();
  const auto eval = [](double u) { return proofs::EvalPoint(proofs::ArbTanhOverNorm, u); };
  const double hi = a == 0.0 ? 1.0 : eval(a).up;
  const double lo = b == proofs::kInf ? 0.0 : b == 0.0 ? 1.0 : eval(b).down;
  return proofs::Make(lo, hi, 0.0, 1.0);
}

// c(u) = 2 h'(u) = -sum_k 4 / (u + a_k^2)^2 is increasing on [0, inf), from c(0) = -2/3 to 0.
template <>
Interval VectorTanhJacobianCoefficient<Interval>(const Interval& s2) {
  proofs::CheckSquaredNorm("VectorTanhJacobianCoefficient", s2);
  const double a = std::max(s2.lo(), 0.0);
  const double b = s2.hi();
  const double minus_two_thirds_down = proofs::internal::DivDown(-2.0, 3.0);
  const double minus_two_thirds_up = proofs::internal::DivUp(-2.0, 3.0);
  const auto eval = [](double u) {
    return proofs::EvalPoint(proofs::ArbJacobianCoefficient, u, proofs::CancellationPrecision(u));
  };
  const double lo = a == 0.0 ? minus_two_thirds_down : eval(a).down;
  const double hi = b == proofs::kInf ? 0.0 : b == 0.0 ? minus_two_thirds_up : eval(b).up;
  return proofs::Make(lo, hi, minus_two_thirds_down, 0.0);
}

}  // namespace shoal::math

namespace shoal::proofs {

// c'(u) = 2 h''(u) = sum_k 8 / (u + a_k^2)^3 is positive and decreasing on [0, inf), from
// c'(0) = 8/15 to 0 (the same Mittag-Leffler series as TanhOverNorm).
Interval JacobianCoefficientDerivative(const Interval& s2) {
  CheckSquaredNorm("JacobianCoefficientDerivative", s2);
  const double a = std::max(s2.lo(), 0.0);
  const double b = s2.hi();
  const double eight_fifteenths_down = internal::DivDown(8.0, 15.0);
  const double eight_fifteenths_up = internal::DivUp(8.0, 15.0);
  const auto eval = [](double u) {
    const slong prec = u >= 1.0 ? kPrec : kPrec + 8 - 3 * std::ilogb(u);
    return EvalPoint(ArbJacobianCoefficientDerivative, u, prec);
  };
  const double hi = a == 0.0 ? eight_fifteenths_up : eval(a).up;
  const double lo = b == kInf ? 0.0 : b == 0.0 ? eight_fifteenths_down : eval(b).down;
  return Make(lo, hi, 0.0, eight_fifteenths_up);
}

}  // namespace shoal::proofs
