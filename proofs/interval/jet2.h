#pragma once
/// @file
/// `Jet2<N>`: second-order forward-mode derivatives over the sound interval scalar, for the
/// second-order Taylor forms of the closed-loop certificate (proofs/closed_loop.h).
///
/// Evaluated on a box X (variables made with Jet2::Variable), a Jet2's `v` encloses f(X), `g[i]`
/// encloses df/dx_i and `h[k]` (the upper triangle, packed: HessianIndex) encloses
/// d2f/dx_i dx_j at every point of X. Then for every x in X and a point c in X, by Taylor's theorem
/// with the integral remainder,
///   f(x) in f(c) + grad f(c) . (x - c) + 1/2 (x - c)^T H(X) (x - c),
/// whose error shrinks with the cube of the box. Every operation is a function of Interval
/// operations (outward rounding), so soundness is inherited from Interval.
///
/// Non-smooth points. `abs` of an interval that contains 0 has no bounded second derivative.
/// EncloseOverAbsBranches evaluates f once per choice of branch, +x or -x, at every abs call
/// ("site") whose argument straddles 0 on the box, the same choice at the same site for the box
/// and for its centre, and takes the hull: pointwise |x| is one of its branches, and each branch
/// is smooth, so each choice's Taylor form is sound for it. Outside it, a straddling abs is
/// flagged (AbsBranches::unexpected).
///
/// The core's templates run with it unchanged (core/math/scalar.h's ScalarTraits, the vector
/// tanh's TanhOverNorm found by argument-dependent lookup). Include in any order.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include <Eigen/Core>

#include "core/math/scalar.h"
#include "proofs/interval/abs_branches.h"
#include "proofs/interval/interval.h"

namespace shoal::proofs {

/// The packed index of the Hessian entry (i, j) of an N-variable Jet2 (upper triangle by rows).
constexpr int HessianIndex(int n, int i, int j) {
  return i <= j ? i * n - i * (i - 1) / 2 + (j - i) : HessianIndex(n, j, i);
}

// AbsBranches, CurrentAbsBranches: abs_branches.h.

/// `Order` 2 (the default) carries the Hessian; `Order` 1 is the same sparse jet without it (value
/// and gradient only, with the same bits as the Order-2 jet's), for a box's centre, where the forms
/// use g(c) and grad g(c) only.
template <int N, int Order = 2>
struct Jet2 {
  static_assert(Order == 1 || Order == 2, "a Jet2 is of first or second order");
  static constexpr bool kSecond = Order == 2;
  static constexpr int kHessian = N * (N + 1) / 2;
  static_assert(N >= 1 && kHessian <= 32, "the sparsity masks hold at most 32 Hessian entries");
  Interval v;
  std::array<Interval, N> g{};
  std::array<Interval, kSecond ? kHessian : 0> h{};
  /// Sparsity: bit i of g_mask clear means g[i] is exactly [0, 0], bit k of h_mask the same for
  /// h[k]. Arithmetic leaves out the products with such a factor (Interval's product makes them
  /// exactly [0, 0]) and still forms every sum the general formula forms, with [0, 0] in their
  /// place, so a result has the general formula's bits (up to the sign of a zero bound, which
  /// compares and multiplies as zero). The closed-loop certificate's field depends on a few of the
  /// six variables at each step: most of its products are left out (bench/README.md).
  std::uint32_t g_mask{0};
  std::uint32_t h_mask{0};

  Jet2() = default;
  Jet2(double x) : v(x) {}           // NOLINT(google-explicit-constructor): constants
  Jet2(const Interval& x) : v(x) {}  // NOLINT(google-explicit-constructor)
  /// The i-th variable over the interval x: gradient e_i, Hessian 0.
  static Jet2 Variable(const Interval& x, int i) {
    Jet2 j(x);
    j.g[static_cast<std::size_t>(i)] = Interval(1.0);
    j.g_mask = 1U << static_cast<unsigned>(i);
    return j;
  }
  /// The same jet with every entry marked as possibly nonzero: arithmetic on it is the general
  /// formulas' (for the tests of the masks).
  Jet2 Dense() const {
    Jet2 out = *this;
    out.g_mask = Bits(N);
    if constexpr (kSecond) out.h_mask = Bits(kHessian);
    return out;
  }
  /// phi(this) for a scalar function phi with phi = f0, phi' = f1, phi'' = f2 enclosed over the
  /// argument: the chain rule to second order, g = f1 g, h_ij = f1 h_ij + f2 g_i g_j.
  Jet2 Chain(const Interval& f0, const Interval& f1, const Interval& f2) const {
    Jet2 out(f0);
    if (g_mask == 0 && h_mask == 0) return out;
    out.g_mask = g_mask;
    for (std::size_t i = 0; i < N; ++i) {
      if (Has(g_mask, i)) out.g[i] = f1 * g[i];
    }
    if constexpr (kSecond) AddChainHessian(f1, f2, &out);
    return out;
  }
  /// Chain with phi'' computed by `second()` only where it is used (Order 2).
  template <typename Second>
  Jet2 ChainWith(const Interval& f0, const Interval& f1, const Second& second) const {
    if constexpr (kSecond) {
      return Chain(f0, f1, second());
    } else {
      return Chain(f0, f1, Interval(0.0));
    }
  }

  Jet2 operator-() const {
    Jet2 out(-v);
    out.g_mask = g_mask;
    out.h_mask = h_mask;
    for (std::size_t i = 0; i < N; ++i) {
      if (Has(g_mask, i)) out.g[i] = -g[i];
    }
    if constexpr (kSecond) {
      for (std::size_t k = 0; k < kHessian; ++k) {
        if (Has(h_mask, k)) out.h[k] = -h[k];
      }
    }
    return out;
  }
  Jet2 operator+() const { return *this; }
  Jet2& operator+=(const Jet2& b) { return *this = *this + b; }
  Jet2& operator-=(const Jet2& b) { return *this = *this - b; }
  Jet2& operator*=(const Jet2& b) { return *this = *this * b; }
  Jet2& operator/=(const Jet2& b) { return *this = *this / b; }

  friend Jet2 operator+(const Jet2& a, const Jet2& b) {
    Jet2 out(a.v + b.v);
    out.g_mask = a.g_mask | b.g_mask;
    out.h_mask = a.h_mask | b.h_mask;
    for (std::size_t i = 0; i < N; ++i) {
      if (Has(out.g_mask, i)) out.g[i] = a.g[i] + b.g[i];
    }
    if constexpr (kSecond) {
      for (std::size_t k = 0; k < kHessian; ++k) {
        if (Has(out.h_mask, k)) out.h[k] = a.h[k] + b.h[k];
      }
    }
    return out;
  }
  friend Jet2 operator-(const Jet2& a, const Jet2& b) {
    Jet2 out(a.v - b.v);
    out.g_mask = a.g_mask | b.g_mask;
    out.h_mask = a.h_mask | b.h_mask;
    for (std::size_t i = 0; i < N; ++i) {
      if (Has(out.g_mask, i)) out.g[i] = a.g[i] - b.g[i];
    }
    if constexpr (kSecond) {
      for (std::size_t k = 0; k < kHessian; ++k) {
        if (Has(out.h_mask, k)) out.h[k] = a.h[k] - b.h[k];
      }
    }
    return out;
  }
  /// The product rule, g_i = a_i' b + a b_i', h_ij = a_ij'' b + a b_ij'' + (a_i' b_j' + a_j' b_i').
  friend Jet2 operator*(const Jet2& a, const Jet2& b) {
    const Interval zero(0.0);
    Jet2 out(a.v * b.v);
    out.g_mask = a.g_mask | b.g_mask;
    for (std::size_t i = 0; i < N; ++i) {
      if (!Has(out.g_mask, i)) continue;
      out.g[i] =
          (Has(a.g_mask, i) ? a.g[i] * b.v : zero) + (Has(b.g_mask, i) ? a.v * b.g[i] : zero);
    }
    if constexpr (kSecond) {
      if (a.h_mask == 0 && b.h_mask == 0 && (a.g_mask == 0 || b.g_mask == 0)) return out;
      for (std::size_t i = 0; i < N; ++i) {
        for (std::size_t j = i; j < N; ++j) {
          const auto k =
              static_cast<std::size_t>(HessianIndex(N, static_cast<int>(i), static_cast<int>(j)));
          const bool ah = Has(a.h_mask, k), bh = Has(b.h_mask, k);
          const bool ij = Has(a.g_mask, i) && Has(b.g_mask, j);
          const bool ji = Has(a.g_mask, j) && Has(b.g_mask, i);
          if (!ah && !bh && !ij && !ji) continue;
          const Interval cross = (ij ? a.g[i] * b.g[j] : zero) + (ji ? a.g[j] * b.g[i] : zero);
          out.h[k] = ((ah ? a.h[k] * b.v : zero) + (bh ? a.v * b.h[k] : zero)) + cross;
          out.h_mask |= 1U << k;
        }
      }
    }
    return out;
  }
  /// a / b = a * (1 / b), 1/y with derivatives -1/y^2 and 2/y^3 (b must not contain 0).
  friend Jet2 operator/(const Jet2& a, const Jet2& b) {
    const Interval inv = Interval(1.0) / b.v;
    const Interval inv2 = sqr(inv);
    return a * b.ChainWith(inv, -inv2, [&] { return inv2 * inv * 2.0; });
  }

 private:
  // h_ij = f1 h_ij + f2 g_i g_j, the second-order part of Chain.
  void AddChainHessian(const Interval& f1, const Interval& f2, Jet2* out_ptr) const {
    Jet2& out = *out_ptr;
    for (std::size_t i = 0; i < N; ++i) {
      for (std::size_t j = i; j < N; ++j) {
        const auto k =
            static_cast<std::size_t>(HessianIndex(N, static_cast<int>(i), static_cast<int>(j)));
        const bool curved = Has(h_mask, k);
        const bool outer = Has(g_mask, i) && Has(g_mask, j);
        if (!curved && !outer) continue;
        out.h[k] =
            (curved ? f1 * h[k] : Interval(0.0)) + (outer ? f2 * (g[i] * g[j]) : Interval(0.0));
        out.h_mask |= 1U << k;
      }
    }
  }

  static constexpr bool Has(std::uint32_t mask, std::size_t bit) {
    return ((mask >> bit) & 1U) != 0U;
  }
  static constexpr std::uint32_t Bits(int count) {
    return count >= 32 ? ~0U : (1U << static_cast<unsigned>(count)) - 1U;
  }
};

template <int N, int O>
Jet2<N, O> sqr(const Jet2<N, O>& x) {
  return x.Chain(sqr(x.v), x.v * 2.0, Interval(2.0));
}
template <int N, int O>
Jet2<N, O> sqrt(const Jet2<N, O>& x) {
  const Interval s = sqrt(x.v);
  const Interval d1 = Interval(1.0) / (s * 2.0);
  return x.ChainWith(s, d1, [&] { return -(d1 / (x.v * 2.0)); });  // -1 / (4 x^(3/2))
}
template <int N, int O>
Jet2<N, O> sin(const Jet2<N, O>& x) {
  const Interval s = sin(x.v);
  return x.Chain(s, cos(x.v), -s);
}
template <int N, int O>
Jet2<N, O> cos(const Jet2<N, O>& x) {
  const Interval c = cos(x.v);
  return x.Chain(c, -sin(x.v), -c);
}
template <int N, int O>
Jet2<N, O> tanh(const Jet2<N, O>& x) {
  const Interval t = tanh(x.v);
  const Interval d1 = Interval(1.0) - sqr(t);
  return x.ChainWith(t, d1, [&] { return -(d1 * t * 2.0); });
}
/// |x|: x or -x where the sign is known on the argument; at a site recorded as straddling, the
/// forced branch; an unrecorded straddle is flagged (CurrentAbsBranches().unexpected) and gets +x.
template <int N, int O>
Jet2<N, O> abs(const Jet2<N, O>& x) {
  return NextAbsSite(x.v.lo(), x.v.hi()) == AbsSite::kMinus ? -x : x;
}
template <int N, int O>
double ToDouble(const Jet2<N, O>& x) noexcept {
  return x.v.mid();
}

/// tanh(s)/s of (4.9) as a function of u = s^2 (found by argument-dependent lookup from core's
/// VectorTanh): h = TanhOverNorm, h' = c / 2 with c = VectorTanhJacobianCoefficient, and
/// h'' = c' / 2 (JacobianCoefficientDerivative), each enclosed over the whole argument.
template <int N, int O>
Jet2<N, O> TanhOverNorm(const Jet2<N, O>& s2) {
  return s2.ChainWith(math::TanhOverNorm<Interval>(s2.v),
                      math::VectorTanhJacobianCoefficient<Interval>(s2.v) * 0.5,
                      [&] { return JacobianCoefficientDerivative(s2.v) * 0.5; });
}

/// c''(u) of c = VectorTanhJacobianCoefficient, enclosed over u (u >= 0 a squared norm): with the
/// Mittag-Leffler series h(u) = tanh(s)/s = sum_k 2 / (u + a_k^2), a_k = (k - 1/2) pi, c = 2 h',
/// c'' = 2 h''' = -sum_k 24 / (u + a_k^2)^4 is negative and increasing from c''(0) = -68/105, and
/// c''' = sum_k 96 / (u + a_k^2)^5 is positive and decreasing from c'''(0) = 2976/2835 (the Taylor
/// coefficients of tanh(s)/s). So -68/105 <= c''(u) <= min(0, -68/105 + 2976/2835 u).
inline Interval JacobianCoefficientSecondDerivative(const Interval& s2) {
  const Interval at_zero = Interval(-68.0) / Interval(105.0);
  const double u = std::fmax(s2.hi(), 0.0);
  const double hi =
      u == INFINITY
          ? 0.0
          : std::fmin(0.0, (at_zero + Interval(2976.0) / Interval(2835.0) * Interval(u)).hi());
  return Interval(at_zero.lo(), std::fmax(hi, at_zero.lo()));
}

/// The vector tanh's Jacobian coefficient c(u) of (4.26) as a function of u = s^2 (found by
/// argument-dependent lookup from core's VectorTanhJacobian): c, c' = JacobianCoefficientDerivative
/// and c'' (JacobianCoefficientSecondDerivative), each enclosed over the whole argument, so that
/// a box with e' near 0 has a bounded jet (the double formula divides by s^2).
template <int N, int O>
Jet2<N, O> VectorTanhJacobianCoefficient(const Jet2<N, O>& s2) {
  return s2.ChainWith(math::VectorTanhJacobianCoefficient<Interval>(s2.v),
                      JacobianCoefficientDerivative(s2.v),
                      [&] { return JacobianCoefficientSecondDerivative(s2.v); });
}

/// The hull over every branch choice of f's enclosure, for f built from Jet2 operations: pointwise
/// every |x| equals one of its branches, so the hull encloses f. `evaluate(branches)` must reset
/// `branches.site` to 0 before each evaluation of the field whose sites are to match (say, once for
/// a box and once for its centre): a site's branch is then the same in both. It is run once to
/// record the straddling sites, then once per choice (2^sites, at most 2^8) but the first, all +x,
/// which the recording pass is when the box is evaluated before its centre (abs_branches.h).
/// @throws
/// std::domain_error for more than 8 straddling sites or a straddle the recording did not see.
template <typename Evaluate, typename Merge>
auto EncloseOverAbsBranches(const Evaluate& evaluate, const Merge& merge) -> decltype(evaluate()) {
  AbsBranches& b = CurrentAbsBranches();
  // The thread's previous choice comes back however this ends (an exception included).
  struct Restore {
    AbsBranches& branches;
    AbsBranches saved;
    ~Restore() { branches = saved; }
  } restore{b, b};
  b = AbsBranches{AbsBranches::Mode::kRecord};
  auto out = evaluate();
  const std::uint32_t straddling = b.straddling;
  const bool unexpected = b.unexpected;
  // The recording pass took +x at every straddling site after it was recorded (abs_branches.h):
  // it is choice 0's evaluation unless an evaluation took -x at a site recorded later.
  const bool recording_is_choice_0 = (b.minus_taken & straddling) == 0U;
  if (straddling != 0U || unexpected) {
    std::array<int, 32> sites{};
    int count = 0;
    for (int s = 0; s < 32; ++s) {
      if (((straddling >> s) & 1U) != 0U) sites[static_cast<std::size_t>(count++)] = s;
    }
    if (count > 8 || unexpected) {
      throw std::domain_error("EncloseOverAbsBranches: " + std::to_string(count) +
                              " abs sites straddle 0 (at most 8), or one past site 31");
    }
    for (std::uint32_t choice = recording_is_choice_0 ? 1U : 0U; choice < (1U << count); ++choice) {
      std::uint32_t negative = 0;
      for (int k = 0; k < count; ++k) {
        if (((choice >> k) & 1U) != 0U) negative |= 1U << sites[static_cast<std::size_t>(k)];
      }
      b = AbsBranches{AbsBranches::Mode::kForce, 0, straddling, negative, false};
      auto branch = evaluate();
      if (b.unexpected)
        throw std::domain_error(
            "EncloseOverAbsBranches: a straddle appeared that the recording did not see");
      out = choice == 0 ? branch : merge(out, branch);
    }
  }
  return out;
}

}  // namespace shoal::proofs

namespace shoal::math {

/// The jet as a core scalar (core/math/scalar.h): its value's midpoint chooses discrete modes.
template <int N, int O>
struct ScalarTraits<proofs::Jet2<N, O>> {
  static double ToDouble(const proofs::Jet2<N, O>& x) noexcept { return x.v.mid(); }
};

}  // namespace shoal::math

namespace Eigen {

template <int N, int O>
struct NumTraits<shoal::proofs::Jet2<N, O>> : NumTraits<shoal::proofs::Interval> {
  using Real = shoal::proofs::Jet2<N, O>;
  using NonInteger = shoal::proofs::Jet2<N, O>;
  using Literal = shoal::proofs::Jet2<N, O>;
  using Nested = shoal::proofs::Jet2<N, O>;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = 2 * (1 + N + N * (N + 1) / 2),
    AddCost = 10 * (1 + N + N * (N + 1) / 2),
    MulCost = 20 * (1 + N + N * (N + 1) / 2),
  };
  static inline Real epsilon() { return Real(NumTraits<double>::epsilon()); }
  static inline Real dummy_precision() { return Real(NumTraits<double>::dummy_precision()); }
  static inline Real highest() { return Real(NumTraits<double>::highest()); }
  static inline Real lowest() { return Real(NumTraits<double>::lowest()); }
};

namespace internal {
template <int N, int O>
struct abs2_impl<shoal::proofs::Jet2<N, O>> {
  static inline shoal::proofs::Jet2<N, O> run(const shoal::proofs::Jet2<N, O>& x) {
    return shoal::proofs::sqr(x);
  }
};
}  // namespace internal

}  // namespace Eigen
