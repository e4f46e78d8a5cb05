#include "proofs/observer_cert.h"

// Arb and FLINT stay private to proofs/: only this file sees them.
#include <acb.h>
#include <arb.h>
#include <arb_fmpz_poly.h>
#include <flint/fmpq.h>
#include <flint/fmpq_mat.h>
#include <flint/fmpz.h>
#include <flint/fmpz_mat.h>
#include <flint/fmpz_poly.h>
#include <flint/fmpz_poly_factor.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/common/validate.h"

namespace shoal::proofs {

namespace {

// Working precision of the ball arithmetic on root enclosures (bits), and the relative
// accuracy the roots are isolated to: far beyond the 53 bits of the doubles they are rounded to.
constexpr slong kPrec = 128;
constexpr int kN = 4;

// ---- Thin owners of FLINT/Arb objects (non-copyable) ---------------------------------------

// One owner for the types with init(x) / clear(x): fmpz, fmpz_poly, arb.
template <typename T, void (*Init)(T*), void (*Clear)(T*)>
struct Owned {
  T v[1];
  Owned() { Init(v); }
  ~Owned() { Clear(v); }
  Owned(const Owned&) = delete;
  Owned& operator=(const Owned&) = delete;
};
using Fmpz = Owned<fmpz, fmpz_init, fmpz_clear>;
using FmpzPoly = Owned<fmpz_poly_struct, fmpz_poly_init, fmpz_poly_clear>;
using Arb = Owned<arb_struct, arb_init, arb_clear>;

struct FmpqMat {
  fmpq_mat_t v;
  FmpqMat(slong rows, slong cols) { fmpq_mat_init(v, rows, cols); }
  ~FmpqMat() { fmpq_mat_clear(v); }
  FmpqMat(const FmpqMat&) = delete;
  FmpqMat& operator=(const FmpqMat&) = delete;
  fmpq* operator()(slong i, slong j) const { return fmpq_mat_entry(v, i, j); }
};

struct AcbVec {
  acb_ptr v;
  slong n;
  explicit AcbVec(slong size) : v(_acb_vec_init(size)), n(size) {}
  ~AcbVec() { _acb_vec_clear(v, n); }
  AcbVec(const AcbVec&) = delete;
  AcbVec& operator=(const AcbVec&) = delete;
  acb_ptr operator[](slong i) const { return v + i; }
};

// ---- Exact values and outward rounding -----------------------------------------------------

// x as the exact dyadic rational m 2^e it is.
void SetExact(fmpq_t q, double x) {
  int e = 0;
  const double f = std::frexp(x, &e);  // x = f 2^e, |f| in [1/2, 1)
  const double m = std::ldexp(f, 53);  // an integer, |m| < 2^53
  e -= 53;
  Fmpz num, den;
  // (fmpz_set_d, fmpq_sub and fmpz_mul_si are library calls: the header-inline fmpz_set_si and
  // fmpz_neg would call GMP directly, which shoal_proofs does not link.)
  fmpz_set_d(num.v, m);  // exact for an integer-valued double
  fmpz_one(den.v);
  if (e >= 0) {
    fmpz_mul_2exp(num.v, num.v, static_cast<ulong>(e));
  } else {
    fmpz_mul_2exp(den.v, den.v, static_cast<ulong>(-e));
  }
  fmpq_set_fmpz_frac(q, num.v, den.v);  // canonical
}

// The ball as double bounds, rounded outward: [floor(mid - rad), ceil(mid + rad)].
Bounds ToBounds(const arb_t x) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (!arb_is_finite(x)) return {-kInf, kInf};
  arf_t lo, hi;
  arf_init(lo);
  arf_init(hi);
  arb_get_lbound_arf(lo, x, kPrec);
  arb_get_ubound_arf(hi, x, kPrec);
  const Bounds b{arf_get_d(lo, ARF_RND_FLOOR), arf_get_d(hi, ARF_RND_CEIL)};
  arf_clear(lo);
  arf_clear(hi);
  return b;
}

Bounds ToBounds(const fmpq_t q) {
  Arb x;
  arb_set_fmpq(x.v, q, kPrec);
  return ToBounds(x.v);
}

// Intersects the enclosure of a quantity with what is known exactly of its sign: > 0 when
// `positive` (also used to clip a nonnegative quantity at 0), <= 0 otherwise. If the two
// disagreed (sound code cannot produce that) the enclosure is returned unchanged; Agrees tells.
Bounds Sharpen(const Bounds& b, bool positive) {
  Bounds out = b;
  if (positive) {
    out.lo = std::max(b.lo, 0.0);
  } else {
    out.hi = std::min(b.hi, 0.0);
  }
  return out.lo <= out.hi ? out : b;
}
bool Agrees(const Bounds& b, bool positive) { return positive ? b.hi > 0.0 : b.lo <= 0.0; }

Verdict Decide(const Bounds& margin) { return DecideMargin(margin); }

// ---- Spectra -----------------------------------------------------------------------------

// The eigenvalues of an exact rational n x n matrix M, with multiplicity, each enclosed by an
// Arb ball that contains exactly that eigenvalue (distinct eigenvalues get disjoint balls, a
// k-fold one k copies of its ball). M = N / den with N integer, so eig(M) = roots(charpoly(N))
// / den; the characteristic polynomial of N is exact (Berkowitz), it is factored exactly into
// irreducible factors over Z (with multiplicities), a linear factor gives its rational root
// exactly, and the roots of the others (squarefree, being irreducible) are isolated by
// arb_fmpz_poly_complex_roots (real roots with imaginary part exactly 0). Repeated eigenvalues
// (Jordan blocks included) therefore need no separate treatment.
struct Spectrum {
  explicit Spectrum(slong n) : eig(n) {}
  AcbVec eig;
  FmpzPoly charpoly;  ///< of N = den M: same signs of Re(eig) as M, since den > 0
  slong max_multiplicity{1};
};

void CalcSpectrum(const FmpqMat& M, Spectrum* out) {
  const slong n = fmpq_mat_nrows(M.v);
  fmpz_mat_t N;
  fmpz_mat_init(N, n, n);
  Fmpz den;
  fmpq_mat_get_fmpz_mat_matwise(N, den.v, M.v);
  fmpz_mat_charpoly_berkowitz(out->charpoly.v, N);
  fmpz_mat_clear(N);
  fmpz_poly_factor_t factors;
  fmpz_poly_factor_init(factors);
  fmpz_poly_factor(factors,
                   out->charpoly.v);  // irreducible factors: squarefree, and exact where linear
  slong at = 0;
  for (slong f = 0; f < factors->num; ++f) {
    const slong degree = fmpz_poly_degree(factors->p + f);
    const slong multiplicity = factors->exp[f];
    out->max_multiplicity = std::max(out->max_multiplicity, multiplicity);
    AcbVec roots(degree);
    if (degree == 1) {
      // A rational eigenvalue -p0 / (p1 den), exactly (a point whenever it is a double).
      fmpq_t root;
      fmpq_init(root);
      Fmpz num, scaled;
      fmpz_poly_get_coeff_fmpz(num.v, factors->p + f, 0);
      fmpz_mul_si(num.v, num.v, -1);
      fmpz_poly_get_coeff_fmpz(scaled.v, factors->p + f, 1);
      fmpz_mul(scaled.v, scaled.v, den.v);
      fmpq_set_fmpz_frac(root, num.v, scaled.v);
      acb_zero(roots[0]);
      arb_set_fmpq(acb_realref(roots[0]), root, kPrec);
      fmpq_clear(root);
    } else {
      arb_fmpz_poly_complex_roots(roots.v, factors->p + f, 0, kPrec);
      for (slong r = 0; r < degree; ++r) acb_div_fmpz(roots[r], roots[r], den.v, kPrec);
    }
    for (slong r = 0; r < degree; ++r) {
      for (slong k = 0; k < multiplicity && at < n; ++k) acb_set(out->eig[at++], roots[r]);
    }
  }
  fmpz_poly_factor_clear(factors);
  // The degrees times the multiplicities sum to n for a characteristic polynomial.
  if (at != n)
    throw std::logic_error("observer_cert: the factored characteristic polynomial lost a root");
  // A canonical order (by the midpoints' real, then imaginary parts), so that nothing
  // downstream depends on the order in which the factors came out.
  const auto before = [](acb_srcptr a, acb_srcptr b) {
    const int re = arf_cmp(arb_midref(acb_realref(a)), arb_midref(acb_realref(b)));
    return re != 0 ? re < 0 : arf_cmp(arb_midref(acb_imagref(a)), arb_midref(acb_imagref(b))) < 0;
  };
  for (slong i = 1; i < n; ++i) {
    for (slong j = i; j > 0 && before(out->eig[j], out->eig[j - 1]); --j)
      acb_swap(out->eig[j], out->eig[j - 1]);
  }
}

// Enclosures of max_i Re(eig_i) and min_i Re(eig_i).
void MaxRe(const Spectrum& s, arb_t out) {
  arb_set(out, acb_realref(s.eig[0]));
  for (slong i = 1; i < s.eig.n; ++i) arb_max(out, out, acb_realref(s.eig[i]), kPrec);
}
void MinRe(const Spectrum& s, arb_t out) {
  arb_set(out, acb_realref(s.eig[0]));
  for (slong i = 1; i < s.eig.n; ++i) arb_min(out, out, acb_realref(s.eig[i]), kPrec);
}

// Routh-Hurwitz for the quartic a4 s^4 + a3 s^3 + a2 s^2 + a1 s + a0 with exact integer
// coefficients: Hurwitz (every root with Re < 0) iff a4 > 0 (after normalising the sign) and
// the Hurwitz determinants D1 = a3, D2 = a3 a2 - a4 a1, D3 = a1 D2 - a3^2 a0, D4 = a0 D3 are
// all > 0. Exact, so it decides; an independent check of the root enclosures.
bool IsHurwitzQuartic(const fmpz_poly_t p) {
  if (fmpz_poly_degree(p) != 4) return false;
  Fmpz a[5], d2, d3, t;
  for (slong i = 0; i <= 4; ++i) fmpz_poly_get_coeff_fmpz(a[i].v, p, i);
  if (fmpz_sgn(a[4].v) < 0) {
    for (Fmpz& c : a) fmpz_mul_si(c.v, c.v, -1);
  }
  fmpz_mul(d2.v, a[3].v, a[2].v);
  fmpz_submul(d2.v, a[4].v, a[1].v);
  fmpz_mul(d3.v, a[1].v, d2.v);
  fmpz_mul(t.v, a[3].v, a[3].v);
  fmpz_submul(d3.v, t.v, a[0].v);
  // D4 = a0 D3 > 0 given D3 > 0 is a0 > 0.
  return fmpz_sgn(a[3].v) > 0 && fmpz_sgn(d2.v) > 0 && fmpz_sgn(d3.v) > 0 && fmpz_sgn(a[0].v) > 0;
}

// Sylvester's criterion, exact: the symmetric M is positive definite iff every leading
// principal minor is > 0.
bool IsPositiveDefiniteExact(const FmpqMat& M) {
  const slong n = fmpq_mat_nrows(M.v);
  fmpq_t det;
  fmpq_init(det);
  bool positive = true;
  for (slong k = 1; k <= n && positive; ++k) {
    fmpq_mat_t window;
    fmpq_mat_window_init(window, M.v, 0, 0, k, k);
    fmpq_mat_det(det, window);
    fmpq_mat_window_clear(window);
    positive = fmpq_sgn(det) > 0;
  }
  fmpq_clear(det);
  return positive;
}

// (5.24) L^T P + P L + Q = 0 on the 10 unknowns P_ab (a <= b) of P = P^T, solved exactly over
// the rationals. Row (r, c), r <= c: sum_k L_kr P_kc + sum_k P_rk L_kc = -Q_rc. The symmetric
// restriction of the Lyapunov operator has the eigenvalues lambda_i + lambda_j (i <= j), the
// same set as the full 16 x 16 Kronecker form, so it is singular exactly when that is, and its
// solution is the unique P. Returns false if the system is singular.
bool SolveLyapunov(const FmpqMat& L, const FmpqMat& Q, FmpqMat* P) {
  int index[kN][kN];
  int unknowns = 0;
  for (int a = 0; a < kN; ++a) {
    for (int b = a; b < kN; ++b) index[a][b] = index[b][a] = unknowns++;
  }
  FmpqMat M(unknowns, unknowns), rhs(unknowns, 1), x(unknowns, 1);
  for (int r = 0; r < kN; ++r) {
    for (int c = r; c < kN; ++c) {
      const int row = index[r][c];
      for (int k = 0; k < kN; ++k) {
        fmpq_add(M(row, index[k][c]), M(row, index[k][c]), L(k, r));
        fmpq_add(M(row, index[r][k]), M(row, index[r][k]), L(k, c));
      }
      fmpq_sub(rhs(row, 0), rhs(row, 0), Q(r, c));  // rhs starts at 0
    }
  }
  if (!fmpq_mat_solve(x.v, M.v, rhs.v)) return false;
  for (int a = 0; a < kN; ++a) {
    for (int b = 0; b < kN; ++b) fmpq_set((*P)(a, b), x(index[a][b], 0));
  }
  return true;
}

// The obligation M > 0 for a symmetric exact M: enclosure and margin lambda_min(M), decided
// exactly by Sylvester's criterion too; lambda_min and lambda_max are returned as balls.
Obligation CertifyPositiveDefinite(const char* name, const char* statement, const FmpqMat& M,
                                   const char* which, arb_t lambda_min, arb_t lambda_max) {
  Spectrum spectrum(fmpq_mat_nrows(M.v));
  CalcSpectrum(M, &spectrum);
  MinRe(spectrum, lambda_min);
  MaxRe(spectrum, lambda_max);
  const bool positive = IsPositiveDefiniteExact(M);
  const Bounds raw = ToBounds(lambda_min);
  const Bounds lambda = Sharpen(raw, positive);
  Obligation out{name,
                 statement,
                 lambda,
                 lambda,
                 Decide(lambda),
                 std::string("eigenvalues of the exact ") + which +
                     " isolated by Arb; Sylvester's criterion (exact): " +
                     (positive ? "positive definite" : "not positive definite")};
  if (!Agrees(raw, positive)) {
    out.verdict = Verdict::kInconclusive;  // cannot happen: both are sound
    out.detail += "; the eigenvalue enclosures disagree with it";
  }
  return out;
}

// ---- Inputs --------------------------------------------------------------------------------

std::string Entry(const char* name, int i, int j) {
  return std::string(name) + "[" + std::to_string(i) + "][" + std::to_string(j) + "]";
}
std::string PoleKey(int i, const char* part) { return "poles[" + std::to_string(i) + "]." + part; }

void Validate(const ObserverCertInputs& in) {
  if (in.kind != ObserverKind::kUpperCurrent && in.kind != ObserverKind::kLowerDisturbance) {
    ThrowParameterError("observer_cert.kind", std::to_string(static_cast<int>(in.kind)),
                        "must be the upper (5.20) or the lower (5.43) observer");
  }
  for (int i = 0; i < kN; ++i) {
    for (int j = 0; j < 2; ++j) RequireFinite("observer_cert." + Entry("Ko", i, j), in.Ko(i, j));
  }
  for (int i = 0; i < kN; ++i) {
    for (int j = 0; j < kN; ++j) RequireFinite("observer_cert." + Entry("Q", i, j), in.Q(i, j));
  }
  for (int i = 0; i < kN; ++i) {
    for (int j = i + 1; j < kN; ++j) {
      if (in.Q(i, j) != in.Q(j, i)) {
        ThrowParameterError("observer_cert." + Entry("Q", i, j), FormatValue(in.Q(i, j)),
                            "must equal Q[" + std::to_string(j) + "][" + std::to_string(i) +
                                "] = " + FormatValue(in.Q(j, i)) + " exactly (Q = Q^T in (5.24))");
      }
    }
  }
  for (int i = 0; i < kN; ++i) {
    const std::complex<double>& p = in.requested_poles[static_cast<std::size_t>(i)];
    if (!std::isfinite(p.real()) || !std::isfinite(p.imag())) {
      ThrowParameterError("observer_cert.poles[" + std::to_string(i) + "]",
                          "(" + FormatValue(p.real()) + ", " + FormatValue(p.imag()) + ")",
                          "must be finite");
    }
  }
  if (!(std::isfinite(in.theta) && in.theta > 0.0 && in.theta < 1.0)) {
    ThrowParameterError("observer_cert.theta", FormatValue(in.theta),
                        "must lie inside (0, 1) (5.25)");
  }
  RequireNonNegative("observer_cert.bound.v", in.v);
  RequireNonNegative("observer_cert.bound.pd_ddot", in.pd_ddot);
}

// ---- Obligations ---------------------------------------------------------------------------

// The permutation of eig(L) (by midpoints) that minimises max_i |eig_perm(i) - requested_i|.
std::array<int, kN> MatchPoles(const Spectrum& s,
                               const std::array<std::complex<double>, 4>& requested) {
  std::array<std::complex<double>, kN> mid;
  for (int i = 0; i < kN; ++i) {
    mid[static_cast<std::size_t>(i)] = {arf_get_d(arb_midref(acb_realref(s.eig[i])), ARF_RND_NEAR),
                                        arf_get_d(arb_midref(acb_imagref(s.eig[i])), ARF_RND_NEAR)};
  }
  std::array<int, kN> perm{0, 1, 2, 3}, best = perm;
  double best_distance = std::numeric_limits<double>::infinity();
  do {
    // Squared distances in plain arithmetic (no libm), so the choice is the same everywhere.
    double worst = 0.0;
    for (std::size_t i = 0; i < kN; ++i) {
      const std::complex<double> d = mid[static_cast<std::size_t>(perm[i])] - requested[i];
      worst = std::max(worst, d.real() * d.real() + d.imag() * d.imag());
    }
    if (worst < best_distance) {
      best_distance = worst;
      best = perm;
    }
  } while (std::next_permutation(perm.begin(), perm.end()));
  return best;
}

std::string KindName(ObserverKind kind) {
  return kind == ObserverKind::kUpperCurrent ? "upper-segment current observer (5.20)"
                                             : "lower-segment observer of d = pd_dot - Vc (5.43)";
}

std::vector<std::string> Assumptions(ObserverKind kind) {
  std::vector<std::string> out;
  if (kind == ObserverKind::kUpperCurrent) {
    out = {"upper-segment model (5.15)-(5.19): x_U = [e_U, Vc] with a constant current Vc",
           "error dynamics x_tilde_dot = L x_tilde + b (5.21), L = A - Ko C, b = [R(psi)[0, v]; 0] "
           "(5.22), so |b| = |v|",
           "|v| <= bound.v along the trajectory (an input: measured or assumed, not proved here)"};
  } else {
    out = {"lower-segment model (5.39)-(5.42): x_L = [e_L, d], d = pd_dot - Vc",
           "error dynamics x_tilde_dot = L x_tilde + b_L (5.44), L = A - Ko C, b_L = [R(psi)[0, "
           "v]; pd_ddot] (5.45), so |b_L| <= sqrt(v^2 + |pd_ddot|^2)",
           "|v| <= bound.v and |pd_ddot| <= bound.pd_ddot along the trajectory (inputs: measured "
           "or assumed, not proved here)"};
  }
  out.push_back(
      "continuous-time observer with measurements at every instant; the sampling, delay and "
      "quantisation of Ch. 6 are not covered");
  out.push_back("Ko, Q and theta are exactly the stored doubles");
  return out;
}

Obligation Pending(const char* name, const char* statement, const char* needs) {
  return {name,
          statement,
          {0.0, 0.0},
          {0.0, 0.0},
          Verdict::kInconclusive,
          std::string("needs ") + needs};
}

}  // namespace

ObserverCertInputs MakeObserverCertInputs(ObserverKind kind, double damping, double w1, double w2) {
  ObserverCertInputs in;
  in.kind = kind;
  in.requested_poles = MakeDampedPoles(damping, w1, w2);
  in.Ko = PlaceObserverPoles(kind, in.requested_poles).Ko;
  return in;
}

std::map<std::string, Bounds> ToInputMap(const ObserverCertInputs& in) {
  std::map<std::string, Bounds> out;
  const auto point = [](double x) { return Bounds{x, x}; };
  out["kind"] = point(in.kind == ObserverKind::kUpperCurrent ? 0.0 : 1.0);
  for (int i = 0; i < kN; ++i) {
    for (int j = 0; j < 2; ++j) out[Entry("Ko", i, j)] = point(in.Ko(i, j));
    for (int j = 0; j < kN; ++j) out[Entry("Q", i, j)] = point(in.Q(i, j));
    out[PoleKey(i, "re")] = point(in.requested_poles[static_cast<std::size_t>(i)].real());
    out[PoleKey(i, "im")] = point(in.requested_poles[static_cast<std::size_t>(i)].imag());
  }
  out["theta"] = point(in.theta);
  out["bound.v"] = point(in.v);
  out["bound.pd_ddot"] = point(in.pd_ddot);
  return out;
}

std::optional<ObserverConclusions> ObserverConclusionsOf(const Certificate& c) {
  if (c.proposition != Proposition::kObserver || c.verdict() != Verdict::kPassed)
    return std::nullopt;
  static constexpr std::pair<const char*, Bounds ObserverConclusions::*> kKeys[] = {
      {"max_re_eig_L", &ObserverConclusions::max_re_eig_L},
      {"pole_distance", &ObserverConclusions::pole_distance},
      {"lambda_min_Q", &ObserverConclusions::lambda_min_Q},
      {"lambda_min_P", &ObserverConclusions::lambda_min_P},
      {"lambda_max_P", &ObserverConclusions::lambda_max_P},
      {"b_norm", &ObserverConclusions::b_norm},
      {"decrease_radius", &ObserverConclusions::decrease_radius},
      {"invariant_level", &ObserverConclusions::invariant_level},
      {"ultimate_bound", &ObserverConclusions::ultimate_bound}};
  ObserverConclusions out;
  for (const auto& [key, member] : kKeys) out.*member = RequireConclusion(c, key);
  return out;
}

ObserverCertInputs ObserverCertInputsFromCertificate(const Certificate& c,
                                                     const std::string& source) {
  const auto get = [&](const std::string& key) -> double {
    const auto it = c.inputs.find(key);
    if (it == c.inputs.end()) throw CertificateError(source + ": inputs." + key + ": missing");
    if (!(it->second.lo == it->second.hi)) {
      throw CertificateError(source + ": inputs." + key + ": must be a point (lo = hi) in a " +
                             "5.27 certificate");
    }
    return it->second.lo;
  };
  ObserverCertInputs in;
  const double kind = get("kind");
  if (kind != 0.0 && kind != 1.0) {
    throw CertificateError(source +
                           ": inputs.kind: must be 0 (upper, (5.20)) or 1 (lower, (5.43))");
  }
  in.kind = kind == 0.0 ? ObserverKind::kUpperCurrent : ObserverKind::kLowerDisturbance;
  for (int i = 0; i < kN; ++i) {
    for (int j = 0; j < 2; ++j) in.Ko(i, j) = get(Entry("Ko", i, j));
    for (int j = 0; j < kN; ++j) in.Q(i, j) = get(Entry("Q", i, j));
    in.requested_poles[static_cast<std::size_t>(i)] = {get(PoleKey(i, "re")),
                                                       get(PoleKey(i, "im"))};
  }
  in.theta = get("theta");
  in.v = get("bound.v");
  in.pd_ddot = get("bound.pd_ddot");
  try {
    Validate(in);
  } catch (const ParameterError& e) {
    throw CertificateError(source + ": inputs: " + e.what());
  }
  return in;
}

Certificate CertifyObserver(const ObserverCertInputs& in) {
  RequireRoundToNearest("observer");
  const auto start = std::chrono::steady_clock::now();
  Validate(in);

  Certificate cert;
  cert.proposition = Proposition::kObserver;
  cert.title = "Observer bound (5.24)-(5.27) of the " + KindName(in.kind) +
               ": eig(L), Lyapunov P, decrease radius and ultimate bound";
  cert.inputs = ToInputMap(in);
  cert.assumptions = Assumptions(in.kind);

  // L = A - Ko C (5.21)/(5.44), exactly, with A and C from the core.
  const ObserverMatrices m = MakeObserverMatrices(in.kind);
  FmpqMat L(kN, kN), Q(kN, kN);
  {
    fmpq_t product, entry;
    fmpq_init(product);
    fmpq_init(entry);
    for (int i = 0; i < kN; ++i) {
      for (int j = 0; j < kN; ++j) {
        SetExact(L(i, j), m.A(i, j));
        for (int k = 0; k < 2; ++k) {
          SetExact(product, in.Ko(i, k));
          SetExact(entry, m.C(k, j));
          fmpq_mul(product, product, entry);
          fmpq_sub(L(i, j), L(i, j), product);
        }
        SetExact(Q(i, j), in.Q(i, j));
      }
    }
    fmpq_clear(product);
    fmpq_clear(entry);
  }

  // 1. eig(L): enclosures, max Re, Routh-Hurwitz, distance from the requested poles.
  Spectrum spec_L(kN);
  CalcSpectrum(L, &spec_L);
  const bool hurwitz = IsHurwitzQuartic(spec_L.charpoly.v);
  Arb max_re;
  MaxRe(spec_L, max_re.v);
  const Bounds max_re_raw = ToBounds(max_re.v);
  const Bounds hurwitz_margin = Sharpen({-max_re_raw.hi, -max_re_raw.lo}, hurwitz);
  Obligation hurwitz_ob{
      "L_hurwitz",
      "every eigenvalue of L = A - Ko C (5.21)/(5.44) has Re < 0; enclosure: max Re(eig L)",
      {-hurwitz_margin.hi, -hurwitz_margin.lo},
      hurwitz_margin,
      Decide(hurwitz_margin),
      ""};
  hurwitz_ob.detail =
      std::string(
          "eig(L) isolated by Arb from the exact characteristic polynomial (irreducible factors") +
      (spec_L.max_multiplicity > 1
           ? ", an eigenvalue of multiplicity " + std::to_string(spec_L.max_multiplicity)
           : std::string(", all simple")) +
      "); Routh-Hurwitz on its exact coefficients: " + (hurwitz ? "Hurwitz" : "not Hurwitz");
  if (!Agrees({-max_re_raw.hi, -max_re_raw.lo}, hurwitz)) {
    hurwitz_ob.verdict = Verdict::kInconclusive;  // cannot happen: both are sound
    hurwitz_ob.detail += "; the root enclosures disagree with Routh-Hurwitz";
  }
  cert.obligations.push_back(hurwitz_ob);

  const std::array<int, kN> match = MatchPoles(spec_L, in.requested_poles);
  {
    Arb distance, d;
    acb_t requested, diff;
    acb_init(requested);
    acb_init(diff);
    arb_zero(distance.v);
    for (int i = 0; i < kN; ++i) {
      const std::complex<double>& p = in.requested_poles[static_cast<std::size_t>(i)];
      const acb_srcptr eig = spec_L.eig[match[static_cast<std::size_t>(i)]];
      acb_set_d_d(requested, p.real(), p.imag());
      acb_sub(diff, eig, requested, kPrec);
      acb_abs(d.v, diff, kPrec);
      arb_max(distance.v, distance.v, d.v, kPrec);
      cert.conclusions["eig_L[" + std::to_string(i) + "].re"] = ToBounds(acb_realref(eig));
      cert.conclusions["eig_L[" + std::to_string(i) + "].im"] = ToBounds(acb_imagref(eig));
    }
    acb_clear(requested);
    acb_clear(diff);
    cert.conclusions["pole_distance"] = Sharpen(ToBounds(distance.v), true);
    cert.conclusions["max_re_eig_L"] = hurwitz_ob.enclosure;
  }

  // 2. Q > 0: lambda_min(Q), with Sylvester's criterion as the exact decision.
  Arb lambda_min_Q, lambda_max_Q;
  const Obligation q_ob = CertifyPositiveDefinite(
      "Q_positive_definite", "Q = Q^T > 0 (a hypothesis of (5.24)); enclosure: lambda_min(Q)", Q,
      "Q", lambda_min_Q.v, lambda_max_Q.v);
  cert.obligations.push_back(q_ob);
  cert.conclusions["lambda_min_Q"] = q_ob.enclosure;

  // 3. (5.24), exactly. Its margin is the separation min_{i<=j} |lambda_i + lambda_j| of the
  // Lyapunov operator from singularity.
  FmpqMat P(kN, kN);
  const bool solved = SolveLyapunov(L, Q, &P);
  Arb separation, term;
  {
    acb_t sum;
    acb_init(sum);
    arb_pos_inf(separation.v);
    for (int i = 0; i < kN; ++i) {
      for (int j = i; j < kN; ++j) {
        acb_add(sum, spec_L.eig[i], spec_L.eig[j], kPrec);
        acb_abs(term.v, sum, kPrec);
        arb_min(separation.v, separation.v, term.v, kPrec);
      }
    }
    acb_clear(sum);
  }
  Bounds separation_bounds = Sharpen(ToBounds(separation.v), true);
  if (hurwitz_ob.verdict == Verdict::kPassed) {
    // |lambda_i + lambda_j| >= -Re(lambda_i + lambda_j) >= -2 max Re(eig L): tighter than the
    // balls when a pole pair has |Re| far below |Im| (the balls' radii scale with |lambda|).
    separation_bounds.lo = std::max(separation_bounds.lo, 2.0 * hurwitz_margin.lo);
  }
  if (!solved) separation_bounds = {0.0, 0.0};  // singular exactly: some lambda_i + lambda_j = 0
  Obligation lyap_ob{
      "lyapunov_solution_5_24",
      "L^T P + P L + Q = 0 (5.24) has a unique solution P = P^T; enclosure and margin: "
      "min_{i<=j} |lambda_i(L) + lambda_j(L)|",
      separation_bounds,
      separation_bounds,
      Verdict::kPassed,
      "solved exactly over the rationals (10 unknowns of P = P^T)"};
  if (!solved) {
    lyap_ob.verdict = Verdict::kFailed;
    lyap_ob.detail =
        "singular: some lambda_i(L) + lambda_j(L) = 0, so (5.24) has no unique solution";
  } else if (!(separation_bounds.lo > 0.0)) {
    lyap_ob.verdict = Verdict::kInconclusive;
    lyap_ob.detail += ", but the separation is not certified > 0 in double precision";
  }
  cert.obligations.push_back(lyap_ob);

  // 4. P > 0: lambda_min(P), lambda_max(P), Sylvester's criterion.
  const char* p_statement = "P > 0; enclosure: lambda_min(P)";
  Obligation p_ob = Pending("P_positive_definite", p_statement, "the solution P of (5.24)");
  Arb lambda_min_P, lambda_max_P;
  if (solved) {
    p_ob = CertifyPositiveDefinite("P_positive_definite", p_statement, P, "P", lambda_min_P.v,
                                   lambda_max_P.v);
    for (int a = 0; a < kN; ++a) {
      for (int b = a; b < kN; ++b) cert.conclusions[Entry("P", a, b)] = ToBounds(P(a, b));
    }
    cert.conclusions["lambda_min_P"] = p_ob.enclosure;
    cert.conclusions["lambda_max_P"] = ToBounds(lambda_max_P.v);
  }
  cert.obligations.push_back(p_ob);

  // 5. The decrease radius (5.27) and 6. the ultimate bound.
  const char* radius_statement =
      "V = x^T P x decreases, V_dot <= -(1 - theta) x^T Q x, wherever |x_tilde| >= r = 2 "
      "lambda_max(P) |b| / "
      "(theta lambda_min(Q)) (5.25)-(5.27); enclosure: r; margin: theta lambda_min(Q)";
  const char* ultimate_statement =
      "[beyond] |x_tilde| is ultimately bounded by r sqrt(lambda_max(P) / lambda_min(P)), the "
      "largest |x| in "
      "{V <= lambda_max(P) r^2}; enclosure: that bound; margin: lambda_min(P) / lambda_max(P)";
  Obligation radius_ob =
      Pending("decrease_radius_5_27", radius_statement, "L Hurwitz, Q > 0 and P > 0");
  Obligation ultimate_ob =
      Pending("ultimate_bound", ultimate_statement, "the decrease radius (5.27)");
  if (hurwitz_ob.verdict == Verdict::kPassed && q_ob.verdict == Verdict::kPassed &&
      lyap_ob.verdict == Verdict::kPassed && p_ob.verdict == Verdict::kPassed) {
    Arb b_norm, theta, denominator, radius, level, ratio, ultimate;
    arb_set_d(b_norm.v, in.v);
    if (in.kind == ObserverKind::kLowerDisturbance) {
      Arb pd;
      arb_set_d(pd.v, in.pd_ddot);
      arb_sqr(b_norm.v, b_norm.v, kPrec);
      arb_addmul(b_norm.v, pd.v, pd.v, kPrec);
      arb_sqrt(b_norm.v, b_norm.v, kPrec);  // |b_L| <= sqrt(v^2 + pd_ddot^2) (5.45)
    }
    arb_set_d(theta.v, in.theta);
    arb_mul(denominator.v, theta.v, lambda_min_Q.v, kPrec);
    arb_mul(radius.v, lambda_max_P.v, b_norm.v, kPrec);
    arb_mul_2exp_si(radius.v, radius.v, 1);
    arb_div(radius.v, radius.v, denominator.v, kPrec);  // (5.27)
    arb_mul(level.v, radius.v, radius.v, kPrec);
    arb_mul(level.v, level.v, lambda_max_P.v, kPrec);
    arb_div(ratio.v, lambda_min_P.v, lambda_max_P.v, kPrec);
    arb_div(ultimate.v, lambda_max_P.v, lambda_min_P.v, kPrec);
    arb_sqrt(ultimate.v, ultimate.v, kPrec);
    arb_mul(ultimate.v, ultimate.v, radius.v, kPrec);
    const Bounds radius_margin = ToBounds(denominator.v);
    radius_ob = {
        "decrease_radius_5_27",
        radius_statement,
        Sharpen(ToBounds(radius.v), true),
        radius_margin,
        Decide(radius_margin),
        in.kind == ObserverKind::kUpperCurrent ? "|b| = v" : "|b| <= sqrt(v^2 + pd_ddot^2)"};
    const Bounds ratio_bounds = ToBounds(ratio.v);
    ultimate_ob = {"ultimate_bound",
                   ultimate_statement,
                   Sharpen(ToBounds(ultimate.v), true),
                   ratio_bounds,
                   Decide(ratio_bounds),
                   "not in the thesis, which stops at the decrease radius"};
    if (radius_ob.verdict == Verdict::kPassed) {
      cert.conclusions["b_norm"] = Sharpen(ToBounds(b_norm.v), true);
      cert.conclusions["decrease_radius"] = radius_ob.enclosure;
      cert.conclusions["invariant_level"] = Sharpen(ToBounds(level.v), true);
    }
    if (radius_ob.verdict == Verdict::kPassed && ultimate_ob.verdict == Verdict::kPassed) {
      cert.conclusions["ultimate_bound"] = ultimate_ob.enclosure;
    }
  }
  cert.obligations.push_back(radius_ob);
  cert.obligations.push_back(ultimate_ob);
  cert.scope = cert.verdict() == Verdict::kPassed
                   ? "for the observer's error from any initial value while the input bounds hold: "
                     "V of (5.24) "
                     "decreases outside decrease_radius and the error is ultimately within "
                     "ultimate_bound; eig_L, P "
                     "and the radii are enclosures"
                   : "enclosures of the quantities computed before the obligation that did not "
                     "pass; no claim about "
                     "the observer's error";
  if (cert.conclusions.empty()) cert.scope.clear();
  cert.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return cert;
}

}  // namespace shoal::proofs
