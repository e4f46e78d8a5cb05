#pragma once
/// @file
/// A validated enclosure of the flow of x_dot = f(x) over [0, h] (issue 16, proofs/sampled.md):
/// interval Picard steps with an a priori enclosure, on the interval scalar or its first-order
/// jets.
///
/// One substep of length s from an enclosure X of x(t): an a priori box B is accepted once
///   X + [0, s] f(B) is inside B,
/// and then every solution from X stays in C = X + [0, s] f(B) over [t, t + s] (the Picard
/// operator maps the solutions that stay in B into C, and by the inclusion none can leave B
/// first: Lohner's a priori enclosure, first order). At t + s it is in
///   X + s f(C)                              (first order: the integral of f over C), or
///   X + s f(X) + s^2 / 2 (f' f)(C)          (second order, the interval scalar only: Taylor
///                                           with the Lagrange remainder over C),
/// intersected. On Jet<N> (proofs/interval/jet.h) the same steps enclose the flow and its
/// derivatives with respect to the jet's variables at once: the pair (x, dx/dx0) solves the
/// variational system (f(x), f'(x) dx/dx0), and a jet's arithmetic over (B, its derivative
/// box) encloses that system's right-hand side over the box, so the a priori argument holds for
/// the pair (with Clarke's generalized derivative where f has a kink, as Jet's abs).
///
/// A step whose a priori box is not found after a few inflations is a failure: the enclosure is
/// then marked invalid and must not be used (EnclosePicardFlow's `ok`).

#include <array>
#include <cmath>
#include <type_traits>

#include <Eigen/Core>

#include "proofs/interval/interval.h"
#include "proofs/interval/jet.h"

namespace shoal::proofs {

namespace internal {

inline bool Inside(const Interval& inner, const Interval& outer) { return outer.Contains(inner); }
template <int N>
bool Inside(const Jet<N>& inner, const Jet<N>& outer) {
  if (!outer.v.Contains(inner.v)) return false;
  for (std::size_t i = 0; i < static_cast<std::size_t>(N); ++i) {
    if (!outer.d[i].Contains(inner.d[i])) return false;
  }
  return true;
}
// The hull of a and b, widened by `factor` of its width and `floor` on each side.
inline Interval Widen(const Interval& a, const Interval& b, double factor, double floor) {
  const Interval hull = Interval::Hull(a, b);
  const double pad = hull.width() * factor + floor;
  return hull + Interval(-pad, pad);
}
template <int N>
Jet<N> Widen(const Jet<N>& a, const Jet<N>& b, double factor, double floor) {
  Jet<N> out(Widen(a.v, b.v, factor, floor));
  for (std::size_t i = 0; i < static_cast<std::size_t>(N); ++i)
    out.d[i] = Widen(a.d[i], b.d[i], factor, floor);
  return out;
}
inline Interval Meet(const Interval& a, const Interval& b) {
  const double lo = std::fmax(a.lo(), b.lo());
  const double hi = std::fmin(a.hi(), b.hi());
  return lo <= hi ? Interval(lo, hi) : a;  // both enclose the same set; they meet unless rounding
}
template <int N>
Jet<N> Meet(const Jet<N>& a, const Jet<N>& b) {
  Jet<N> out(Meet(a.v, b.v));
  for (std::size_t i = 0; i < static_cast<std::size_t>(N); ++i) out.d[i] = Meet(a.d[i], b.d[i]);
  return out;
}
inline bool Finite(const Interval& x) { return x.IsFinite(); }
template <int N>
bool Finite(const Jet<N>& x) {
  return isfinite(x);
}

}  // namespace internal

template <typename S, int D>
struct FlowEnclosure {
  Eigen::Matrix<S, D, 1> end;   ///< x(h) for every x(0) in the start box
  Eigen::Matrix<S, D, 1> tube;  ///< x(t) for every t in [0, h]
  bool ok{false};               ///< false: some substep found no a priori box; do not use
};

/// The default substep observer: none.
struct NoSubstepObserver {
  template <typename V>
  void operator()(int /*substep*/, const Interval& /*times*/, const V& /*enclosure*/) const {}
};

/// The flow of x_dot = f(x) over [0, h] from every x(0) in `x0`, in `substeps` equal substeps.
/// `f` is callable on Eigen::Matrix<S, D, 1> (and, for the second-order step on the interval
/// scalar, on Eigen::Matrix<Jet<D>, D, 1>). `observe(k, times, c)` is called for each substep k
/// with an enclosure of its times and the box c that holds x(t) for every t in them.
/// @pre h > 0, substeps >= 1.
template <int D, typename S, typename F, typename Observer = NoSubstepObserver>
FlowEnclosure<S, D> EnclosePicardFlow(const F& f, const Eigen::Matrix<S, D, 1>& x0, double h,
                                      int substeps, const Observer& observe = {}) {
  using Vec = Eigen::Matrix<S, D, 1>;
  FlowEnclosure<S, D> out;
  // s = h / substeps enclosed (each substep holds every length in s, so the exact h / substeps
  // among them), and [0, s.hi] for the a priori box.
  const Interval s = Interval(h) / Interval(static_cast<double>(substeps));
  const Interval zero_to_s(0.0, s.hi());
  Vec x = x0;
  Vec tube = x0;
  for (int k = 0; k < substeps; ++k) {
    const Vec fx = f(x);
    Vec b;
    for (int i = 0; i < D; ++i)
      b(i) = internal::Widen(x(i), S(x(i) + fx(i) * zero_to_s), 0.1, 1e-12);
    bool found = false;
    Vec c;
    for (int attempt = 0; attempt < 12 && !found; ++attempt) {
      const Vec fb = f(b);
      found = true;
      for (int i = 0; i < D; ++i) {
        c(i) = x(i) + fb(i) * zero_to_s;
        if (!internal::Finite(c(i)) || !internal::Inside(c(i), b(i))) found = false;
      }
      if (!found) {
        // The Picard operator's image, a little wider: it contracts for a short substep, so the
        // iteration settles on a box that holds its own image (widening b itself instead feeds
        // the value's width back into the derivatives' and need not settle).
        for (int i = 0; i < D; ++i) b(i) = internal::Widen(x(i), c(i), 0.05 * (attempt + 1), 1e-12);
      }
    }
    if (!found) return out;
    observe(k,
            Interval::Hull(s * Interval(static_cast<double>(k)),
                           s * Interval(static_cast<double>(k + 1))),
            c);
    const Vec fc = f(c);
    Vec next;
    for (int i = 0; i < D; ++i) next(i) = x(i) + fc(i) * s;
    if constexpr (std::is_same_v<S, Interval>) {
      // Second order: x(s) in x + s f(x) + s^2/2 (f' f)(C), with f' over C from a jet.
      using J = Jet<D>;
      Eigen::Matrix<J, D, 1> cj;
      for (int i = 0; i < D; ++i) cj(i) = J::Variable(c(i), i);
      const Eigen::Matrix<J, D, 1> fj = f(cj);
      const Interval half_s2 = s * s * 0.5;
      for (int i = 0; i < D; ++i) {
        Interval ff(0.0);
        for (int j = 0; j < D; ++j) ff += fj(i).d[static_cast<std::size_t>(j)] * fc(j);
        next(i) = internal::Meet(next(i), x(i) + fx(i) * s + ff * half_s2);
      }
    }
    for (int i = 0; i < D; ++i) {
      tube(i) = internal::Widen(tube(i), c(i), 0.0, 0.0);
      if (!internal::Finite(next(i))) return out;
    }
    x = next;
  }
  out.end = x;
  out.tube = tube;
  out.ok = true;
  return out;
}

}  // namespace shoal::proofs
