// The independent checker of observer certificates, (5.24)-(5.27) (checker.h). It shares nothing
// with the certifier (proofs/observer_cert.cc: FLINT's exact rationals, Arb's root isolation) but
// the file: its own reading (cover.h's Reader), its own exact linear algebra on GMP's rationals
// (the inputs are doubles, so (5.24) is solved exactly), MPFI for the radius and the square root,
// and the matrices written from the thesis's statement (EQUATIONS.md, Sec. 5.1.3 and the lower
// segment's (5.43)).
#include <array>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include <gmp.h>
#include <nlohmann/json.hpp>

#include "proofs/checker/checker.h"
#include "proofs/checker/cover.h"
#include "proofs/checker/mpfi_interval.h"

namespace shoal::checker {

namespace {

constexpr mpfr_prec_t kBits = 128;
using MI = detail::Mpfi<kBits>;
// The unknowns of (5.24): P's upper triangle, row by row (P is symmetric).
constexpr int kUnknowns = 10;

// An exact rational (GMP's mpq) with value semantics: the inputs are doubles, so (5.24)'s
// solution and every definiteness test below are exact.
class Rational {
 public:
  Rational() { mpq_init(v_); }
  explicit Rational(double x) : Rational() { mpq_set_d(v_, x); }
  Rational(const Rational& o) : Rational() { mpq_set(v_, o.v_); }
  Rational& operator=(const Rational& o) {
    if (this != &o) mpq_set(v_, o.v_);
    return *this;
  }
  ~Rational() { mpq_clear(v_); }
  friend Rational operator+(const Rational& a, const Rational& b) { return Op(mpq_add, a, b); }
  friend Rational operator-(const Rational& a, const Rational& b) { return Op(mpq_sub, a, b); }
  friend Rational operator*(const Rational& a, const Rational& b) { return Op(mpq_mul, a, b); }
  friend Rational operator/(const Rational& a, const Rational& b) { return Op(mpq_div, a, b); }
  [[nodiscard]] int Sign() const { return mpq_sgn(v_); }
  [[nodiscard]] int Compare(double x) const { return mpq_cmp(v_, Rational(x).v_); }
  /// An MPFI enclosure of the exact value.
  [[nodiscard]] MI Enclosure() const {
    MI out;
    mpfi_set_q(out.get(), v_);
    return out;
  }
  /// The nearest double (for messages only).
  [[nodiscard]] double Approximate() const { return mpq_get_d(v_); }

 private:
  static Rational Op(void (*f)(mpq_ptr, mpq_srcptr, mpq_srcptr), const Rational& a,
                     const Rational& b) {
    Rational r;
    f(r.v_, a.v_, b.v_);
    return r;
  }
  mpq_t v_;
};
using Matrix4 = std::array<std::array<Rational, 4>, 4>;

int Unknown(int i, int j) {
  if (i > j) return Unknown(j, i);
  return i * 4 - i * (i - 1) / 2 + (j - i);
}

// Whether the symmetric matrix `a` is positive semidefinite (or definite with `strict`), by an
// exact LDL^T: each pivot > 0, or 0 with its column below it all 0 (a zero row of a semidefinite
// matrix; then the rest is the trailing block's). Exact, so it decides.
bool Semidefinite(Matrix4 a, bool strict) {
  for (int k = 0; k < 4; ++k) {
    const Rational pivot = a[k][k];
    if (pivot.Sign() > 0) {
      for (int i = k + 1; i < 4; ++i) {
        const Rational l = a[i][k] / pivot;
        for (int j = k + 1; j <= i; ++j) {
          a[i][j] = a[i][j] - l * a[j][k];
          a[j][i] = a[i][j];
        }
      }
      continue;
    }
    if (strict || pivot.Sign() < 0) return false;
    for (int i = k + 1; i < 4; ++i) {
      if (a[i][k].Sign() != 0) return false;
    }
  }
  return true;
}

// a - t I (or t I - a with `flip`).
Matrix4 Shifted(const Matrix4& a, const Rational& t, bool flip) {
  Matrix4 out = a;
  for (int i = 0; i < 4; ++i) out[i][i] = flip ? t - a[i][i] : a[i][i] - t;
  if (flip) {
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j < 4; ++j) {
        if (i != j) out[i][j] = Rational(0.0) - a[i][j];
      }
    }
  }
  return out;
}

// A bound on an extreme eigenvalue of `a`, proved by exact semidefiniteness and sharpened by 100
// bisections between the file's double bounds [lo, hi]: with `upper`, the smallest t found with
// t I - a >= 0 (lambda_max <= t), starting from hi; otherwise the largest t with a - t I >= 0
// (lambda_min >= t), starting from lo. False when the file's own bound does not hold. (The
// file's bounds are rounded outward to doubles; the sharpened ones are within about 2^-100 of the
// eigenvalue, so what the file derives from them is checked against tighter numbers.)
bool EigenBound(const Matrix4& a, double lo, double hi, bool upper, Rational* bound) {
  Rational proved(upper ? hi : lo);
  Rational other(upper ? lo : hi);
  if (!Semidefinite(Shifted(a, proved, upper), false)) return false;
  const Rational half(0.5);
  for (int step = 0; step < 100; ++step) {
    const Rational mid = (proved + other) * half;
    if (Semidefinite(Shifted(a, mid, upper), false)) {
      proved = mid;
    } else {
      other = mid;
    }
  }
  *bound = proved;
  return true;
}

// The solution of m x = y by exact Gaussian elimination; false when m is singular.
bool Solve(std::array<std::array<Rational, kUnknowns>, kUnknowns> m,
           std::array<Rational, kUnknowns> y, std::array<Rational, kUnknowns>* x) {
  for (int k = 0; k < kUnknowns; ++k) {
    int pivot = k;
    while (pivot < kUnknowns && m[pivot][k].Sign() == 0) ++pivot;
    if (pivot == kUnknowns) return false;
    std::swap(m[k], m[pivot]);
    std::swap(y[k], y[pivot]);
    for (int i = k + 1; i < kUnknowns; ++i) {
      if (m[i][k].Sign() == 0) continue;
      const Rational l = m[i][k] / m[k][k];
      for (int j = k; j < kUnknowns; ++j) m[i][j] = m[i][j] - l * m[k][j];
      y[i] = y[i] - l * y[k];
    }
  }
  for (int k = kUnknowns - 1; k >= 0; --k) {
    Rational s = y[k];
    for (int j = k + 1; j < kUnknowns; ++j) s = s - m[k][j] * (*x)[j];
    (*x)[k] = s / m[k][k];
  }
  return true;
}

std::string Text(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.17g", x);
  return buffer;
}

}  // namespace

CheckResult CheckObserverCertificate(const std::string& json_text) {
  const auto start = std::chrono::steady_clock::now();
  CheckResult out;
  out.method = CheckerLibraryVersion() + " and GMP " + gmp_version +
               " rationals; L = A - Ko C and |b| from the thesis's (5.20)/(5.43), (5.24) solved "
               "exactly, definiteness by exact LDL^T, the radius on " +
               std::to_string(kBits) + "-bit intervals";
  std::vector<std::string>& fail = out.failures;
  nlohmann::json root;
  try {
    root = nlohmann::json::parse(json_text);
  } catch (const nlohmann::json::exception& e) {
    fail.push_back(std::string("the file is not JSON: ") + e.what());
    return out;
  }
  if (!root.is_object() || root.value("proposition", "") != "5.27") {
    fail.push_back("proposition: not an observer certificate (5.27)");
    return out;
  }
  if (root.value("verdict", "") != "passed") {
    fail.push_back("verdict: the checker checks passed certificates only");
    return out;
  }
  detail::Reader read(&fail);
  auto point = [&](const std::string& group, const std::string& key) {
    const detail::Interval b = read.Bounds(root, group, key);
    if (b.lo != b.hi) read.Fail(group + "." + key, "must be a point (an input)");
    return b.lo;
  };
  const double kind = point("inputs", "kind");
  if (kind != 0.0 && kind != 1.0) read.Fail("inputs.kind", "must be 0 (upper) or 1 (lower)");
  std::array<std::array<double, 2>, 4> ko{};
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 2; ++j)
      ko[i][j] = point("inputs", "Ko[" + std::to_string(i) + "][" + std::to_string(j) + "]");
  }
  Matrix4 q;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j)
      q[i][j] =
          Rational(point("inputs", "Q[" + std::to_string(i) + "][" + std::to_string(j) + "]"));
  }
  const double theta = point("inputs", "theta");
  const double v = point("inputs", "bound.v");
  const double pd_ddot = point("inputs", "bound.pd_ddot");
  std::array<detail::Interval, kUnknowns> p_file;
  for (int i = 0; i < 4; ++i) {
    for (int j = i; j < 4; ++j) {
      p_file[Unknown(i, j)] = read.Bounds(
          root, "conclusions", "P[" + std::to_string(i) + "][" + std::to_string(j) + "]");
    }
  }
  const detail::Interval lambda_min_q = read.Bounds(root, "conclusions", "lambda_min_Q");
  const detail::Interval lambda_min_p = read.Bounds(root, "conclusions", "lambda_min_P");
  const detail::Interval lambda_max_p = read.Bounds(root, "conclusions", "lambda_max_P");
  const detail::Interval b_norm = read.Bounds(root, "conclusions", "b_norm");
  const detail::Interval radius = read.Bounds(root, "conclusions", "decrease_radius");
  const detail::Interval ultimate = read.Bounds(root, "conclusions", "ultimate_bound");
  if (!fail.empty()) return out;
  if (!(theta > 0.0 && theta < 1.0)) fail.push_back("inputs.theta: must be in (0, 1)");
  if (!(v >= 0.0) || !(pd_ddot >= 0.0)) fail.push_back("inputs.bound: must be >= 0");
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      if ((q[i][j] - q[j][i]).Sign() != 0) fail.push_back("inputs.Q: not symmetric");
    }
  }
  if (!fail.empty()) return out;

  // The error dynamics x_tilde_dot = L x_tilde + b, L = A - Ko C with C = [I2, 0]:
  // A = [[0, I2], [0, 0]] (upper segment, (5.20)) or [[0, -I2], [0, 0]] (lower, (5.43)).
  const double sign = kind == 0.0 ? 1.0 : -1.0;
  Matrix4 l;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      const double a = (i < 2 && j == i + 2) ? sign : 0.0;
      l[i][j] = Rational(a) - Rational(j < 2 ? ko[i][j] : 0.0);
    }
  }
  // (5.24), L^T P + P L = -Q, as ten equations (the upper triangle) in P's ten entries.
  std::array<std::array<Rational, kUnknowns>, kUnknowns> m;
  std::array<Rational, kUnknowns> rhs;
  for (int a = 0; a < 4; ++a) {
    for (int b = a; b < 4; ++b) {
      const int row = Unknown(a, b);
      // (L^T P)_ab = sum_k L_ka P_kb, (P L)_ab = sum_k P_ak L_kb.
      for (int k = 0; k < 4; ++k) {
        m[row][Unknown(k, b)] = m[row][Unknown(k, b)] + l[k][a];
        m[row][Unknown(a, k)] = m[row][Unknown(a, k)] + l[k][b];
      }
      rhs[row] = Rational(0.0) - q[a][b];
    }
  }
  std::array<Rational, kUnknowns> p_exact;
  if (!Solve(m, rhs, &p_exact)) {
    fail.push_back("lyapunov_solution_5_24: the system of (5.24) is singular");
    return out;
  }
  Matrix4 p;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) p[i][j] = p_exact[Unknown(i, j)];
  }
  for (int i = 0; i < 4; ++i) {
    for (int j = i; j < 4; ++j) {
      const detail::Interval& f = p_file[Unknown(i, j)];
      if (p[i][j].Compare(f.lo) < 0 || p[i][j].Compare(f.hi) > 0) {
        fail.push_back("conclusions.P[" + std::to_string(i) + "][" + std::to_string(j) +
                       "]: the solution of (5.24) is about " + Text(p[i][j].Approximate()) +
                       ", not within the file's [" + Text(f.lo) + ", " + Text(f.hi) + "]");
      }
    }
  }
  // Q > 0 and P > 0: then L^T P + P L = -Q < 0 with P > 0 makes L Hurwitz (Lyapunov), and the
  // solution is unique (no two eigenvalues of L sum to 0).
  if (!Semidefinite(q, true)) fail.push_back("Q_positive_definite: Q is not certainly > 0");
  if (!Semidefinite(p, true)) fail.push_back("P_positive_definite: P is not certainly > 0");
  // The file's eigenvalue bounds: lambda_min(Q) >= lo, lambda_min(P) >= lo, lambda_max(P) <= hi,
  // each proved, then sharpened for the radius below.
  Rational min_q, min_p, max_p;
  if (!(lambda_min_q.lo > 0.0) || !EigenBound(q, lambda_min_q.lo, lambda_min_q.hi, false, &min_q))
    fail.push_back("conclusions.lambda_min_Q: lambda_min(Q) >= " + Text(lambda_min_q.lo) +
                   " fails");
  if (!(lambda_min_p.lo > 0.0) || !EigenBound(p, lambda_min_p.lo, lambda_min_p.hi, false, &min_p))
    fail.push_back("conclusions.lambda_min_P: lambda_min(P) >= " + Text(lambda_min_p.lo) +
                   " fails");
  if (!EigenBound(p, lambda_max_p.lo, lambda_max_p.hi, true, &max_p))
    fail.push_back("conclusions.lambda_max_P: lambda_max(P) <= " + Text(lambda_max_p.hi) +
                   " fails");
  if (!fail.empty()) return out;
  // |b| <= |v| (upper: b = [R(psi) [0, v]; 0]) or sqrt(v^2 + pd_ddot^2) (lower: b_L =
  // [R(psi) [0, v]; pd_ddot]).
  const MI b = kind == 0.0 ? MI(v) : Sqrt(Sqr(MI(v)) + Sqr(MI(pd_ddot)));
  if (!b.Within(-INFINITY, b_norm.hi))
    fail.push_back("conclusions.b_norm: |b| <= " + Text(b_norm.hi) + " fails");
  // (5.27): V_dot <= -(1 - theta) x^T Q x wherever |x| >= 2 lambda_max(P) |b| / (theta
  // lambda_min(Q)); with the bounds just checked, that radius is at most r below.
  const MI r = MI(2.0) * max_p.Enclosure() * b / (MI(theta) * min_q.Enclosure());
  if (!r.Within(-INFINITY, radius.hi)) {
    fail.push_back("conclusions.decrease_radius: the radius of (5.27) is up to " + Text(r.hi()) +
                   ", above the file's " + Text(radius.hi));
  }
  // [beyond] the ultimate bound r sqrt(lambda_max(P) / lambda_min(P)).
  const MI u = r * Sqrt(max_p.Enclosure() / min_p.Enclosure());
  if (!u.Within(-INFINITY, ultimate.hi)) {
    fail.push_back("conclusions.ultimate_bound: r sqrt(lambda_max(P) / lambda_min(P)) is up to " +
                   Text(u.hi()) + ", above the file's " + Text(ultimate.hi));
  }
  out.leaves = 0;
  out.evaluations = 1;
  out.ok = fail.empty();
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace shoal::checker
