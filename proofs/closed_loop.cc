#include "proofs/closed_loop.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <exception>
#include <limits>
#include <thread>
#include <span>
#include <utility>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include "core/common/validate.h"
#include "core/control/closed_loop.h"
#include "proofs/branch_and_bound.h"
#include "proofs/interval/interval.h"
#include "proofs/interval/jet2.h"
#include "proofs/interval/matrix_bounds.h"
#include "proofs/obligation_helpers.h"

namespace shoal::proofs {

namespace {

using I = Interval;
using internal::ToBounds;
using Matrix6 = Eigen::Matrix<double, 6, 6>;
using J = Jet2<6>;
using JC = Jet2<6, 1>;  // a box's centre: value and gradient (the forms use no Hessian there)

constexpr int kDims = 6;
constexpr long kMaxBudget = 1000000000L;
constexpr double kMaxPeriod = 10.0;
// The hold bounds' box cover of a mode's set: bisections per path (at most 2^depth leaves).
constexpr int kHoldCoverDepth = 14;
// The most split-tree codes a certificate keeps (one byte each; S1 has 439 604).
constexpr std::size_t kMaxTreeCodes = std::size_t{8} << 20;

using internal::ModeKey;
using internal::SegmentKey;

void Validate(const ClosedLoopInputs& in) {
  ValidateOuterLoopGains(in.outer, "closed_loop");
  ValidateInnerLoopGains(in.inner, "closed_loop");
  ValidateMedusaParameters(in.model);
  if (in.thrusters.enabled) ValidateThrusterConfig(in.thrusters, "closed_loop.thrusters");
  RequirePositive("closed_loop.speed", in.speed);
  for (const auto& [name, bound] :
       {std::pair<const char*, double>{"closed_loop.bound.current", in.current},
        std::pair<const char*, double>{"closed_loop.bound.d_tilde", in.d_tilde}}) {
    if (!(std::isfinite(bound) && bound >= 0.0 && bound < in.speed)) {
      ThrowParameterError(name, FormatValue(bound),
                          "must be finite, >= 0 and below the speed (m/s)");
    }
  }
  if (in.modes.empty())
    ThrowParameterError("closed_loop.modes", "(none)", "must hold at least one mode");
  if (in.segments.empty())
    ThrowParameterError("closed_loop.segments", "(none)", "must hold at least one segment");
  for (std::size_t m = 0; m < in.modes.size(); ++m) {
    const ClosedLoopMode& mode = in.modes[m];
    RequireFinite("closed_loop." + ModeKey(m, "curvature"), mode.curvature);
    for (int i = 0; i < kDims; ++i) {
      RequireFinite("closed_loop." + ModeKey(m, "centre[" + std::to_string(i) + "]"),
                    mode.centre(i));
      RequirePositive(
          "closed_loop." + ModeKey(m, "U[" + std::to_string(i) + "][" + std::to_string(i) + "]"),
          mode.factor(i, i));
      for (int j = i + 1; j < kDims; ++j) {
        RequireFinite(
            "closed_loop." + ModeKey(m, "U[" + std::to_string(i) + "][" + std::to_string(j) + "]"),
            mode.factor(i, j));
      }
    }
    if (mode.levels.size() < 2) {
      ThrowParameterError("closed_loop." + ModeKey(m, "levels"),
                          std::to_string(mode.levels.size()) + " levels",
                          "must hold at least two (the inner and the invariant level)");
    }
    for (std::size_t j = 0; j < mode.levels.size(); ++j) {
      const std::string key = "closed_loop." + ModeKey(m, "level[" + std::to_string(j) + "]");
      RequirePositive(key, mode.levels[j]);
      if (j > 0 && !(mode.levels[j] > mode.levels[j - 1])) {
        ThrowParameterError(key, FormatValue(mode.levels[j]),
                            "must be above level[" + std::to_string(j - 1) +
                                "] = " + FormatValue(mode.levels[j - 1]) + " (increasing levels)");
      }
    }
    if (mode.rates.size() + 1 != mode.levels.size()) {
      ThrowParameterError("closed_loop." + ModeKey(m, "rates"),
                          std::to_string(mode.rates.size()) + " rates",
                          "must be one per band: " + std::to_string(mode.levels.size() - 1));
    }
    for (std::size_t j = 0; j < mode.rates.size(); ++j) {
      RequirePositive("closed_loop." + ModeKey(m, "rate[" + std::to_string(j) + "]"),
                      mode.rates[j]);
    }
  }
  for (std::size_t k = 0; k < in.segments.size(); ++k) {
    const ClosedLoopSegment& s = in.segments[k];
    if (s.mode < 0 || static_cast<std::size_t>(s.mode) >= in.modes.size()) {
      ThrowParameterError("closed_loop." + SegmentKey(k, "mode"), std::to_string(s.mode),
                          "must name a mode in [0, " + std::to_string(in.modes.size() - 1) + "]");
    }
    RequirePositive("closed_loop." + SegmentKey(k, "duration"), s.duration);
  }
  if (!(std::isfinite(in.period) && in.period >= 0.0 && in.period <= kMaxPeriod)) {
    ThrowParameterError(
        "closed_loop.period", FormatValue(in.period),
        "must be in [0, 10] s (0: the continuous loop; > 0: (4.11) sampled and held)");
  }
  if (in.period > 0.0) {
    for (std::size_t i = 0; i < 2; ++i) {
      RequirePositive("closed_loop.hold.command_rate_bound[" + std::to_string(i) + "]",
                      in.command_rate_bound[i]);
    }
    for (std::size_t i = 0; i < kDims; ++i) {
      RequirePositive("closed_loop.hold.state_rate_bound[" + std::to_string(i) + "]",
                      in.state_rate_bound[i]);
    }
  }
  if (in.threads < 1 || in.threads > 256)
    ThrowParameterError("closed_loop.threads", std::to_string(in.threads), "must be in [1, 256]");
  if (in.max_boxes < 1 || in.max_boxes > kMaxBudget) {
    ThrowParameterError("closed_loop.search.max_boxes", std::to_string(in.max_boxes),
                        "must be in [1, 1e9]");
  }
}

template <typename T>
OuterLoopController<T> Outer(const ClosedLoopInputs& in) {
  return OuterLoopController<T>(in.outer.template cast<T>());
}
template <typename T>
InnerLoopController<T> Inner(const ClosedLoopInputs& in) {
  return InnerLoopController<T>(in.model.template cast<T>(), in.inner.template cast<T>());
}

// The exogenous inputs of the field: the current's path-frame components c = R(chi)^T Vc and the
// estimate error d_tilde_B = R(psi)^T (d - d_hat), each anywhere in the box |.|_inf <= its bound
// (the box holds the disk of every direction, so c may rotate on an arc). In double (the planner,
// the tests' point functions) the nominal 0.
template <typename T>
Vector2<T> InputBox(double bound) {
  if constexpr (std::is_same_v<T, double>) {
    return Vector2<T>(0.0, 0.0);
  } else {
    return Vector2<T>(T(I(-bound, bound)), T(I(-bound, bound)));
  }
}

// The one formula of the certificate, g = V_dot + gamma V at z (V = |z|^2, z = U (x - centre)),
// with the field of CalcPathFramePhysicalRates at x. The branch and bound evaluates it on Jet2
// (x from its box variables below), the planner and the tests in double.
// With `hold` the inner law tracks the held command (CalcPathFrameHeldRates, the sampled loop).
template <typename T>
T Decrease(const ClosedLoopInputs& in, const ClosedLoopMode& mode, double gamma,
           const OuterLoopController<T>& outer, const InnerLoopController<T>& inner,
           const std::array<T, kDims>& z, const Vector6<T>& x, const Vector2<T>* hold = nullptr,
           const std::array<double, 4>* inputs = nullptr) {
  // The inputs' boxes, or (the tests' point function) given values in them.
  const Vector2<T> current =
      inputs == nullptr ? InputBox<T>(in.current) : Vector2<T>(T((*inputs)[0]), T((*inputs)[1]));
  const Vector2<T> d_tilde =
      inputs == nullptr ? InputBox<T>(in.d_tilde) : Vector2<T>(T((*inputs)[2]), T((*inputs)[3]));
  const Vector6<T> f = hold == nullptr
                           ? CalcPathFramePhysicalRates<T>(outer, inner, x, T(in.speed),
                                                           T(mode.curvature), current, d_tilde)
                           : CalcPathFrameHeldRates<T>(outer, inner, x, T(in.speed),
                                                       T(mode.curvature), current, d_tilde, *hold);
  // V_dot = 2 z^T U f = 2 w^T f with w = U^T z (w_j = sum_(i <= j) U_ij z_i). On the jets z is
  // linear in the box's variables, so w has no Hessian and its six products with f cost less
  // than forming U f (21 products of a constant with a full jet) and then z_i (U f)_i.
  T rate(0.0);
  T norm2(0.0);
  for (int j = 0; j < kDims; ++j) {
    T w(0.0);
    for (int i = 0; i <= j; ++i) w += T(mode.factor(i, j)) * z[static_cast<std::size_t>(i)];
    rate += w * f(j);
    norm2 += z[static_cast<std::size_t>(j)] * z[static_cast<std::size_t>(j)];
  }
  return T(rate * T(2.0)) + T(gamma) * norm2;
}

// The branch and bound's variables are y = [z_0 .. z_4, r]: the yaw rate itself is the last, so
// that the kink of |r| in the drag (3.13) and the inner law (4.22) is the exact plane r = 0 of
// the boxes. z_5 = U_55 (r - centre_5); x - centre = U^-1 z by back substitution.
template <typename T>
Vector6<T> StateFromY(const ClosedLoopMode& mode, const std::array<T, kDims>& y,
                      std::array<T, kDims>* z_out) {
  std::array<T, kDims>& z = *z_out;
  z = y;
  const T xi5 = y[5] - T(mode.centre(5));
  z[5] = T(mode.factor(5, 5)) * xi5;
  std::array<T, kDims> xi;
  xi[5] = xi5;
  for (int i = kDims - 2; i >= 0; --i) {
    T s = z[static_cast<std::size_t>(i)];
    for (int j = i + 1; j < kDims; ++j) s -= T(mode.factor(i, j)) * xi[static_cast<std::size_t>(j)];
    xi[static_cast<std::size_t>(i)] = s / T(mode.factor(i, i));
  }
  Vector6<T> x;
  for (int i = 0; i < kDims - 1; ++i) x(i) = T(mode.centre(i)) + xi[static_cast<std::size_t>(i)];
  x(5) = y[5];
  return x;
}

template <typename T>
T DecreaseOnBox(const ClosedLoopInputs& in, const ClosedLoopMode& mode, double gamma,
                const OuterLoopController<T>& outer, const InnerLoopController<T>& inner,
                const std::array<T, kDims>& y, const Vector2<T>* hold = nullptr,
                const std::array<double, 4>* inputs = nullptr) {
  std::array<T, kDims> z;
  const Vector6<T> x = StateFromY<T>(mode, y, &z);
  return Decrease<T>(in, mode, gamma, outer, inner, z, x, hold, inputs);
}

// The box cut to the ball |z|^2 <= level that holds the band: z_i^2 <= level - sum_(j != i)
// min z_j^2 (rounded outward). The points cut away are not admissible. False if nothing is left.
bool ShrinkToBall(const ClosedLoopMode& mode, double level, IntervalBox<kDims>* box) {
  std::array<I, kDims> z;
  for (std::size_t i = 0; i + 1 < kDims; ++i) z[i] = (*box)[i];
  z[5] = I(mode.factor(5, 5)) * ((*box)[5] - I(mode.centre(5)));
  std::array<double, kDims> least{};
  for (std::size_t i = 0; i < kDims; ++i)
    least[i] = z[i].lo() > 0.0 || z[i].hi() < 0.0 ? sqr(z[i]).lo() : 0.0;
  for (std::size_t i = 0; i < kDims; ++i) {
    I others(0.0);
    for (std::size_t j = 0; j < kDims; ++j) {
      if (j != i) others += I(least[j]);
    }
    const double room = (I(level) - I(others.lo())).hi();
    if (room < 0.0) return false;
    const double reach = sqrt(I(room)).hi();
    if (i + 1 < kDims) {
      const double lo = std::fmax((*box)[i].lo(), -reach);
      const double hi = std::fmin((*box)[i].hi(), reach);
      if (lo > hi) return false;
      (*box)[i] = I(lo, hi);
    } else {
      const I span = I(mode.centre(5)) + I(-reach, reach) / I(mode.factor(5, 5));
      const double lo = std::fmax((*box)[5].lo(), span.lo());
      const double hi = std::fmin((*box)[5].hi(), span.hi());
      if (lo > hi) return false;
      (*box)[5] = I(lo, hi);
    }
  }
  return true;
}

// The x-box of a y-box (back substitution on the interval scalar).
Vector6<I> StateBox(const ClosedLoopMode& mode, const IntervalBox<kDims>& y) {
  std::array<I, kDims> z;
  return StateFromY<I>(mode, y, &z);
}

// The curvatures of the modes the segments use, as one interval (a hold can straddle a switch).
I CurvatureHull(const ClosedLoopInputs& in) {
  I out(in.modes[static_cast<std::size_t>(in.segments.front().mode)].curvature);
  for (const ClosedLoopSegment& s : in.segments)
    out = I::Hull(out, I(in.modes[static_cast<std::size_t>(s.mode)].curvature));
  return out;
}

// (4.24) along the loop, d/dt [u_d, r_d] (CalcPathFrameCommandRate), over an x-box and a range of
// curvatures.
Vector2<I> CommandRate(const ClosedLoopInputs& in, const Vector6<I>& x, const I& curvature) {
  return CalcPathFrameCommandRate<I>(Outer<I>(in), x, I(in.speed), curvature,
                                     InputBox<I>(in.current), InputBox<I>(in.d_tilde));
}

// The hold offset o(t) = [u_d, r_d](x_k) - [u_d, r_d](x(t)) = -int_(t_k)^t c(x(s)) ds, c = d/dt
// [u_d, r_d] (4.24), tau = t - t_k in [0, period]. With c(x(s)) = c(x(t)) + Dc(xi) (x(s) - x(t))
// and |x_j(s) - x_j(t)| <= (t - s) state_rate_bound_j (obligation hold.state_rate):
//   o(t) = -tau c(x(t)) + R,  |R_i| <= period^2 / 2 sum_j max |dc_i/dx_j| state_rate_bound_j,
// the maximum over the x-box widened by period * state_rate_bound (any used curvature: a hold can
// straddle a switch). The search keeps c(x(t)) a function of the box's variables, so that the
// offset moves with the state; the remainder and tau are intervals.
struct HoldModel {
  I tau;                       // [0, period]
  std::array<I, 2> remainder;  // [-rho_i, rho_i]
};

template <typename T>
Vector2<T> CommandRateOf(const ClosedLoopInputs& in, const ClosedLoopMode& mode,
                         const OuterLoopController<T>& outer, const std::array<T, kDims>& y,
                         const T& curvature) {
  std::array<T, kDims> z;
  const Vector6<T> x = StateFromY<T>(mode, y, &z);
  return CalcPathFrameCommandRate<T>(outer, x, T(in.speed), curvature, InputBox<T>(in.current),
                                     InputBox<T>(in.d_tilde));
}

HoldModel MakeHoldModel(const ClosedLoopInputs& in, const ClosedLoopMode& mode,
                        const IntervalBox<kDims>& y) {
  const Vector6<I> x = StateBox(mode, y);
  const I h(in.period);
  Vector6<J> wide;
  for (int j = 0; j < kDims; ++j) {
    const double reach = (h * I(in.state_rate_bound[static_cast<std::size_t>(j)])).hi();
    wide(j) = J::Variable(x(j) + I(-reach, reach), j);
  }
  const Vector2<J> c =
      CalcPathFrameCommandRate<J>(Outer<J>(in), wide, J(in.speed), J(CurvatureHull(in)),
                                  InputBox<J>(in.current), InputBox<J>(in.d_tilde));
  HoldModel out{I(0.0, in.period), {}};
  for (int i = 0; i < 2; ++i) {
    I s(0.0);
    for (std::size_t j = 0; j < kDims; ++j) {
      s += abs(c(i).g[j]) * I(in.state_rate_bound[j]);  // [0, inf] where the jet is unbounded
    }
    const double rho = (h * h * s * 0.5).hi();
    out.remainder[static_cast<std::size_t>(i)] = I(-rho, rho);
  }
  return out;
}

// The offset's enclosure over a box (naive in the box: for the tests and the point checks).
Vector2<I> HoldOffset(const ClosedLoopInputs& in, const ClosedLoopMode& mode,
                      const IntervalBox<kDims>& y) {
  const HoldModel model = MakeHoldModel(in, mode, y);
  std::array<I, kDims> yy;
  for (std::size_t d = 0; d < kDims; ++d) yy[d] = y[d];
  const Vector2<I> c = CommandRateOf<I>(in, mode, Outer<I>(in), yy, CurvatureHull(in));
  return Vector2<I>(-(model.tau * c(0)) + model.remainder[0],
                    -(model.tau * c(1)) + model.remainder[1]);
}

// The hull of f over a box cover of {V_m <= level} (each leaf cut to the ball, in x).
template <typename F>
void CoverSet(const ClosedLoopMode& mode, double level, const F& visit) {
  const double rho = sqrt(I(level)).hi();
  IntervalBox<kDims> root;
  for (int i = 0; i < kDims - 1; ++i) root[static_cast<std::size_t>(i)] = I(-rho, rho);
  root[5] = I(mode.centre(5)) + I(-rho, rho) / I(mode.factor(5, 5));
  std::array<double, kDims> range{};
  for (std::size_t d = 0; d < kDims; ++d) range[d] = root[d].width();
  std::vector<std::pair<IntervalBox<kDims>, int>> stack{{root, 0}};
  while (!stack.empty()) {
    auto [box, depth] = stack.back();
    stack.pop_back();
    if (!ShrinkToBall(mode, level, &box)) continue;
    if (depth == kHoldCoverDepth) {
      visit(StateBox(mode, box));
      continue;
    }
    std::size_t widest = 0;
    for (std::size_t d = 1; d < kDims; ++d) {
      if (box[d].width() / range[d] > box[widest].width() / range[widest]) widest = d;
    }
    const double mid = box[widest].mid();
    IntervalBox<kDims> low = box;
    IntervalBox<kDims> high = box;
    low[widest] = I(box[widest].lo(), mid);
    high[widest] = I(mid, box[widest].hi());
    stack.push_back({low, depth + 1});
    stack.push_back({high, depth + 1});
  }
}

ClosedLoopHoldRates HoldRates(const ClosedLoopInputs& in) {
  const bool sampled = in.period > 0.0;
  std::vector<bool> used(in.modes.size(), false);
  for (const ClosedLoopSegment& s : in.segments) used[static_cast<std::size_t>(s.mode)] = true;
  const I curvature = CurvatureHull(in);
  const OuterLoopController<I> outer = Outer<I>(in);
  const InnerLoopController<I> inner = Inner<I>(in);
  const I h(in.period);
  const Vector2<I> offset(h * I(-in.command_rate_bound[0], in.command_rate_bound[0]),
                          h * I(-in.command_rate_bound[1], in.command_rate_bound[1]));
  const Vector2<I> zero(I(0.0), I(0.0));
  const Vector2<I> current = InputBox<I>(in.current);
  const Vector2<I> d_tilde = InputBox<I>(in.d_tilde);
  ClosedLoopHoldRates out;
  const auto most = [](double* m, const I& x) {
    *m = std::fmax(*m, std::fmax(std::abs(x.lo()), std::abs(x.hi())));
  };
  double force_lo = INFINITY;
  double force_hi = -INFINITY;
  for (std::size_t m = 0; m < in.modes.size(); ++m) {
    if (!used[m]) continue;
    const ClosedLoopMode& mode = in.modes[m];
    CoverSet(mode, mode.level(), [&](const Vector6<I>& x) {
      if (sampled) {
        const Vector2<I> rate = CommandRate(in, x, curvature);
        for (std::size_t i = 0; i < 2; ++i) most(&out.command[i], rate(static_cast<int>(i)));
        const Vector6<I> f = CalcPathFrameHeldRates<I>(outer, inner, x, I(in.speed),
                                                       I(mode.curvature), current, d_tilde, offset);
        for (std::size_t i = 0; i < kDims; ++i) most(&out.state[i], f(static_cast<int>(i)));
      }
      // (4.22)'s tau on the command the inner law tracks (the held one when sampled), and the
      // thrusters' forces for it (Sec. 3.5).
      const Vector2<I> command = CalcPathFrameCommand<I>(outer, x, I(in.speed), current, d_tilde) +
                                 (sampled ? offset : zero);
      const Vector2<I> tau =
          inner.CalcControl(Vector3<I>(x(2), x(3), x(5)), command(0), command(1));
      const Vector2<I> forces = CalcThrusterForces(tau, in.thrusters.arm);
      for (int i = 0; i < 2; ++i) {
        force_lo = std::fmin(force_lo, forces(i).lo());
        force_hi = std::fmax(force_hi, forces(i).hi());
      }
    });
  }
  out.force = {force_lo, force_hi};
  return out;
}

// max |u - u_d(x)| and |r - r_d(x)| over {V_m <= level}: the inner-loop errors (4.12) against
// the command (4.11) at the state (CalcPathFrameCommand, the exogenous inputs in their boxes),
// enclosed on the box cover of the set (naive in each leaf).
std::array<I, 2> InnerLoopErrors(const ClosedLoopInputs& in, const ClosedLoopMode& mode,
                                 double level) {
  const OuterLoopController<I> outer = Outer<I>(in);
  const Vector2<I> current = InputBox<I>(in.current);
  const Vector2<I> d_tilde = InputBox<I>(in.d_tilde);
  std::array<I, 2> out{I(0.0), I(0.0)};
  CoverSet(mode, level, [&](const Vector6<I>& x) {
    const Vector2<I> command = CalcPathFrameCommand<I>(outer, x, I(in.speed), current, d_tilde);
    out[0] = I::Hull(out[0], abs(x(2) - command(0)));
    out[1] = I::Hull(out[1], abs(x(5) - command(1)));
  });
  return out;
}

// Is -Q positive definite? An interval Cholesky of the exact matrix: success proves it.
bool NegativeDefinite(const Matrix6& Q) {
  std::array<std::array<I, kDims>, kDims> L{};
  for (int j = 0; j < kDims; ++j) {
    I s(-Q(j, j));
    for (int k = 0; k < j; ++k) s -= sqr(L[j][k]);
    if (!(s.lo() > 0.0)) return false;
    L[j][j] = sqrt(s);
    for (int i = j + 1; i < kDims; ++i) {
      I t(-Q(i, j));
      for (int k = 0; k < j; ++k) t -= L[i][k] * L[j][k];
      L[i][j] = t / L[j][j];
    }
  }
  return true;
}

// An upper bound of a + b.d + 1/2 d^T Q d over |d_i| <= r_i (Q negative definite, b enclosed):
// the tangent plane of the concave function at an approximate maximiser d0 (coordinate ascent in
// double) bounds it from above everywhere, and is maximised at the box's corners.
double ConcaveMax(const I& a, const std::array<I, kDims>& b, const Matrix6& Q,
                  const std::array<double, kDims>& r) {
  if (!a.IsFinite() || std::any_of(b.begin(), b.end(), [](const I& x) { return !x.IsFinite(); }))
    return INFINITY;
  std::array<double, kDims> d0{};
  for (int sweep = 0; sweep < 30; ++sweep) {
    for (int i = 0; i < kDims; ++i) {
      double s = b[static_cast<std::size_t>(i)].mid();
      for (int j = 0; j < kDims; ++j) {
        if (j != i) s += Q(i, j) * d0[static_cast<std::size_t>(j)];
      }
      d0[static_cast<std::size_t>(i)] =
          std::clamp(-s / Q(i, i), -r[static_cast<std::size_t>(i)], r[static_cast<std::size_t>(i)]);
    }
  }
  I q = a;
  std::array<I, kDims> slope;
  for (int i = 0; i < kDims; ++i) {
    I qd(0.0);
    for (int j = 0; j < kDims; ++j) qd += I(Q(i, j)) * I(d0[static_cast<std::size_t>(j)]);
    const auto ui = static_cast<std::size_t>(i);
    q += b[ui] * I(d0[ui]) + qd * I(d0[ui]) * 0.5;
    slope[ui] = b[ui] + qd;
  }
  for (std::size_t i = 0; i < kDims; ++i) {
    const I low = slope[i] * (I(-r[i]) - I(d0[i]));
    const I high = slope[i] * (I(r[i]) - I(d0[i]));
    const double most = std::fmax(low.hi(), high.hi());
    if (!std::isfinite(most)) return INFINITY;
    q += I(most);
  }
  return q.hi();
}

// An upper bound of 1/2 d^T E d over |d_i| <= r_i, E an interval symmetric matrix (packed).
double QuadraticMax(const std::array<I, J::kHessian>& E, const std::array<double, kDims>& r) {
  I s(0.0);
  for (int i = 0; i < kDims; ++i) {
    for (int j = i; j < kDims; ++j) {
      const I& e = E[static_cast<std::size_t>(HessianIndex(kDims, i, j))];
      const I ri(r[static_cast<std::size_t>(i)]);
      const I rj(r[static_cast<std::size_t>(j)]);
      const double size =
          i == j ? std::fmax(e.hi(), 0.0) : std::fmax(std::abs(e.lo()), std::abs(e.hi()));
      if (!std::isfinite(size)) return INFINITY;
      s += i == j ? I(size) * ri * ri * 0.5 : I(size) * ri * rj;
    }
  }
  return s.hi();
}

// The enclosure of g over a box on which every |.| of the field is smooth or enumerated
// (EncloseOverAbsBranches): [naive lower bound, the least of three upper bounds]. With c the
// box's centre and d = y - c, g(y) = g(c) + grad g(c).d + 1/2 d^T H d with H in the Hessian's
// enclosure over the box (Taylor with the integral remainder, for each choice of branch at the
// abs sites that straddle 0 on the box: EncloseOverAbsBranches, jet2.h):
// - the centred form g(c) + grad g(X).d;
// - the second-order form g(c) + grad g(c).d + max 1/2 d^T H(X) d;
// - the concave form: Q = the midpoint of H(X) with its eigenvalues clipped below 0, proved
//   negative definite, and ConcaveMax(g(c), grad g(c), Q) + max 1/2 d^T (H(X) - Q) d.
struct BandEnclosure {
  const ClosedLoopInputs& in;
  const ClosedLoopMode& mode;
  double gamma;
  double level_hi;
  OuterLoopController<J> outer;
  InnerLoopController<J> inner;
  OuterLoopController<JC> outer_c;
  InnerLoopController<JC> inner_c;
  /// Per dimension, r_i (|dg/dy_i(c)| + 1/2 sum_j |H_ij| r_j) of the last box (not a point):
  /// the split rule bisects the largest term of the second-order form.
  mutable std::array<double, kDims> contribution{};

  // The box's variables, and those of its centre.
  static void Variables(const IntervalBox<kDims>& box, std::array<J, kDims>* over_box,
                        std::array<JC, kDims>* at_centre, std::array<double, kDims>* r) {
    for (std::size_t d = 0; d < kDims; ++d) {
      (*over_box)[d] = J::Variable(box[d], static_cast<int>(d));
      const double c = box[d].mid();
      (*at_centre)[d] = JC::Variable(I(c), static_cast<int>(d));
      (*r)[d] = std::fmax((I(box[d].hi()) - I(c)).hi(), (I(c) - I(box[d].lo())).hi());
    }
  }

  // The sampled loop: the held command's offset -tau c(y) + R over the box and at its centre, c
  // (4.24) on the same variables as the field (no abs site: computed once for every branch).
  struct Offsets {
    Vector2<J> over_box;
    Vector2<JC> at_centre;
  };
  // -tau c(y) + R on the scalar T (the box's jets, or its centre's).
  template <typename T>
  static Vector2<T> HeldOffset(const ClosedLoopInputs& in, const ClosedLoopMode& mode,
                               const OuterLoopController<T>& outer, const std::array<T, kDims>& y,
                               const HoldModel& hold) {
    const Vector2<T> c = CommandRateOf<T>(in, mode, outer, y, T(CurvatureHull(in)));
    Vector2<T> out;
    for (int i = 0; i < 2; ++i)
      out(i) = T(-hold.tau) * c(i) + T(hold.remainder[static_cast<std::size_t>(i)]);
    return out;
  }
  Offsets HeldOffsets(const IntervalBox<kDims>& box, const HoldModel& hold) const {
    std::array<J, kDims> over_box;
    std::array<JC, kDims> at_centre;
    std::array<double, kDims> r{};
    Variables(box, &over_box, &at_centre, &r);
    return {HeldOffset<J>(in, mode, outer, over_box, hold),
            HeldOffset<JC>(in, mode, outer_c, at_centre, hold)};
  }

  I Smooth(const IntervalBox<kDims>& box, const Offsets* offsets) const {
    std::array<J, kDims> over_box;
    std::array<JC, kDims> at_centre;
    std::array<double, kDims> r{};
    Variables(box, &over_box, &at_centre, &r);
    // The same abs sites, so the same branches, for the box and its centre (abs_branches.h). The
    // centre needs g(c) and grad g(c) only: the first-order Jet2, with the same sparsity.
    CurrentAbsBranches().site = 0;
    const J gb = DecreaseOnBox<J>(in, mode, gamma, outer, inner, over_box,
                                  offsets != nullptr ? &offsets->over_box : nullptr);
    CurrentAbsBranches().site = 0;
    const JC gc = DecreaseOnBox<JC>(in, mode, gamma, outer_c, inner_c, at_centre,
                                    offsets != nullptr ? &offsets->at_centre : nullptr);
    double upper = gb.v.hi();
    I centred = gc.v;
    I taylor = gc.v;
    for (std::size_t d = 0; d < kDims; ++d) {
      centred += gb.g[d] * I(-r[d], r[d]);
      taylor += gc.g[d] * I(-r[d], r[d]);
    }
    upper = std::fmin(upper, centred.hi());
    const double quadratic = QuadraticMax(gb.h, r);
    if (std::isfinite(taylor.hi()) && std::isfinite(quadratic))
      upper = std::fmin(upper, (I(taylor.hi()) + I(quadratic)).hi());
    if (std::any_of(r.begin(), r.end(), [](double x) { return x > 0.0; })) {
      for (int i = 0; i < kDims; ++i) {
        double curvature = 0.0;
        for (int j = 0; j < kDims; ++j) {
          const I& e = gb.h[static_cast<std::size_t>(HessianIndex(kDims, i, j))];
          curvature +=
              std::fmax(std::abs(e.lo()), std::abs(e.hi())) * r[static_cast<std::size_t>(j)];
        }
        const I& gi = gc.g[static_cast<std::size_t>(i)];
        const double term = r[static_cast<std::size_t>(i)] *
                            (std::fmax(std::abs(gi.lo()), std::abs(gi.hi())) + 0.5 * curvature);
        contribution[static_cast<std::size_t>(i)] =
            std::isfinite(term) ? std::fmax(contribution[static_cast<std::size_t>(i)], term)
                                : INFINITY;
      }
    }
    // Q's Hessian is the midpoint of the box's enclosure H(X): any symmetric Q keeps the form
    // sound (the rest, H(X) - Q, is bounded below), and the midpoint makes the rest smallest.
    Matrix6 H;
    for (int i = 0; i < kDims; ++i) {
      for (int j = i; j < kDims; ++j)
        H(i, j) = H(j, i) = gb.h[static_cast<std::size_t>(HessianIndex(kDims, i, j))].mid();
    }
    if (H.allFinite()) {
      const Eigen::SelfAdjointEigenSolver<Matrix6> eig(H);
      Eigen::Matrix<double, kDims, 1> lambda = eig.eigenvalues();
      const double largest = lambda.cwiseAbs().maxCoeff();
      for (int i = 0; i < kDims; ++i) lambda(i) = std::fmin(lambda(i), -1e-3 * largest);
      Matrix6 Q = eig.eigenvectors() * lambda.asDiagonal() * eig.eigenvectors().transpose();
      Q = 0.5 * (Q + Q.transpose());
      if (largest > 0.0 && NegativeDefinite(Q)) {
        std::array<I, J::kHessian> E;
        for (int i = 0; i < kDims; ++i) {
          for (int j = i; j < kDims; ++j) {
            const auto k = static_cast<std::size_t>(HessianIndex(kDims, i, j));
            E[k] = gb.h[k] - I(Q(i, j));
          }
        }
        const double concave = ConcaveMax(gc.v, gc.g, Q, r);
        const double rest = QuadraticMax(E, r);
        if (std::isfinite(concave) && std::isfinite(rest))
          upper = std::fmin(upper, (I(concave) + I(rest)).hi());
      }
    }
    const double lower = gb.v.lo();
    return I(std::fmin(lower, upper), upper);
  }

  // g's enclosure at a point: every form of Smooth collapses there (r = 0) to the value part of
  // the jets, which is computed with the same operations, so the same bits, on constant
  // first-order jets (their masks empty: no derivative work). A point's state is a thin interval
  // (back substitution), so an abs argument near 0 can still straddle it: the branches are
  // enumerated as for a box.
  I PointValue(const IntervalBox<kDims>& point, const HoldModel* hold) const {
    std::array<JC, kDims> y;
    for (std::size_t d = 0; d < kDims; ++d) y[d] = JC(point[d]);
    Vector2<JC> offset;
    if (hold != nullptr) offset = HeldOffset<JC>(in, mode, outer_c, y, *hold);
    return EncloseOverAbsBranches(
        [&] {
          CurrentAbsBranches().site = 0;
          return DecreaseOnBox<JC>(in, mode, gamma, outer_c, inner_c, y,
                                   hold != nullptr ? &offset : nullptr)
              .v;
        },
        [](const I& a, const I& b) { return I::Hull(a, b); });
  }

  I Enclose(const IntervalBox<kDims>& whole) const {
    IntervalBox<kDims> box = whole;
    if (!ShrinkToBall(mode, level_hi, &box))
      return I(-1.0);  // no admissible point: nothing to prove
    // The sampled loop: the hold's remainder over the whole box (before the r = 0 split).
    HoldModel model;
    const HoldModel* hold = nullptr;
    if (in.period > 0.0) {
      model = MakeHoldModel(in, mode, box);
      hold = &model;
    }
    // A point (the search's centre test) keeps the box's contributions for its split.
    if (std::none_of(whole.begin(), whole.end(), [](const I& x) { return x.width() > 0.0; }))
      return PointValue(box, hold);
    for (double& c : contribution) c = 0.0;
    const auto once = [&](const IntervalBox<kDims>& b) {
      Offsets offsets;
      if (hold != nullptr) offsets = HeldOffsets(b, *hold);
      const Offsets* held = hold != nullptr ? &offsets : nullptr;
      return EncloseOverAbsBranches([&] { return Smooth(b, held); },
                                    [](const I& a, const I& c) { return I::Hull(a, c); });
    };
    // Split at the exact plane r = 0 (the kink of |r|): each piece has |r| smooth.
    if (box[5].lo() < 0.0 && box[5].hi() > 0.0) {
      IntervalBox<kDims> low = box;
      IntervalBox<kDims> high = box;
      low[5] = I(box[5].lo(), 0.0);
      high[5] = I(0.0, box[5].hi());
      return I::Hull(once(low), once(high));
    }
    return once(box);
  }
};

// |z|^2 over a box of y (z_5 = U_55 (r - centre_5)).
I NormSquared(const ClosedLoopMode& mode, const IntervalBox<kDims>& y) {
  I s(0.0);
  for (int i = 0; i < kDims - 1; ++i) s += sqr(y[static_cast<std::size_t>(i)]);
  return s + sqr(I(mode.factor(5, 5)) * (y[5] - I(mode.centre(5))));
}

// The band's search, and its split tree when the continuous loop's band passed (`tree`, else
// left empty): the independent checker's hint (SplitTree, proofs/certificate.h).
Obligation ProveBand(const ClosedLoopInputs& in, std::size_t m, std::size_t band, SplitTree* tree) {
  const ClosedLoopMode& mode = in.modes[m];
  const double gamma = mode.rates[band];
  const I lo_level(mode.levels[band]);
  const I hi_level(mode.levels[band + 1]);
  const double rho = sqrt(hi_level).hi();
  IntervalBox<kDims> root;
  for (int i = 0; i < kDims - 1; ++i) root[static_cast<std::size_t>(i)] = I(-rho, rho);
  root[5] = I(mode.centre(5)) + I(-rho, rho) / I(mode.factor(5, 5));
  std::array<double, kDims> range{};
  for (std::size_t d = 0; d < kDims; ++d) range[d] = root[d].width();
  const BandEnclosure enclosure{in,           mode,         gamma,         hi_level.hi(),
                                Outer<J>(in), Inner<J>(in), Outer<JC>(in), Inner<JC>(in)};
  const auto enclose = [&](const IntervalBox<kDims>& box) { return enclosure.Enclose(box); };
  const auto split = [&](const IntervalBox<kDims>& box, std::size_t widest) {
    std::size_t best = widest;
    double most = 0.0;
    for (std::size_t d = 0; d < kDims; ++d) {
      if (box[d].width() > 0.0 && enclosure.contribution[d] > most) {
        most = enclosure.contribution[d];
        best = d;
      }
    }
    return best;
  };
  const auto admissible = [&](const IntervalBox<kDims>& box) {
    const I s = NormSquared(mode, box);
    if (s.lo() > hi_level.hi() || s.hi() < lo_level.lo()) return Admissibility::kOutside;
    return s.lo() >= lo_level.hi() && s.hi() <= hi_level.lo() ? Admissibility::kInside
                                                              : Admissibility::kPartly;
  };
  std::string codes;
  const bool keep = in.period == 0.0;  // the sampled bands' hold is not checked independently
  const SearchOutcome<kDims> result =
      SearchNegative<kDims>({root}, range, in.max_boxes, enclose, admissible, split, nullptr, {},
                            keep ? &codes : nullptr);
  Obligation o{
      ModeKey(m, "band[" + std::to_string(band) + "].decrease_bnb"),
      "V_dot + rate[" + std::to_string(band) + "] V < 0 on level[" + std::to_string(band) +
          "] <= V <= level[" + std::to_string(band + 1) + "] of mode " + std::to_string(m) +
          " (kappa = " + FormatValue(mode.curvature) +
          "): V = |U (x - centre)|^2, V_dot from the core's CalcPathFramePhysicalRates ((4.7), "
          "(4.11), (4.22), "
          "(3.13)) on the second-order interval jet, Taylor forms with a concave quadratic bound" +
          std::string(
              in.period > 0.0
                  ? "; (4.11) held since the last sample: the inner law tracks the command at "
                    "the state plus the offset -tau (4.24) + R, tau in [0, period], |R_i| <= "
                    "period^2 / 2 sum_j max |d(4.24)_i/dx_j| hold.state_rate_bound[j] on the "
                    "x-box widened by period * hold.state_rate_bound"
                  : ""),
      {mode.levels[band], mode.levels[band + 1]},
      {0.0, 0.0},
      Verdict::kInconclusive,
      ""};
  internal::RecordSearch(&o, result.counterexample, result.undecided, result.worst,
                         result.evaluated, in.max_boxes);
  if (keep && o.verdict == Verdict::kPassed) {
    tree->obligation = o.name;
    tree->dims = {"z_0", "z_1", "z_2", "z_3", "z_4", "r"};
    for (const I& x : root) tree->root.push_back(ToBounds(x));
    tree->codes = std::move(codes);
  }
  if (result.counterexample) {
    std::string where;
    for (std::size_t d = 0; d < kDims; ++d)
      where += (d ? ", " : "") + internal::Show(ToBounds(result.witness[d]));
    o.detail = "V_dot + gamma V >= " + FormatValue(result.worst) + " at (z_0..z_4, r) = (" + where +
               "), x = centre + U^-1 z, z_5 = U_55 (r - centre_5)";
  }
  return o;
}

// U^-1 of an upper-triangular U, enclosed (back substitution on the columns of I).
std::array<std::array<I, kDims>, kDims> InverseFactor(const Matrix6& U) {
  return InverseUpperTriangular<kDims>(U);
}

// max |x_i - centre_i| over {V <= level}: |row_i(U^-1)| sqrt(level), enclosed.
std::array<I, kDims> HalfExtents(const ClosedLoopMode& mode, double level) {
  const auto inv = InverseFactor(mode.factor);
  const I root = sqrt(I(level));
  std::array<I, kDims> out;
  for (std::size_t i = 0; i < kDims; ++i) out[i] = Norm(inv[i]) * root;
  return out;
}
// max |e' + (offset, 0)| over {V <= level}. On the set x = centre + U^-1 w with |w|^2 <= level,
// so e' + (offset, 0) = centre_e' + (offset, 0) + B w with B the rows 0, 1 of U^-1, and the max
// is at most |centre_e' + (offset, 0)| + sigma sqrt(level), sigma = |B|_2. sigma^2 is the
// largest eigenvalue of the 2 x 2 G = B B^T = [a b; b d], (a + d)/2 + sqrt(((a - d)/2)^2 + b^2),
// enclosed from G's enclosure; the Frobenius norm sqrt(a + d) >= sigma bounds it too, and the
// smaller upper end is kept. With offset = 0 the bound on |e'|, with offset = delta on |e|
// (e = e' + (delta, 0), (4.6)).
I PlanarExtent(const ClosedLoopMode& mode, double level, double offset) {
  const auto inv = InverseFactor(mode.factor);
  I a(0.0);
  I b(0.0);
  I d(0.0);
  for (std::size_t j = 0; j < kDims; ++j) {
    a += sqr(inv[0][j]);
    b += inv[0][j] * inv[1][j];
    d += sqr(inv[1][j]);
  }
  const I half_sum = (a + d) / I(2.0);
  const I half_difference = (a - d) / I(2.0);
  const I spectral = sqrt(half_sum + sqrt(sqr(half_difference) + sqr(b)));
  const I frobenius = sqrt(a + d);
  const I sigma(0.0, std::fmin(spectral.hi(), frobenius.hi()));
  return sqrt(sqr(I(mode.centre(0)) + I(offset)) + sqr(I(mode.centre(1)))) + sigma * sqrt(I(level));
}

// The entry time of mode m: sum_j ln(c_(j+1) / c_j) / gamma_j, enclosed.
I EntryTime(const ClosedLoopMode& mode) {
  I out(0.0);
  for (std::size_t j = 0; j < mode.rates.size(); ++j)
    out += log(I(mode.levels[j + 1]) / I(mode.levels[j])) / I(mode.rates[j]);
  return out;
}

// Segment k's switch into k+1: the dwell (the entry time of its mode fits in the segment) and the
// entry ({V_m <= level[0]} inside {V_n <= level[L]}).
void ProveSwitch(const ClosedLoopInputs& in, std::size_t k, Certificate* cert) {
  const ClosedLoopMode& from = in.modes[static_cast<std::size_t>(in.segments[k].mode)];
  const ClosedLoopMode& to = in.modes[static_cast<std::size_t>(in.segments[k + 1].mode)];
  const I entry_time = EntryTime(from);
  const I dwell_margin = I(in.segments[k].duration) - entry_time;
  cert->obligations.push_back(
      {SegmentKey(k, "dwell"),
       "the entry time sum_j ln(level[j+1] / level[j]) / rate[j] of segment " + std::to_string(k) +
           "'s mode <= its duration: the state reaches the inner set before the switch",
       ToBounds(entry_time), ToBounds(dwell_margin), internal::Decide(dwell_margin), ""});
  // sqrt(V_n(x)) <= |U_n U_m^-1|_2 sqrt(level[0]_m) + |U_n (centre_m - centre_n)| for V_m(x) <=
  // level[0]_m.
  const auto inv = InverseFactor(from.factor);
  std::array<std::array<I, kDims>, kDims> M{};
  I shift2(0.0);
  for (int i = 0; i < kDims; ++i) {
    I shift_i(0.0);
    for (int j = i; j < kDims; ++j)
      shift_i += I(to.factor(i, j)) * (I(from.centre(j)) - I(to.centre(j)));
    shift2 += sqr(shift_i);
    for (int c = 0; c < kDims; ++c) {
      I entry(0.0);
      for (int j = i; j < kDims; ++j)
        entry += I(to.factor(i, j)) * inv[static_cast<std::size_t>(j)][static_cast<std::size_t>(c)];
      M[static_cast<std::size_t>(i)][static_cast<std::size_t>(c)] = entry;
    }
  }
  const double gain = SpectralNormBound(M);
  // Without a proved norm bound the entry is undecided (an inconclusive obligation, not an error).
  const I unknown(-std::numeric_limits<double>::max(), std::numeric_limits<double>::max());
  const I reach =
      std::isfinite(gain) ? I(gain) * sqrt(I(from.level_inner())) + sqrt(shift2) : unknown;
  const I entry_margin = std::isfinite(gain) ? sqrt(I(to.level())) - reach : unknown;
  cert->obligations.push_back(
      {SegmentKey(k, "entry"),
       "{V <= level[0]} of segment " + std::to_string(k) +
           "'s mode lies in {V <= level[L]} of segment " + std::to_string(k + 1) +
           "'s mode: |U_n U_m^-1|_2 sqrt(level[0]_m) + |U_n (centre_m - "
           "centre_n)| <= sqrt(level[L]_n) (the norm bounded by an interval Cholesky)",
       ToBounds(reach), ToBounds(entry_margin), internal::Decide(entry_margin), ""});
}

}  // namespace

std::map<std::string, Bounds> ToInputMap(const ClosedLoopInputs& in) {
  auto point = [](double x) { return Bounds{x, x}; };
  std::map<std::string, Bounds> out = {
      {"K.k11", point(in.outer.K(0, 0))},
      {"K.k12", point(in.outer.K(0, 1))},
      {"K.k22", point(in.outer.K(1, 1))},
      {"n", point(in.outer.n)},
      {"delta", point(in.outer.delta)},
      {"Kd.k_u", point(in.inner.k_u)},
      {"Kd.k_r", point(in.inner.k_r)},
      {"speed", point(in.speed)},
      {"bound.current", point(in.current)},
      {"bound.d_tilde", point(in.d_tilde)},
      {"search.max_boxes", point(static_cast<double>(in.max_boxes))}};
  internal::AddModelInputs(in.model, &out);
  if (in.thrusters.enabled) {
    out["thrusters.arm"] = point(in.thrusters.arm);
    out["thrusters.max_forward"] = point(in.thrusters.max_forward);
    out["thrusters.max_reverse"] = point(in.thrusters.max_reverse);
  }
  if (in.period > 0.0) {
    out["period"] = point(in.period);
    for (std::size_t i = 0; i < 2; ++i)
      out["hold.command_rate_bound[" + std::to_string(i) + "]"] = point(in.command_rate_bound[i]);
    for (std::size_t i = 0; i < kDims; ++i)
      out["hold.state_rate_bound[" + std::to_string(i) + "]"] = point(in.state_rate_bound[i]);
  }
  for (std::size_t k = 0; k < in.modes.size(); ++k) {
    const ClosedLoopMode& mode = in.modes[k];
    out[ModeKey(k, "curvature")] = point(mode.curvature);
    for (std::size_t j = 0; j < mode.levels.size(); ++j)
      out[ModeKey(k, "level[" + std::to_string(j) + "]")] = point(mode.levels[j]);
    for (std::size_t j = 0; j < mode.rates.size(); ++j)
      out[ModeKey(k, "rate[" + std::to_string(j) + "]")] = point(mode.rates[j]);
    internal::AddModeShape(k, mode.centre, mode.factor, &out);
  }
  internal::AddSegments(in.segments, &out);
  return out;
}

ClosedLoopInputs ClosedLoopInputsFromCertificate(const Certificate& c, const std::string& source) {
  const internal::InputReader reader(c, source);
  const auto get = [&](const std::string& key) { return reader.Point(key); };
  const auto integer = [&](const std::string& key, double lo, double hi) {
    return reader.Integer(key, lo, hi);
  };
  ClosedLoopInputs in;
  in.outer.K << get("K.k11"), get("K.k12"), get("K.k12"), get("K.k22");
  in.outer.n = get("n");
  in.outer.delta = get("delta");
  in.inner.k_u = get("Kd.k_u");
  in.inner.k_r = get("Kd.k_r");
  in.model = internal::ReadModelInputs(get);
  in.speed = get("speed");
  in.current = get("bound.current");
  in.d_tilde = get("bound.d_tilde");
  in.max_boxes = integer("search.max_boxes", 1.0, static_cast<double>(kMaxBudget));
  if (c.inputs.count("thrusters.arm") != 0) {
    in.thrusters.enabled = true;
    in.thrusters.arm = get("thrusters.arm");
    in.thrusters.max_forward = get("thrusters.max_forward");
    in.thrusters.max_reverse = get("thrusters.max_reverse");
  }
  if (c.proposition == Proposition::kSampled) {
    in.period = get("period");
    if (!(in.period > 0.0 && in.period <= kMaxPeriod)) {
      throw CertificateError(source + ": inputs.period: " + FormatValue(in.period) +
                             " must be in (0, 10] s for a sampled certificate");
    }
    for (std::size_t i = 0; i < 2; ++i)
      in.command_rate_bound[i] = get("hold.command_rate_bound[" + std::to_string(i) + "]");
    for (std::size_t i = 0; i < kDims; ++i)
      in.state_rate_bound[i] = get("hold.state_rate_bound[" + std::to_string(i) + "]");
  }
  // Execution only (the certificate is the same for any count): a recheck uses the hardware's.
  in.threads = std::clamp(static_cast<int>(std::thread::hardware_concurrency()), 1, 256);
  for (std::size_t k = 0; c.inputs.count(ModeKey(k, "curvature")) != 0; ++k) {
    ClosedLoopMode mode;
    mode.curvature = get(ModeKey(k, "curvature"));
    mode.levels.clear();
    mode.rates.clear();
    for (std::size_t j = 0; c.inputs.count(ModeKey(k, "level[" + std::to_string(j) + "]")) != 0;
         ++j) {
      mode.levels.push_back(get(ModeKey(k, "level[" + std::to_string(j) + "]")));
    }
    for (std::size_t j = 0; c.inputs.count(ModeKey(k, "rate[" + std::to_string(j) + "]")) != 0;
         ++j) {
      mode.rates.push_back(get(ModeKey(k, "rate[" + std::to_string(j) + "]")));
    }
    internal::ReadModeShape(reader, k, &mode.centre, &mode.factor);
    in.modes.push_back(mode);
  }
  in.segments = internal::ReadSegments<ClosedLoopSegment>(reader, in.modes.size());
  reader.RequireAllRead(ToInputMap(in).size());
  return in;
}

double ClosedLoopLyapunov(const ClosedLoopInputs& in, int mode_index, const Vector6<double>& x) {
  const ClosedLoopMode& mode = in.modes.at(static_cast<std::size_t>(mode_index));
  double out = 0.0;
  for (int i = 0; i < kDims; ++i) {
    double z = 0.0;
    for (int j = i; j < kDims; ++j) z += mode.factor(i, j) * (x(j) - mode.centre(j));
    out += z * z;
  }
  return out;
}

double ClosedLoopLyapunovRate(const ClosedLoopInputs& in, int mode_index,
                              const Vector6<double>& x) {
  const ClosedLoopMode& mode = in.modes.at(static_cast<std::size_t>(mode_index));
  std::array<double, kDims> z{};
  for (int i = 0; i < kDims; ++i) {
    for (int j = i; j < kDims; ++j)
      z[static_cast<std::size_t>(i)] += mode.factor(i, j) * (x(j) - mode.centre(j));
  }
  return Decrease<double>(in, mode, 0.0, Outer<double>(in), Inner<double>(in), z, x);
}

ClosedLoopHoldRates EncloseClosedLoopHoldRates(const ClosedLoopInputs& in) {
  Validate(in);
  return HoldRates(in);
}

std::array<Bounds, 2> ClosedLoopHoldOffsetEnclosure(const ClosedLoopInputs& in, int mode_index,
                                                    const std::array<Bounds, 6>& box) {
  const ClosedLoopMode& mode = in.modes.at(static_cast<std::size_t>(mode_index));
  IntervalBox<kDims> b;
  for (std::size_t d = 0; d < kDims; ++d) b[d] = internal::ToInterval(box[d]);
  const Vector2<I> o = HoldOffset(in, mode, b);
  return {ToBounds(o(0)), ToBounds(o(1))};
}

double ClosedLoopBandFunction(const ClosedLoopInputs& in, int mode_index, double gamma,
                              const std::array<double, 6>& y,
                              const std::array<double, 2>& hold_offset,
                              const std::array<double, 4>& inputs) {
  const ClosedLoopMode& mode = in.modes.at(static_cast<std::size_t>(mode_index));
  const Vector2<double> hold(hold_offset[0], hold_offset[1]);
  return DecreaseOnBox<double>(in, mode, gamma, Outer<double>(in), Inner<double>(in), y,
                               in.period > 0.0 ? &hold : nullptr, &inputs);
}

Bounds ClosedLoopBandEnclosure(const ClosedLoopInputs& in, int mode_index, double gamma,
                               double level_hi, const std::array<Bounds, 6>& box) {
  const ClosedLoopMode& mode = in.modes.at(static_cast<std::size_t>(mode_index));
  const BandEnclosure enclosure{in,           mode,         gamma,         level_hi,
                                Outer<J>(in), Inner<J>(in), Outer<JC>(in), Inner<JC>(in)};
  IntervalBox<kDims> b;
  for (std::size_t d = 0; d < kDims; ++d) b[d] = internal::ToInterval(box[d]);
  return ToBounds(enclosure.Enclose(b));
}

Certificate CertifyClosedLoop(const ClosedLoopInputs& in) {
  RequireRoundToNearest("closed_loop");
  const auto start = std::chrono::steady_clock::now();
  Validate(in);
  Certificate cert;
  const bool sampled = in.period > 0.0;
  cert.proposition = sampled ? Proposition::kSampled : Proposition::kClosedLoop;
  cert.title = sampled ? "The sampled-data closed loop on its mission ((4.11) sampled and held "
                         "every `period` s, (4.22) "
                         "continuous, (4.7), (3.11)-(3.13)): certified invariant sets per segment, "
                         "with dwell and entry "
                         "at each switch"
                       : "The closed loop on its mission ((4.7), (4.11), (4.22), (3.11)-(3.13)): "
                         "certified invariant sets "
                         "per segment, with dwell and entry at each switch";
  cert.inputs = ToInputMap(in);
  cert.assumptions = {
      sampled ? "vehicle model (3.11)-(3.13) with the given coefficients; outer loop (4.11) "
                "evaluated at the sample instants "
                "t_k = k period from the state there and held (zero-order hold), inner loop (4.22) "
                "in continuous time on "
                "the held command, " +
                    std::string(
                        in.thrusters.enabled
                            ? "through the thrusters (Sec. 3.5), proved unsaturated on the sets "
                              "(obligation thrusters)"
                            : "without actuator saturation")
              : "vehicle model (3.11)-(3.13) with the given coefficients; outer loop (4.11) and "
                "inner loop (4.22) in continuous "
                "time, " +
                    std::string(
                        in.thrusters.enabled
                            ? "through the thrusters (Sec. 3.5), proved unsaturated on the sets "
                              "(obligation thrusters)"
                            : "without actuator saturation"),
      "the target moves at `speed` along the segments in order, each of constant curvature "
      "mode[segment.mode].curvature "
      "for segment.duration seconds; its course is continuous at the switches",
      std::string(sampled ? "a constant current |Vc| <= bound.current"
                          : "a current |Vc| <= bound.current, constant or varying in time") +
          " (any direction: its path-frame components anywhere in the box |c|_inf <= "
          "bound.current, so they may turn with the path) and an estimate error d - d_hat " +
          (sampled ? "constant in {I}" : "constant or varying in time") +
          " with |.| <= bound.d_tilde (its body-frame components anywhere in the box |.|_inf <= "
          "bound.d_tilde)" +
          (sampled ? std::string(" (the hold's command rate (4.24) takes both constant)")
                   : std::string("; the field uses their values only, not their rates, so the "
                                 "bands hold for any such signal")),
      "state x = [e'_x, e'_y, u, v, phi, r], phi = psi - chi (CalcPathFramePhysicalRates); V_m(x) "
      "= |U_m (x - centre_m)|^2 "
      "with U_m = mode[m].U (upper triangular)"};
  cert.provenance["bound.current"] = {Source::kExogenous,
                                      in.current == 0.0
                                          ? "0: no current, an input of the certificate"
                                          : "the current's magnitude, an input of the certificate"};
  cert.provenance["bound.d_tilde"] = {
      Source::kExogenous, in.d_tilde == 0.0 ? "0: an exact estimate of d, by construction"
                                            : "|d - d_hat| by construction of the vehicle's d "
                                              "source (target-velocity: |Vc|), an input"};
  // One cover of the sets for the hold's rates and the thrusters' forces.
  const ClosedLoopHoldRates rates =
      sampled || in.thrusters.enabled ? HoldRates(in) : ClosedLoopHoldRates{};
  if (sampled) {
    // The hold's two bounds, proved on the sets before the bands use them.
    // Each bound against its enclosure: the margin is the least bound - enclosure, the enclosure
    // field the largest enclosure / bound.
    const auto push = [&](const std::string& name, const std::string& statement,
                          std::span<const double> bound, std::span<const double> enclosed) {
      I margin(std::numeric_limits<double>::max());
      double most = 0.0;
      for (std::size_t i = 0; i < bound.size(); ++i) {
        margin = math::Min(margin, I(bound[i]) - I(enclosed[i]));
        most = std::fmax(most, enclosed[i] / bound[i]);
      }
      cert.obligations.push_back(
          {name, statement, {most, most}, ToBounds(margin), internal::Decide(margin), ""});
    };
    push("hold.command_rate",
         "|d/dt u_d| <= hold.command_rate_bound[0] and |d/dt r_d| <= hold.command_rate_bound[1] on "
         "every used mode's "
         "{V_m <= level[L]}: (4.24) along the loop (CalcPathFrameCommandRate, any used curvature) "
         "on a box cover of the "
         "set; enclosure: the largest |rate| / bound",
         in.command_rate_bound, rates.command);
    push("hold.state_rate",
         "|x_dot_i| <= hold.state_rate_bound[i] on every used mode's {V_m <= level[L]} for every "
         "held command within "
         "period * hold.command_rate_bound of the command at the state (CalcPathFrameHeldRates on "
         "a box cover of the "
         "set); enclosure: the largest |x_dot_i| / bound",
         in.state_rate_bound, rates.state);
  }
  if (in.thrusters.enabled) {
    // Both commanded forces inside their limits on the sets: the unsaturated field is the plant's.
    const I force(rates.force.lo, rates.force.hi);
    const I margin = math::Min(I(in.thrusters.max_forward) - I(force.hi()),
                               I(force.lo()) + I(in.thrusters.max_reverse));
    const I lower(margin.lo(),
                  INFINITY);  // a lower bound of the true margin: the cover over-encloses
    cert.obligations.push_back(
        {"thrusters",
         "both commanded thruster forces Fs, Fp of (4.22)'s tau (CalcThrusterForces) in "
         "(-thrusters.max_reverse, thrusters.max_forward) on every used mode's {V_m <= level[L]}" +
             std::string(sampled ? ", for every held command the hold allows" : "") +
             " (a box cover of the set): the plant receives the commanded tau; enclosure: the "
             "forces (N)",
         ToBounds(force), ToBounds(lower), internal::Decide(lower), ""});
  }
  // The bands, each its own search, on `threads` threads; the obligations in band order.
  std::vector<std::pair<std::size_t, std::size_t>> bands;
  for (std::size_t m = 0; m < in.modes.size(); ++m) {
    for (std::size_t j = 0; j < in.modes[m].rates.size(); ++j) bands.emplace_back(m, j);
  }
  std::vector<Obligation> proved(bands.size());
  std::vector<SplitTree> trees(bands.size());
  std::vector<std::exception_ptr> errors(bands.size());
  std::atomic<std::size_t> next{0};
  const auto work = [&] {
    for (std::size_t i = next++; i < bands.size(); i = next++) {
      try {
        proved[i] = ProveBand(in, bands[i].first, bands[i].second, &trees[i]);
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::min<int>(in.threads, static_cast<int>(bands.size())); ++t)
    pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);  // the lowest band's, whatever the timing
  }
  for (Obligation& o : proved) cert.obligations.push_back(std::move(o));
  for (SplitTree& t : trees) {
    if (!t.codes.empty()) cert.trees.push_back(std::move(t));
  }
  for (std::size_t k = 0; k + 1 < in.segments.size(); ++k) ProveSwitch(in, k, &cert);
  // A hint for a passed file only, and only while it keeps the file readable (16 MiB): past
  // kMaxTreeCodes recheck says the independent checker did not run.
  std::size_t codes = 0;
  for (const SplitTree& t : cert.trees) codes += t.codes.size();
  if (cert.verdict() != Verdict::kPassed || codes > kMaxTreeCodes) cert.trees.clear();

  if (cert.verdict() == Verdict::kPassed) {
    std::vector<bool> used(in.modes.size(), false);
    for (const ClosedLoopSegment& s : in.segments) used[static_cast<std::size_t>(s.mode)] = true;
    I e_prime(0.0);
    I e(0.0);
    double u_lo = INFINITY;
    double u_hi = -INFINITY;
    I v(0.0);
    I r(0.0);
    I phi(0.0);
    I u_tilde(0.0);
    I r_tilde(0.0);
    for (std::size_t m = 0; m < in.modes.size(); ++m) {
      if (!used[m]) continue;
      const ClosedLoopMode& mode = in.modes[m];
      const std::array<I, kDims> half = HalfExtents(mode, mode.level());
      e_prime = I::Hull(e_prime, PlanarExtent(mode, mode.level(), 0.0));
      e = I::Hull(e, PlanarExtent(mode, mode.level(), in.outer.delta));
      u_lo = std::fmin(u_lo, (I(mode.centre(2)) - half[2]).lo());
      u_hi = std::fmax(u_hi, (I(mode.centre(2)) + half[2]).hi());
      v = I::Hull(v, abs(I(mode.centre(3))) + half[3]);
      phi = I::Hull(phi, abs(I(mode.centre(4))) + half[4]);
      r = I::Hull(r, abs(I(mode.centre(5))) + half[5]);
      const std::array<I, 2> inner_errors = InnerLoopErrors(in, mode, mode.level());
      u_tilde = I::Hull(u_tilde, inner_errors[0]);
      r_tilde = I::Hull(r_tilde, inner_errors[1]);
      cert.conclusions[ModeKey(m, "bound.e_prime")] = {0.0,
                                                       PlanarExtent(mode, mode.level(), 0.0).hi()};
      cert.conclusions[ModeKey(m, "bound.e")] = {
          0.0, PlanarExtent(mode, mode.level(), in.outer.delta).hi()};
      cert.conclusions[ModeKey(m, "bound.e_prime_inner")] = {
          0.0, PlanarExtent(mode, mode.level_inner(), 0.0).hi()};
      cert.conclusions[ModeKey(m, "bound.e_inner")] = {
          0.0, PlanarExtent(mode, mode.level_inner(), in.outer.delta).hi()};
      cert.conclusions[ModeKey(m, "entry_time")] = {0.0, EntryTime(mode).hi()};
    }
    auto up = [](const I& x) { return Bounds{0.0, x.hi()}; };
    cert.conclusions["bound.e_prime"] = up(e_prime);
    cert.conclusions["bound.e"] = up(e);
    cert.conclusions["range.u"] = {u_lo, u_hi};
    cert.conclusions["bound.v"] = up(v);
    cert.conclusions["bound.phi"] = up(phi);
    cert.conclusions["bound.r"] = up(r);
    cert.conclusions["bound.u_tilde"] = up(u_tilde);
    cert.conclusions["bound.r_tilde"] = up(r_tilde);
    if (sampled) cert.conclusions["period"] = {in.period, in.period};
    if (in.thrusters.enabled) {
      const Bounds& force = cert.obligations[sampled ? 2 : 0].enclosure;
      cert.conclusions["bound.thruster_force"] = {
          0.0, std::fmax(std::fabs(force.lo), std::fabs(force.hi))};
    }
    cert.scope =
        std::string(sampled ? "for the loop with (4.11) sampled and held every `period` s, and "
                            : "") +
        "for a trajectory whose state at the start of some segment k lies in {V_m <= "
        "mode[m].level[L]}, m = "
        "segment[k].mode" +
        (sampled ? " (and has lain in the set of its segment's mode since the last sample instant "
                   "before that start)"
                 : "") +
        ": for the rest of the mission it stays in its segment's set, so |e'|, |e|, u, |v|, |phi|, "
        "|r| and the inner-loop errors |u - u_d(x)|, |r - r_d(x)| against the command (4.11) at "
        "the state stay within bound.* and range.u, and during a segment of mode m |e'| <= "
        "mode[m].bound.e_prime and |e| <= mode[m].bound.e; within mode[m].entry_time of a "
        "segment's start "
        "it is in "
        "{V_m <= mode[m].level[0]}, where |e'| <= mode[m].bound.e_prime_inner and |e| <= "
        "mode[m].bound.e_inner, when the segment lasts that "
        "long (proved for every segment but the last by its dwell)";
  }
  cert.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return cert;
}

}  // namespace shoal::proofs
