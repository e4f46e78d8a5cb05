#pragma once
// Internal to shoal::checker (not installed): an MPFI interval with value semantics, for the
// independent checkers (checker.cc, observer_checker.cc, prop46_checker.cc). Every operation rounds
// outward (MPFI's contract). Nothing here is shared with the certifier's interval type
// (proofs/interval/).

#include <mpfi.h>
#include <mpfr.h>

#include <cmath>

namespace shoal::checker::detail {

template <mpfr_prec_t kBits>
class Mpfi {
 public:
  Mpfi() { mpfi_init2(v_, kBits); }
  explicit Mpfi(double x) : Mpfi() { mpfi_set_d(v_, x); }
  Mpfi(double lo, double hi) : Mpfi() { mpfi_interv_d(v_, lo, hi); }
  Mpfi(const Mpfi& o) : Mpfi() { mpfi_set(v_, o.v_); }
  Mpfi& operator=(const Mpfi& o) {
    if (this != &o) mpfi_set(v_, o.v_);
    return *this;
  }
  ~Mpfi() { mpfi_clear(v_); }
  /// The endpoints rounded outward to doubles.
  [[nodiscard]] double lo() const { return End(true); }
  [[nodiscard]] double hi() const { return End(false); }
  /// Whether [lo, hi] (doubles) contains this interval, on the exact endpoints (an interval with
  /// a NaN endpoint is contained in nothing).
  [[nodiscard]] bool Within(double lo, double hi) const {
    mpfr_t left, right;
    mpfr_init2(left, kBits);
    mpfr_init2(right, kBits);
    mpfi_get_left(left, v_);
    mpfi_get_right(right, v_);
    const bool inside = mpfr_nan_p(left) == 0 && mpfr_nan_p(right) == 0 && !std::isnan(lo) &&
                        !std::isnan(hi) && mpfr_cmp_d(left, lo) >= 0 && mpfr_cmp_d(right, hi) <= 0;
    mpfr_clear(left);
    mpfr_clear(right);
    return inside;
  }
  mpfi_ptr get() { return v_; }
  [[nodiscard]] mpfi_srcptr get() const { return v_; }

 private:
  [[nodiscard]] double End(bool left) const {
    mpfr_t x;
    mpfr_init2(x, kBits);
    if (left)
      mpfi_get_left(x, v_);
    else
      mpfi_get_right(x, v_);
    const double d = mpfr_get_d(x, left ? MPFR_RNDD : MPFR_RNDU);
    mpfr_clear(x);
    return d;
  }
  mpfi_t v_;
};

template <mpfr_prec_t B, int (*F)(mpfi_ptr, mpfi_srcptr, mpfi_srcptr)>
Mpfi<B> Binary(const Mpfi<B>& a, const Mpfi<B>& b) {
  Mpfi<B> r;
  F(r.get(), a.get(), b.get());
  return r;
}
template <mpfr_prec_t B, int (*F)(mpfi_ptr, mpfi_srcptr)>
Mpfi<B> Unary(const Mpfi<B>& a) {
  Mpfi<B> r;
  F(r.get(), a.get());
  return r;
}
template <mpfr_prec_t B>
Mpfi<B> operator+(const Mpfi<B>& a, const Mpfi<B>& b) {
  return Binary<B, mpfi_add>(a, b);
}
template <mpfr_prec_t B>
Mpfi<B> operator-(const Mpfi<B>& a, const Mpfi<B>& b) {
  return Binary<B, mpfi_sub>(a, b);
}
template <mpfr_prec_t B>
Mpfi<B> operator*(const Mpfi<B>& a, const Mpfi<B>& b) {
  return Binary<B, mpfi_mul>(a, b);
}
template <mpfr_prec_t B>
Mpfi<B> operator/(const Mpfi<B>& a, const Mpfi<B>& b) {
  return Binary<B, mpfi_div>(a, b);
}
template <mpfr_prec_t B>
Mpfi<B> operator-(const Mpfi<B>& a) {
  return Unary<B, mpfi_neg>(a);
}
template <mpfr_prec_t B>
Mpfi<B> operator*(double a, const Mpfi<B>& b) {
  return Mpfi<B>(a) * b;
}
template <mpfr_prec_t B>
Mpfi<B> Sin(const Mpfi<B>& a) {
  return Unary<B, mpfi_sin>(a);
}
template <mpfr_prec_t B>
Mpfi<B> Cos(const Mpfi<B>& a) {
  return Unary<B, mpfi_cos>(a);
}
template <mpfr_prec_t B>
Mpfi<B> Tan(const Mpfi<B>& a) {
  return Unary<B, mpfi_tan>(a);
}
template <mpfr_prec_t B>
Mpfi<B> Tanh(const Mpfi<B>& a) {
  return Unary<B, mpfi_tanh>(a);
}
template <mpfr_prec_t B>
Mpfi<B> Atanh(const Mpfi<B>& a) {
  return Unary<B, mpfi_atanh>(a);
}
template <mpfr_prec_t B>
Mpfi<B> Sqrt(const Mpfi<B>& a) {
  return Unary<B, mpfi_sqrt>(a);
}
template <mpfr_prec_t B>
Mpfi<B> Abs(const Mpfi<B>& a) {
  return Unary<B, mpfi_abs>(a);
}
template <mpfr_prec_t B>
Mpfi<B> Sqr(const Mpfi<B>& a) {
  return Unary<B, mpfi_sqr>(a);
}
template <mpfr_prec_t B>
Mpfi<B> Intersect(const Mpfi<B>& a, const Mpfi<B>& b) {
  return Binary<B, mpfi_intersect>(a, b);
}
template <mpfr_prec_t B>
Mpfi<B> Pi() {
  Mpfi<B> r;
  mpfi_const_pi(r.get());
  return r;
}

}  // namespace shoal::checker::detail
