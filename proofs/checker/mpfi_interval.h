#pragma once
// Internal to shoal::checker (not installed): an MPFI interval with value semantics, for the
// independent checkers (checker.cc, observer_checker.cc, prop46_checker.cc). Every operation rounds
// outward (MPFI's contract). Nothing here is shared with the certifier's interval type
// (proofs/interval/).

#include <mpfi.h>
#include <mpfr.h>

#include <cmath>
#include <cstddef>

namespace shoal::checker::detail {

template <mpfr_prec_t kBits>
class Mpfi {
 public:
  // The endpoints' significands live in the object itself (MPFR's custom interface), so that an
  // interval costs no allocation: MPFI never changes an output's precision, so it never
  // reallocates them, and nothing is freed.
  Mpfi() {
    mpfr_custom_init(limbs_[0], kBits);
    mpfr_custom_init(limbs_[1], kBits);
    mpfr_custom_init_set(&v_->left, MPFR_NAN_KIND, 0, kBits, limbs_[0]);
    mpfr_custom_init_set(&v_->right, MPFR_NAN_KIND, 0, kBits, limbs_[1]);
  }
  explicit Mpfi(double x) : Mpfi() { mpfi_set_d(v_, x); }
  Mpfi(double lo, double hi) : Mpfi() { mpfi_interv_d(v_, lo, hi); }
  Mpfi(const Mpfi& o) : Mpfi() { mpfi_set(v_, o.v_); }
  Mpfi& operator=(const Mpfi& o) {
    if (this != &o) mpfi_set(v_, o.v_);
    return *this;
  }
  ~Mpfi() = default;
  /// The endpoints rounded outward to doubles.
  [[nodiscard]] double lo() const { return mpfr_get_d(&v_->left, MPFR_RNDD); }
  [[nodiscard]] double hi() const { return mpfr_get_d(&v_->right, MPFR_RNDU); }
  /// Whether [lo, hi] (doubles) contains this interval, on the exact endpoints (an interval with
  /// a NaN endpoint is contained in nothing).
  [[nodiscard]] bool Within(double lo, double hi) const {
    return mpfr_nan_p(&v_->left) == 0 && mpfr_nan_p(&v_->right) == 0 && !std::isnan(lo) &&
           !std::isnan(hi) && mpfr_cmp_d(&v_->left, lo) >= 0 && mpfr_cmp_d(&v_->right, hi) <= 0;
  }
  mpfi_ptr get() { return v_; }
  [[nodiscard]] mpfi_srcptr get() const { return v_; }

 private:
  static constexpr std::size_t kLimbs = (kBits + GMP_NUMB_BITS - 1) / GMP_NUMB_BITS;
  mpfi_t v_;
  mp_limb_t limbs_[2][kLimbs];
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
