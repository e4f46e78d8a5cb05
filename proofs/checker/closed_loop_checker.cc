// The independent checker of continuous closed-loop certificates (checker.h,
// proofs/closed-loop.md): the path-frame field of the thesis's (3.13), (4.7), (4.9), (4.11) and
// (4.22) written here on MPFI intervals, sharing nothing with the certifier (proofs/closed_loop.cc,
// core/control/closed_loop.h, proofs/interval/) but the file.
#include <mpfi.h>
#include <mpfr.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>
#include <nlohmann/json.hpp>

#include "proofs/checker/checker.h"
#include "proofs/checker/cover.h"
#include "proofs/checker/mpfi_interval.h"
#include "proofs/checker/saturation.h"

namespace shoal::checker {

namespace {

constexpr mpfr_prec_t kBits = 64;
constexpr std::size_t kDims = 6;
// The depth of the bisections the checker may make of one terminal box of the file's tree
// before it fails it (the cut at r = 0 aside).
constexpr int kMaxDepth = 10;
using MI = detail::Mpfi<kBits>;
using detail::Interval;
using detail::Sqr;
using detail::Sqrt;
using Box = std::array<Interval, kDims>;

MI Of(const Interval& i) { return MI(i.lo, i.hi); }

std::string Text(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.17g", x);
  return buffer;
}

std::string Describe(const Box& b) {
  static const char* const kNames[kDims] = {"z_0", "z_1", "z_2", "z_3", "z_4", "r"};
  std::string out;
  for (std::size_t d = 0; d < kDims; ++d) {
    out += (d ? ", " : "") + std::string(kNames[d]) + " in [" + Text(b[d].lo) + ", " +
           Text(b[d].hi) + "]";
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// A second-order jet on MPFI: a value, its gradient and its Hessian (the upper triangle, packed)
// with respect to the box's six variables. Over a box each part encloses its quantity at every
// point of the box, so for y in the box, with c its centre and d = y - c,
//   g(y) = g(c) + grad g(c).d + 1/2 d^T H(xi) d,  H(xi) in the box's Hessian enclosure
// (Taylor's theorem with the Lagrange remainder). `constant` and `linear` record a gradient or a
// Hessian known to be 0, whose entries are then not read; with second-order off (a centre, where
// only the value and the gradient are used) no Hessian is formed: a nonlinear result is still not
// `linear`, and its Hessian entries stay NaN (MPFR's initial value), so a jet of that kind read as
// second-order gives NaN bounds, which UpperBound and Band::Upper take as +inf (undecided).
constexpr std::size_t kHessian = kDims * (kDims + 1) / 2;
constexpr std::size_t HessianAt(std::size_t i, std::size_t j) {
  return i <= j ? i * kDims - i * (i - 1) / 2 + (j - i) : HessianAt(j, i);
}
thread_local bool second_order = true;

// Second order off for a scope (the centre's jets), on again after it.
class FirstOrderOnly {
 public:
  FirstOrderOnly() { second_order = false; }
  ~FirstOrderOnly() { second_order = true; }
  FirstOrderOnly(const FirstOrderOnly&) = delete;
  FirstOrderOnly& operator=(const FirstOrderOnly&) = delete;
};

struct Jet {
  MI v;
  std::array<MI, kDims> g;
  std::array<MI, kHessian> h;
  bool constant{true};
  bool linear{true};
};

Jet Variable(const MI& x, std::size_t k) {
  Jet j;
  j.v = x;
  for (std::size_t i = 0; i < kDims; ++i) j.g[i] = MI(i == k ? 1.0 : 0.0);
  j.constant = false;
  return j;
}
Jet Scale(const Jet& a, const MI& c) {
  Jet o;
  o.v = c * a.v;
  o.constant = a.constant;
  o.linear = a.linear;
  if (!a.constant) {
    for (std::size_t k = 0; k < kDims; ++k) o.g[k] = c * a.g[k];
  }
  if (!a.linear && second_order) {
    for (std::size_t k = 0; k < kHessian; ++k) o.h[k] = c * a.h[k];
  }
  return o;
}
Jet operator+(const Jet& a, const Jet& b) {
  Jet o;
  o.v = a.v + b.v;
  o.constant = a.constant && b.constant;
  o.linear = a.linear && b.linear;
  for (std::size_t k = 0; k < kDims && !o.constant; ++k)
    o.g[k] = a.constant ? b.g[k] : b.constant ? a.g[k] : a.g[k] + b.g[k];
  for (std::size_t k = 0; k < kHessian && !o.linear && second_order; ++k)
    o.h[k] = a.linear ? b.h[k] : b.linear ? a.h[k] : a.h[k] + b.h[k];
  return o;
}
Jet operator-(const Jet& a) { return Scale(a, MI(-1.0)); }
Jet operator-(const Jet& a, const Jet& b) { return a + (-b); }
Jet operator*(const Jet& a, const Jet& b) {
  if (a.constant) return Scale(b, a.v);
  if (b.constant) return Scale(a, b.v);
  Jet o;
  o.v = a.v * b.v;
  o.constant = false;
  o.linear = false;
  for (std::size_t k = 0; k < kDims; ++k) o.g[k] = a.g[k] * b.v + a.v * b.g[k];
  if (second_order) {
    for (std::size_t i = 0; i < kDims; ++i) {
      for (std::size_t j = i; j < kDims; ++j) {
        const std::size_t k = HessianAt(i, j);
        MI t = a.g[i] * b.g[j] + a.g[j] * b.g[i];
        if (!a.linear) t = t + a.h[k] * b.v;
        if (!b.linear) t = t + a.v * b.h[k];
        o.h[k] = t;
      }
    }
  }
  return o;
}
Jet operator*(const MI& c, const Jet& a) { return Scale(a, c); }
Jet operator+(const Jet& a, const MI& c) {
  Jet o = a;
  o.v = a.v + c;
  return o;
}
Jet operator-(const Jet& a, const MI& c) {
  Jet o = a;
  o.v = a.v - c;
  return o;
}
// f(a) with f(a), f'(a) and f''(a) over a's range enclosed by f0, f1 and f2 (the chain rule).
Jet Chain(const Jet& a, const MI& f0, const MI& f1, const MI& f2) {
  Jet o;
  o.v = f0;
  if (a.constant) return o;
  o.constant = false;
  o.linear = false;
  for (std::size_t k = 0; k < kDims; ++k) o.g[k] = f1 * a.g[k];
  if (second_order) {
    for (std::size_t i = 0; i < kDims; ++i) {
      for (std::size_t j = i; j < kDims; ++j) {
        const std::size_t k = HessianAt(i, j);
        MI t = f2 * (a.g[i] * a.g[j]);
        if (!a.linear) t = t + f1 * a.h[k];
        o.h[k] = t;
      }
    }
  }
  return o;
}
Jet Cos(const Jet& a) {
  const MI c = detail::Cos(a.v);
  return Chain(a, c, -detail::Sin(a.v), -c);
}
Jet Sin(const Jet& a) {
  const MI s = detail::Sin(a.v);
  return Chain(a, s, detail::Cos(a.v), -s);
}
MI Cos(const MI& a) { return detail::Cos(a); }
MI Sin(const MI& a) { return detail::Sin(a); }
MI Abs(const MI& a) { return detail::Abs(a); }

// |x| on one branch: sign * x (sign = +1 or -1), or (sign = 0, a point's enclosure) |x| itself.
// The drag's |u|, |v|, |r| are smooth on each branch; Band::Prove enumerates the branches of a
// box where the argument's range holds 0 and takes the worst, since |x| is one of them at every
// point.
Jet Magnitude(const Jet& x, int sign) { return Scale(x, MI(static_cast<double>(sign))); }
MI Magnitude(const MI& x, int sign) {
  return sign == 0 ? Abs(x) : MI(static_cast<double>(sign)) * x;
}

// G(w) = tanh(sqrt w) / sqrt w, the vector tanh (4.9) as tanh(x) = G(|x|^2) x, with
// G'(w) = h(s) / 2 (s = sqrt w; h of saturation.h: g'(s) = s h(s) and G'(w) = g'(s) / (2 s)) and
// G''(w) over w in [0, W], W < rho = 2 < pi^2 / 4 (the radius of convergence in w, tanh's poles
// at +-i pi / 2): G(w) = sum c_k w^k with c_k = (-1)^k |c_k| and sum |c_k| t^k = tan(sqrt t) /
// sqrt t =: F(t) (tanh(x) = -i tan(i x), and tan's Taylor coefficients are positive), so
// |c_k| rho^k <= F(rho) and
//   |G''(w) - 2 c_2| <= sum_(k >= 3) k (k - 1) |c_k| W^(k-2) <= F(rho) rho^-2 (2 / (1 - q)^3 - 2),
// q = W / rho, with 2 c_2 = 4/15. Past W = 1.5 (|e'| > 1.2 n) G'' is not enclosed: such a box is
// undecided, and bisected.
MI SecondDerivativeG(const MI& w) {
  const double W = std::fmax(w.hi(), 0.0);
  if (!(W <= 1.5)) return MI(-INFINITY, INFINITY);
  const MI rho(2.0);
  const MI F = detail::Tan(Sqrt(rho)) / Sqrt(rho);
  const MI q = MI(W) / rho;
  const MI one(1.0);
  const MI tail = F / Sqr(rho) * (MI(2.0) / (Sqr(one - q) * (one - q)) - MI(2.0));
  const double t = tail.hi();
  return MI(4.0) / MI(15.0) + MI(-t, t);
}
void VectorTanh(const MI& a, const MI& b, MI* ta, MI* tb) {
  const MI g = detail::SaturationRatio(Sqrt(Sqr(a) + Sqr(b)));
  *ta = g * a;
  *tb = g * b;
}
void VectorTanh(const Jet& a, const Jet& b, Jet* ta, Jet* tb) {
  const Jet w = a * a + b * b;
  const MI s = Sqrt(MI(std::fmax(w.v.lo(), 0.0), w.v.hi()));
  const MI g0 = detail::SaturationRatio(s);
  const MI g1 = MI(0.5) * detail::SaturationCurvature(s);
  const Jet G = Chain(w, g0, g1, second_order ? SecondDerivativeG(w.v) : MI(0.0));
  *ta = G * a;
  *tb = G * b;
}

// ---------------------------------------------------------------------------------------------
// What the file states, as points.
struct Mode {
  double curvature{0.0};
  std::array<double, kDims> centre{};
  std::array<std::array<double, kDims>, kDims> U{};  // upper triangular
  std::vector<double> levels, rates;
};
struct Statement : detail::MedusaPoints, detail::GainPoints {
  double speed, current, d_tilde;
  std::vector<Mode> modes;
  std::vector<std::pair<int, double>> segments;  // mode, duration
};

// The statement's constants as intervals (m_u = m - X_udot, ... (3.13)).
struct Constants {
  MI k11, k12, k22, n, delta, minus_inv_delta, k_u, k_r, speed;
  MI m_u, m_v, m_r, m_uv, X_u, Y_v, N_r, X_uu, Y_vv, N_rr;
  MI current, d_tilde;  // [-bound, bound]: each component anywhere in the box |.|_inf <= bound
  explicit Constants(const Statement& s)
      : k11(s.k11),
        k12(s.k12),
        k22(s.k22),
        n(s.n),
        delta(s.delta),
        minus_inv_delta(MI(-1.0) / MI(s.delta)),
        k_u(s.k_u),
        k_r(s.k_r),
        speed(s.speed),
        m_u(MI(s.m) - MI(s.X_udot)),
        m_v(MI(s.m) - MI(s.Y_vdot)),
        m_r(MI(s.Iz) - MI(s.N_rdot)),
        m_uv(m_u - m_v),
        X_u(s.X_u),
        Y_v(s.Y_v),
        N_r(s.N_r),
        X_uu(s.X_uu),
        Y_vv(s.Y_vv),
        N_rr(s.N_rr),
        current(-s.current, s.current),
        d_tilde(-s.d_tilde, s.d_tilde) {}
};

// d = -linear - quadratic |x|: a drag coefficient of (3.13) (d_u = -X_u - X_|u|u |u|, ...), on
// the branch `sign` of |x| (Magnitude).
template <typename S>
S Drag(const MI& linear, const MI& quadratic, const S& x, int sign) {
  return -(quadratic * Magnitude(x, sign)) - linear;
}

// The branches of |u|, |v|, |r| (Magnitude).
using Signs = std::array<int, 3>;

// The closed loop's path-frame field at x = [e'_x, e'_y, u, v, phi, r], phi = psi - chi, on a
// target moving at speed V on a path of curvature kappa, written from the thesis
// (d = pd_dot - Vc, R(psi) = R(chi) R(phi), c = R(chi)^T Vc, d~_B the estimate error in {B}):
//   R(psi)^T d = R(phi)^T ([V, 0] - c),  R(psi)^T d_hat = R(psi)^T d - d~_B
//   [u_d, r_d] = Gamma^-1 (R^T d_hat - K tanh(e'/n)),  Gamma = diag(1, -delta)         (4.11)
//   tau_u = -k_u (u - u_d) + d_u(u) u_d,  tau_r = -k_r (r - r_d) + d_r(r) r_d          (4.22)
//   m_u u_dot = m_v v r - d_u(u) u + tau_u                                              (3.13)
//   m_v v_dot = -m_u u r - d_v(v) v
//   m_r r_dot = m_uv u v - d_r(r) r + tau_r
//   e'_dot = Gamma [u, r] + [0, v] - R^T d - S(r) e'
//          = [u + r e'_y - d_x, -delta r + v - r e'_x - d_y]                              (4.7)
//   phi_dot = r - kappa V.
template <typename S>
std::array<S, kDims> Field(const Constants& c, const MI& curvature, const std::array<S, kDims>& x,
                           const Signs& sign) {
  const S& ex = x[0];
  const S& ey = x[1];
  const S& u = x[2];
  const S& v = x[3];
  const S& phi = x[4];
  const S& r = x[5];
  const S co = Cos(phi), si = Sin(phi);
  const MI qx = c.speed - c.current, qy = -c.current;
  const S dx = qx * co + qy * si;  // R(phi)^T [qx, qy]
  const S dy = qy * co - qx * si;
  const S dhx = dx - c.d_tilde, dhy = dy - c.d_tilde;
  const MI inv_n = MI(1.0) / c.n;
  S tx = ex, ty = ey;
  VectorTanh(inv_n * ex, inv_n * ey, &tx, &ty);
  const S u_d = dhx - (c.k11 * tx + c.k12 * ty);
  const S r_d = c.minus_inv_delta * (dhy - (c.k12 * tx + c.k22 * ty));
  const S d_u = Drag(c.X_u, c.X_uu, u, sign[0]), d_v = Drag(c.Y_v, c.Y_vv, v, sign[1]),
          d_r = Drag(c.N_r, c.N_rr, r, sign[2]);
  const S tau_u = d_u * u_d - c.k_u * (u - u_d);
  const S tau_r = d_r * r_d - c.k_r * (r - r_d);
  const MI inv_m_u = MI(1.0) / c.m_u, inv_m_v = MI(1.0) / c.m_v, inv_m_r = MI(1.0) / c.m_r;
  std::array<S, kDims> f = x;
  f[0] = u + r * ey - dx;
  f[1] = v - c.delta * r - r * ex - dy;
  f[2] = inv_m_u * (c.m_v * (v * r) - d_u * u + tau_u);
  f[3] = inv_m_v * (-(c.m_u * (u * r)) - d_v * v);
  f[4] = r - curvature * c.speed;
  f[5] = inv_m_r * (c.m_uv * (u * v) - d_r * r + tau_r);
  return f;
}

// One mode's quantities on intervals.
struct ModeConstants {
  MI curvature;
  std::array<MI, kDims> centre;
  std::array<std::array<MI, kDims>, kDims> U;
  explicit ModeConstants(const Mode& m) : curvature(m.curvature) {
    for (std::size_t i = 0; i < kDims; ++i) {
      centre[i] = MI(m.centre[i]);
      for (std::size_t j = 0; j < kDims; ++j) U[i][j] = MI(j >= i ? m.U[i][j] : 0.0);
    }
  }
};

// x = centre + U^-1 z at the box's variables y = [z_0 .. z_4, r], z_5 = U_55 (r - centre_5) (back
// substitution); z is returned in `z`.
template <typename S>
std::array<S, kDims> StateOf(const ModeConstants& m, const std::array<S, kDims>& y,
                             std::array<S, kDims>* z) {
  *z = y;
  std::array<S, kDims> xi = y;
  xi[5] = y[5] - m.centre[5];
  (*z)[5] = m.U[5][5] * xi[5];
  for (int i = static_cast<int>(kDims) - 2; i >= 0; --i) {
    const auto ui = static_cast<std::size_t>(i);
    S t = (*z)[ui];
    for (std::size_t j = ui + 1; j < kDims; ++j) t = t - m.U[ui][j] * xi[j];
    xi[ui] = (MI(1.0) / m.U[ui][ui]) * t;
  }
  std::array<S, kDims> x = xi;
  for (std::size_t i = 0; i + 1 < kDims; ++i) x[i] = xi[i] + m.centre[i];
  x[5] = y[5];
  return x;
}

// g = V_dot + gamma V (S: Jet over a box or at its centre, MI at a point), V = |z|^2 and
// V_dot = 2 z^T U f(x), on the branches `sign` of the drag's |.|.
template <typename S>
S Decrease(const Constants& c, const ModeConstants& m, const MI& gamma,
           const std::array<S, kDims>& y, const Signs& sign) {
  std::array<S, kDims> z;
  const std::array<S, kDims> x = StateOf<S>(m, y, &z);
  const std::array<S, kDims> f = Field<S>(c, m.curvature, x, sign);
  // (U f)_i = sum_(j >= i) U_ij f_j.
  const auto uf = [&](std::size_t i) {
    S t = m.U[i][i] * f[i];
    for (std::size_t j = i + 1; j < kDims; ++j) t = t + m.U[i][j] * f[j];
    return t;
  };
  S rate = z[0] * uf(0);
  S norm2 = z[0] * z[0];
  for (std::size_t i = 1; i < kDims; ++i) {
    rate = rate + z[i] * uf(i);
    norm2 = norm2 + z[i] * z[i];
  }
  return MI(2.0) * rate + gamma * norm2;
}

// An upper bound of 1/2 d^T E d over |d_i| <= r_i (E symmetric, packed, enclosed).
double QuadraticMax(const std::array<MI, kHessian>& E, const std::array<double, kDims>& r) {
  MI s(0.0);
  for (std::size_t i = 0; i < kDims; ++i) {
    for (std::size_t j = i; j < kDims; ++j) {
      const MI& e = E[HessianAt(i, j)];
      if (!(e.lo() > -INFINITY && e.hi() < INFINITY)) return INFINITY;  // NaN or unbounded
      const double size = i == j ? std::fmax(e.hi(), 0.0) : std::fmax(-e.lo(), e.hi());
      s = s + (i == j ? MI(0.5) * MI(size) * MI(r[i]) * MI(r[i]) : MI(size) * MI(r[i]) * MI(r[j]));
    }
  }
  return s.hi();
}

// Whether the symmetric interval matrix A is certainly positive definite (below).
bool PositiveDefinite(std::vector<std::vector<MI>> A);
// Whether the (double) symmetric Q is negative definite: an interval Cholesky of -Q.
bool NegativeDefinite(const Eigen::Matrix<double, kDims, kDims>& Q);

// An upper bound of a + b.d + 1/2 d^T Q d over |d_i| <= r_i, Q negative definite: the tangent
// plane at a point d0 (coordinate ascent in double: any d0 is sound) bounds the concave quadratic
// from above, and the plane is largest at a corner.
double ConcaveMax(const MI& a, const std::array<MI, kDims>& b,
                  const Eigen::Matrix<double, kDims, kDims>& Q,
                  const std::array<double, kDims>& r) {
  std::array<double, kDims> d0{};
  for (int sweep = 0; sweep < 30; ++sweep) {
    for (std::size_t i = 0; i < kDims; ++i) {
      double t = 0.5 * b[i].lo() + 0.5 * b[i].hi();
      for (std::size_t j = 0; j < kDims; ++j) {
        if (j != i) t += Q(static_cast<int>(i), static_cast<int>(j)) * d0[j];
      }
      d0[i] = std::clamp(-t / Q(static_cast<int>(i), static_cast<int>(i)), -r[i], r[i]);
    }
  }
  MI q = a;
  for (std::size_t i = 0; i < kDims; ++i) {
    MI qd(0.0);
    for (std::size_t j = 0; j < kDims; ++j)
      qd = qd + MI(Q(static_cast<int>(i), static_cast<int>(j))) * MI(d0[j]);
    q = q + b[i] * MI(d0[i]) + MI(0.5) * qd * MI(d0[i]);
    const MI slope = b[i] + qd;
    const double most =
        std::fmax((slope * (MI(-r[i]) - MI(d0[i]))).hi(), (slope * (MI(r[i]) - MI(d0[i]))).hi());
    q = q + MI(most);
  }
  return q.hi();
}

// The least of the naive, centred, second-order and concave upper bounds of g over a box with
// centre c and half-widths r, from the box's jet and the centre's; `contribution` gets each
// dimension's r_i (|dg/dy_i(c)| + 1/2 sum_j |H_ij| r_j) for the split.
double UpperBound(const Jet& box, const Jet& centre, const std::array<double, kDims>& r,
                  std::array<double, kDims>* contribution) {
  double upper = box.v.hi();
  MI centred = centre.v;
  double taylor = centre.v.hi();
  for (std::size_t k = 0; k < kDims; ++k) {
    const MI d(-r[k], r[k]);
    centred = centred + (box.constant ? MI(0.0) : box.g[k]) * d;
    taylor = (MI(taylor) + (centre.constant ? MI(0.0) : centre.g[k]) * d).hi();
  }
  upper = std::fmin(upper, centred.hi());
  if (box.linear || box.constant) return std::fmin(upper, taylor);
  const double quadratic = QuadraticMax(box.h, r);
  if (std::isfinite(quadratic)) upper = std::fmin(upper, (MI(taylor) + MI(quadratic)).hi());
  for (std::size_t i = 0; i < kDims; ++i) {
    MI curvature(0.0);
    for (std::size_t j = 0; j < kDims; ++j)
      curvature = curvature + Abs(box.h[HessianAt(i, j)]) * MI(r[j]);
    const MI gi = centre.constant ? MI(0.0) : Abs(centre.g[i]);
    const double term = (MI(r[i]) * (gi + MI(0.5) * curvature)).hi();
    (*contribution)[i] = std::isfinite(term) ? std::fmax((*contribution)[i], term) : INFINITY;
  }
  // The concave form: Q the midpoint of the Hessian's enclosure with its eigenvalues clipped below
  // 0 (any symmetric Q is sound: the rest H - Q is bounded over the box).
  Eigen::Matrix<double, kDims, kDims> H;
  for (std::size_t i = 0; i < kDims; ++i) {
    for (std::size_t j = i; j < kDims; ++j) {
      const MI& e = box.h[HessianAt(i, j)];
      H(static_cast<int>(i), static_cast<int>(j)) = H(static_cast<int>(j), static_cast<int>(i)) =
          0.5 * e.lo() + 0.5 * e.hi();
    }
  }
  if (!H.allFinite() || centre.constant) return upper;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, kDims, kDims>> eig(H);
  Eigen::Matrix<double, kDims, 1> lambda = eig.eigenvalues();
  const double largest = lambda.cwiseAbs().maxCoeff();
  if (!(largest > 0.0)) return upper;
  for (int i = 0; i < static_cast<int>(kDims); ++i)
    lambda(i) = std::fmin(lambda(i), -1e-3 * largest);
  Eigen::Matrix<double, kDims, kDims> Q =
      eig.eigenvectors() * lambda.asDiagonal() * eig.eigenvectors().transpose();
  Q = (0.5 * (Q + Q.transpose())).eval();
  if (!NegativeDefinite(Q)) return upper;
  std::array<MI, kHessian> rest;
  for (std::size_t i = 0; i < kDims; ++i) {
    for (std::size_t j = i; j < kDims; ++j)
      rest[HessianAt(i, j)] =
          box.h[HessianAt(i, j)] - MI(Q(static_cast<int>(i), static_cast<int>(j)));
  }
  const double concave = ConcaveMax(centre.v, centre.g, Q, r);
  const double remainder = QuadraticMax(rest, r);
  if (std::isfinite(concave) && std::isfinite(remainder))
    upper = std::fmin(upper, (MI(concave) + MI(remainder)).hi());
  return upper;
}

// ---------------------------------------------------------------------------------------------
// One band: g < 0 on {level_lo <= V <= level_hi}, every box of the file's tree re-proved.
struct Band {
  const Constants& c;
  const ModeConstants& mode;
  MI gamma, level_lo, level_hi;
  long evaluations{0};
  long subdivided{0};
  std::string failure;

  // |z|^2 over a box of y.
  [[nodiscard]] MI NormSquared(const Box& b) const {
    MI s(0.0);
    for (std::size_t i = 0; i + 1 < kDims; ++i) s = s + Sqr(Of(b[i]));
    return s + Sqr(mode.U[5][5] * (Of(b[5]) - mode.centre[5]));
  }
  [[nodiscard]] bool Outside(const Box& b) const {
    const MI s = NormSquared(b);
    return s.lo() > level_hi.hi() || s.hi() < level_lo.lo();
  }
  // The box cut to the ball |z|^2 <= level_hi (rounded outward: more is kept, never less).
  // False when no point of the box is in the ball.
  [[nodiscard]] bool CutToBall(Box* b) const {
    std::array<MI, kDims> z;
    for (std::size_t i = 0; i + 1 < kDims; ++i) z[i] = Of((*b)[i]);
    z[5] = mode.U[5][5] * (Of((*b)[5]) - mode.centre[5]);
    std::array<double, kDims> least{};
    for (std::size_t i = 0; i < kDims; ++i)
      least[i] = z[i].lo() > 0.0 || z[i].hi() < 0.0 ? Sqr(z[i]).lo() : 0.0;
    for (std::size_t i = 0; i < kDims; ++i) {
      MI others(0.0);
      for (std::size_t j = 0; j < kDims; ++j) {
        if (j != i) others = others + MI(least[j]);
      }
      const MI room = level_hi - MI(others.lo());
      if (room.hi() < 0.0) return false;
      const double reach = Sqrt(MI(0.0, room.hi())).hi();
      const MI span =
          i + 1 < kDims ? MI(-reach, reach) : mode.centre[5] + MI(-reach, reach) / mode.U[5][5];
      const double lo = std::fmax((*b)[i].lo, span.lo());
      const double hi = std::fmin((*b)[i].hi, span.hi());
      if (lo > hi) return false;
      (*b)[i] = {lo, hi};
    }
    return true;
  }
  // The upper bound of g on the box (r's range on one side of 0), the worst over the branches of
  // |u| and |v| where their ranges hold 0.
  double Upper(const Box& b, std::array<double, kDims>* contribution) {
    ++evaluations;
    std::array<MI, kDims> yb;
    for (std::size_t k = 0; k < kDims; ++k) yb[k] = Of(b[k]);
    std::array<MI, kDims> zb;
    const std::array<MI, kDims> xb = StateOf<MI>(mode, yb, &zb);
    const auto branches = [](const MI& x) {
      return x.lo() >= 0.0   ? std::vector<int>{1}
             : x.hi() <= 0.0 ? std::vector<int>{-1}
                             : std::vector<int>{1, -1};
    };
    std::array<Jet, kDims> y, yc;
    std::array<double, kDims> r{};
    for (std::size_t k = 0; k < kDims; ++k) {
      y[k] = Variable(yb[k], k);
      const double mid = 0.5 * b[k].lo + 0.5 * b[k].hi;
      yc[k] = Variable(MI(mid), k);
      r[k] = std::fmax((MI(b[k].hi) - MI(mid)).hi(), (MI(mid) - MI(b[k].lo)).hi());
    }
    const int r_sign = b[5].lo >= 0.0 ? 1 : -1;  // the caller splits at r = 0
    double worst = -INFINITY;
    for (const int su : branches(xb[2])) {
      for (const int sv : branches(xb[3])) {
        const Signs sign{su, sv, r_sign};
        const Jet g = Decrease<Jet>(c, mode, gamma, y, sign);
        const Jet gc = [&] {
          const FirstOrderOnly first;
          return Decrease<Jet>(c, mode, gamma, yc, sign);
        }();
        const double u = UpperBound(g, gc, r, contribution);
        worst = u < INFINITY ? std::fmax(worst, u) : INFINITY;  // NaN counts as undecided
      }
    }
    return worst;
  }
  // Whether g >= 0 certainly at a point certainly in the band (the failure then says where).
  bool RefutedAt(const Box& point) {
    std::array<MI, kDims> y;
    for (std::size_t k = 0; k < kDims; ++k) y[k] = Of(point[k]);
    const MI s = NormSquared(point);
    if (!(s.lo() >= level_lo.hi() && s.hi() <= level_hi.lo())) return false;
    const MI g = Decrease<MI>(c, mode, gamma, y, Signs{0, 0, 0});
    if (!(g.lo() >= 0.0)) return false;
    failure =
        "V_dot + rate V >= " + Text(g.lo()) + " at the point " + Describe(point) + " of the band";
    return true;
  }
  bool Refuted(const Box& b) {
    Box point;
    std::array<double, kDims> z{};
    for (std::size_t k = 0; k < kDims; ++k) {
      const double mid = 0.5 * b[k].lo + 0.5 * b[k].hi;
      point[k] = {mid, mid};
      z[k] = mid;
    }
    if (RefutedAt(point)) return true;
    z[5] = mode.U[5][5].hi() * (z[5] - 0.5 * (mode.centre[5].lo() + mode.centre[5].hi()));
    double norm2 = 0.0;
    for (const double x : z) norm2 += x * x;
    if (!(norm2 > 0.0)) return false;
    const double scale =
        std::sqrt(0.5 * (level_lo.lo() + level_hi.hi()) / norm2);  // any point will do: checked
    for (std::size_t k = 0; k + 1 < kDims; ++k) point[k] = {z[k] * scale, z[k] * scale};
    const double r = 0.5 * (mode.centre[5].lo() + mode.centre[5].hi()) +
                     z[5] * scale / (0.5 * (mode.U[5][5].lo() + mode.U[5][5].hi()));
    point[5] = {r, r};
    return RefutedAt(point);
  }
  // Proves g < 0 on the box's points in the band, bisecting up to kMaxDepth times.
  bool Prove(const Box& whole, int depth) {
    if (Outside(whole)) return true;
    Box b = whole;
    if (!CutToBall(&b)) return true;
    // The kink of |r| is the plane r = 0: each side is proved on its own.
    if (b[5].lo < 0.0 && b[5].hi > 0.0) {
      Box low = b, high = b;
      low[5].hi = 0.0;
      high[5].lo = 0.0;
      return Prove(low, depth) && Prove(high, depth);
    }
    std::array<double, kDims> contribution{};
    const double upper = Upper(b, &contribution);
    if (upper < 0.0) return true;
    // A point of the band where g >= 0 refutes the file's claim, wherever it lies: the box's
    // centre, or the centre moved along its z to the band's middle level.
    if (Refuted(b)) return false;
    if (depth == kMaxDepth) {
      failure = "undecided after " + std::to_string(kMaxDepth) + " bisections: " + Describe(b) +
                " (enclosure up to " + Text(upper) + ")";
      return false;
    }
    if (depth == 0) ++subdivided;
    std::size_t split = 0;
    double most = -1.0;
    for (std::size_t k = 0; k < kDims; ++k) {
      if (b[k].hi > b[k].lo && contribution[k] > most) {
        most = contribution[k];
        split = k;
      }
    }
    const double mid = 0.5 * b[split].lo + 0.5 * b[split].hi;
    Box low = b, high = b;
    low[split].hi = mid;
    high[split].lo = mid;
    return Prove(low, depth + 1) && Prove(high, depth + 1);
  }
};

bool NegativeDefinite(const Eigen::Matrix<double, kDims, kDims>& Q) {
  std::vector<std::vector<MI>> A(kDims, std::vector<MI>(kDims, MI(0.0)));
  for (std::size_t i = 0; i < kDims; ++i) {
    for (std::size_t j = 0; j < kDims; ++j)
      A[i][j] = MI(-Q(static_cast<int>(i), static_cast<int>(j)));
  }
  return PositiveDefinite(A);
}

// Replays the tree's codes from its root: every box the codes end a path with is proved (or
// shown outside the band) by Band::Prove. The tree is a hint: a box the file calls outside is
// proved like any other.
bool ReplayTree(Band* band, const Box& root, const std::string& codes, long* terminals) {
  std::vector<Box> stack{root};
  std::size_t pos = 0;
  while (!stack.empty()) {
    const Box b = stack.back();
    stack.pop_back();
    if (pos >= codes.size()) {
      band->failure = "the codes end before the tree does (" + std::to_string(codes.size()) +
                      " codes; the box " + Describe(b) + " has none)";
      return false;
    }
    const char code = codes[pos++];
    if (code >= '0' && code < static_cast<char>('0' + kDims)) {
      const auto d = static_cast<std::size_t>(code - '0');
      const double mid = 0.5 * b[d].lo + 0.5 * b[d].hi;
      Box low = b, high = b;
      low[d].hi = mid;
      high[d].lo = mid;
      stack.push_back(high);
      stack.push_back(low);  // the lower half first, as the search took it
      continue;
    }
    ++*terminals;
    if (!band->Prove(b, 0)) return false;
  }
  if (pos != codes.size()) {
    band->failure = std::to_string(codes.size() - pos) + " codes left after the tree ended";
    return false;
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// Interval linear algebra for the switches and the conclusions.
using Matrix = std::array<std::array<MI, kDims>, kDims>;

// U^-1 of an upper-triangular U (back substitution on the columns of I).
Matrix InverseUpper(const ModeConstants& m) {
  Matrix inv;
  for (std::size_t col = 0; col < kDims; ++col) {
    for (int i = static_cast<int>(kDims) - 1; i >= 0; --i) {
      const auto ui = static_cast<std::size_t>(i);
      MI s(ui == col ? 1.0 : 0.0);
      for (std::size_t j = ui + 1; j < kDims; ++j) s = s - m.U[ui][j] * inv[j][col];
      inv[ui][col] = s / m.U[ui][ui];
    }
  }
  return inv;
}

// Whether the symmetric interval matrix A (n x n) is certainly positive definite: an interval
// Cholesky whose every pivot is certainly > 0.
bool PositiveDefinite(std::vector<std::vector<MI>> A) {
  const std::size_t n = A.size();
  for (std::size_t j = 0; j < n; ++j) {
    MI s = A[j][j];
    for (std::size_t k = 0; k < j; ++k) s = s - Sqr(A[j][k]);
    if (!(s.lo() > 0.0)) return false;
    A[j][j] = Sqrt(s);
    for (std::size_t i = j + 1; i < n; ++i) {
      MI t = A[i][j];
      for (std::size_t k = 0; k < j; ++k) t = t - A[i][k] * A[j][k];
      A[i][j] = t / A[j][j];
    }
  }
  return true;
}

// Whether |M|_2 <= t for the rows x cols interval matrix M: t^2 I - M^T M positive definite
// (or M M^T, whichever is smaller).
bool SpectralNormAtMost(const std::vector<std::vector<MI>>& M, const MI& t) {
  if (!(t.lo() > 0.0)) return false;
  const std::size_t rows = M.size(), cols = M.front().size();
  const bool left = rows <= cols;  // t^2 I - M M^T (rows x rows) or t^2 I - M^T M
  const std::size_t n = left ? rows : cols;
  std::vector<std::vector<MI>> A(n, std::vector<MI>(n, MI(0.0)));
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j) {
      MI s(0.0);
      for (std::size_t k = 0; k < (left ? cols : rows); ++k)
        s = s + (left ? M[i][k] * M[j][k] : M[k][i] * M[k][j]);
      A[i][j] = (i == j ? Sqr(MI(t.lo())) : MI(0.0)) - s;
    }
  }
  return PositiveDefinite(A);
}

MI Norm(const std::vector<MI>& x) {
  MI s(0.0);
  for (const MI& v : x) s = s + Sqr(v);
  return Sqrt(s);
}

// The largest |e' + offset| over {V <= level}, offset = [offset_x, 0]: |centre_e' + offset| +
// |B|_2 sqrt(level), B = U^-1's e' rows. Whether `claimed` is at least that.
bool PlanarBoundHolds(const ModeConstants& m, const Matrix& inv, double level, double offset,
                      double claimed) {
  std::vector<std::vector<MI>> B(2, std::vector<MI>(kDims, MI(0.0)));
  for (std::size_t i = 0; i < 2; ++i) {
    for (std::size_t j = 0; j < kDims; ++j) B[i][j] = inv[i][j];
  }
  const MI centre = Norm({m.centre[0] + MI(offset), m.centre[1]});
  const MI t = (MI(claimed) - centre) / Sqrt(MI(level));
  return SpectralNormAtMost(B, t);
}

// The half extent of state i over {V <= level}: |row i of U^-1| sqrt(level).
MI HalfExtent(const Matrix& inv, std::size_t i, double level) {
  std::vector<MI> row(inv[i].begin(), inv[i].end());
  return Norm(row) * Sqrt(MI(level));
}

MI EntryTime(const Mode& m) {
  MI t(0.0);
  for (std::size_t j = 0; j + 1 < m.levels.size(); ++j) {
    MI ratio = MI(m.levels[j + 1]) / MI(m.levels[j]);
    MI log_ratio;
    mpfi_log(log_ratio.get(), ratio.get());
    t = t + log_ratio / MI(m.rates[j]);
  }
  return t;
}

std::string ModeKey(std::size_t m, const std::string& field) {
  return "mode[" + std::to_string(m) + "]." + field;
}
std::string SegmentKey(std::size_t k, const std::string& field) {
  return "segment[" + std::to_string(k) + "]." + field;
}

// The file's obligation `name`: whether it is there and passed.
bool ObligationPassed(const nlohmann::json& root, const std::string& name) {
  if (!root.contains("obligations") || !root["obligations"].is_array()) return false;
  for (const nlohmann::json& o : root["obligations"]) {
    if (o.is_object() && o.value("name", "") == name) return o.value("verdict", "") == "passed";
  }
  return false;
}

}  // namespace

namespace {

// The statement of a closed-loop file's inputs, checked for what the statement needs; each
// problem is appended to `fail` with the field named.
void ReadStatement(const nlohmann::json& root, Statement* statement,
                   std::vector<std::string>* fail) {
  detail::Reader read(fail);
  const auto has = [&](const std::string& key) {
    return root.contains("inputs") && root["inputs"].is_object() && root["inputs"].contains(key);
  };
  const auto point = [&](const std::string& key) {
    return detail::InputPoint(&read, root, key, fail);
  };
  Statement& s = *statement;
  detail::ReadGainPoints(point, &s);
  s.speed = point("speed");
  s.current = point("bound.current");
  s.d_tilde = point("bound.d_tilde");
  detail::ReadMedusaPoints(point, &s, fail);
  for (std::size_t m = 0; has(ModeKey(m, "curvature")); ++m) {
    Mode mode;
    mode.curvature = point(ModeKey(m, "curvature"));
    for (std::size_t i = 0; i < kDims; ++i) {
      mode.centre[i] = point(ModeKey(m, "centre[" + std::to_string(i) + "]"));
      for (std::size_t j = i; j < kDims; ++j)
        mode.U[i][j] = point(ModeKey(m, "U[" + std::to_string(i) + "][" + std::to_string(j) + "]"));
      if (!(mode.U[i][i] > 0.0))
        fail->push_back(ModeKey(m, "U[" + std::to_string(i) + "][" + std::to_string(i) + "]") +
                        ": must be > 0");
    }
    for (std::size_t j = 0; has(ModeKey(m, "level[" + std::to_string(j) + "]")); ++j) {
      mode.levels.push_back(point(ModeKey(m, "level[" + std::to_string(j) + "]")));
      if (!(mode.levels.back() > 0.0) || (j > 0 && !(mode.levels[j] > mode.levels[j - 1])))
        fail->push_back(ModeKey(m, "level[" + std::to_string(j) + "]") +
                        ": the levels must be > 0 and increasing");
    }
    for (std::size_t j = 0; has(ModeKey(m, "rate[" + std::to_string(j) + "]")); ++j) {
      mode.rates.push_back(point(ModeKey(m, "rate[" + std::to_string(j) + "]")));
      if (!(mode.rates.back() > 0.0))
        fail->push_back(ModeKey(m, "rate[" + std::to_string(j) + "]") + ": must be > 0");
    }
    if (mode.levels.size() < 2 || mode.rates.size() + 1 != mode.levels.size())
      fail->push_back(ModeKey(m, "levels") + ": must be at least two, with one rate a band");
    s.modes.push_back(std::move(mode));
  }
  for (std::size_t k = 0; has(SegmentKey(k, "mode")); ++k) {
    const double mode = point(SegmentKey(k, "mode"));
    const double duration = point(SegmentKey(k, "duration"));
    if (!(duration > 0.0)) fail->push_back(SegmentKey(k, "duration") + ": must be > 0");
    if (!(mode >= 0.0 && mode < static_cast<double>(s.modes.size()) && mode == std::floor(mode))) {
      fail->push_back(SegmentKey(k, "mode") + ": must name a mode");
      continue;
    }
    s.segments.emplace_back(static_cast<int>(mode), duration);
  }
  if (!fail->empty()) return;  // what follows reads the values just read
  if (s.modes.empty()) fail->push_back("inputs.mode[0]: no mode");
  if (s.segments.empty()) fail->push_back("inputs.segment[0]: no segment");
  if (!(s.k11 > 0.0 && s.k11 * s.k22 > s.k12 * s.k12))
    fail->push_back("inputs.K: not positive definite");
  if (!(s.n > 0.0)) fail->push_back("inputs.n: must be > 0");
  if (!(s.delta < 0.0)) fail->push_back("inputs.delta: must be < 0");
  if (!(s.speed > 0.0)) fail->push_back("inputs.speed: must be > 0");
  if (!(s.current >= 0.0 && s.d_tilde >= 0.0))
    fail->push_back("inputs.bound: bound.current and bound.d_tilde must be >= 0");
}

// CheckClosedLoopCertificate's work; a JSON field of the wrong type may throw (caught there).
CheckResult Check(const std::string& json_text, int threads) {
  const auto start = std::chrono::steady_clock::now();
  CheckResult out;
  out.method = CheckerLibraryVersion() + ", " + std::to_string(kBits) +
               "-bit endpoints; the path-frame field from (3.13), (4.7), (4.9), (4.11), (4.22) on "
               "second-order jets of its own (naive, centred, second-order and concave forms), "
               "each box of the file's split trees bisected to a depth of " +
               std::to_string(kMaxDepth) + " at most";
  std::vector<std::string>& fail = out.failures;
  const auto finish = [&] {
    out.ok = fail.empty();
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
  };
  nlohmann::json root;
  if (!detail::ReadRoot(json_text, "closed-loop",
                        "continuous closed-loop certificate (\"closed-loop\")", &root, &fail))
    return finish();
  if (root.value("verdict", "") != "passed") {
    fail.push_back("verdict: \"" + root.value("verdict", "") +
                   "\": the checker checks passed certificates (a failed or inconclusive one "
                   "claims nothing)");
    return finish();
  }
  const auto has = [&](const std::string& key) {
    return root.contains("inputs") && root["inputs"].is_object() && root["inputs"].contains(key);
  };
  if (has("period")) {
    fail.push_back("inputs.period: a sampled certificate; the checker checks the continuous loop");
    return finish();
  }
  Statement s{};
  ReadStatement(root, &s, &fail);
  detail::Reader read(&fail);
  if (!fail.empty()) return finish();
  if (has("thrusters.arm"))
    out.method +=
        "; the thrusters' obligation (that the unsaturated field is the plant's) is "
        "recheck's, not this checker's";

  // The bands, each from its split tree, on `threads` threads.
  const Constants c(s);
  std::vector<ModeConstants> modes;
  for (const Mode& m : s.modes) modes.emplace_back(m);
  struct Job {
    std::size_t mode, band;
    const nlohmann::json* tree;
    std::string failure;
    long evaluations{0}, subdivided{0}, terminals{0};
  };
  std::vector<Job> jobs;
  for (std::size_t m = 0; m < s.modes.size(); ++m) {
    for (std::size_t j = 0; j < s.modes[m].rates.size(); ++j) {
      const std::string name = ModeKey(m, "band[" + std::to_string(j) + "].decrease_bnb");
      if (!ObligationPassed(root, name)) {
        fail.push_back("obligations." + name + ": missing or not passed");
        continue;
      }
      const nlohmann::json* tree = nullptr;
      if (root.contains("split_trees") && root["split_trees"].is_array()) {
        for (const nlohmann::json& t : root["split_trees"]) {
          if (t.is_object() && t.value("obligation", "") == name) tree = &t;
        }
      }
      if (tree == nullptr) {
        fail.push_back("split_trees: no tree for " + name);
        continue;
      }
      jobs.push_back({m, j, tree, "", 0, 0, 0});
    }
  }
  if (!fail.empty()) return finish();
  const auto run = [&](Job* job) {
    const Mode& mode = s.modes[job->mode];
    const ModeConstants& mc = modes[job->mode];
    std::vector<std::string> local;
    detail::Reader reader(&local);
    const nlohmann::json& t = *job->tree;
    const std::string field = "split_trees (" + t.value("obligation", "") + ")";
    Box box{};
    if (!t.contains("root") || !t["root"].is_array() || t["root"].size() != kDims) {
      job->failure = field + ".root: must hold six intervals";
      return;
    }
    for (std::size_t d = 0; d < kDims; ++d) {
      const std::vector<Interval> v =
          reader.Intervals(t["root"][d], field + ".root[" + std::to_string(d) + "]");
      if (v.size() != 1) {
        job->failure = field + ".root[" + std::to_string(d) + "]: must be one interval";
        return;
      }
      box[d] = v[0];
    }
    if (!local.empty()) {
      job->failure = local.front();
      return;
    }
    // The root must hold the band's every point: |z_i| <= sqrt(level_hi), and
    // |r - centre_5| <= sqrt(level_hi) / U_55.
    const MI level_hi(mode.levels[job->band + 1]);
    const MI reach = Sqrt(level_hi);
    const MI r_span = mc.centre[5] + MI(-reach.hi(), reach.hi()) / mc.U[5][5];
    for (std::size_t d = 0; d < kDims; ++d) {
      const double lo = d + 1 < kDims ? -reach.hi() : r_span.lo();
      const double hi = d + 1 < kDims ? reach.hi() : r_span.hi();
      if (!(box[d].lo <= lo && box[d].hi >= hi)) {
        job->failure = field + ".root[" + std::to_string(d) + "]: [" + Text(box[d].lo) + ", " +
                       Text(box[d].hi) + "] does not hold the band's [" + Text(lo) + ", " +
                       Text(hi) + "]";
        return;
      }
    }
    if (!t.contains("codes") || !t["codes"].is_string()) {
      job->failure = field + ".codes: must be a string";
      return;
    }
    Band band{c, mc, MI(mode.rates[job->band]), MI(mode.levels[job->band]), level_hi, 0, 0, ""};
    if (!ReplayTree(&band, box, t["codes"].get<std::string>(), &job->terminals))
      job->failure = field + ": " + band.failure;
    job->evaluations = band.evaluations;
    job->subdivided = band.subdivided;
  };
  std::atomic<std::size_t> next{0};
  const auto work = [&] {
    for (std::size_t i = next++; i < jobs.size(); i = next++) run(&jobs[i]);
  };
  std::vector<std::thread> pool;
  for (int k = 1; k < std::min<int>(std::max(threads, 1), static_cast<int>(jobs.size())); ++k) {
    pool.emplace_back([&work] {
      work();
      mpfr_free_cache2(MPFR_FREE_LOCAL_CACHE);  // the thread's own constants (pi, log 2), freed
    });
  }
  work();
  for (std::thread& t : pool) t.join();
  for (const Job& job : jobs) {
    if (!job.failure.empty()) fail.push_back(job.failure);
    out.leaves += job.terminals;
    out.evaluations += job.evaluations;
    out.subdivided += job.subdivided;
  }

  // Dwell and entry at each switch.
  std::vector<Matrix> inverse;
  inverse.reserve(modes.size());
  for (const ModeConstants& m : modes) inverse.push_back(InverseUpper(m));
  for (std::size_t k = 0; k + 1 < s.segments.size(); ++k) {
    const Mode& from = s.modes[static_cast<std::size_t>(s.segments[k].first)];
    const Mode& to = s.modes[static_cast<std::size_t>(s.segments[k + 1].first)];
    const ModeConstants& mf = modes[static_cast<std::size_t>(s.segments[k].first)];
    const ModeConstants& mt = modes[static_cast<std::size_t>(s.segments[k + 1].first)];
    if (!(EntryTime(from).hi() <= s.segments[k].second))
      fail.push_back(SegmentKey(k, "dwell") + ": the entry time " + Text(EntryTime(from).hi()) +
                     " s exceeds the segment's " + Text(s.segments[k].second) + " s");
    // {V_from <= level[0]} in {V_to <= level[L]}: |U_to U_from^-1|_2 sqrt(level[0]) +
    // |U_to (centre_from - centre_to)| <= sqrt(level[L]).
    const Matrix& inv = inverse[static_cast<std::size_t>(s.segments[k].first)];
    std::vector<std::vector<MI>> A(kDims, std::vector<MI>(kDims, MI(0.0)));
    std::vector<MI> shift(kDims, MI(0.0));
    for (std::size_t i = 0; i < kDims; ++i) {
      for (std::size_t j = 0; j < kDims; ++j) {
        MI sum(0.0);
        for (std::size_t l = i; l < kDims; ++l) sum = sum + mt.U[i][l] * inv[l][j];
        A[i][j] = sum;
      }
      MI sum(0.0);
      for (std::size_t l = i; l < kDims; ++l)
        sum = sum + mt.U[i][l] * (mf.centre[l] - mt.centre[l]);
      shift[i] = sum;
    }
    const MI t = (Sqrt(MI(to.levels.back())) - Norm(shift)) / Sqrt(MI(from.levels.front()));
    if (!SpectralNormAtMost(A, t))
      fail.push_back(SegmentKey(k, "entry") + ": {V <= level[0]} of mode " +
                     std::to_string(s.segments[k].first) + " not proved inside {V <= level[L]} " +
                     "of mode " + std::to_string(s.segments[k + 1].first));
  }

  // The conclusions that follow from the sets' shapes: each mode's |e'|, |e| and entry time, and
  // the union's |e'|, |e|, u, |v|, |phi|, |r|. (bound.u_tilde and bound.r_tilde, enclosed by the
  // certifier on a box cover of the sets, and the thrusters' forces are recomputed by recheck,
  // not here.)
  // A bound.* conclusion claims its interval: its lower end must be 0 or below (the sets'
  // bounds are upper bounds).
  const auto conclusion = [&](const std::string& key, Interval* b) {
    const std::size_t before = fail.size();
    *b = read.Bounds(root, "conclusions", key);
    if (fail.size() != before) return false;  // missing or malformed: nothing to compare
    if (key.find("range.") == std::string::npos && !(b->lo <= 0.0))
      fail.push_back("conclusions." + key + ": a lower end above 0 (" + Text(b->lo) +
                     ") is not proved");
    return true;
  };
  std::vector<bool> used(s.modes.size(), false);
  for (const auto& [mode, duration] : s.segments) used[static_cast<std::size_t>(mode)] = true;
  Interval union_e_prime{}, union_e{}, u_range{}, v_bound{}, phi_bound{}, r_bound{};
  const bool have = conclusion("bound.e_prime", &union_e_prime) &&
                    conclusion("bound.e", &union_e) && conclusion("range.u", &u_range) &&
                    conclusion("bound.v", &v_bound) && conclusion("bound.phi", &phi_bound) &&
                    conclusion("bound.r", &r_bound);
  for (std::size_t m = 0; m < s.modes.size() && have; ++m) {
    if (!used[m]) continue;
    const Mode& mode = s.modes[m];
    const ModeConstants& mc = modes[m];
    const Matrix& inv = inverse[m];
    const double level = mode.levels.back();
    struct Planar {
      const char* key;
      double level, offset;
    };
    for (const Planar& p : {Planar{"bound.e_prime", level, 0.0}, Planar{"bound.e", level, s.delta},
                            Planar{"bound.e_prime_inner", mode.levels.front(), 0.0},
                            Planar{"bound.e_inner", mode.levels.front(), s.delta}}) {
      Interval b{};
      if (!conclusion(ModeKey(m, p.key), &b)) continue;
      if (!PlanarBoundHolds(mc, inv, p.level, p.offset, b.hi))
        fail.push_back("conclusions." + ModeKey(m, p.key) + ": " + Text(b.hi) +
                       " not proved on the mode's set");
    }
    for (const Planar& p :
         {Planar{"bound.e_prime", level, 0.0}, Planar{"bound.e", level, s.delta}}) {
      const double claimed = std::string(p.key) == "bound.e" ? union_e.hi : union_e_prime.hi;
      if (!PlanarBoundHolds(mc, inv, p.level, p.offset, claimed))
        fail.push_back("conclusions." + std::string(p.key) + ": " + Text(claimed) +
                       " not proved on mode " + std::to_string(m) + "'s set");
    }
    Interval entry{};
    if (conclusion(ModeKey(m, "entry_time"), &entry) && !(EntryTime(mode).hi() <= entry.hi))
      fail.push_back("conclusions." + ModeKey(m, "entry_time") + ": below the bands' " +
                     Text(EntryTime(mode).hi()) + " s");
    const MI du = HalfExtent(inv, 2, level);
    if (!((mc.centre[2] - du).lo() >= u_range.lo && (mc.centre[2] + du).hi() <= u_range.hi))
      fail.push_back("conclusions.range.u: does not hold mode " + std::to_string(m) + "'s set");
    struct Extent {
      const char* key;
      std::size_t state;
      const Interval& claimed;
    };
    for (const Extent& e : {Extent{"bound.v", 3, v_bound}, Extent{"bound.phi", 4, phi_bound},
                            Extent{"bound.r", 5, r_bound}}) {
      if (!((Abs(mc.centre[e.state]) + HalfExtent(inv, e.state, level)).hi() <= e.claimed.hi))
        fail.push_back("conclusions." + std::string(e.key) + ": does not hold mode " +
                       std::to_string(m) + "'s set");
    }
  }
  return finish();
}

}  // namespace

ClosedLoopProbe ProbeClosedLoopBand(const std::string& json_text, std::size_t mode, double rate,
                                    const std::array<double, 6>& y, double half_width) {
  ClosedLoopProbe out{NAN, NAN, NAN};
  std::vector<std::string> fail;
  Statement s{};
  try {
    ReadStatement(nlohmann::json::parse(json_text), &s, &fail);
  } catch (const nlohmann::json::exception&) {
    return out;
  }
  if (!fail.empty() || mode >= s.modes.size()) return out;
  const Constants c(s);
  const ModeConstants m(s.modes[mode]);
  std::array<MI, kDims> point;
  Box box{};
  for (std::size_t k = 0; k < kDims; ++k) {
    point[k] = MI(y[k]);
    box[k] = {y[k] - half_width, y[k] + half_width};
  }
  const MI g = Decrease<MI>(c, m, MI(rate), point, Signs{0, 0, 0});
  out.point_lo = g.lo();
  out.point_hi = g.hi();
  Band band{c, m, MI(rate), MI(0.0), MI(INFINITY), 0, 0, ""};
  std::array<double, kDims> contribution{};
  if (box[5].lo < 0.0 && box[5].hi > 0.0) return out;  // one side of r = 0, as Band::Prove splits
  out.box_upper = band.Upper(box, &contribution);
  return out;
}

CheckResult CheckClosedLoopCertificate(const std::string& json_text, int threads) {
  try {
    return Check(json_text, threads);
  } catch (const nlohmann::json::exception& e) {
    CheckResult out;
    out.failures.push_back(std::string("a field of the wrong type: ") + e.what());
    return out;
  }
}

}  // namespace shoal::checker
