#include "core/estimation/observer.h"

#include <rapidcheck/catch.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "core/common/validate.h"
#include "core/sim/rk4.h"
#include "tests/common/allocation_counter.h"
#include "tests/common/test_helpers.h"

namespace shoal {
namespace {

using Vector4d = Eigen::Matrix<double, 4, 1>;
using Poles = std::array<std::complex<double>, 4>;

constexpr ObserverKind kKinds[] = {ObserverKind::kUpperCurrent, ObserverKind::kLowerDisturbance};
constexpr double kStep = 0.01;  // 100 Hz

rc::Gen<double> GenReal(double lo, double hi) {
  return rc::gen::map(rc::gen::inRange(0, 1000001),
                      [lo, hi](int k) { return lo + (hi - lo) * (k / 1000000.0); });
}

Poles MakePoles(std::complex<double> a, std::complex<double> b, std::complex<double> c,
                std::complex<double> d) {
  return Poles{a, b, c, d};
}

double KindSign(ObserverKind kind) { return kind == ObserverKind::kUpperCurrent ? 1.0 : -1.0; }

// The per-axis 2x2 block {e_i, w_i} of a 4x4 matrix.
Eigen::Matrix2d AxisBlock(const Eigen::Matrix4d& M, int axis) {
  Eigen::Matrix2d out;
  out << M(axis, axis), M(axis, axis + 2), M(axis + 2, axis), M(axis + 2, axis + 2);
  return out;
}

// Max distance between two pole sets after the best matching (independent of the library's).
double MatchedDistance(const Poles& requested, const Eigen::Vector4cd& eig) {
  std::array<int, 4> perm{0, 1, 2, 3};
  double best = std::numeric_limits<double>::infinity();
  do {
    double worst = 0.0;
    for (int i = 0; i < 4; ++i) worst = std::max(worst, std::abs(eig(perm[i]) - requested[i]));
    best = std::min(best, worst);
  } while (std::next_permutation(perm.begin(), perm.end()));
  return best;
}

TEST_CASE(
    "Observer: pole placement puts eig(L) at the thesis design (damping 0.7, 0.7 and 1.4 rad/s)",
    "[core][estimation]") {
  const Poles poles = MakeDampedPoles(0.7, 0.7, 1.4);
  REQUIRE(std::abs(poles[0] - std::complex<double>(-0.49, 0.7 * std::sqrt(0.51))) < 1e-15);
  REQUIRE(poles[1] == std::conj(poles[0]));
  REQUIRE(std::abs(poles[2] - std::complex<double>(-0.98, 1.4 * std::sqrt(0.51))) < 1e-15);
  REQUIRE(poles[3] == std::conj(poles[2]));
  for (const ObserverKind kind : kKinds) {
    const ObserverDesign design = PlaceObserverPoles(kind, poles);
    REQUIRE(design.placement_error < 1e-9);
    const Eigen::EigenSolver<Eigen::Matrix4d> solver(design.L);
    REQUIRE(MatchedDistance(poles, solver.eigenvalues()) < 1e-9);
    for (int i = 0; i < 4; ++i) REQUIRE(std::abs(design.achieved[i] - poles[i]) < 1e-9);
    // L = A - Ko C.
    const ObserverMatrices m = MakeObserverMatrices(kind);
    REQUIRE((design.L - (m.A - design.Ko * m.C)).cwiseAbs().maxCoeff() == 0.0);
    // Per-axis closed form: x axis gets the first pair (w = 0.7), y axis the second (1.4).
    // L_axis = [[-k1, s], [-k2, 0]] has char poly s^2 + k1 s + s k2 = s^2 + 2 zeta w s + w^2,
    // so k1 = 2 zeta w and k2 = s w^2 (s = +1 upper, -1 lower).
    const double s = KindSign(kind);
    const double w[2] = {0.7, 1.4};
    for (int axis = 0; axis < 2; ++axis) {
      const double k1 = 2.0 * 0.7 * w[axis];
      const double k2 = s * w[axis] * w[axis];
      REQUIRE(design.Ko(axis, axis) == Approx(k1).epsilon(1e-14));
      REQUIRE(design.Ko(axis + 2, axis) == Approx(k2).epsilon(1e-14));
      REQUIRE(design.Ko(1 - axis, axis) == 0.0);
      REQUIRE(design.Ko(3 - axis, axis) == 0.0);
      const Eigen::Matrix2d L_axis = AxisBlock(design.L, axis);
      Eigen::Matrix2d expected;
      expected << -k1, s, -k2, 0.0;
      REQUIRE((L_axis - expected).cwiseAbs().maxCoeff() < 1e-15);
      REQUIRE(-L_axis.trace() == Approx(2.0 * 0.7 * w[axis]));     // s^2 + a1 s + a0: a1
      REQUIRE(L_axis.determinant() == Approx(w[axis] * w[axis]));  // a0
    }
  }
}

TEST_CASE("Observer: random stable requests (pairs, reals, any order) are placed to 1e-9",
          "[core][estimation]") {
  rc::prop("eig(A - Ko C) = requested", [] {
    const ObserverKind kind =
        *rc::gen::element(ObserverKind::kUpperCurrent, ObserverKind::kLowerDisturbance);
    Poles poles;
    for (int g = 0; g < 2; ++g) {
      if (*rc::gen::arbitrary<bool>()) {
        const std::complex<double> p(-*GenReal(0.05, 5.0), *GenReal(0.05, 5.0));
        poles[2 * g] = p;
        poles[2 * g + 1] = std::conj(p);
      } else {
        const double r1 = -*GenReal(0.05, 5.0);
        const double gap = *GenReal(0.05, 3.0);
        poles[2 * g] = {r1, 0.0};
        poles[2 * g + 1] = {r1 - gap, 0.0};
      }
    }
    const int rotation = *rc::gen::inRange(0, 4);
    std::rotate(poles.begin(), poles.begin() + rotation, poles.end());
    const ObserverDesign design = PlaceObserverPoles(kind, poles);
    const Eigen::EigenSolver<Eigen::Matrix4d> solver(design.L);
    RC_ASSERT(MatchedDistance(poles, solver.eigenvalues()) < 1e-9);
    RC_ASSERT(design.placement_error < 1e-9);
  });
}

TEST_CASE("Observer: damping >= 1 gives real poles, and a repeated pole reports a ~sqrt(eps) error",
          "[core][estimation]") {
  const Poles over = MakeDampedPoles(2.0, 1.0, 2.0);
  for (const auto& p : over) REQUIRE(p.imag() == 0.0);
  REQUIRE(over[0].real() * over[1].real() == Approx(1.0));     // product w^2
  REQUIRE(-(over[0].real() + over[1].real()) == Approx(4.0));  // sum 2 zeta w
  REQUIRE(PlaceObserverPoles(ObserverKind::kUpperCurrent, over).placement_error < 1e-9);
  // Critical damping: a double pole per axis (a Jordan block); the gain is exact, the
  // computed eigenvalues are only good to ~sqrt(eps).
  const ObserverDesign critical =
      PlaceObserverPoles(ObserverKind::kLowerDisturbance, MakeDampedPoles(1.0, 0.7, 1.4));
  REQUIRE(critical.Ko(0, 0) == Approx(1.4));
  REQUIRE(critical.Ko(2, 0) == Approx(-0.49));
  REQUIRE(critical.placement_error < 1e-6);
}

TEST_CASE("Observer: bad pole requests are rejected naming observer.poles, the value and the rule",
          "[core][estimation]") {
  using Catch::Matchers::Contains;
  const ObserverKind kind = ObserverKind::kUpperCurrent;
  const std::complex<double> good(-0.49, 0.5);
  REQUIRE_THROWS_AS(
      PlaceObserverPoles(kind, MakePoles(good, std::conj(good), {0.1, 0.0}, {-1.0, 0.0})),
      ParameterError);
  REQUIRE_THROWS_WITH(
      PlaceObserverPoles(kind, MakePoles(good, std::conj(good), {0.1, 0.0}, {-1.0, 0.0})),
      Contains("observer.poles[2] = (0.1, 0)") && Contains("unstable request"));
  REQUIRE_THROWS_WITH(
      PlaceObserverPoles(kind, MakePoles({0.0, 1.0}, {0.0, -1.0}, {-1.0, 0.0}, {-2.0, 0.0})),
      Contains("observer.poles[0] = (0, 1)") && Contains("unstable request") && Contains("Re < 0"));
  REQUIRE_THROWS_WITH(
      PlaceObserverPoles(kind, MakePoles(good, {-0.49, 0.6}, {-1.0, 0.0}, {-2.0, 0.0})),
      Contains("observer.poles[0] = (-0.49, 0.5)") &&
          Contains("unplaceable: complex poles must come in conjugate pairs"));
  REQUIRE_THROWS_WITH(  // three complex and one real: one complex is left unpaired
      PlaceObserverPoles(kind, MakePoles({-1.0, 0.0}, good, std::conj(good), {-2.0, 1.0})),
      Contains("observer.poles[3]") && Contains("conjugate pairs"));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  REQUIRE_THROWS_WITH(
      PlaceObserverPoles(kind, MakePoles(good, std::conj(good), {nan, 0.0}, {-1.0, 0.0})),
      Contains("observer.poles[2] = (nan, 0)") && Contains("must be finite"));
  REQUIRE_THROWS_WITH(
      PlaceObserverPoles(kind, MakePoles({-1.0, inf}, good, std::conj(good), {-1.0, 0.0})),
      Contains("observer.poles[0] = (-1, inf)") && Contains("must be finite"));
  REQUIRE_THROWS_WITH(MakeDampedPoles(0.0, 0.7, 1.4), Contains("observer.damping = 0"));
  REQUIRE_THROWS_WITH(MakeDampedPoles(0.7, -0.7, 1.4), Contains("observer.w1 = -0.7"));
  REQUIRE_THROWS_WITH(MakeDampedPoles(0.7, 0.7, nan), Contains("observer.w2 = nan"));
}

// RK4 of (5.20)/(5.43) over one held step, with `substeps` sub-steps.
Vector4d Rk4ObserverStep(ObserverKind kind, const ObserverGain& Ko, const Vector4d& x_hat,
                         const Vector2<double>& z, const Vector2<double>& y, int substeps) {
  Vector4d x = x_hat;
  const double h = kStep / substeps;
  for (int i = 0; i < substeps; ++i) {
    x = Rk4Step(
        [&](double, const Vector4d& s) {
          return CalcObserverDerivative<double>(kind, Ko, s, z, y);
        },
        0.0, x, h);
  }
  return x;
}

TEST_CASE("Observer: the discrete observer equals RK4 of (5.20)/(5.43) with held inputs to 1e-9",
          "[core][estimation]") {
  const Poles poles = MakeDampedPoles(0.7, 0.7, 1.4);
  for (const ObserverKind kind : kKinds) {
    const ObserverDesign design = PlaceObserverPoles(kind, poles);
    DiscreteObserver observer(design, kStep);
    Vector4d x0;
    x0 << 3.0, -2.0, 0.4, -0.1;
    observer.Reset(x0);
    Vector4d reference = x0;
    double worst = 0.0;
    for (int k = 0; k < 2000; ++k) {
      const double t = k * kStep;
      const Vector2<double> z(std::cos(0.3 * t), 0.5 * std::sin(0.7 * t));
      const Vector2<double> y(5.0 * std::sin(0.1 * t), -4.0 + 0.02 * t * t);
      observer.Step(z, y);
      reference = Rk4ObserverStep(kind, design.Ko, reference, z, y, 4);
      worst = std::max(worst, (observer.state() - reference).cwiseAbs().maxCoeff());
    }
    REQUIRE(worst < 1e-9);
    REQUIRE(observer.skipped_updates() == 0);
    REQUIRE(observer.estimate() == observer.state().tail<2>());
  }
}

// Truth of (5.19)/(5.42) with z, the sway term and pd_ddot held over each step, stepped
// exactly (A is nilpotent: e is linear in t apart from the d-acceleration term).
struct Truth {
  Vector4d x;
  void Step(ObserverKind kind, const Vector2<double>& z, const Vector2<double>& sway_I,
            const Vector2<double>& w_dot, double h) {
    const double s = KindSign(kind);
    const Vector2<double> w = x.tail<2>();
    x.head<2>() += h * (z + s * w + sway_I) + 0.5 * h * h * s * w_dot;
    x.tail<2>() += h * w_dot;
  }
};

TEST_CASE("Observer: with v = 0 and a constant current (upper) or d (lower), the error -> 0",
          "[core][estimation]") {
  const Poles poles = MakeDampedPoles(0.7, 0.7, 1.4);
  for (const ObserverKind kind : kKinds) {
    const ObserverDesign design = PlaceObserverPoles(kind, poles);
    const double s = KindSign(kind);
    const Vector2<double> w_true(0.5, -0.2);  // Vc (upper) or d (lower), constant
    SECTION(kind == ObserverKind::kUpperCurrent ? "upper, formation held"
                                                : "lower, formation held") {
      // The follower keeps its place (e_dot = z + s w = 0): y is constant over every step, so
      // the held-input discretisation is exact and the discrete error obeys exp(L h) exactly.
      DiscreteObserver observer(design, kStep);
      observer.Reset(Vector4d::Zero());
      Truth truth{Vector4d::Zero()};
      truth.x << 4.0, -3.0, w_true(0), w_true(1);
      for (int k = 0; k < 6000; ++k) {
        const Vector2<double> z = -s * w_true;
        observer.Step(z, truth.x.head<2>());
        truth.Step(kind, z, Vector2<double>::Zero(), Vector2<double>::Zero(), kStep);
      }
      REQUIRE((truth.x - observer.state()).norm() < 1e-6);
    }
    SECTION(kind == ObserverKind::kUpperCurrent ? "upper, moving, continuous y"
                                                : "lower, moving, continuous y") {
      // (5.20)/(5.43) itself, fed the continuous measurement y(t) = C x(t) of a follower that
      // turns: truth and observer integrated together by RK4 (8 states).
      using Vector8d = Eigen::Matrix<double, 8, 1>;
      auto z_of = [](double t) {
        return Vector2<double>(Rotation(0.1 * t) * Vector2<double>(1.2, 0.0) -
                               Vector2<double>(1.0, 0.2));
      };
      auto f = [&](double t, const Vector8d& state) {
        const Vector4d x = state.head<4>();
        const Vector4d x_hat = state.tail<4>();
        const Vector2<double> z = z_of(t);
        Vector8d out;
        out.head<2>() = z + s * x.tail<2>();
        out.segment<2>(2).setZero();
        out.tail<4>() = CalcObserverDerivative<double>(kind, design.Ko, x_hat, z, x.head<2>());
        return out;
      };
      Vector8d state = Vector8d::Zero();
      state.head<4>() << 4.0, -3.0, w_true(0), w_true(1);
      for (int k = 0; k < 6000; ++k) state = Rk4Step(f, k * kStep, state, kStep);
      REQUIRE((state.head<4>() - state.tail<4>()).norm() < 1e-6);
    }
    SECTION(kind == ObserverKind::kUpperCurrent ? "upper, moving, sampled y"
                                                : "lower, moving, sampled y") {
      // The held-y discretisation fed samples y(k) of a moving e (constant e_dot = m) lags:
      // per axis the error at the sampling instants settles at e_tilde = m h/2 + O(h^2) and
      // w_tilde = k2 m h^2/12 + O(h^3) (docs/observers-and-ranges.md). It does not go to 0.
      for (const double h : {0.01, 0.02}) {
        DiscreteObserver observer(design, h);
        observer.Reset(Vector4d::Zero());
        Truth truth{Vector4d::Zero()};
        truth.x << 4.0, -3.0, w_true(0), w_true(1);
        const Vector2<double> z(0.7, -0.4);
        const Vector2<double> m = z + s * w_true;  // e_dot
        const int steps = static_cast<int>(std::lround(60.0 / h));
        for (int k = 0; k < steps; ++k) {
          observer.Step(z, truth.x.head<2>());
          truth.Step(kind, z, Vector2<double>::Zero(), Vector2<double>::Zero(), h);
        }
        const Vector4d error = truth.x - observer.state();
        for (int axis = 0; axis < 2; ++axis) {
          const double k2 = design.Ko(axis + 2, axis);
          REQUIRE(error(axis) == Approx(m(axis) * h / 2.0).epsilon(0.05));
          REQUIRE(error(axis + 2) == Approx(k2 * m(axis) * h * h / 12.0).epsilon(0.05));
        }
      }
    }
  }
}

TEST_CASE(
    "Observer: with sway (and pd_ddot) the error enters and stays in the ISS envelope "
    "(5.24)-(5.27)",
    "[core][estimation]") {
  // Why this check. x_tilde_dot = L x_tilde + b_total with |b_total| <= b_norm. With
  // V = x^T P x, (5.25)-(5.27) give V_dot <= -(1 - theta) x^T Q x < 0 wherever |x| >= r,
  // r = 2 lambda_max(P) b_norm / (theta lambda_min(Q)). Hence the sublevel set
  // Omega = {V <= lambda_max(P) r^2} (which contains the ball |x| <= r) is positively
  // invariant (on its boundary |x|^2 >= V / lambda_max(P) = r^2, so V decreases) and every
  // trajectory reaches it in finite time (outside it |x| >= r and V_dot <= -(1-theta)
  // lambda_min(Q) r^2). Inside Omega, |x|^2 <= V / lambda_min(P), so the ultimate bound on
  // |x| is r sqrt(lambda_max(P) / lambda_min(P)), not r: (5.27) alone is the decrease radius.
  //
  // b_total: the sway (5.22) [R(psi)[0, v]; 0] (upper) or (5.45) [R(psi)[0, v]; pd_ddot]
  // (lower), plus the held-measurement term Ko (C x(t) - y(k)) of the discrete implementation,
  // |.| <= |Ko| max|e_dot| h. Truth and inputs are held over each step, so the discrete error
  // is the continuous one sampled: the envelope holds at every sample.
  const Poles poles = MakeDampedPoles(0.7, 0.7, 1.4);
  const double v_max = 0.2, a_max = 0.05, u = 1.0, leader_speed = 1.0;
  const Vector2<double> w0(0.5, -0.1);
  for (const ObserverKind kind : kKinds) {
    const bool lower = kind == ObserverKind::kLowerDisturbance;
    const ObserverDesign design = PlaceObserverPoles(kind, poles);
    const double a_bound = lower ? a_max : 0.0;
    // |w| <= |w0| + 5 a_max for the lower truth below (d = d0 + (a_max / 0.2) sin(0.2 t)).
    const double e_dot_max = u + (lower ? 0.0 : leader_speed) + w0.norm() + 5.0 * a_bound + v_max;
    const double held_y = design.Ko.operatorNorm() * e_dot_max * kStep;
    const double b_norm = std::hypot(v_max, a_bound) + held_y;
    const ObserverBound bound =
        CalcObserverBound(design.L, Eigen::Matrix4d::Identity(), 0.5, b_norm);
    // Negative control: the same check with a bound 100x too small must fail.
    const ObserverBound too_small =
        CalcObserverBound(design.L, Eigen::Matrix4d::Identity(), 0.5, b_norm / 100.0);
    REQUIRE(bound.ultimate_radius > bound.decrease_radius);

    DiscreteObserver observer(design, kStep);
    observer.Reset(Vector4d::Zero());
    Truth truth{Vector4d::Zero()};
    truth.x << 6.0, -4.0, w0(0), w0(1);
    bool entered = false, stayed = true, negative_control_failed = false;
    double max_error_after_entry = 0.0;
    for (int k = 0; k < 6000; ++k) {
      const double t = k * kStep;
      const double psi = 0.2 * t;
      const double v = 0.15 * std::sin(0.5 * t) + 0.05;
      const Vector2<double> sway_I = Rotation(psi) * Vector2<double>(0.0, v);
      const Vector2<double> along = Rotation(psi) * Vector2<double>(u, 0.0);
      const Vector2<double> pL_dot = Rotation(0.05 * t) * Vector2<double>(leader_speed, 0.0);
      const Vector2<double> z = lower ? along : Vector2<double>(along - pL_dot);
      const Vector2<double> w_dot =
          lower ? Vector2<double>(a_max * std::cos(0.2 * t), 0.0) : Vector2<double>::Zero();
      const Vector4d error = truth.x - observer.state();
      const double V = error.dot(bound.P * error);
      if (V <= bound.invariant_level) entered = true;
      if (entered) {
        if (V > bound.invariant_level) stayed = false;
        max_error_after_entry = std::max(max_error_after_entry, error.norm());
      }
      if (t > 30.0 && error.dot(too_small.P * error) > too_small.invariant_level) {
        negative_control_failed = true;
      }
      observer.Step(z, truth.x.head<2>());
      truth.Step(kind, z, sway_I, w_dot, kStep);
    }
    REQUIRE(entered);
    REQUIRE(stayed);
    REQUIRE(max_error_after_entry <= bound.ultimate_radius);
    REQUIRE(max_error_after_entry > 0.01);  // the sway does perturb the estimate
    REQUIRE(negative_control_failed);
  }
}

TEST_CASE(
    "Observer: CalcObserverBound matches the closed-form per-axis Lyapunov solution with Q = I",
    "[core][estimation]") {
  // L_axis = [[-k1, 1], [-k2, 0]], P_axis = [[a, b], [b, c]]: L^T P + P L = -I gives
  // 2 b = -1, -2 k1 a - 2 k2 b = -1, a - k1 b - k2 c = 0, so
  // b = -1/2, a = (1 + k2) / (2 k1), c = (a + k1 / 2) / k2.
  const double k[2][2] = {{0.98, 0.49}, {1.96, 1.96}};
  Eigen::Matrix4d L = Eigen::Matrix4d::Zero();
  Eigen::Matrix4d P_expected = Eigen::Matrix4d::Zero();
  for (int axis = 0; axis < 2; ++axis) {
    const double k1 = k[axis][0], k2 = k[axis][1];
    L(axis, axis) = -k1;
    L(axis, axis + 2) = 1.0;
    L(axis + 2, axis) = -k2;
    const double b = -0.5, a = (1.0 + k2) / (2.0 * k1), c = (a + k1 / 2.0) / k2;
    P_expected(axis, axis) = a;
    P_expected(axis, axis + 2) = P_expected(axis + 2, axis) = b;
    P_expected(axis + 2, axis + 2) = c;
  }
  const ObserverBound bound = CalcObserverBound(L, Eigen::Matrix4d::Identity(), 0.5, 0.2);
  REQUIRE((bound.P - P_expected).cwiseAbs().maxCoeff() < 1e-12);
  REQUIRE(bound.lyapunov_residual < 1e-12);
  // Eigenvalues of the 2x2 blocks by the quadratic formula.
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  for (int axis = 0; axis < 2; ++axis) {
    const Eigen::Matrix2d Pa = AxisBlock(P_expected, axis);
    const double tr = Pa.trace(), det = Pa.determinant();
    const double disc = std::sqrt(tr * tr / 4.0 - det);
    lo = std::min(lo, tr / 2.0 - disc);
    hi = std::max(hi, tr / 2.0 + disc);
  }
  REQUIRE(bound.lambda_min_P == Approx(lo).epsilon(1e-12));
  REQUIRE(bound.lambda_max_P == Approx(hi).epsilon(1e-12));
  REQUIRE(bound.lambda_min_Q == Approx(1.0));
  REQUIRE(bound.decrease_radius == Approx(2.0 * hi * 0.2 / 0.5));
  REQUIRE(bound.invariant_level == Approx(hi * bound.decrease_radius * bound.decrease_radius));
  REQUIRE(bound.ultimate_radius == Approx(bound.decrease_radius * std::sqrt(hi / lo)));
  // The observer designed for the thesis poles gives the same L (upper kind).
  const ObserverDesign design =
      PlaceObserverPoles(ObserverKind::kUpperCurrent, MakeDampedPoles(0.7, 0.7, 1.4));
  REQUIRE((design.L - L).cwiseAbs().maxCoeff() < 1e-15);
}

TEST_CASE("Observer: CalcObserverBound rejects non-Hurwitz L, Q not SPD and theta outside (0, 1)",
          "[core][estimation]") {
  using Catch::Matchers::Contains;
  const Eigen::Matrix4d L =
      PlaceObserverPoles(ObserverKind::kUpperCurrent, MakeDampedPoles(0.7, 0.7, 1.4)).L;
  const Eigen::Matrix4d I = Eigen::Matrix4d::Identity();
  const ObserverMatrices m = MakeObserverMatrices(ObserverKind::kUpperCurrent);
  REQUIRE_THROWS_WITH(CalcObserverBound(m.A, I, 0.5, 0.1),  // Ko = 0: eigenvalues at 0
                      Contains("observer_bound.L") && Contains("must be Hurwitz"));
  REQUIRE_THROWS_WITH(CalcObserverBound(-L, I, 0.5, 0.1), Contains("must be Hurwitz"));
  Eigen::Matrix4d Q_indefinite = I;
  Q_indefinite(3, 3) = -0.1;
  REQUIRE_THROWS_WITH(CalcObserverBound(L, Q_indefinite, 0.5, 0.1),
                      Contains("observer_bound.Q") && Contains("positive definite"));
  Eigen::Matrix4d Q_asym = I;
  Q_asym(0, 1) = 0.3;
  REQUIRE_THROWS_WITH(CalcObserverBound(L, Q_asym, 0.5, 0.1), Contains("symmetric"));
  REQUIRE_THROWS_WITH(CalcObserverBound(L, I, 0.0, 0.1),
                      Contains("observer_bound.theta = 0") && Contains("(0, 1)"));
  REQUIRE_THROWS_WITH(CalcObserverBound(L, I, 1.0, 0.1), Contains("observer_bound.theta = 1"));
  REQUIRE_THROWS_WITH(CalcObserverBound(L, I, std::nan(""), 0.1), Contains("theta = nan"));
  REQUIRE_THROWS_WITH(CalcObserverBound(L, I, 0.5, -1.0), Contains("observer_bound.b_norm = -1"));
  REQUIRE_NOTHROW(CalcObserverBound(L, 2.0 * I, 0.5, 0.0));
}

TEST_CASE("Observer: AutoDiff derivatives of CalcObserverDerivative match central differences",
          "[core][estimation]") {
  const Poles poles = MakeDampedPoles(0.7, 0.7, 1.4);
  for (const ObserverKind kind : kKinds) {
    ObserverGain Ko = PlaceObserverPoles(kind, poles).Ko;
    Ko(1, 0) = 0.3;  // a general (coupled) gain too
    Ko(2, 1) = -0.2;
    Eigen::VectorXd x0(8);
    x0 << 1.0, -2.0, 0.3, 0.1, 0.5, -0.7, 1.4, -1.1;  // x_hat, z, y
    auto f = [&](const Eigen::VectorXd& v) -> Eigen::VectorXd {
      const Vector4d x_hat = v.head<4>();
      return CalcObserverDerivative<double>(kind, Ko, x_hat, v.segment<2>(4), v.tail<2>());
    };
    const Eigen::MatrixXd numeric = testing::CentralDifferenceJacobian(f, x0);
    const auto ad = testing::MakeAutoDiffVariables(x0);
    const Eigen::Matrix<AutoDiffXd, 4, 1> x_hat = ad.head<4>();
    const Vector2<AutoDiffXd> z = ad.segment<2>(4), y = ad.tail<2>();
    const Eigen::Matrix<AutoDiffXd, Eigen::Dynamic, 1> out =
        CalcObserverDerivative<AutoDiffXd>(kind, Ko, x_hat, z, y);
    REQUIRE((testing::AutoDiffJacobian(out, 8) - numeric).cwiseAbs().maxCoeff() < 1e-8);
    for (int i = 0; i < 4; ++i) REQUIRE(out(i).value() == Approx(f(x0)(i)).margin(1e-15));
    // Constant (empty-derivative) z and y alongside variable x_hat.
    const auto ad4 = testing::MakeAutoDiffVariables(x0.head<4>());
    const Eigen::Matrix<AutoDiffXd, 4, 1> x_only = ad4;
    const Vector2<AutoDiffXd> z_const(AutoDiffXd(0.5), AutoDiffXd(-0.7));
    const Vector2<AutoDiffXd> y_const(AutoDiffXd(1.4), AutoDiffXd(-1.1));
    const Eigen::Matrix<AutoDiffXd, Eigen::Dynamic, 1> out4 =
        CalcObserverDerivative<AutoDiffXd>(kind, Ko, x_only, z_const, y_const);
    REQUIRE((testing::AutoDiffJacobian(out4, 4) - numeric.leftCols<4>()).cwiseAbs().maxCoeff() <
            1e-8);
  }
}

TEST_CASE("Observer: non-finite z or y skip the correction (y := C x_hat, z held) and are counted",
          "[core][estimation]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const ObserverDesign design =
      PlaceObserverPoles(ObserverKind::kUpperCurrent, MakeDampedPoles(0.7, 0.7, 1.4));
  DiscreteObserver observer(design, kStep);
  DiscreteObserver reference(design, kStep);
  Vector4d x0;
  x0 << 1.0, 2.0, 0.3, -0.2;
  observer.Reset(x0);
  reference.Reset(x0);
  const Vector2<double> z(0.4, 0.1);
  observer.Step(z, Vector2<double>(1.5, 2.5));
  reference.Step(z, Vector2<double>(1.5, 2.5));
  // NaN y: same as a step with y = C x_hat.
  const Vector2<double> y_pred = reference.state().head<2>();
  observer.Step(z, Vector2<double>(nan, 2.0));
  reference.Step(z, y_pred);
  REQUIRE((observer.state() - reference.state()).cwiseAbs().maxCoeff() == 0.0);
  REQUIRE(observer.skipped_updates() == 1);
  // Infinite z: the last finite z is held and the correction skipped.
  const Vector2<double> y_pred2 = reference.state().head<2>();
  observer.Step(Vector2<double>(std::numeric_limits<double>::infinity(), 0.0),
                Vector2<double>(9.0, 9.0));
  reference.Step(z, y_pred2);
  REQUIRE((observer.state() - reference.state()).cwiseAbs().maxCoeff() == 0.0);
  REQUIRE(observer.skipped_updates() == 2);
  REQUIRE(observer.state().allFinite());
  observer.Reset(x0);
  REQUIRE(observer.skipped_updates() == 0);
  REQUIRE_THROWS_WITH(observer.Reset(Vector4d::Constant(nan)),
                      Catch::Matchers::Contains("observer.initial_state"));
  REQUIRE_THROWS_WITH(DiscreteObserver(design, 0.0),
                      Catch::Matchers::Contains("observer.step = 0"));
  ObserverGain bad = design.Ko;
  bad(3, 1) = nan;
  REQUIRE_THROWS_WITH(
      DiscreteObserver(ObserverKind::kUpperCurrent, bad, kStep),
      Catch::Matchers::Contains("observer.Ko") && Catch::Matchers::Contains("finite"));
}

TEST_CASE("Observer: DiscreteObserver::Step allocates nothing", "[core][estimation][alloc]") {
  if (!testing::AllocationCountingAvailable()) {
    WARN("allocation counting is unavailable in this build (sanitizer); skipped");
    return;
  }
  const ObserverDesign design =
      PlaceObserverPoles(ObserverKind::kLowerDisturbance, MakeDampedPoles(0.7, 0.7, 1.4));
  DiscreteObserver observer(design, kStep);
  observer.Reset(Vector4d::Zero());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  double checksum = 0.0;
  testing::AllocationCounter counter;
  for (int k = 0; k < 1000; ++k) {
    const Vector2<double> y(k % 97 == 0 ? nan : 0.01 * k, 1.0);
    observer.Step(Vector2<double>(0.5, -0.1), y);
    checksum += observer.estimate()(0);
  }
  const long allocations = counter.count();
  REQUIRE(allocations == 0);
  REQUIRE(std::isfinite(checksum));
}

}  // namespace
}  // namespace shoal
