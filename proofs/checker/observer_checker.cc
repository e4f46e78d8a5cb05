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

// Two-sided bounds [lo, hi] on an extreme eigenvalue of the symmetric `a` (lambda_max with
// `max`, else lambda_min), each proved exactly and sharpened by 100 bisections inside the file's
// double enclosure [file_lo, file_hi]:
//   lambda_min >= t  iff  a - t I >= 0,     lambda_min <= t  iff  a - t I is not > 0;
//   lambda_max <= t  iff  t I - a >= 0,     lambda_max >= t  iff  t I - a is not > 0.
// False (with the side in `*side`) when the file's own bound does not hold. The file's bounds are
// rounded outward to doubles; the sharpened ones are within about 2^-100 of the eigenvalue, so
// what the file derives from them is checked against tighter numbers.
struct Bracket {
  Rational lo, hi;
};
bool EncloseEigenvalue(const Matrix4& a, double file_lo, double file_hi, bool max, Bracket* out,
                       std::string* side) {
  // at_least(t): the eigenvalue is >= t; at_most(t): it is <= t.
  auto at_least = [&](const Rational& t) {
    return max ? !Semidefinite(Shifted(a, t, true), true)
               : Semidefinite(Shifted(a, t, false), false);
  };
  auto at_most = [&](const Rational& t) {
    return max ? Semidefinite(Shifted(a, t, true), false)
               : !Semidefinite(Shifted(a, t, false), true);
  };
  const Rational half(0.5);
  Rational lo(file_lo), hi(file_hi);
  if (!at_least(lo)) {
    *side = ">= " + std::to_string(file_lo);
    return false;
  }
  if (!at_most(hi)) {
    *side = "<= " + std::to_string(file_hi);
    return false;
  }
  Rational other = hi;
  for (int step = 0; step < 100; ++step) {
    const Rational mid = (lo + other) * half;
    (at_least(mid) ? lo : other) = mid;
  }
  other = lo;
  for (int step = 0; step < 100; ++step) {
    const Rational mid = (hi + other) * half;
    (at_most(mid) ? hi : other) = mid;
  }
  *out = {lo, hi};
  return true;
}

// The solution P of the Lyapunov equation L^T P + P L + Q = 0 as ten equations (the upper
// triangle) in P's ten entries, solved exactly; false when the system is singular (then two
// eigenvalues of L sum to 0, so L is not Hurwitz).
bool SolveLyapunov(const Matrix4& l, const Matrix4& q, Matrix4* p);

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

bool SolveLyapunov(const Matrix4& l, const Matrix4& q, Matrix4* p) {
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
  std::array<Rational, kUnknowns> x;
  if (!Solve(m, rhs, &x)) return false;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) (*p)[i][j] = x[Unknown(i, j)];
  }
  return true;
}

// Whether l - t I is Hurwitz (every eigenvalue of l has real part < t), by Lyapunov's theorem
// both ways: it is iff the solution of (l - t I)^T X + X (l - t I) + I = 0 exists and X > 0.
bool HurwitzShifted(const Matrix4& l, const Rational& t) {
  Matrix4 shifted = l, identity;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) identity[i][j] = Rational(i == j ? 1.0 : 0.0);
    shifted[i][i] = l[i][i] - t;
  }
  Matrix4 x;
  return SolveLyapunov(shifted, identity, &x) && Semidefinite(x, true);
}

// [lo, hi] as an MPFI interval.
MI Hull(const Rational& lo, const Rational& hi) {
  MI a = lo.Enclosure(), b = hi.Enclosure(), out;
  mpfi_union(out.get(), a.get(), b.get());
  return out;
}

std::string Text(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.17g", x);
  return buffer;
}

// The checks, their findings in out->failures.
void Check(const std::string& json_text, CheckResult* result) {
  CheckResult& out = *result;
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
    return;
  }
  if (!root.is_object() || root.value("proposition", "") != "5.27") {
    fail.push_back("proposition: not an observer certificate (5.27)");
    return;
  }
  if (root.value("verdict", "") != "passed") {
    fail.push_back("verdict: the checker checks passed certificates only");
    return;
  }
  detail::Reader read(&fail);
  auto point = [&](const std::string& group, const std::string& key) {
    const std::size_t before = fail.size();
    const detail::Interval b = read.Bounds(root, group, key);
    if (fail.size() == before && b.lo != b.hi)
      read.Fail(group + "." + key, "must be a point (an input)");
    return b.lo;
  };
  const std::size_t before_kind = fail.size();
  const double kind = point("inputs", "kind");
  if (fail.size() == before_kind && kind != 0.0 && kind != 1.0)
    read.Fail("inputs.kind", "must be 0 (upper) or 1 (lower)");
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
  const detail::Interval level_file = read.Bounds(root, "conclusions", "invariant_level");
  const detail::Interval max_re = read.Bounds(root, "conclusions", "max_re_eig_L");
  if (!fail.empty()) return;
  if (!(theta > 0.0 && theta < 1.0)) fail.push_back("inputs.theta: must be in (0, 1)");
  if (!(v >= 0.0)) fail.push_back("inputs.bound.v: must be >= 0");
  if (!(pd_ddot >= 0.0)) fail.push_back("inputs.bound.pd_ddot: must be >= 0");
  for (int i = 0; i < 4; ++i) {
    for (int j = i + 1; j < 4; ++j) {
      if ((q[i][j] - q[j][i]).Sign() != 0) {
        fail.push_back("inputs.Q[" + std::to_string(i) + "][" + std::to_string(j) +
                       "]: not equal to Q[" + std::to_string(j) + "][" + std::to_string(i) +
                       "] (Q must be symmetric)");
      }
    }
  }
  if (!fail.empty()) return;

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
  // (5.24), L^T P + P L + Q = 0.
  Matrix4 p;
  if (!SolveLyapunov(l, q, &p)) {
    fail.push_back("lyapunov_solution_5_24: the system of (5.24) is singular");
    return;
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
  // The file's eigenvalue enclosures, each side proved, then sharpened.
  Bracket min_q, min_p, max_p;
  std::string side;
  if (!EncloseEigenvalue(q, lambda_min_q.lo, lambda_min_q.hi, false, &min_q, &side))
    fail.push_back("conclusions.lambda_min_Q: lambda_min(Q) " + side + " fails");
  if (!EncloseEigenvalue(p, lambda_min_p.lo, lambda_min_p.hi, false, &min_p, &side))
    fail.push_back("conclusions.lambda_min_P: lambda_min(P) " + side + " fails");
  if (!EncloseEigenvalue(p, lambda_max_p.lo, lambda_max_p.hi, true, &max_p, &side))
    fail.push_back("conclusions.lambda_max_P: lambda_max(P) " + side + " fails");
  // max Re eig(L) in the file's [lo, hi]: L - lo I is not Hurwitz (max Re >= lo), and L - t I is
  // for t just above hi (max Re < t). Hurwitz is strict, so an eigenvalue exactly at hi (a double
  // pole of a critically damped design) needs t > hi: t = hi + 2^-100 (1 + |hi|), so this side
  // holds to within that.
  const Rational slack = Rational(std::ldexp(1.0, -100)) * Rational(1.0 + std::abs(max_re.hi));
  if (!HurwitzShifted(l, Rational(max_re.hi) + slack)) {
    fail.push_back("conclusions.max_re_eig_L: max Re eig(L) <= " + Text(max_re.hi) +
                   " (to 2^-100) fails");
  }
  if (HurwitzShifted(l, Rational(max_re.lo)))
    fail.push_back("conclusions.max_re_eig_L: max Re eig(L) >= " + Text(max_re.lo) + " fails");
  if (!fail.empty()) return;
  // |b| = |v| (upper: b = [R(psi) [0, v]; 0]) or <= sqrt(v^2 + pd_ddot^2) (lower: b_L =
  // [R(psi) [0, v]; pd_ddot]); the file's enclosure must contain it.
  const MI b = kind == 0.0 ? MI(v) : Sqrt(Sqr(MI(v)) + Sqr(MI(pd_ddot)));
  const MI lambda_max = Hull(max_p.lo, max_p.hi);
  const MI lambda_min = Hull(min_p.lo, min_p.hi);
  // (5.27): V_dot <= -(1 - theta) x^T Q x wherever |x| >= 2 lambda_max(P) |b| / (theta
  // lambda_min(Q)); the invariant level lambda_max(P) r^2 and [beyond] the ultimate bound
  // r sqrt(lambda_max(P) / lambda_min(P)). Each from the checker's own enclosures, each inside the
  // file's.
  const MI r = MI(2.0) * lambda_max * b / (MI(theta) * Hull(min_q.lo, min_q.hi));
  const MI level = lambda_max * Sqr(r);
  const MI u = r * Sqrt(lambda_max / lambda_min);
  const struct {
    const char* key;
    const MI* value;
    detail::Interval file;
  } derived[] = {{"b_norm", &b, b_norm},
                 {"decrease_radius", &r, radius},
                 {"invariant_level", &level, level_file},
                 {"ultimate_bound", &u, ultimate}};
  for (const auto& d : derived) {
    if (!d.value->Within(d.file.lo, d.file.hi)) {
      fail.push_back(std::string("conclusions.") + d.key + ": the checker's enclosure [" +
                     Text(d.value->lo()) + ", " + Text(d.value->hi()) +
                     "] is not within the file's [" + Text(d.file.lo) + ", " + Text(d.file.hi) +
                     "]");
    }
  }
  out.leaves = 0;
  out.evaluations = 1;
  out.ok = fail.empty();
}

}  // namespace

CheckResult CheckObserverCertificate(const std::string& json_text) {
  const auto start = std::chrono::steady_clock::now();
  CheckResult out;
  Check(json_text, &out);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace shoal::checker
