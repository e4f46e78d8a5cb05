// The interval scalar: containment against MPFR (an implementation independent of Arb), edge
// cases, the hull semantics of the branch helpers, and core templates run with Interval.
// The interval header comes after the core headers on purpose: its core customization is found
// where the templates are instantiated (core/math/scalar.h, ScalarTraits), in any include order.
#include <mpfr.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <catch2/catch.hpp>
#include <rapidcheck/catch.h>

#include "core/control/inner_loop.h"
#include "core/control/outer_loop.h"
#include "core/math/scalar.h"
#include "core/model/medusa_model.h"
#include "proofs/interval/interval.h"

namespace shoal::proofs {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMax = std::numeric_limits<double>::max();
constexpr int kSamples = 1000;
constexpr int kSlowSamples = 100000;

// ---- MPFR reference ----------------------------------------------------------------------------

class Mp {
 public:
  explicit Mp(mpfr_prec_t prec = 256) { mpfr_init2(v_, prec); }
  Mp(double x, mpfr_prec_t prec) : Mp(prec) { mpfr_set_d(v_, x, MPFR_RNDN); }  // exact
  ~Mp() { mpfr_clear(v_); }
  Mp(const Mp&) = delete;
  Mp& operator=(const Mp&) = delete;
  mpfr_ptr get() { return v_; }
  mpfr_srcptr get() const { return v_; }

 private:
  mpfr_t v_;
};

// f(out, rounding) sets out to the exact value rounded at 256 bits. The exact value v lies in
// [RD(v), RU(v)], so lo <= RD(v) and RU(v) <= hi prove lo <= v <= hi.
bool EnclosesExact(const Interval& y, const std::function<void(mpfr_ptr, mpfr_rnd_t)>& f) {
  Mp down, up;
  f(down.get(), MPFR_RNDD);
  f(up.get(), MPFR_RNDU);
  if (mpfr_nan_p(down.get()) || mpfr_nan_p(up.get())) return false;
  return mpfr_cmp_d(down.get(), y.lo()) >= 0 && mpfr_cmp_d(up.get(), y.hi()) <= 0;
}

using MpfrUnary = int (*)(mpfr_ptr, mpfr_srcptr, mpfr_rnd_t);

bool EnclosesUnary(const Interval& y, MpfrUnary f, double x) {
  const Mp in(x, 64);
  return EnclosesExact(y, [&](mpfr_ptr out, mpfr_rnd_t r) { f(out, in.get(), r); });
}

// A composite reference evaluated in round-to-nearest with at least 256 bits to spare (its
// relative error, below 2^-250, cannot move it across a double bound short of a tie).
bool EnclosesValue(const Interval& y, mpfr_srcptr v) {
  return !mpfr_nan_p(v) && mpfr_cmp_d(v, y.lo()) >= 0 && mpfr_cmp_d(v, y.hi()) <= 0;
}
constexpr mpfr_prec_t kRefPrec = 320;
// (sech^2 s - tanh(s)/s) cancels to about -2/3 u near u = s^2 = 0: log2(1/u) more bits.
mpfr_prec_t CancellationPrecision(double u) {
  return u >= 1.0 || u == 0.0 ? kRefPrec : kRefPrec - std::ilogb(u);
}

// tanh(s)/s and (sech^2 s - tanh(s)/s)/s^2 at s^2 = u.
void MpTanhOverNorm(mpfr_ptr out, double u) {
  if (u == 0.0) {
    mpfr_set_d(out, 1.0, MPFR_RNDN);
    return;
  }
  Mp s(u, kRefPrec);
  mpfr_sqrt(s.get(), s.get(), MPFR_RNDN);
  mpfr_tanh(out, s.get(), MPFR_RNDN);
  mpfr_div(out, out, s.get(), MPFR_RNDN);
}
void MpJacobianCoefficient(mpfr_ptr out, double u) {
  if (u == 0.0) {
    mpfr_set_d(out, -2.0, MPFR_RNDN);
    mpfr_div_ui(out, out, 3, MPFR_RNDN);
    return;
  }
  const mpfr_prec_t prec = CancellationPrecision(u);
  Mp s(u, prec), sech(prec), t(prec);
  mpfr_sqrt(s.get(), s.get(), MPFR_RNDN);
  mpfr_sech(sech.get(), s.get(), MPFR_RNDN);
  mpfr_sqr(sech.get(), sech.get(), MPFR_RNDN);
  mpfr_tanh(t.get(), s.get(), MPFR_RNDN);
  mpfr_div(t.get(), t.get(), s.get(), MPFR_RNDN);
  mpfr_sub(out, sech.get(), t.get(), MPFR_RNDN);
  mpfr_div_d(out, out, u, MPFR_RNDN);
}

// Results below 2^-900 in magnitude may be two ulps wide (a product that may underflow is
// widened both ways; Arb bounds sin x - x by x^3 for tiny x).
bool AtMostOneUlp(const Interval& y) {
  const double tiny = 0x1p-900;
  if (std::fabs(y.lo()) < tiny && std::fabs(y.hi()) < tiny) return true;
  return y.hi() <= std::nextafter(y.lo(), kInf);
}

// ---- Generators --------------------------------------------------------------------------------

// +-(1 + m 2^-52) 2^e with e in [min_exp, max_exp] (subnormal if e < -1022), or a small
// special value.
rc::Gen<double> GenDouble(int min_exp, int max_exp) {
  return rc::gen::weightedOneOf<double>(
      {{1, rc::gen::element(0.0, 1.0, -1.0, 2.0, -0.5)},
       {8, rc::gen::apply(
               [](bool negative, std::int64_t mantissa, int exponent) {
                 const double x =
                     std::ldexp(1.0 + std::ldexp(static_cast<double>(mantissa), -52), exponent);
                 return negative ? -x : x;
               },
               rc::gen::arbitrary<bool>(), rc::gen::inRange<std::int64_t>(0, std::int64_t{1} << 52),
               rc::gen::inRange(min_exp, max_exp + 1))}});
}

// Points, narrow intervals [x, x + |x| 2^-k] and hulls of two independent doubles.
rc::Gen<Interval> GenInterval(int min_exp, int max_exp) {
  return rc::gen::weightedOneOf<Interval>(
      {{1, rc::gen::map(GenDouble(min_exp, max_exp), [](double x) { return Interval(x); })},
       {2, rc::gen::apply(
               [](double x, int k) {
                 const double w = std::ldexp(x == 0.0 ? 1.0 : std::fabs(x), -k);
                 const double y = x + w;
                 return Interval::Hull(x, std::isfinite(y) ? y : x);
               },
               GenDouble(min_exp, max_exp), rc::gen::inRange(1, 60))},
       {2, rc::gen::apply([](double a, double b) { return Interval::Hull(a, b); },
                          GenDouble(min_exp, max_exp), GenDouble(min_exp, max_exp))}});
}

// Narrow intervals around k pi/4 (the critical points and poles of sin, cos and tan), with
// offsets down to 2^-52 relative.
rc::Gen<Interval> GenNearQuarterPi() {
  return rc::gen::apply(
      [](int k, int e1, int e2, bool below) {
        const double centre = k * (Interval::Pi().lo() / 4.0);
        const double scale = std::max(1.0, std::fabs(centre));
        const double a = centre + (below ? -1.0 : 1.0) * std::ldexp(scale, -e1);
        const double b = centre + std::ldexp(scale, -e2);
        return Interval::Hull(a, b);
      },
      rc::gen::inRange(-4000000, 4000001), rc::gen::inRange(1, 54), rc::gen::inRange(1, 54),
      rc::gen::arbitrary<bool>());
}

// Sample points of a finite interval: both ends and two random interior points.
std::vector<double> SamplePoints(const Interval& x) {
  std::vector<double> points{x.lo(), x.hi()};
  for (int i = 0; i < 2; ++i) {
    const double t = *rc::gen::inRange(0, 1000001) / 1e6;
    const double p = x.lo() * (1.0 - t) + x.hi() * t;
    // + 0.0: a real zero is +0 (MPFR's atan2 tells -0 from +0).
    points.push_back((std::isfinite(p) ? std::clamp(p, x.lo(), x.hi()) : x.lo()) + 0.0);
  }
  return points;
}

// rc::prop with a chosen number of samples (rapidcheck's default is 100).
template <typename Testable>
void Property(const std::string& description, int samples, Testable&& testable) {
  SECTION(description) {
    rc::detail::TestParams params = rc::detail::configuration().testParams;
    params.maxSuccess = samples;
    rc::detail::TestMetadata metadata;
    metadata.id = description;
    metadata.description = description;
    const auto result =
        rc::detail::checkTestable(std::forward<Testable>(testable), metadata, params);
    std::ostringstream message;
    rc::detail::printResultMessage(result, message);
    INFO(message.str());
    REQUIRE(result.template is<rc::detail::SuccessResult>());
  }
}

// ---- The containment battery ---------------------------------------------------------------

struct UnaryCase {
  std::string name;
  std::function<Interval(const Interval&)> f;
  MpfrUnary reference;
  rc::Gen<Interval> inputs;
  // Domain of the reference; the interval function must throw std::domain_error when the
  // input does not meet it as documented.
  std::function<bool(double)> in_domain;
  std::function<bool(const Interval&)> throws;
};

void RunUnary(const UnaryCase& c, int samples) {
  Property("Interval: " + c.name + " encloses MPFR at points of its argument", samples, [&c] {
    const Interval x = *c.inputs;
    if (c.throws(x)) {
      RC_ASSERT_THROWS_AS(c.f(x), std::domain_error);
      return;
    }
    const Interval y = c.f(x);
    RC_ASSERT(y.lo() <= y.hi());
    for (const double p : SamplePoints(x)) {
      if (!c.in_domain(p)) continue;
      RC_ASSERT(EnclosesUnary(y, c.reference, p));
    }
    // Tight: at a point, the two doubles around the value (one ulp apart) or the value.
    if (x.IsPoint()) RC_ASSERT(AtMostOneUlp(y));
  });
}

std::vector<UnaryCase> UnaryCases() {
  const auto always = [](double) { return true; };
  const auto never = [](const Interval&) { return false; };
  const auto sqr_ref = [](mpfr_ptr out, mpfr_srcptr x, mpfr_rnd_t r) {
    return mpfr_sqr(out, x, r);
  };
  const auto abs_ref = [](mpfr_ptr out, mpfr_srcptr x, mpfr_rnd_t r) {
    return mpfr_abs(out, x, r);
  };
  const auto neg_ref = [](mpfr_ptr out, mpfr_srcptr x, mpfr_rnd_t r) {
    return mpfr_neg(out, x, r);
  };
  const rc::Gen<Interval> atanh_inputs = rc::gen::weightedOneOf<Interval>(
      {{2, GenInterval(-60, -1)},
       {1, rc::gen::apply(
               [](int k1, int k2, bool negative) {
                 // Near +-1: 1 - 2^-k, which is 1 itself for k > 53 (a domain error).
                 const double a = 1.0 - std::ldexp(1.0, -k1);
                 const double b = 1.0 - std::ldexp(1.0, -k2);
                 return negative ? Interval::Hull(-a, -b) : Interval::Hull(a, b);
               },
               rc::gen::inRange(1, 56), rc::gen::inRange(1, 56), rc::gen::arbitrary<bool>())},
       {1, GenInterval(-3, 2)}});
  const rc::Gen<Interval> trig_inputs = rc::gen::weightedOneOf<Interval>(
      {{3, GenInterval(-30, 24)}, {3, GenNearQuarterPi()}, {1, GenInterval(-1074, 1023)}});
  return {
      {"negation", [](const Interval& x) { return -x; }, neg_ref, GenInterval(-1074, 1023), always,
       never},
      {"abs", [](const Interval& x) { return abs(x); }, abs_ref, GenInterval(-1074, 1023), always,
       never},
      {"sqr", [](const Interval& x) { return sqr(x); }, sqr_ref, GenInterval(-1074, 1023), always,
       never},
      {"sqrt", [](const Interval& x) { return sqrt(x); }, mpfr_sqrt, GenInterval(-1074, 1023),
       [](double p) { return p >= 0.0; }, [](const Interval& x) { return x.hi() < 0.0; }},
      {"exp", [](const Interval& x) { return exp(x); }, mpfr_exp, GenInterval(-60, 11), always,
       never},
      {"log", [](const Interval& x) { return log(x); }, mpfr_log, GenInterval(-1074, 1023),
       [](double p) { return p > 0.0; }, [](const Interval& x) { return x.hi() <= 0.0; }},
      {"sin", [](const Interval& x) { return sin(x); }, mpfr_sin, trig_inputs, always, never},
      {"cos", [](const Interval& x) { return cos(x); }, mpfr_cos, trig_inputs, always, never},
      {"tan", [](const Interval& x) { return tan(x); }, mpfr_tan, trig_inputs, always, never},
      {"tanh", [](const Interval& x) { return tanh(x); }, mpfr_tanh, GenInterval(-60, 1023), always,
       never},
      {"atanh", [](const Interval& x) { return atanh(x); }, mpfr_atanh, atanh_inputs,
       [](double p) { return std::fabs(p) < 1.0; },
       [](const Interval& x) { return x.lo() <= -1.0 || x.hi() >= 1.0; }},
      {"atan", [](const Interval& x) { return atan(x); }, mpfr_atan, GenInterval(-1074, 1023),
       always, never},
  };
}

using MpfrBinary = int (*)(mpfr_ptr, mpfr_srcptr, mpfr_srcptr, mpfr_rnd_t);

void RunBinary(const std::string& name,
               const std::function<Interval(const Interval&, const Interval&)>& f,
               MpfrBinary reference, const rc::Gen<Interval>& gen_a, const rc::Gen<Interval>& gen_b,
               int samples, bool skip_zero_b = false) {
  Property("Interval: " + name + " encloses MPFR at points of its arguments", samples, [&] {
    const Interval a = *gen_a;
    const Interval b = *gen_b;
    const Interval y = f(a, b);
    RC_ASSERT(y.lo() <= y.hi());
    for (const double p : SamplePoints(a)) {
      for (const double q : SamplePoints(b)) {
        if (skip_zero_b && q == 0.0) continue;
        const Mp mp(p, 64), mq(q, 64);
        RC_ASSERT(EnclosesExact(
            y, [&](mpfr_ptr out, mpfr_rnd_t r) { reference(out, mp.get(), mq.get(), r); }));
      }
    }
  });
}

void RunBattery(int samples) {
  for (const UnaryCase& c : UnaryCases()) RunUnary(c, samples);

  // Wide exponent ranges reach overflow, subnormals and the exactness thresholds.
  const rc::Gen<Interval> any =
      rc::gen::weightedOneOf<Interval>({{3, GenInterval(-40, 40)}, {1, GenInterval(-1074, 1023)}});
  RunBinary(
      "a + b", [](const Interval& a, const Interval& b) { return a + b; }, mpfr_add, any, any,
      samples);
  RunBinary(
      "a - b", [](const Interval& a, const Interval& b) { return a - b; }, mpfr_sub, any, any,
      samples);
  RunBinary(
      "a * b", [](const Interval& a, const Interval& b) { return a * b; }, mpfr_mul, any, any,
      samples);
  RunBinary(
      "a / b", [](const Interval& a, const Interval& b) { return a / b; }, mpfr_div, any, any,
      samples, /*skip_zero_b=*/true);
  RunBinary(
      "compound assignment",
      [](const Interval& a, const Interval& b) {
        Interval y = a;
        y *= b;
        y += a;
        return y;
      },
      [](mpfr_ptr out, mpfr_srcptr a, mpfr_srcptr b, mpfr_rnd_t r) {
        // a b is exact at 512 bits (it needs 106); the sum is then rounded once, in r.
        Mp product(512);
        mpfr_mul(product.get(), a, b, MPFR_RNDN);
        return mpfr_add(out, product.get(), a, r);
      },
      GenInterval(-40, 40), GenInterval(-40, 40), samples);
  RunBinary(
      "atan2(y, x)", [](const Interval& y, const Interval& x) { return atan2(y, x); }, mpfr_atan2,
      any, any, samples);

  Property("Interval: pow(x, n) encloses MPFR at points of x", samples, [] {
    const Interval x = *GenInterval(-30, 30);
    const int n = *rc::gen::inRange(-9, 10);
    const Interval y = pow(x, n);
    RC_ASSERT(y.lo() <= y.hi());
    for (const double p : SamplePoints(x)) {
      if (p == 0.0 && n < 0) continue;
      const Mp mp(p, 64);
      RC_ASSERT(
          EnclosesExact(y, [&](mpfr_ptr out, mpfr_rnd_t r) { mpfr_pow_si(out, mp.get(), n, r); }));
    }
  });

  const rc::Gen<Interval> squared_norms = rc::gen::map(
      rc::gen::weightedOneOf<Interval>({{3, GenInterval(-40, 25)}, {1, GenInterval(-1074, 1023)}}),
      [](const Interval& x) { return abs(x); });
  Property("Interval: TanhOverNorm encloses tanh(s)/s at points of s^2", samples, [&] {
    const Interval s2 = *squared_norms;
    const Interval y = math::TanhOverNorm(s2);
    for (const double u : SamplePoints(s2)) {
      Mp ref(kRefPrec);
      MpTanhOverNorm(ref.get(), u);
      RC_ASSERT(EnclosesValue(y, ref.get()));
    }
    if (s2.IsPoint()) RC_ASSERT(AtMostOneUlp(y));
  });
  Property("Interval: VectorTanhJacobianCoefficient encloses its value at points of s^2", samples,
           [&] {
             const Interval s2 = *squared_norms;
             const Interval y = math::VectorTanhJacobianCoefficient(s2);
             for (const double u : SamplePoints(s2)) {
               Mp ref(kRefPrec);
               MpJacobianCoefficient(ref.get(), u);
               RC_ASSERT(EnclosesValue(y, ref.get()));
             }
             if (s2.IsPoint()) RC_ASSERT(AtMostOneUlp(y));
           });
}

TEST_CASE("Interval: every operation and function encloses MPFR's value at random points",
          "[proofs][interval]") {
  RunBattery(kSamples);
}

TEST_CASE("Interval: every operation and function encloses MPFR's value, 100000 samples",
          "[proofs][interval][.slow]") {
  RunBattery(kSlowSamples);
}

// ---- Representation and arithmetic ---------------------------------------------------------

TEST_CASE("Interval: construction checks its bounds, and the accessors", "[proofs][interval]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  REQUIRE_THROWS_AS(Interval(2.0, 1.0), std::invalid_argument);
  REQUIRE_THROWS_AS(Interval(nan, 1.0), std::invalid_argument);
  REQUIRE_THROWS_AS(Interval(0.0, nan), std::invalid_argument);
  REQUIRE_THROWS_AS(Interval(kInf, kInf), std::invalid_argument);
  REQUIRE_THROWS_AS(Interval(-kInf, -kInf), std::invalid_argument);
  REQUIRE_THROWS_AS(Interval(kInf), std::invalid_argument);
  REQUIRE_THROWS_AS(Interval(nan), std::invalid_argument);
  REQUIRE_NOTHROW(Interval(-kInf, 0.0));
  REQUIRE_NOTHROW(Interval(0.0, kInf));

  const Interval x(1.0, 3.0);
  REQUIRE(x.lo() == 1.0);
  REQUIRE(x.hi() == 3.0);
  REQUIRE(x.mid() == 2.0);
  REQUIRE(x.rad() == 1.0);
  REQUIRE(x.width() == 2.0);
  REQUIRE(x.Contains(1.0));
  REQUIRE(x.Contains(3.0));
  REQUIRE_FALSE(x.Contains(3.5));
  REQUIRE(x.Contains(Interval(1.5, 3.0)));
  REQUIRE_FALSE(x.Contains(Interval(0.5, 2.0)));
  REQUIRE(x.IsFinite());
  REQUIRE_FALSE(Interval(0.0, kInf).IsFinite());
  REQUIRE(Interval().lo() == 0.0);
  REQUIRE(Interval().hi() == 0.0);
  const Interval h = Interval::Hull(Interval(4.0), Interval(-1.0, 0.0));
  REQUIRE(h.lo() == -1.0);
  REQUIRE(h.hi() == 4.0);
  REQUIRE(Interval::Hull(2.0, 1.0).lo() == 1.0);

  // mid() is a point of the interval also where the naive (lo + hi) / 2 fails.
  REQUIRE(Interval(kMax, kMax).mid() == kMax);
  REQUIRE(Interval(-kMax, kMax).mid() == 0.0);
  const double tiny = std::numeric_limits<double>::denorm_min();
  REQUIRE(Interval(tiny).mid() == tiny);
  REQUIRE(Interval::Entire().mid() == 0.0);
  REQUIRE(Interval(1.0, kInf).mid() == kMax);
  REQUIRE(Interval(1.0, kInf).rad() == kInf);
  // rad and width are upper bounds.
  const Interval odd(0.1, 0.7);
  REQUIRE(odd.mid() - odd.rad() <= odd.lo());
  REQUIRE(odd.mid() + odd.rad() >= odd.hi());
  REQUIRE(odd.lo() + odd.width() >= odd.hi());

  const Interval pi = Interval::Pi();
  Mp ref;
  mpfr_const_pi(ref.get(), MPFR_RNDN);
  REQUIRE(EnclosesValue(pi, ref.get()));
  REQUIRE(std::nextafter(pi.lo(), kInf) == pi.hi());

  std::ostringstream out;
  out << Interval(0.5, 2.0);
  REQUIRE(out.str() == "[0.5, 2]");
}

TEST_CASE("Interval: arithmetic is exact where the result is a double, outward otherwise",
          "[proofs][interval]") {
  const Interval a(2.0, 3.0), b(4.0, 5.0);
  REQUIRE((a + b).lo() == 6.0);
  REQUIRE((a + b).hi() == 8.0);
  REQUIRE((a - b).lo() == -3.0);
  REQUIRE((a - b).hi() == -1.0);
  REQUIRE((a * b).lo() == 8.0);
  REQUIRE((a * b).hi() == 15.0);
  REQUIRE((Interval(1.0) / Interval(4.0)).lo() == 0.25);
  REQUIRE((Interval(1.0) / Interval(4.0)).hi() == 0.25);
  REQUIRE((-a).lo() == -3.0);
  // 0.1 + 0.2 (the doubles) is not a double: the result is the two neighbours of the sum.
  const Interval s = Interval(0.1) + Interval(0.2);
  REQUIRE(s.lo() < s.hi());
  REQUIRE(std::nextafter(s.lo(), kInf) == s.hi());
  const Interval third = Interval(1.0) / Interval(3.0);
  REQUIRE(std::nextafter(third.lo(), kInf) == third.hi());
  REQUIRE(third.lo() == 1.0 / 3.0);  // RN(1/3) < 1/3
  // Mixed with doubles through the implicit point constructor.
  const Interval scaled = 2.0 * a - 1.0;
  REQUIRE(scaled.lo() == 3.0);
  REQUIRE(scaled.hi() == 5.0);
  Interval c(1.0, 2.0);
  c += 1.0;
  c -= Interval(0.5);
  c *= 2.0;
  c /= 4.0;
  REQUIRE(c.lo() == 0.75);
  REQUIRE(c.hi() == 1.25);
  // 0 * inf is 0 for bounds (an infinite bound is a limit, not a point).
  const Interval zero_times_half_line = Interval(0.0) * Interval(1.0, kInf);
  REQUIRE(zero_times_half_line.lo() == 0.0);
  REQUIRE(zero_times_half_line.hi() == 0.0);
  REQUIRE((Interval(-1.0, 2.0) * Interval(-kInf, 3.0)).lo() == -kInf);
}

TEST_CASE("Interval: division by an interval containing 0 is the entire line",
          "[proofs][interval]") {
  for (const Interval& divisor : {Interval(-1.0, 1.0), Interval(0.0), Interval(0.0, 2.0),
                                  Interval(-3.0, 0.0), Interval::Entire()}) {
    const Interval q = Interval(1.0, 2.0) / divisor;
    REQUIRE(q.lo() == -kInf);
    REQUIRE(q.hi() == kInf);
  }
  REQUIRE_NOTHROW(Interval(0.0) / Interval(0.0));
  const Interval r = pow(Interval(-1.0, 1.0), -2);
  REQUIRE(r.lo() == -kInf);
  const Interval positive = Interval(1.0, 2.0) / Interval(4.0, kInf);
  REQUIRE(positive.lo() == 0.0);
  REQUIRE(positive.hi() == 0.5);
}

TEST_CASE("Interval: huge values overflow to half-lines, never to a point at infinity",
          "[proofs][interval]") {
  const Interval big(1e300);
  const Interval product = big * big;
  REQUIRE(product.lo() == kMax);
  REQUIRE(product.hi() == kInf);
  const Interval sum = Interval(kMax) + Interval(kMax);
  REQUIRE(sum.lo() == kMax);
  REQUIRE(sum.hi() == kInf);
  const Interval negative = -big * big;
  REQUIRE(negative.lo() == -kInf);
  REQUIRE(negative.hi() == -kMax);
  REQUIRE(exp(Interval(1e300)).lo() == kMax);
  REQUIRE(exp(Interval(1e300)).hi() == kInf);
  REQUIRE(exp(Interval(-1e300)).lo() == 0.0);
  REQUIRE(exp(Interval(-1e300)).hi() > 0.0);
  const Interval e = exp(Interval(1.0, 1e300));
  REQUIRE(e.Contains(std::exp(1.0)));
  REQUIRE(e.hi() == kInf);
  // Tiny products underflow outward.
  const Interval tiny = Interval(1e-200) * Interval(1e-200);
  REQUIRE(tiny.lo() <= 0.0);
  REQUIRE(tiny.hi() > 0.0);
  REQUIRE(sqrt(Interval(1e300)).Contains(1e150));
  REQUIRE(log(Interval(1e300, kInf)).hi() == kInf);
}

TEST_CASE("Interval: sqrt at 0 and its domain", "[proofs][interval]") {
  REQUIRE(sqrt(Interval(0.0)).lo() == 0.0);
  REQUIRE(sqrt(Interval(0.0)).hi() == 0.0);
  REQUIRE(sqrt(Interval(4.0)).lo() == 2.0);
  REQUIRE(sqrt(Interval(4.0)).hi() == 2.0);
  // lo < 0 <= hi: sqrt over the non-negative part.
  const Interval partly = sqrt(Interval(-1.0, 4.0));
  REQUIRE(partly.lo() == 0.0);
  REQUIRE(partly.hi() == 2.0);
  REQUIRE(sqrt(Interval(-1.0, 0.0)).hi() == 0.0);
  REQUIRE_THROWS_AS(sqrt(Interval(-2.0, -1.0)), std::domain_error);
  const Interval two = sqrt(Interval(2.0));
  REQUIRE(std::nextafter(two.lo(), kInf) == two.hi());
  REQUIRE_THROWS_AS(log(Interval(-1.0, 0.0)), std::domain_error);
  REQUIRE(log(Interval(0.0, 1.0)).lo() == -kInf);
  REQUIRE(log(Interval(0.0, 1.0)).hi() == 0.0);
}

TEST_CASE("Interval: atanh near 1 and its domain", "[proofs][interval]") {
  const double below_one = std::nextafter(1.0, 0.0);
  const Interval near = atanh(Interval(0.5, below_one));
  Mp ref;
  mpfr_set_d(ref.get(), below_one, MPFR_RNDN);
  mpfr_atanh(ref.get(), ref.get(), MPFR_RNDN);
  REQUIRE(EnclosesValue(near, ref.get()));
  REQUIRE(near.hi() < 19.0);  // atanh(1 - 2^-53) = 18.7...
  REQUIRE(atanh(Interval(-below_one)).lo() > -19.0);
  REQUIRE_THROWS_AS(atanh(Interval(0.5, 1.0)), std::domain_error);
  REQUIRE_THROWS_AS(atanh(Interval(-1.0, 0.0)), std::domain_error);
  REQUIRE_THROWS_AS(atanh(Interval(2.0)), std::domain_error);
  REQUIRE_THROWS_AS(math::Atanh(Interval(-3.0, 3.0)), std::domain_error);
  REQUIRE(atanh(Interval(0.0)).lo() == 0.0);
  REQUIRE(atanh(Interval(0.0)).hi() == 0.0);
}

TEST_CASE("Interval: sin and cos are correct over wide intervals", "[proofs][interval]") {
  const Interval wide(0.0, 10.0);
  REQUIRE(sin(wide).lo() == -1.0);
  REQUIRE(sin(wide).hi() == 1.0);
  REQUIRE(cos(wide).lo() == -1.0);
  REQUIRE(cos(wide).hi() == 1.0);
  REQUIRE(sin(Interval::Entire()).lo() == -1.0);
  REQUIRE(cos(Interval(-kInf, 0.0)).hi() == 1.0);
  // [0, 1]: increasing, so [sin 0, sin 1], tight.
  const Interval s01 = sin(Interval(0.0, 1.0));
  REQUIRE(s01.lo() == 0.0);
  REQUIRE(s01.Contains(std::sin(1.0)));
  REQUIRE(s01.hi() - std::sin(1.0) < 1e-15);
  // [1, 2] contains pi/2: the maximum 1, the minimum at an end.
  const Interval s12 = sin(Interval(1.0, 2.0));
  REQUIRE(s12.hi() == 1.0);
  REQUIRE(s12.lo() <= std::sin(1.0));
  REQUIRE(s12.lo() > std::sin(1.0) - 1e-15);
  // [3, 4] contains pi: cos reaches -1, sin decreases through 0.
  REQUIRE(cos(Interval(3.0, 4.0)).lo() == -1.0);
  REQUIRE(cos(Interval(3.0, 4.0)).hi() < -0.65);
  REQUIRE(sin(Interval(3.0, 4.0)).Contains(0.0));
  // sin(pi) for the double pi: a tiny positive number, enclosed.
  const Interval s_pi = sin(Interval::Pi());
  REQUIRE(s_pi.Contains(std::sin(Interval::Pi().lo())));
  REQUIRE(s_pi.width() < 1e-15);
  // Huge arguments are reduced with enough precision to stay tight.
  const Interval s_huge = sin(Interval(1e300));
  REQUIRE(s_huge.width() < 1e-15);
  REQUIRE(EnclosesUnary(s_huge, mpfr_sin, 1e300));
  REQUIRE(tan(Interval(1.0, 2.0)).hi() == kInf);  // contains the pole pi/2
  REQUIRE(tan(Interval(-1.0, 1.0)).Contains(std::tan(1.0)));
}

TEST_CASE("Interval: tanh, atan and atan2 limits and special boxes", "[proofs][interval]") {
  const Interval t = tanh(Interval(1e300));
  REQUIRE(t.hi() == 1.0);
  REQUIRE(t.lo() == std::nextafter(1.0, 0.0));
  REQUIRE(tanh(Interval(-1e300, 1e300)).lo() == -1.0);
  REQUIRE(tanh(Interval::Entire()).hi() == 1.0);
  REQUIRE(tanh(Interval(20.0, kInf)).lo() < 1.0);
  REQUIRE(atan(Interval::Entire()).Contains(Interval(-1.5707963267948966, 1.5707963267948966)));
  const double pi_hi = Interval::Pi().hi();
  // Boxes containing the origin, or crossing the negative x axis: [-pi, pi].
  for (const auto& [y, x] : {std::pair{Interval(-1.0, 1.0), Interval(-1.0, 1.0)},
                             std::pair{Interval(-1.0, 0.0), Interval(-2.0, -1.0)},
                             std::pair{Interval(0.0), Interval(0.0)}}) {
    REQUIRE(atan2(y, x).lo() == -pi_hi);
    REQUIRE(atan2(y, x).hi() == pi_hi);
  }
  // The upper half of the negative axis: up to pi, not across.
  const Interval upper = atan2(Interval(0.0, 1.0), Interval(-2.0, -1.0));
  REQUIRE(upper.hi() == pi_hi);
  REQUIRE(upper.lo() > 2.0);
  const Interval first = math::Atan2(Interval(1.0, 2.0), Interval(1.0, 2.0));
  REQUIRE(first.Contains(std::atan2(1.0, 2.0)));
  REQUIRE(first.Contains(std::atan2(2.0, 1.0)));
  REQUIRE(first.hi() < std::atan2(2.0, 1.0) + 1e-15);
}

TEST_CASE(
    "Interval: TanhOverNorm and VectorTanhJacobianCoefficient enclose the true values, "
    "also on intervals containing 0",
    "[proofs][interval]") {
  for (const Interval& s2 :
       {Interval(0.0, 1e-10), Interval(0.0, 1.0), Interval(1e-5, 2e-4), Interval(100.0, 1e6),
        Interval(0.0), Interval(1e-300, 1e-290), Interval(1e300, kInf)}) {
    const Interval a = math::TanhOverNorm(s2);
    const Interval b = math::VectorTanhJacobianCoefficient(s2);
    CAPTURE(s2, a, b);
    std::vector<double> points{s2.lo(), s2.hi()};
    for (int i = 1; i < 16; ++i) points.push_back(s2.lo() + (s2.hi() - s2.lo()) * (i / 16.0));
    for (const double u : points) {
      if (!std::isfinite(u)) continue;
      CAPTURE(u);
      Mp ref_a(kRefPrec), ref_b(kRefPrec);
      MpTanhOverNorm(ref_a.get(), u);
      MpJacobianCoefficient(ref_b.get(), u);
      REQUIRE(EnclosesValue(a, ref_a.get()));
      REQUIRE(EnclosesValue(b, ref_b.get()));
    }
    REQUIRE(a.lo() >= 0.0);
    REQUIRE(a.hi() <= 1.0);
    REQUIRE(b.hi() <= 0.0);
  }
  // At 0 both are the limits 1 and -2/3; on narrow intervals the enclosures are tight.
  REQUIRE(math::TanhOverNorm(Interval(0.0)).lo() == 1.0);
  REQUIRE(math::VectorTanhJacobianCoefficient(Interval(0.0)).Contains(-2.0 / 3.0));
  const Interval narrow = math::VectorTanhJacobianCoefficient(Interval(1e-5, 1e-5));
  REQUIRE(narrow.width() < 1e-15);
  REQUIRE(math::TanhOverNorm(Interval(0.0, kInf)).lo() == 0.0);
  // A slightly negative lower bound (a rounded squared norm) is clamped; a negative one throws.
  REQUIRE(math::TanhOverNorm(Interval(-1e-20, 0.0)).hi() == 1.0);
  REQUIRE_THROWS_AS(math::TanhOverNorm(Interval(-2.0, -1.0)), std::domain_error);
  REQUIRE_THROWS_AS(math::VectorTanhJacobianCoefficient(Interval(-2.0, -1.0)), std::domain_error);
}

// ---- Three-valued comparisons and the branch helpers
// ---------------------------------------------

TEST_CASE("Interval: comparisons are three-valued", "[proofs][interval]") {
  const Interval a(0.0, 1.0), b(2.0, 3.0), c(0.5, 2.5);
  REQUIRE(Less(a, b) == Certainty::kTrue);
  REQUIRE(Less(b, a) == Certainty::kFalse);
  REQUIRE(Less(a, c) == Certainty::kUndecided);
  REQUIRE(Greater(b, a) == Certainty::kTrue);
  REQUIRE(LessOrEqual(Interval(1.0), Interval(1.0, 2.0)) == Certainty::kTrue);
  REQUIRE(Less(Interval(1.0), Interval(1.0, 2.0)) == Certainty::kUndecided);
  REQUIRE(GreaterOrEqual(Interval(1.0), Interval(1.0)) == Certainty::kTrue);
  REQUIRE(CertainlyLess(a, b));
  REQUIRE_FALSE(CertainlyLess(a, c));
  REQUIRE(PossiblyLess(a, c));
  REQUIRE_FALSE(PossiblyLess(b, a));
  REQUIRE(CertainlyGreater(b, a));
  REQUIRE(PossiblyGreater(c, a));
  REQUIRE(CertainlyLessOrEqual(Interval(1.0), Interval(1.0)));
  REQUIRE(PossiblyLessOrEqual(Interval(1.0), Interval(1.0)));
  REQUIRE_FALSE(CertainlyGreaterOrEqual(b, c));
  REQUIRE(PossiblyGreaterOrEqual(b, c));
}

TEST_CASE("Interval: IfLess, Max, Min and Saturate take the hull when undecided",
          "[proofs][interval]") {
  const Interval yes(10.0), no(20.0, 21.0);
  const Interval certain = math::IfLess(Interval(0.0, 1.0), Interval(2.0, 3.0), yes, no);
  REQUIRE(certain.lo() == 10.0);
  REQUIRE(certain.hi() == 10.0);
  const Interval certainly_not = math::IfLess(Interval(2.0, 3.0), Interval(0.0, 1.0), yes, no);
  REQUIRE(certainly_not.lo() == 20.0);
  const Interval undecided = math::IfLess(Interval(0.0, 2.0), Interval(1.0, 3.0), yes, no);
  REQUIRE(undecided.lo() == 10.0);
  REQUIRE(undecided.hi() == 21.0);
  // Equal points: a < b is false.
  REQUIRE(math::IfLess(Interval(1.0), Interval(1.0), yes, no).lo() == 20.0);

  // Max and Min: the exact ranges, which lie within the hulls of their arguments.
  const Interval mx = math::Max(Interval(0.0, 2.0), Interval(1.0, 3.0));
  REQUIRE(mx.lo() == 1.0);
  REQUIRE(mx.hi() == 3.0);
  const Interval mn = math::Min(Interval(0.0, 2.0), Interval(1.0, 3.0));
  REQUIRE(mn.lo() == 0.0);
  REQUIRE(mn.hi() == 2.0);
  REQUIRE(math::Max(Interval(5.0), Interval(1.0, 3.0)).lo() == 5.0);
  // Saturate: certainly inside, certainly outside, straddling a limit.
  const Interval lo(-1.0), hi(1.0);
  REQUIRE(math::Saturate(Interval(-0.5, 0.5), lo, hi).lo() == -0.5);
  REQUIRE(math::Saturate(Interval(2.0, 3.0), lo, hi).lo() == 1.0);
  REQUIRE(math::Saturate(Interval(2.0, 3.0), lo, hi).hi() == 1.0);
  const Interval straddle = math::Saturate(Interval(0.0, 5.0), lo, hi);
  REQUIRE(straddle.lo() == 0.0);
  REQUIRE(straddle.hi() == 1.0);
  const Interval everything = math::Saturate(Interval::Entire(), lo, hi);
  REQUIRE(everything.lo() == -1.0);
  REQUIRE(everything.hi() == 1.0);

  // As a property: the helpers enclose the double helpers at every pair of points.
  Property("Interval: Max, Min, Saturate and IfLess enclose the double helpers at points", kSamples,
           [] {
             const Interval a = *GenInterval(-3, 3);
             const Interval b = *GenInterval(-3, 3);
             const Interval x = *GenInterval(-3, 3);
             const Interval c = math::IfLess(a, b, x, -x);
             const Interval mx2 = math::Max(a, b);
             const Interval mn2 = math::Min(a, b);
             const Interval sat = math::Saturate(x, math::Min(a, b), math::Max(a, b));
             for (const double p : SamplePoints(a)) {
               for (const double q : SamplePoints(b)) {
                 RC_ASSERT(mx2.Contains(math::Max(p, q)));
                 RC_ASSERT(mn2.Contains(math::Min(p, q)));
                 for (const double r : SamplePoints(x)) {
                   RC_ASSERT(c.Contains(math::IfLess(p, q, r, -r)));
                   RC_ASSERT(sat.Contains(math::Saturate(r, std::min(p, q), std::max(p, q))));
                 }
               }
             }
           });
}

TEST_CASE("Interval: ToDouble, Cast and WrapToPi", "[proofs][interval]") {
  REQUIRE(math::ToDouble(Interval(1.0, 3.0)) == 2.0);
  REQUIRE(math::Cast<double>(Interval(1.0, 3.0)) == 2.0);
  const Interval cast = math::Cast<Interval>(0.25);
  REQUIRE(cast.lo() == 0.25);
  REQUIRE(cast.hi() == 0.25);
  // 7 rad wraps by one turn; the turn is enclosed, so 7 - 2 pi (the real) is inside.
  const Interval w = math::WrapToPi(Interval(7.0));
  Mp ref;
  mpfr_const_pi(ref.get(), MPFR_RNDN);
  mpfr_mul_si(ref.get(), ref.get(), -2, MPFR_RNDN);
  mpfr_add_d(ref.get(), ref.get(), 7.0, MPFR_RNDN);
  REQUIRE(EnclosesValue(w, ref.get()));
  REQUIRE(w.width() < 1e-14);
  REQUIRE(math::WrapToPi(Interval(0.5, 1.0)).lo() == 0.5);  // no turn: unchanged
  // Many turns: 1e6 rad.
  const Interval many = math::WrapToPi(Interval(1e6));
  REQUIRE(many.Contains(math::WrapToPi(1e6)));
  REQUIRE(many.lo() >= -Interval::Pi().hi());
  REQUIRE(many.hi() <= Interval::Pi().hi());
}

// ---- Eigen and core templates ----------------------------------------------------------------

Vector2<Interval> Box(const Vector2<double>& centre, double radius) {
  return {Interval(centre(0) - radius, centre(0) + radius),
          Interval(centre(1) - radius, centre(1) + radius)};
}

bool Encloses(const Vector2<Interval>& box, const Vector2<double>& x) {
  return box(0).Contains(x(0)) && box(1).Contains(x(1));
}

TEST_CASE("Interval: Eigen matrices of intervals multiply and enclose double products",
          "[proofs][interval]") {
  Matrix2<Interval> A;
  A << Interval(1.0, 1.5), Interval(-0.5), Interval(0.25, 0.5), Interval(2.0);
  const Vector2<Interval> x(Interval(-1.0, 1.0), Interval(3.0));
  const Vector2<Interval> y = A * x;
  const Matrix2<Interval> AA = A * A.transpose();
  const Interval n2 = x.squaredNorm();
  Eigen::Matrix2d Ad;
  Ad << 1.25, -0.5, 0.3, 2.0;
  const Eigen::Vector2d xd(0.5, 3.0);
  REQUIRE(Encloses(y, Ad * xd));
  const Eigen::Matrix2d AAd = Ad * Ad.transpose();
  for (int i = 0; i < 4; ++i) REQUIRE(AA(i).Contains(AAd(i)));
  // squaredNorm squares each entry (non-negative), rather than forming x * x.
  REQUIRE(n2.lo() == 9.0);
  REQUIRE(n2.hi() == 10.0);
  const Matrix2<Interval> I2 = Matrix2<Interval>::Identity();
  REQUIRE((I2 * A)(0, 1).lo() == -0.5);
  REQUIRE(Matrix2<Interval>::Zero()(1, 0).hi() == 0.0);
  REQUIRE(Eigen::NumTraits<Interval>::epsilon().lo() == std::numeric_limits<double>::epsilon());
}

// A vector whose entries span tiny (the double series branch), moderate and large norms.
rc::Gen<Vector2<double>> GenVector2() {
  return rc::gen::apply(
      [](int a, int b, int e) {
        const double scale = std::pow(10.0, e) / 1e6;
        return Vector2<double>(a * scale, b * scale);
      },
      rc::gen::inRange(-1000000, 1000001), rc::gen::inRange(-1000000, 1000001),
      rc::gen::inRange(-8, 3));
}

TEST_CASE("Interval: VectorTanh and its Jacobian on a box enclose the double values at its points",
          "[proofs][interval]") {
  Property("VectorTanh<Interval> encloses VectorTanh<double> and the exact value", kSamples, [] {
    const Vector2<double> centre = *GenVector2();
    const double radius = std::ldexp(1.0, -*rc::gen::inRange(2, 30)) * (1.0 + centre.norm());
    const Vector2<Interval> box = Box(centre, radius);
    const Vector2<Interval> y = VectorTanh(box);
    const Matrix2<Interval> jac = VectorTanhJacobian(box);
    for (const double p0 : SamplePoints(box(0))) {
      for (const double p1 : SamplePoints(box(1))) {
        const Vector2<double> p(p0, p1);
        RC_ASSERT(Encloses(y, VectorTanh(p)));
        const Matrix2<double> jac_d = VectorTanhJacobian(p);
        for (int i = 0; i < 4; ++i) RC_ASSERT(jac(i).Contains(jac_d(i)));
        // The exact value x tanh(|x|)/|x|.
        Mp s2(kRefPrec), factor(kRefPrec), component(kRefPrec);
        mpfr_set_d(s2.get(), p0, MPFR_RNDN);
        mpfr_sqr(s2.get(), s2.get(), MPFR_RNDN);
        Mp p1_sq(p1, kRefPrec);
        mpfr_sqr(p1_sq.get(), p1_sq.get(), MPFR_RNDN);
        mpfr_add(s2.get(), s2.get(), p1_sq.get(), MPFR_RNDN);
        if (mpfr_zero_p(s2.get())) {
          mpfr_set_d(factor.get(), 1.0, MPFR_RNDN);
        } else {
          mpfr_sqrt(s2.get(), s2.get(), MPFR_RNDN);
          mpfr_tanh(factor.get(), s2.get(), MPFR_RNDN);
          mpfr_div(factor.get(), factor.get(), s2.get(), MPFR_RNDN);
        }
        mpfr_mul_d(component.get(), factor.get(), p0, MPFR_RNDN);
        RC_ASSERT(EnclosesValue(y(0), component.get()));
        mpfr_mul_d(component.get(), factor.get(), p1, MPFR_RNDN);
        RC_ASSERT(EnclosesValue(y(1), component.get()));
      }
    }
  });
}

TEST_CASE("Interval: OuterLoopController<Interval> on a tiny box encloses the double command",
          "[proofs][interval]") {
  const OuterLoopController<double> controller{OuterLoopGains<double>()};
  const OuterLoopController<Interval> interval_controller(
      OuterLoopGains<double>().cast<Interval>());
  Property("CalcControl and CalcControlFromError enclose the double results", kSamples, [&] {
    const Vector2<double> p(*rc::gen::inRange(-100000, 100001) / 1000.0,
                            *rc::gen::inRange(-100000, 100001) / 1000.0);
    const Vector2<double> pd(*rc::gen::inRange(-100000, 100001) / 1000.0,
                             *rc::gen::inRange(-100000, 100001) / 1000.0);
    const Vector2<double> d_hat(*rc::gen::inRange(-2000, 2001) / 1000.0,
                                *rc::gen::inRange(-2000, 2001) / 1000.0);
    const double psi = *rc::gen::inRange(-7000, 7001) / 1000.0;
    const double radius = 1e-9;
    const OuterLoopCommand<double> expected = controller.CalcControl(p, psi, pd, d_hat);
    const OuterLoopCommand<Interval> got = interval_controller.CalcControl(
        Box(p, radius), Interval(psi - radius, psi + radius), Box(pd, radius), Box(d_hat, radius));
    RC_ASSERT(got.u_d.Contains(expected.u_d));
    RC_ASSERT(got.r_d.Contains(expected.r_d));
    RC_ASSERT(Encloses(got.error.e, expected.error.e));
    RC_ASSERT(Encloses(got.error.e_prime, expected.error.e_prime));
    // Tight: a box of radius 1e-9 gives commands a few 1e-6 wide at most (Gamma^-1 = 50).
    RC_ASSERT(got.u_d.width() < 1e-6);
    RC_ASSERT(got.r_d.width() < 1e-5);

    const OuterLoopCommand<double> from_error =
        controller.CalcControlFromError(expected.error.e, psi, d_hat);
    const OuterLoopCommand<Interval> got_from_error = interval_controller.CalcControlFromError(
        Box(expected.error.e, radius), Interval(psi - radius, psi + radius), Box(d_hat, radius));
    RC_ASSERT(got_from_error.u_d.Contains(from_error.u_d));
    RC_ASSERT(got_from_error.r_d.Contains(from_error.r_d));
  });
  // A point input reproduces the double result to within a few ulps.
  const OuterLoopCommand<double> expected =
      controller.CalcControl({1.0, 2.0}, 0.3, {4.0, -1.0}, {0.2, 0.1});
  const OuterLoopCommand<Interval> got = interval_controller.CalcControl(
      {Interval(1.0), Interval(2.0)}, Interval(0.3), {Interval(4.0), Interval(-1.0)},
      {Interval(0.2), Interval(0.1)});
  REQUIRE(got.u_d.Contains(expected.u_d));
  REQUIRE(got.r_d.Contains(expected.r_d));
  REQUIRE(got.u_d.width() < 1e-13);
}

TEST_CASE("Interval: the model and the inner loop run with Interval and enclose double results",
          "[proofs][interval]") {
  const MedusaParameters<double> params;
  const MedusaParameters<Interval> interval_params = params.cast<Interval>();
  const InnerLoopController<double> inner(params, InnerLoopGains<double>());
  const InnerLoopController<Interval> interval_inner(interval_params,
                                                     InnerLoopGains<double>().cast<Interval>());
  Property("CalcDrag, CalcNuDot and InnerLoopController::CalcControl", kSamples, [&] {
    const Vector3<double> nu(*rc::gen::inRange(-2000, 2001) / 1000.0,
                             *rc::gen::inRange(-500, 501) / 1000.0,
                             *rc::gen::inRange(-1000, 1001) / 1000.0);
    const Vector2<double> tau(*rc::gen::inRange(-50000, 50001) / 1000.0,
                              *rc::gen::inRange(-10000, 10001) / 1000.0);
    const double u_d = *rc::gen::inRange(0, 2001) / 1000.0;
    const double r_d = *rc::gen::inRange(-500, 501) / 1000.0;
    const double radius = 1e-6;
    const Vector3<Interval> nu_box(Interval(nu(0) - radius, nu(0) + radius),
                                   Interval(nu(1) - radius, nu(1) + radius),
                                   Interval(nu(2) - radius, nu(2) + radius));
    const Vector3<Interval> drag = CalcDrag(interval_params, nu_box);
    const Vector3<double> drag_d = CalcDrag(params, nu);
    const Vector3<Interval> nu_dot = CalcNuDot(interval_params, nu_box, Box(tau, radius));
    const Vector3<double> nu_dot_d = CalcNuDot(params, nu, tau);
    for (int i = 0; i < 3; ++i) {
      RC_ASSERT(drag(i).Contains(drag_d(i)));
      RC_ASSERT(nu_dot(i).Contains(nu_dot_d(i)));
    }
    const Vector2<Interval> tau_cmd =
        interval_inner.CalcControl(nu_box, Interval(u_d), Interval(r_d));
    RC_ASSERT(Encloses(tau_cmd, inner.CalcControl(nu, u_d, r_d)));
    const Vector2<Interval> tau_full = interval_inner.CalcFullControl(
        nu_box, Interval(u_d), Interval(r_d), Interval(0.1), Interval(-0.05));
    RC_ASSERT(Encloses(tau_full, inner.CalcFullControl(nu, u_d, r_d, 0.1, -0.05)));
  });
  // Rotation of an angle box encloses the rotations of its points.
  const Matrix2<Interval> R = Rotation(Interval(0.1, 0.2));
  for (const double a : {0.1, 0.15, 0.2}) {
    const Matrix2<double> Rd = Rotation(a);
    for (int i = 0; i < 4; ++i) REQUIRE(R(i).Contains(Rd(i)));
  }
  const TrackingError<Interval> e = CalcTrackingError<Interval>(
      Box({1.0, 2.0}, 1e-3), Interval(0.3), Box({0.0, 0.0}, 0.0), Interval(-0.02));
  const TrackingError<double> ed = CalcTrackingError<double>({1.0, 2.0}, 0.3, {0.0, 0.0}, -0.02);
  REQUIRE(Encloses(e.e, ed.e));
  REQUIRE(Encloses(e.e_prime, ed.e_prime));
}

TEST_CASE("Interval: NextDown and NextUp are std::nextafter towards -inf and +inf, bit for bit",
          "[proofs][interval]") {
  const double special[] = {0.0,
                            -0.0,
                            1.0,
                            -1.0,
                            std::numeric_limits<double>::denorm_min(),
                            -std::numeric_limits<double>::denorm_min(),
                            std::numeric_limits<double>::min(),
                            -std::numeric_limits<double>::min(),
                            std::numeric_limits<double>::max(),
                            -std::numeric_limits<double>::max(),
                            std::numeric_limits<double>::infinity(),
                            -std::numeric_limits<double>::infinity(),
                            std::numeric_limits<double>::quiet_NaN()};
  const auto same = [](double a, double b) {
    return (std::isnan(a) && std::isnan(b)) ||
           std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
  };
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  for (const double x : special) {
    INFO(x);
    REQUIRE(same(internal::NextDown(x), std::nextafter(x, -kInfinity)));
    REQUIRE(same(internal::NextUp(x), std::nextafter(x, kInfinity)));
  }
  rc::prop("random bit patterns", [&] {
    const auto bits = *rc::gen::arbitrary<std::uint64_t>();
    const double x = std::bit_cast<double>(bits);
    RC_ASSERT(same(internal::NextDown(x), std::nextafter(x, -kInfinity)));
    RC_ASSERT(same(internal::NextUp(x), std::nextafter(x, kInfinity)));
  });
}

TEST_CASE("Interval: a sum with a zero operand is the sum TwoSum bounds, with the same bits",
          "[proofs][interval]") {
  rc::prop("AddDown and AddUp with a zero operand", [] {
    const double x = std::bit_cast<double>(*rc::gen::arbitrary<std::uint64_t>());
    RC_PRE(!std::isnan(x));
    for (const double zero : {0.0, -0.0}) {
      const Interval a(std::fmin(x, 0.0), std::fmax(x, 0.0));
      const Interval z(zero);
      const Interval s = a + z, t = z + a;
      RC_ASSERT(std::bit_cast<std::uint64_t>(s.lo()) ==
                std::bit_cast<std::uint64_t>(a.lo() + zero));
      RC_ASSERT(std::bit_cast<std::uint64_t>(t.hi()) ==
                std::bit_cast<std::uint64_t>(zero + a.hi()));
    }
  });
}

// MulDown and MulUp as they were before their inline part and the direct FMA instruction
// (interval.h): libm's fma on every finite product.
double PreviousMulDown(double a, double b) {
  if (a == 0.0 || b == 0.0) return 0.0;
  const double p = a * b;
  if (!std::isfinite(p)) return (std::isinf(a) || std::isinf(b)) ? p : internal::OverflowDown(p);
  if (std::fabs(p) < internal::kExactResidualMin) return internal::NextDown(p);
  const double err = std::fma(a, b, -p);
  return err >= 0.0 ? p : internal::NextDown(p);
}
double PreviousMulUp(double a, double b) {
  if (a == 0.0 || b == 0.0) return 0.0;
  const double p = a * b;
  if (!std::isfinite(p)) return (std::isinf(a) || std::isinf(b)) ? p : internal::OverflowUp(p);
  if (std::fabs(p) < internal::kExactResidualMin) return internal::NextUp(p);
  const double err = std::fma(a, b, -p);
  return err <= 0.0 ? p : internal::NextUp(p);
}

TEST_CASE("Interval: MulDown and MulUp are the libm-fma formula, bit for bit",
          "[proofs][interval]") {
  const auto same = [](double a, double b) {
    return (std::isnan(a) && std::isnan(b)) ||
           std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
  };
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  const double special[] = {0.0,
                            -0.0,
                            1.0,
                            -3.0,
                            0x1p-960,
                            0x1.8p-481,
                            -0x1p-481,
                            std::numeric_limits<double>::denorm_min(),
                            std::numeric_limits<double>::min(),
                            std::numeric_limits<double>::max(),
                            -std::numeric_limits<double>::max(),
                            0x1.fffffffffffffp+511,
                            kInfinity,
                            -kInfinity,
                            std::numeric_limits<double>::quiet_NaN()};
  for (const double a : special) {
    for (const double b : special) {
      INFO(a << " * " << b);
      REQUIRE(same(internal::MulDown(a, b), PreviousMulDown(a, b)));
      REQUIRE(same(internal::MulUp(a, b), PreviousMulUp(a, b)));
    }
  }
  rc::prop("random bit patterns and simulation-sized factors", [&] {
    const bool raw = *rc::gen::arbitrary<bool>();
    const double a =
        raw ? std::bit_cast<double>(*rc::gen::arbitrary<std::uint64_t>()) : *GenDouble(-40, 40);
    const double b =
        raw ? std::bit_cast<double>(*rc::gen::arbitrary<std::uint64_t>()) : *GenDouble(-40, 40);
    RC_ASSERT(same(internal::MulDown(a, b), PreviousMulDown(a, b)));
    RC_ASSERT(same(internal::MulUp(a, b), PreviousMulUp(a, b)));
  });
}

}  // namespace
}  // namespace shoal::proofs
