// Jet2's sparsity masks (proofs/interval/jet2.h): a jet whose masks leave out the products with a
// known [0, 0] factor gives the same bounds as the general formulas (every entry marked, Dense()),
// on random expressions through every operation and on the closed-loop field of S1; a cleared mask
// bit always holds an exact zero. The first-order Jet2 has the second-order one's value and
// gradient bits.
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include <catch2/catch.hpp>
#include <rapidcheck/catch.h>

#include "core/control/closed_loop.h"
#include "core/sim/scenario.h"
#include "proofs/interval/jet2.h"

namespace shoal::proofs {
namespace {

template <int N>
void RequireSameBounds(const Jet2<N>& sparse, const Jet2<N>& dense) {
  // == on the bounds: the sign of a zero bound may differ (-0 == 0), nothing else.
  RC_ASSERT(sparse.v.lo() == dense.v.lo());
  RC_ASSERT(sparse.v.hi() == dense.v.hi());
  for (std::size_t i = 0; i < N; ++i) {
    RC_ASSERT(sparse.g[i].lo() == dense.g[i].lo());
    RC_ASSERT(sparse.g[i].hi() == dense.g[i].hi());
    if (((sparse.g_mask >> i) & 1U) == 0U)
      RC_ASSERT(sparse.g[i].lo() == 0.0 && sparse.g[i].hi() == 0.0);
  }
  for (std::size_t k = 0; k < Jet2<N>::kHessian; ++k) {
    RC_ASSERT(sparse.h[k].lo() == dense.h[k].lo());
    RC_ASSERT(sparse.h[k].hi() == dense.h[k].hi());
    if (((sparse.h_mask >> k) & 1U) == 0U)
      RC_ASSERT(sparse.h[k].lo() == 0.0 && sparse.h[k].hi() == 0.0);
  }
}

// The first-order jet's value and gradient are the second-order one's, bit for bit.
template <int N>
void RequireSameFirstOrder(const Jet2<N, 1>& first, const Jet2<N>& second) {
  const auto same = [](const Interval& a, const Interval& b) {
    return std::bit_cast<std::uint64_t>(a.lo()) == std::bit_cast<std::uint64_t>(b.lo()) &&
           std::bit_cast<std::uint64_t>(a.hi()) == std::bit_cast<std::uint64_t>(b.hi());
  };
  RC_ASSERT(same(first.v, second.v));
  RC_ASSERT(first.g_mask == second.g_mask);
  RC_ASSERT(first.h_mask == 0U);
  for (std::size_t i = 0; i < N; ++i) RC_ASSERT(same(first.g[i], second.g[i]));
}

// An expression of three of four variables through every operation; `k` makes its constants (a
// sparse constant or one with every entry marked).
template <typename K, int O = 2>
Jet2<4, O> Expression(const Jet2<4, O>& x, const Jet2<4, O>& y, const Jet2<4, O>& z, int shape,
                      const K& k) {
  const Jet2<4, O> a = sin(x) * k(0.7) + cos(y) * z;
  const Jet2<4, O> b = tanh(z * k(-1.3)) - sqr(x - y) / (k(2.0) + sqr(z));
  const Jet2<4, O> c = sqrt(k(1.5) + x * x) * abs(y - k(10.0)) - (-a);
  switch (shape % 3) {
    case 0:
      return a * b + c;
    case 1:
      return (a - c) * (b * k(3.0)) + math::TanhOverNorm(x * x + z * z);
    default:
      return c / (k(4.0) + sqr(a)) - b * b * b;
  }
}

TEST_CASE("Jet2: the sparsity masks give the general formulas' bounds",
          "[proofs][closed_loop][jet2]") {
  rc::prop("random expressions, sparse against every entry marked", [] {
    Interval box[4];
    for (Interval& b : box) {
      const double c = *rc::gen::inRange(-300, 300) / 100.0;
      const double w = *rc::gen::inRange(0, 200) / 1000.0;
      b = Interval(c - w, c + w);
    }
    const int shape = *rc::gen::inRange(0, 3);
    using J = Jet2<4>;
    const auto sparse_constant = [](double c) { return J(c); };
    const auto dense_constant = [](double c) { return J(c).Dense(); };
    // Variable 2 stays out of the expression: its column of the result is zero in both.
    const J sparse = Expression(J::Variable(box[0], 0), J::Variable(box[1], 1),
                                J::Variable(box[3], 3), shape, sparse_constant);
    const J dense = Expression(J::Variable(box[0], 0).Dense(), J::Variable(box[1], 1).Dense(),
                               J::Variable(box[3], 3).Dense(), shape, dense_constant);
    RequireSameBounds(sparse, dense);
    RC_ASSERT(((sparse.g_mask >> 2) & 1U) == 0U);
    using J1 = Jet2<4, 1>;
    const J1 first = Expression(J1::Variable(box[0], 0), J1::Variable(box[1], 1),
                                J1::Variable(box[3], 3), shape, [](double c) { return J1(c); });
    RequireSameFirstOrder(first, sparse);
  });
}

TEST_CASE("Jet2: the closed-loop field of S1 with sparse jets has the dense jets' bounds",
          "[proofs][closed_loop][jet2]") {
  const Scenario s1 = MakeBuiltinScenario("S1");
  const VehicleConfig& v = s1.vehicles[0];
  using J = Jet2<6>;
  const OuterLoopController<J> outer(v.outer.cast<J>());
  const InnerLoopController<J> inner(v.model.cast<J>(), v.inner.cast<J>());
  rc::prop("random boxes of [e'_x, e'_y, u, v, phi, r]", [&] {
    const double centre[6] = {
        *rc::gen::inRange(-50, 50) / 100.0, *rc::gen::inRange(-50, 50) / 100.0,
        *rc::gen::inRange(30, 70) / 100.0,  *rc::gen::inRange(-10, 10) / 100.0,
        *rc::gen::inRange(-30, 30) / 100.0, *rc::gen::inRange(-20, 20) / 100.0};
    const double w = *rc::gen::inRange(1, 50) / 1000.0;
    Vector6<J> sparse, dense;
    for (int i = 0; i < 6; ++i) {
      sparse(i) = J::Variable(Interval(centre[i] - w, centre[i] + w), i);
      dense(i) = sparse(i).Dense();
    }
    const J speed(0.5), curvature(0.1);
    const Vector2<J> current(J(0.0), J(0.0)), d_tilde(J(0.0), J(0.0));
    const Vector6<J> a =
        CalcPathFramePhysicalRates<J>(outer, inner, sparse, speed, curvature, current, d_tilde);
    const Vector6<J> b =
        CalcPathFramePhysicalRates<J>(outer, inner, dense, speed, curvature, current, d_tilde);
    for (int i = 0; i < 6; ++i) RequireSameBounds(a(i), b(i));
    // The first-order jet (a box's centre in the closed-loop certificate): the same value and
    // gradient bits.
    using J1 = Jet2<6, 1>;
    const OuterLoopController<J1> outer1(v.outer.cast<J1>());
    const InnerLoopController<J1> inner1(v.model.cast<J1>(), v.inner.cast<J1>());
    Vector6<J1> first_state;
    for (int i = 0; i < 6; ++i) first_state(i) = J1::Variable(sparse(i).v, i);
    const Vector6<J1> c = CalcPathFramePhysicalRates<J1>(outer1, inner1, first_state, J1(0.5),
                                                         J1(0.1), Vector2<J1>(J1(0.0), J1(0.0)),
                                                         Vector2<J1>(J1(0.0), J1(0.0)));
    for (int i = 0; i < 6; ++i) RequireSameFirstOrder(c(i), a(i));
  });
}

}  // namespace
}  // namespace shoal::proofs
