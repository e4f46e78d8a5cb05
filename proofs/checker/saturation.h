#pragma once
// Internal to shoal::checker (not installed): the vector saturation (4.9) of the thesis on MPFI,
// tanh(x) = g(|x|) x with g(s) = tanh(s) / s, and its Jacobian B(x) = g(s) I + h(s) x x^T, for the
// independent checkers of Prop. 4.6 (prop46_checker.cc) and of the closed loop
// (closed_loop_checker.cc). Nothing here is shared with the certifier.

#include "proofs/checker/mpfi_interval.h"

#include <cmath>

namespace shoal::checker::detail {

// g(s) = tanh(s) / s (g(0) = 1) over s in [a, b], a >= 0: g' = s h(s) <= 0 (below), so g is
// decreasing and g([a, b]) = [g(b), g(a)], each endpoint enclosed on a point.
template <mpfr_prec_t B>
Mpfi<B> SaturationRatio(const Mpfi<B>& s) {
  using MI = Mpfi<B>;
  const double a = std::fmax(s.lo(), 0.0), b = s.hi();
  const auto at = [](double t) { return t == 0.0 ? MI(1.0) : Tanh(MI(t)) / MI(t); };
  return MI(at(b).lo(), at(a).hi());
}

// h(s) = (sech^2 s - g(s)) / s^2 (h(0) = -2/3) over s: the vector tanh's Jacobian (4.9) is
// B(x) = g I + h x x^T, s = |x|. For every s >= 0, -2/3 <= h <= 0:
// - h <= 0 iff s <= sinh(s) cosh(s) = sinh(2s)/2, true as sinh(t) >= t;
// - h >= -2/3 iff sinh(2s)/(2s) - 1 <= (2/3) s^2 cosh^2 s; both sides are power series in s^2
//   with the same s^2 coefficient 2/3, and for k >= 2 the left's s^(2k) coefficient
//   4^k/(2k+1)! is below the right's 4^(k-1)/(3 (2k-2)!) (12 <= (2k+1)(2k)(2k-1)).
// Away from 0 the formula itself, intersected with [-2/3, 0].
template <mpfr_prec_t B>
Mpfi<B> SaturationCurvature(const Mpfi<B>& s) {
  using MI = Mpfi<B>;
  const MI bound(-2.0 / 3.0 - 1e-15, 0.0);  // -2/3 rounded outward
  if (!(s.lo() > 0.25)) return bound;
  const MI t = Tanh(s);
  const MI naive = ((MI(1.0) - Sqr(t)) - t / s) / Sqr(s);
  return Intersect(naive, bound);
}

}  // namespace shoal::checker::detail
