#include "proofs/observer_cert.h"

#include <gmp.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <rapidcheck/catch.h>

#include "proofs/prop42.h"
#include "proofs/recheck.h"
#include "tests/common/tamper.h"

namespace shoal::proofs {
namespace {

using Poles = std::array<std::complex<double>, 4>;
constexpr ObserverKind kUpper = ObserverKind::kUpperCurrent;
constexpr ObserverKind kLower = ObserverKind::kLowerDisturbance;

const Obligation& Find(const Certificate& c, const std::string& name) {
  for (const Obligation& o : c.obligations) {
    if (o.name == name) return o;
  }
  FAIL("no obligation " << name);
  throw;
}

bool Contains(const Bounds& b, double x) { return b.lo <= x && x <= b.hi; }
double Width(const Bounds& b) { return b.hi - b.lo; }
std::string Key(const char* name, int i, int j) {
  return std::string(name) + "[" + std::to_string(i) + "][" + std::to_string(j) + "]";
}

// The thesis design (Sec. 7.2) with bounds on the sway and the target's acceleration.
ObserverCertInputs Thesis(ObserverKind kind, double v = 0.2, double pd_ddot = 0.05) {
  ObserverCertInputs in = MakeObserverCertInputs(kind, 0.7, 0.7, 1.4);
  in.v = v;
  in.pd_ddot = pd_ddot;
  return in;
}

// An exact rational, for closed forms compared exactly with the certified double bounds.
class Rational {
 public:
  Rational() { mpq_init(v_); }
  explicit Rational(double x) : Rational() { mpq_set_d(v_, x); }  // exact
  Rational(const Rational& o) : Rational() { mpq_set(v_, o.v_); }
  Rational& operator=(const Rational& o) {
    mpq_set(v_, o.v_);
    return *this;
  }
  ~Rational() { mpq_clear(v_); }
  friend Rational operator+(const Rational& a, const Rational& b) { return Op(mpq_add, a, b); }
  friend Rational operator*(const Rational& a, const Rational& b) { return Op(mpq_mul, a, b); }
  friend Rational operator/(const Rational& a, const Rational& b) { return Op(mpq_div, a, b); }
  bool In(const Bounds& b) const {
    return mpq_cmp(Rational(b.lo).v_, v_) <= 0 && mpq_cmp(v_, Rational(b.hi).v_) <= 0;
  }

 private:
  static Rational Op(void (*f)(mpq_ptr, mpq_srcptr, mpq_srcptr), const Rational& a,
                     const Rational& b) {
    Rational r;
    f(r.v_, a.v_, b.v_);
    return r;
  }
  mpq_t v_;
};

// Ko of the per-axis form: axis i has L_axis = [[-k1, s], [-s k2, 0]] after the gain
// [k1, s k2] (s = +1 upper, -1 lower), i.e. the characteristic polynomial s^2 + k1 s + k2.
ObserverCertInputs PerAxis(ObserverKind kind, const double k1[2], const double k2[2]) {
  ObserverCertInputs in;
  in.kind = kind;
  in.Ko.setZero();
  const double s = kind == kUpper ? 1.0 : -1.0;
  for (int axis = 0; axis < 2; ++axis) {
    in.Ko(axis, axis) = k1[axis];
    in.Ko(axis + 2, axis) = s * k2[axis];
    // Roots of s^2 + k1 s + k2, for the distance report.
    const std::complex<double> root =
        std::sqrt(std::complex<double>(k1[axis] * k1[axis] - 4.0 * k2[axis], 0.0));
    in.requested_poles[2 * axis] = (-k1[axis] + root) / 2.0;
    in.requested_poles[2 * axis + 1] = (-k1[axis] - root) / 2.0;
  }
  return in;
}

// The closed form of (5.24) for one axis with Q = I, checked against the certified P.
//
// Upper axis: L = [[-k1, 1], [-k2, 0]], P = [[a, b], [b, c]]. Then
//   L^T P = [[-k1 a - k2 b, -k1 b - k2 c], [a, b]],   P L = [[-k1 a - k2 b, a], [-k1 b - k2 c, b]],
// and L^T P + P L = -I reads, entry by entry,
//   (1,1): -2 k1 a - 2 k2 b = -1,   (1,2): a - k1 b - k2 c = 0,   (2,2): 2 b = -1,
// so b = -1/2, a = (1 + k2) / (2 k1), c = (a + k1 / 2) / k2 = (1 + k2 + k1^2) / (2 k1 k2).
// Lower axis: L' = D L D with D = diag(1, -1) (the gain's sign flips with A's), so P' = D P D:
// the same a and c, and b' = +1/2.
// Returns the entries of the certified P that do not contain the closed form ("" if none).
std::string ClosedFormMismatch(const Certificate& c, ObserverKind kind, const double k1[2],
                               const double k2[2]) {
  const Rational one(1.0), two(2.0), half(0.5), minus_half(-0.5);
  std::string out;
  const auto check = [&](const Rational& exact, int i, int j) {
    if (!exact.In(c.conclusions.at(Key("P", i, j)))) out += Key("P", i, j) + " ";
  };
  for (int axis = 0; axis < 2; ++axis) {
    const Rational K1(k1[axis]), K2(k2[axis]);
    check((one + K2) / (two * K1), axis, axis);
    check(kind == kUpper ? minus_half : half, axis, axis + 2);
    check((one + K2 + K1 * K1) / (two * K1 * K2), axis + 2, axis + 2);
  }
  // The axes are decoupled: the cross entries are exactly 0.
  for (const auto& [i, j] : {std::pair{0, 1}, std::pair{0, 3}, std::pair{1, 2}, std::pair{2, 3}}) {
    if (!(c.conclusions.at(Key("P", i, j)) == Bounds{0.0, 0.0})) out += Key("P", i, j) + " ";
  }
  return out;
}

TEST_CASE("ObserverCert: the thesis design passes for the upper and the lower segment",
          "[proofs][observer_cert]") {
  for (const ObserverKind kind : {kUpper, kLower}) {
    const ObserverCertInputs in = Thesis(kind);
    const Certificate c = CertifyObserver(in);
    INFO(FormatCertificateJson(c));
    REQUIRE(c.proposition == Proposition::kObserver);
    REQUIRE(c.verdict() == Verdict::kPassed);
    REQUIRE(c.obligations.size() == 6);
    // The typed conclusions are the file's.
    const std::optional<ObserverConclusions> typed = ObserverConclusionsOf(c);
    REQUIRE(typed.has_value());
    REQUIRE(typed->pole_distance == c.conclusions.at("pole_distance"));
    REQUIRE(typed->decrease_radius == c.conclusions.at("decrease_radius"));
    REQUIRE(typed->ultimate_bound == c.conclusions.at("ultimate_bound"));
    REQUIRE(typed->max_re_eig_L.hi < 0.0);
    REQUIRE_FALSE(Prop42ConclusionsOf(c).has_value());  // another proposition's
    Certificate failed = c;
    failed.obligations.front().verdict = Verdict::kFailed;
    REQUIRE_FALSE(
        ObserverConclusionsOf(failed).has_value());  // one that did not pass concludes nothing
    Certificate cut = c;
    cut.conclusions.erase("invariant_level");
    REQUIRE_THROWS_WITH(ObserverConclusionsOf(cut),
                        Catch::Contains("conclusions.invariant_level: missing"));
    // eig(L) is where the poles were requested: each enclosure is within the certified distance
    // of its requested pole, and that distance is at the level of the gain's rounding.
    const Bounds distance = c.conclusions.at("pole_distance");
    REQUIRE(distance.hi < 1e-14);
    for (int i = 0; i < 4; ++i) {
      const Bounds re = c.conclusions.at("eig_L[" + std::to_string(i) + "].re");
      const Bounds im = c.conclusions.at("eig_L[" + std::to_string(i) + "].im");
      REQUIRE(Width(re) < 1e-15);
      REQUIRE(Width(im) < 1e-15);
      REQUIRE(Contains(re, in.requested_poles[i].real()));
      REQUIRE(Contains(im, in.requested_poles[i].imag()));
      REQUIRE(std::abs(std::complex<double>(re.lo, im.lo) - in.requested_poles[i]) <=
              distance.hi + 1e-15);
    }
    // max Re = -zeta w1 = -0.49.
    REQUIRE(c.conclusions.at("max_re_eig_L").hi == Approx(-0.49).epsilon(1e-12));
    REQUIRE(c.conclusions.at("lambda_min_Q") == (Bounds{1.0, 1.0}));

    // The double computation of core agrees.
    const ObserverDesign design = PlaceObserverPoles(kind, in.requested_poles);
    const double b_norm = kind == kUpper ? in.v : std::hypot(in.v, in.pd_ddot);
    const ObserverBound bound = CalcObserverBound(design.L, in.Q, in.theta, b_norm);
    const auto agrees = [&](const char* name, double value) {
      const Bounds b = c.conclusions.at(name);
      INFO(name << ": certified [" << b.lo << ", " << b.hi << "], double " << value);
      REQUIRE(Width(b) <= 1e-14 * std::abs(value));
      REQUIRE(b.lo == Approx(value).epsilon(1e-9));
    };
    agrees("lambda_min_P", bound.lambda_min_P);
    agrees("lambda_max_P", bound.lambda_max_P);
    agrees("decrease_radius", bound.decrease_radius);
    agrees("invariant_level", bound.invariant_level);
    agrees("ultimate_bound", bound.ultimate_radius);
    agrees("b_norm", b_norm);
    for (int i = 0; i < 4; ++i) {
      for (int j = i; j < 4; ++j) {
        const Bounds p = c.conclusions.at(Key("P", i, j));
        REQUIRE(p.lo <= bound.P(i, j) + 1e-12);
        REQUIRE(bound.P(i, j) - 1e-12 <= p.hi);
      }
    }
    // docs/observers-and-ranges.md: lambda(P) in [0.316, 2.68], r = 10.7 |b|, ultimate 31.2 |b|.
    REQUIRE(c.conclusions.at("lambda_min_P").lo == Approx(0.316).margin(5e-4));
    REQUIRE(c.conclusions.at("lambda_max_P").hi == Approx(2.68).margin(5e-3));
    REQUIRE(c.conclusions.at("decrease_radius").hi / b_norm == Approx(10.7).margin(0.05));
    REQUIRE(c.conclusions.at("ultimate_bound").hi / b_norm == Approx(31.2).margin(0.05));
    REQUIRE(Find(c, "ultimate_bound").enclosure.lo > Find(c, "decrease_radius_5_27").enclosure.hi);
  }
}

TEST_CASE(
    "ObserverCert: the lower segment's |b| combines v and pd_ddot, the upper's ignores pd_ddot",
    "[proofs][observer_cert]") {
  const Certificate upper = CertifyObserver(Thesis(kUpper, 0.3, 0.4));
  const Certificate lower = CertifyObserver(Thesis(kLower, 0.3, 0.4));
  REQUIRE(upper.conclusions.at("b_norm") == (Bounds{0.3, 0.3}));
  REQUIRE(Contains(lower.conclusions.at("b_norm"), 0.5));
  REQUIRE(Width(lower.conclusions.at("b_norm")) < 1e-15);
  SECTION("no disturbance: radius and ultimate bound are 0") {
    const Certificate c = CertifyObserver(Thesis(kLower, 0.0, 0.0));
    REQUIRE(c.verdict() == Verdict::kPassed);
    REQUIRE(c.conclusions.at("decrease_radius") == (Bounds{0.0, 0.0}));
    REQUIRE(c.conclusions.at("ultimate_bound") == (Bounds{0.0, 0.0}));
  }
}

TEST_CASE(
    "ObserverCert: the per-axis L with rows (-k1, 1) and (-k2, 0) and Q = I has the closed-form P",
    "[proofs][observer_cert]") {
  SECTION("k1 = 1.4, k2 = 0.49 (and the thesis's 1.96, 1.96 on the other axis)") {
    const double k1[2] = {1.4, 1.96}, k2[2] = {0.49, 1.96};
    for (const ObserverKind kind : {kUpper, kLower}) {
      const Certificate c = CertifyObserver(PerAxis(kind, k1, k2));
      REQUIRE(c.verdict() == Verdict::kPassed);
      REQUIRE(ClosedFormMismatch(c, kind, k1, k2).empty());
      // k1 = 1.4, k2 = 0.49: a double root at -0.7 (up to the rounding of 1.4 and 0.49).
      REQUIRE(c.conclusions.at("P[0][0]").lo == Approx(1.49 / 2.8).epsilon(1e-15));
      REQUIRE(c.conclusions.at("P[2][2]").lo == Approx(3.45 / 1.372).epsilon(1e-15));
    }
  }
  SECTION("random k1, k2 > 0, both kinds") {
    rc::prop("the certified P contains the closed form", [] {
      const auto gain = [] { return *rc::gen::inRange(1, 4001) / 200.0; };  // (0, 20]
      const double k1[2] = {gain(), gain()}, k2[2] = {gain(), gain()};
      const ObserverKind kind = *rc::gen::element(kUpper, kLower);
      const Certificate c = CertifyObserver(PerAxis(kind, k1, k2));
      RC_ASSERT(c.verdict() == Verdict::kPassed);
      RC_ASSERT(ClosedFormMismatch(c, kind, k1, k2).empty());
    });
  }
}

TEST_CASE("ObserverCert: repeated poles are enclosed exactly, with their multiplicity",
          "[proofs][observer_cert]") {
  SECTION("damping 1 at 1 and 2 rad/s: two exact double real poles, -1 and -2 (Jordan blocks)") {
    const ObserverCertInputs in = MakeObserverCertInputs(kUpper, 1.0, 1.0, 2.0);
    const Certificate c = CertifyObserver(in);
    INFO(FormatCertificateJson(c));
    REQUIRE(c.verdict() == Verdict::kPassed);
    REQUIRE_THAT(Find(c, "L_hurwitz").detail, Catch::Contains("multiplicity 2"));
    REQUIRE(c.conclusions.at("max_re_eig_L") == (Bounds{-1.0, -1.0}));
    REQUIRE(c.conclusions.at("pole_distance") == (Bounds{0.0, 0.0}));
    for (int i = 0; i < 4; ++i)
      REQUIRE(c.conclusions.at("eig_L[" + std::to_string(i) + "].im") == (Bounds{0.0, 0.0}));
  }
  SECTION("the same pair on both axes (semisimple double eigenvalues)") {
    const Certificate c = CertifyObserver(MakeObserverCertInputs(kLower, 0.7, 0.7, 0.7));
    REQUIRE(c.verdict() == Verdict::kPassed);
    REQUIRE_THAT(Find(c, "L_hurwitz").detail, Catch::Contains("multiplicity 2"));
    REQUIRE(c.conclusions.at("pole_distance").hi < 1e-14);
  }
}

TEST_CASE("ObserverCert: negative controls fail or stay inconclusive, never pass",
          "[proofs][observer_cert]") {
  SECTION("Ko placing a pole in the right half-plane, so P is indefinite") {
    ObserverCertInputs in = Thesis(kUpper);
    in.Ko(2, 0) = -in.Ko(2, 0);  // x axis: s^2 + 0.98 s - 0.49, a root at +0.36
    const Certificate c = CertifyObserver(in);
    INFO(FormatCertificateJson(c));
    REQUIRE(Find(c, "L_hurwitz").verdict == Verdict::kFailed);
    REQUIRE(c.conclusions.at("max_re_eig_L").lo > 0.36);
    // (5.24) is still uniquely solvable (no lambda_i + lambda_j = 0), and its P has a negative
    // eigenvalue for the unstable one (the inertia theorem).
    REQUIRE(Find(c, "lyapunov_solution_5_24").verdict == Verdict::kPassed);
    REQUIRE(Find(c, "P_positive_definite").verdict == Verdict::kFailed);
    REQUIRE(c.conclusions.at("lambda_min_P").hi < 0.0);
    REQUIRE(Find(c, "decrease_radius_5_27").verdict != Verdict::kPassed);
    REQUIRE(c.verdict() == Verdict::kFailed);
    REQUIRE(c.conclusions.count("decrease_radius") == 0);
    REQUIRE(c.conclusions.count("ultimate_bound") == 0);
  }
  SECTION("a P that is not positive definite: two unstable real poles on one axis") {
    ObserverCertInputs in = Thesis(kUpper);
    in.Ko(0, 0) = -3.0;  // s^2 - 3 s + 2 = (s - 1)(s - 2)
    in.Ko(2, 0) = 2.0;
    const Certificate c = CertifyObserver(in);
    REQUIRE(Find(c, "P_positive_definite").verdict == Verdict::kFailed);
    REQUIRE_THAT(Find(c, "P_positive_definite").detail, Catch::Contains("not positive definite"));
    REQUIRE(c.verdict() == Verdict::kFailed);
  }
  SECTION("Q not positive definite is a failed obligation (a hypothesis), not an error") {
    Eigen::Matrix4d indefinite = Eigen::Matrix4d::Identity();
    indefinite(0, 1) = indefinite(1, 0) = 2.0;  // positive diagonal, eigenvalues 3 and -1
    Eigen::Matrix4d semidefinite = Eigen::Matrix4d::Identity();
    semidefinite(3, 3) = 0.0;
    for (const Eigen::Matrix4d& Q : {indefinite, semidefinite}) {
      ObserverCertInputs in = Thesis(kLower);
      in.Q = Q;
      const Certificate c = CertifyObserver(in);
      REQUIRE(Find(c, "Q_positive_definite").verdict == Verdict::kFailed);
      REQUIRE(Find(c, "Q_positive_definite").margin.hi <= 0.0);
      REQUIRE(Find(c, "decrease_radius_5_27").verdict == Verdict::kInconclusive);
      REQUIRE(c.verdict() == Verdict::kFailed);
      REQUIRE(c.conclusions.count("decrease_radius") == 0);
    }
  }
  SECTION(
      "a pole pair just across the imaginary axis (Re = +1e-6) fails and one just inside (Re = "
      "-1e-6) passes") {
    for (const double re : {1e-6, -1e-6}) {
      // x axis: (s - re)^2 + 0.25 = s^2 - 2 re s + re^2 + 0.25.
      ObserverCertInputs in = Thesis(kUpper);
      in.Ko(0, 0) = -2.0 * re;
      in.Ko(2, 0) = re * re + 0.25;
      in.requested_poles[0] = {re, 0.5};
      in.requested_poles[1] = {re, -0.5};
      const Certificate c = CertifyObserver(in);
      const Bounds max_re = c.conclusions.at("max_re_eig_L");
      INFO("Re = " << re << ": max Re in [" << max_re.lo << ", " << max_re.hi << "]");
      REQUIRE(Width(max_re) < 1e-18);
      REQUIRE(max_re.lo == Approx(re).epsilon(1e-9));
      if (re > 0.0) {
        REQUIRE(Find(c, "L_hurwitz").verdict == Verdict::kFailed);
        REQUIRE(c.verdict() == Verdict::kFailed);
      } else {
        REQUIRE(Find(c, "L_hurwitz").verdict == Verdict::kPassed);
        REQUIRE(c.verdict() == Verdict::kPassed);
      }
    }
  }
  SECTION("poles exactly on the imaginary axis: not Hurwitz, and (5.24) is singular") {
    ObserverCertInputs in = Thesis(kUpper);
    in.Ko(0, 0) = 0.0;  // s^2 + 0.25: +-0.5 i
    in.Ko(2, 0) = 0.25;
    const Certificate c = CertifyObserver(in);
    REQUIRE(Find(c, "L_hurwitz").verdict == Verdict::kFailed);
    REQUIRE(Find(c, "lyapunov_solution_5_24").verdict == Verdict::kFailed);
    REQUIRE(Find(c, "P_positive_definite").verdict == Verdict::kInconclusive);
    REQUIRE(c.conclusions.count("lambda_min_P") == 0);
    REQUIRE(c.verdict() == Verdict::kFailed);
  }
}

TEST_CASE("ObserverCert: bad inputs are errors that name the field",
          "[proofs][observer_cert][errors]") {
  ObserverCertInputs in = Thesis(kUpper);
  in.theta = 1.0;
  REQUIRE_THROWS_WITH(CertifyObserver(in),
                      "observer_cert.theta = 1: must lie inside (0, 1) (5.25)");
  in = Thesis(kUpper);
  in.v = -1.0;
  REQUIRE_THROWS_WITH(CertifyObserver(in), "observer_cert.bound.v = -1: must be finite and >= 0");
  in = Thesis(kLower);
  in.pd_ddot = INFINITY;
  REQUIRE_THROWS_WITH(CertifyObserver(in), Catch::StartsWith("observer_cert.bound.pd_ddot = inf"));
  in = Thesis(kUpper);
  in.Ko(3, 1) = std::nan("");
  REQUIRE_THROWS_WITH(CertifyObserver(in), Catch::StartsWith("observer_cert.Ko[3][1] = nan"));
  in = Thesis(kUpper);
  in.Q(0, 2) = 0.1;
  REQUIRE_THROWS_WITH(CertifyObserver(in),
                      Catch::StartsWith("observer_cert.Q[0][2] = 0.1: must equal Q[2][0] = 0"));
  in = Thesis(kUpper);
  in.requested_poles[2] = {INFINITY, 0.0};
  REQUIRE_THROWS_WITH(CertifyObserver(in), Catch::StartsWith("observer_cert.poles[2]"));
  in = Thesis(kUpper);
  in.kind = static_cast<ObserverKind>(7);
  REQUIRE_THROWS_WITH(CertifyObserver(in), Catch::StartsWith("observer_cert.kind = 7"));
  REQUIRE_THROWS_AS(CertifyObserver(in), ParameterError);
}

TEST_CASE("ObserverCert: inputs round-trip exactly and the certificate is deterministic",
          "[proofs][observer_cert]") {
  ObserverCertInputs in = Thesis(kLower, 0.123, 0.0456);
  in.Q(1, 3) = in.Q(3, 1) = 0.25;
  in.theta = 0.3;
  const std::map<std::string, Bounds> map = ToInputMap(in);
  REQUIRE(map.size() == 1 + 8 + 16 + 8 + 3);
  Certificate c = CertifyObserver(in);
  const ObserverCertInputs back = ObserverCertInputsFromCertificate(
      ParseCertificateJson(FormatCertificateJson(c), "c.json"), "c.json");
  REQUIRE(back.kind == in.kind);
  REQUIRE(back.Ko == in.Ko);
  REQUIRE(back.Q == in.Q);
  REQUIRE(back.requested_poles == in.requested_poles);
  REQUIRE(back.theta == in.theta);
  REQUIRE(back.v == in.v);
  REQUIRE(back.pd_ddot == in.pd_ddot);
  Certificate again = CertifyObserver(back);
  c.seconds = again.seconds = 0.0;
  REQUIRE(FormatCertificateJson(c) == FormatCertificateJson(again));
}

TEST_CASE("ObserverCert: a written certificate rechecks, and an edited verdict does not",
          "[proofs][observer_cert]") {
  for (const ObserverKind kind : {kUpper, kLower}) {
    const std::string text = FormatCertificateJson(CertifyObserver(Thesis(kind)));
    const RecheckResult good =
        RecheckCertificate(ParseCertificateJson(text, "cert.json"), "cert.json");
    INFO(text);
    REQUIRE(good.ok);
    REQUIRE(good.mismatches.empty());
  }
  ObserverCertInputs unstable = Thesis(kUpper);
  unstable.Ko(2, 0) = -unstable.Ko(2, 0);
  std::string edited = FormatCertificateJson(CertifyObserver(unstable));
  const std::size_t at = edited.find("\"verdict\": \"failed\"", edited.find("\"L_hurwitz\""));
  REQUIRE(at != std::string::npos);
  edited.replace(at, 19, "\"verdict\": \"passed\"");
  // Its margin is negative: refused as it is read.
  REQUIRE_THROWS_WITH(
      ParseCertificateJson(edited, "edited.json"),
      Catch::Contains("a passed obligation needs a margin whose lower bound is > 0"));
  // Forged with a positive margin and a consistent file, the recomputation catches it.
  Certificate forged = CertifyObserver(unstable);
  for (Obligation& o : forged.obligations) {
    if (o.name == "L_hurwitz") {
      o.verdict = Verdict::kPassed;
      o.margin = {1.0, 1.0};
    }
  }
  const RecheckResult r = RecheckCertificate(
      ParseCertificateJson(FormatCertificateJson(forged), "edited.json"), "edited.json");
  REQUIRE_FALSE(r.ok);
}

TEST_CASE(
    "ObserverCert: flipping any digit of an input, enclosure, margin or conclusion fails recheck",
    "[proofs][observer_cert]") {
  for (const ObserverKind kind : {kUpper, kLower}) {
    const std::string text = FormatCertificateJson(CertifyObserver(Thesis(kind)));
    const std::vector<std::size_t> positions = testing::CertificateDigitPositions(text);
    REQUIRE(positions.size() > 1000);
    rc::prop("tampering is detected", [&] { testing::CheckTamperingIsDetected(text, positions); });
  }
}

TEST_CASE("ObserverCert: malformed files get a CertificateError, never a crash",
          "[proofs][observer_cert][errors]") {
  const Certificate c = CertifyObserver(Thesis(kLower));
  const std::string text = FormatCertificateJson(c);
  const auto recheck = [](const std::string& t) {
    return RecheckCertificate(ParseCertificateJson(t, "m.json"), "m.json");
  };
  REQUIRE_THROWS_AS(recheck(text.substr(0, text.size() / 3)), CertificateError);
  std::string missing = text;
  missing.replace(missing.find("\"Ko[0][0]\""), 10, "\"Ko[9][0]\"");
  REQUIRE_THROWS_WITH(recheck(missing), "m.json: inputs.Ko[0][0]: missing");
  const auto with_input = [&](const std::string& key, Bounds b) {
    Certificate edited = c;
    edited.inputs[key] = b;
    return FormatCertificateJson(edited);
  };
  REQUIRE_THROWS_WITH(recheck(with_input("kind", {2.0, 2.0})),
                      Catch::Contains("inputs.kind: must be 0"));
  REQUIRE_THROWS_WITH(recheck(with_input("theta", {0.4, 0.5})),
                      Catch::Contains("inputs.theta: must be a point"));
  REQUIRE_THROWS_WITH(recheck(with_input("theta", {1.5, 1.5})),
                      "m.json: inputs: observer_cert.theta = 1.5: must lie inside (0, 1) (5.25)");
  REQUIRE_THROWS_WITH(recheck(with_input("Q[1][0]", {0.5, 0.5})),
                      Catch::Contains("observer_cert.Q[0][1]"));
  REQUIRE_THROWS_WITH(recheck(with_input("bound.v", {-0.1, -0.1})),
                      Catch::Contains("observer_cert.bound.v"));
  // A proposition shoal does not certify is refused when the file is read.
  std::string other = FormatCertificateJson(c);
  const std::size_t at = other.find("\"proposition\": \"5.27\"");
  REQUIRE(at != std::string::npos);
  other.replace(at, std::string("\"proposition\": \"5.27\"").size(), "\"proposition\": \"5.99\"");
  REQUIRE_THROWS_WITH(recheck(other),
                      Catch::Contains("proposition: \"5.99\" is not one shoal certifies") &&
                          Catch::Contains("5.27, closed-loop, sampled, sampled-heading-surge)"));
  // An extra input is a mismatch, not a crash.
  const RecheckResult extra = recheck(with_input("Ko[4][0]", {1.0, 1.0}));
  REQUIRE_FALSE(extra.ok);
}

}  // namespace
}  // namespace shoal::proofs
