#include "proofs/prop42.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include <catch2/catch.hpp>
#include <rapidcheck/catch.h>

#include "core/sim/simulation.h"
#include "proofs/recheck.h"
#include "tests/common/tamper.h"

namespace shoal::proofs {
namespace {

Prop42Inputs ThesisGains(double u_tilde, double v, double d_tilde) {
  Prop42Inputs in;  // K = diag(0.5, 0.5), n = 5, delta = -0.02, theta = 0.5 (Sec. 7.1)
  in.u_tilde = u_tilde;
  in.v = v;
  in.d_tilde = d_tilde;
  return in;
}

const Obligation& Find(const Certificate& c, const std::string& name) {
  for (const Obligation& o : c.obligations) {
    if (o.name == name) return o;
  }
  FAIL("no obligation " << name);
  throw;
}

TEST_CASE("Prop42: the S1 gains with modest input bounds pass, with the hand-computed radius",
          "[proofs][prop42]") {
  const Certificate c = CertifyProp42(ThesisGains(0.05, 0.02, 0.02));
  INFO(FormatCertificateJson(c));
  REQUIRE(c.verdict() == Verdict::kPassed);
  // W = 0.09 < theta lambda_min(K) = 0.25; rho = 5 artanh(0.36) = 1.88457...
  const double rho = 5.0 * std::atanh(0.09 / 0.25);
  const Bounds r = c.conclusions.at("decrease_radius");
  REQUIRE(r.lo <= rho);
  REQUIRE(rho <= r.hi);
  REQUIRE(r.hi - r.lo < 1e-12);
  REQUIRE(rho == Approx(1.8845).margin(1e-4));
  REQUIRE(c.conclusions.at("ultimate_bound_e").hi == Approx(1.05 * rho + 0.02).epsilon(1e-12));
  REQUIRE(Find(c, "input_restriction_4_16").margin.lo == Approx(0.25 - 0.09).epsilon(1e-12));
  REQUIRE(Find(c, "lyapunov_decrease_bnb").verdict == Verdict::kPassed);
}

TEST_CASE("Prop42: lambda_min of a diagonal K is min(diag), enclosed", "[proofs][prop42]") {
  Prop42Inputs in = ThesisGains(0.0, 0.01, 0.0);
  in.k11 = {0.8, 0.8};
  in.k22 = {0.3, 0.3};
  const Bounds l = Find(CertifyProp42(in), "K_positive_definite").enclosure;
  REQUIRE(l.lo <= 0.3);
  REQUIRE(0.3 <= l.hi);
  REQUIRE(l.hi - l.lo < 1e-15);
}

TEST_CASE("Prop42: negative controls fail or stay inconclusive, never pass", "[proofs][prop42]") {
  SECTION("W just above theta lambda_min(K)") {
    // theta lambda_min = 0.25; W = v = 0.25 + 1e-9.
    const Certificate c = CertifyProp42(ThesisGains(0.0, 0.25 + 1e-9, 0.0));
    REQUIRE(Find(c, "input_restriction_4_16").verdict == Verdict::kFailed);
    REQUIRE(c.verdict() == Verdict::kFailed);
    REQUIRE(c.conclusions.empty());
  }
  SECTION("W just below passes the restriction (the boundary is where it should be)") {
    const Certificate c = CertifyProp42(ThesisGains(0.0, 0.25 - 1e-6, 0.0));
    REQUIRE(Find(c, "input_restriction_4_16").verdict == Verdict::kPassed);
  }
  SECTION("an indefinite K") {
    Prop42Inputs in = ThesisGains(0.0, 0.01, 0.0);
    in.k12 = {0.6, 0.6};  // eigenvalues 1.1 and -0.1
    const Certificate c = CertifyProp42(in);
    REQUIRE(Find(c, "K_positive_definite").verdict == Verdict::kFailed);
    REQUIRE(c.verdict() == Verdict::kFailed);
  }
  SECTION("a gain box straddling the boundary of (4.16)") {
    Prop42Inputs in = ThesisGains(0.0, 0.09, 0.0);
    in.k11 = {0.1, 0.5};  // theta lambda_min(K) ranges over [0.05, 0.25], W = 0.09 inside
    in.k22 = {0.1, 0.5};
    const Certificate c = CertifyProp42(in);
    REQUIRE(Find(c, "input_restriction_4_16").verdict == Verdict::kInconclusive);
    REQUIRE(c.verdict() != Verdict::kPassed);
  }
  SECTION("an empty annulus (inner_factor rho >= outer_radius) is inconclusive, not passed") {
    Prop42Inputs in = ThesisGains(0.05, 0.02, 0.02);  // rho about 1.9 m
    for (const double outer : {1.9, 1.95}) {          // above rho, below 1.05 rho
      in.outer_radius = outer;
      in.inner_factor = 1.05;
      const Certificate c = CertifyProp42(in);
      INFO("outer_radius " << outer << ": " << Find(c, "lyapunov_decrease_bnb").detail);
      REQUIRE(Find(c, "decrease_radius_4_17").verdict == Verdict::kPassed);  // rho < outer_radius
      REQUIRE(Find(c, "lyapunov_decrease_bnb").verdict == Verdict::kInconclusive);
      REQUIRE(c.verdict() != Verdict::kPassed);
      // The file it writes reads back and rechecks (no inverted enclosure).
      const std::string text = FormatCertificateJson(c);
      REQUIRE(RecheckCertificate(ParseCertificateJson(text, "empty.json"), "empty.json").ok);
    }
    in.outer_radius = 100.0;
    in.inner_factor = 100.0;  // inner_factor rho = 190 m > 100 m
    const Certificate c = CertifyProp42(in);
    REQUIRE(Find(c, "lyapunov_decrease_bnb").verdict == Verdict::kInconclusive);
    REQUIRE_THAT(Find(c, "lyapunov_decrease_bnb").detail, Catch::Contains("empty annulus"));
    REQUIRE(c.conclusions.empty());
  }
  SECTION("a branch-and-bound budget too small to conclude is inconclusive, not passed") {
    Prop42Inputs in = ThesisGains(0.05, 0.02, 0.02);
    in.max_boxes = 3;
    const Certificate c = CertifyProp42(in);
    REQUIRE(Find(c, "lyapunov_decrease_bnb").verdict == Verdict::kInconclusive);
    REQUIRE(c.verdict() == Verdict::kInconclusive);
  }
}

TEST_CASE("Prop42: a box of gains inside the conditions is certified for the whole box",
          "[proofs][prop42]") {
  // +-1% around the thesis's gains (about 1e5 boxes: the branch and bound splits the gains too).
  Prop42Inputs in = ThesisGains(0.02, 0.02, 0.0);
  in.k11 = {0.495, 0.505};
  in.k22 = {0.495, 0.505};
  in.n = {4.95, 5.05};
  const Certificate c = CertifyProp42(in);
  INFO(FormatCertificateJson(c));
  REQUIRE(c.verdict() == Verdict::kPassed);
  // The radius covers the worst corner: lambda = 0.495, n = 5.05.
  REQUIRE(c.conclusions.at("decrease_radius").hi >= 5.05 * std::atanh(0.04 / (0.5 * 0.495)));
}

TEST_CASE("Prop42: a bound on |w| given directly replaces the component bounds",
          "[proofs][prop42]") {
  Prop42Inputs in = ThesisGains(1.0, 1.0, 1.0);  // components far outside (4.16): ignored
  in.w = 0.09;
  const Certificate c = CertifyProp42(in);
  REQUIRE(c.verdict() == Verdict::kPassed);
  REQUIRE(Find(c, "input_restriction_4_16").enclosure == Bounds{0.09, 0.09});
  REQUIRE(c.conclusions.at("decrease_radius").hi ==
          Approx(5.0 * std::atanh(0.09 / 0.25)).epsilon(1e-12));
  in.w = 0.25;  // W = theta lambda_min(K): fails
  REQUIRE(Find(CertifyProp42(in), "input_restriction_4_16").verdict == Verdict::kFailed);
  in.w = -0.5;
  REQUIRE_THROWS_WITH(CertifyProp42(in), Catch::Contains("prop42.bound.w = -0.5"));
  in.w = INFINITY;
  REQUIRE_THROWS_WITH(CertifyProp42(in), Catch::Contains("prop42.bound.w"));
}

// The analytic method (Prop42Method::kAnalytic) against the branch and bound, its cross-check.
Prop42Inputs Analytic(Prop42Inputs in) {
  in.method = Prop42Method::kAnalytic;
  return in;
}

TEST_CASE("Prop42: the analytic decrease agrees with the branch and bound on the thesis's gains",
          "[proofs][prop42][analytic]") {
  for (const auto& [u_tilde, v, d_tilde] :
       {std::tuple{0.05, 0.02, 0.02}, std::tuple{0.0, 0.0, 0.0}, std::tuple{0.1, 0.05, 0.05},
        std::tuple{0.2, 0.03, 0.0}}) {
    CAPTURE(u_tilde, v, d_tilde);
    const Certificate bnb = CertifyProp42(ThesisGains(u_tilde, v, d_tilde));
    const Certificate analytic = CertifyProp42(Analytic(ThesisGains(u_tilde, v, d_tilde)));
    REQUIRE(bnb.verdict() == Verdict::kPassed);
    REQUIRE(analytic.verdict() == Verdict::kPassed);
    REQUIRE(analytic.conclusions == bnb.conclusions);  // both from rho and the inner radius
    const Obligation& a = Find(analytic, "lyapunov_decrease_analytic");
    // K = k I: the sup of the slack over the annulus is exactly r_in (W - theta k tanh(r_in / n)),
    // so the margin the branch and bound proves (its worst leaf's upper bound) cannot be larger
    // than the analytic one: a larger one would be unsound.
    const double W = 1.0 * u_tilde + v + d_tilde;
    const double r_in = std::max(a.enclosure.lo, 1e-9);
    const double exact = r_in * (W - 0.5 * 0.5 * std::tanh(r_in / 5.0));
    REQUIRE(-a.margin.hi <= exact);
    REQUIRE(exact <= -a.margin.lo);
    REQUIRE(a.margin.hi - a.margin.lo < 1e-12);
    REQUIRE(Find(bnb, "lyapunov_decrease_bnb").margin.lo <= a.margin.hi);
    REQUIRE(Find(bnb, "lyapunov_decrease_bnb").margin.lo > 0.0);
    REQUIRE(analytic.cover.empty());
    REQUIRE(!bnb.cover.empty());
    REQUIRE(analytic.inputs.at("search.analytic").lo == 1.0);
    REQUIRE(bnb.inputs.count("search.analytic") ==
            0);  // a branch-and-bound certificate is unchanged
  }
}

TEST_CASE("Prop42: the analytic method's negative control fails, and a box passes for every gain",
          "[proofs][prop42][analytic]") {
  // theta lambda_min = 0.25: W just above fails (4.16), and the decrease is never claimed.
  const Certificate outside = CertifyProp42(Analytic(ThesisGains(0.0, 0.25 + 1e-9, 0.0)));
  REQUIRE(outside.verdict() == Verdict::kFailed);
  REQUIRE(outside.conclusions.empty());
  // With (4.16) and (4.17) passed, the analytic obligation itself at its edge: an inner radius of
  // rho (inner_factor 1) puts the slack's sup at 0 to rounding, so the interval cannot decide it.
  // (An AnalyticDecrease that always passed would pass here.)
  Prop42Inputs at_rho = Analytic(ThesisGains(0.05, 0.02, 0.02));
  at_rho.inner_factor = 1.0;
  const Certificate edge = CertifyProp42(at_rho);
  REQUIRE(Find(edge, "input_restriction_4_16").verdict == Verdict::kPassed);
  REQUIRE(Find(edge, "decrease_radius_4_17").verdict == Verdict::kPassed);
  REQUIRE(Find(edge, "lyapunov_decrease_analytic").verdict == Verdict::kInconclusive);
  REQUIRE(edge.verdict() != Verdict::kPassed);
  REQUIRE(edge.conclusions.empty());
  // A +-1 % box of gains, general K (k12 != 0 in the box): passes, with conclusions no smaller
  // than the branch and bound's.
  Prop42Inputs box = ThesisGains(0.05, 0.02, 0.02);
  box.k11 = {0.495, 0.505};
  box.k22 = {0.495, 0.505};
  box.k12 = {-0.002, 0.002};
  box.n = {4.95, 5.05};
  box.delta = {-0.0202, -0.0198};
  const Certificate a = CertifyProp42(Analytic(box));
  const Certificate b = CertifyProp42(box);
  REQUIRE(a.verdict() == Verdict::kPassed);
  REQUIRE(b.verdict() == Verdict::kPassed);
  REQUIRE(a.conclusions == b.conclusions);
}

TEST_CASE(
    "Prop42: wherever the branch and bound passes, the analytic method passes with the same bound",
    "[proofs][prop42][analytic][property]") {
  rc::prop("random gains and input bounds", [] {
    Prop42Inputs in;
    const double k11 = *rc::gen::inRange(100, 2000) / 1000.0;
    const double k22 = *rc::gen::inRange(100, 2000) / 1000.0;
    const double k12 = *rc::gen::inRange(-50, 50) / 1000.0 * std::min(k11, k22);
    in.k11 = {k11, k11};
    in.k22 = {k22, k22};
    in.k12 = {k12, k12};
    const double n = *rc::gen::inRange(1, 20) * 0.5;
    const double delta = -*rc::gen::inRange(1, 100) / 1000.0;
    in.n = {n, n};
    in.delta = {delta, delta};
    in.theta = {0.5, 0.5};
    in.v = *rc::gen::inRange(0, 100) / 1000.0;
    in.max_boxes = 20000;
    const Certificate bnb = CertifyProp42(in);
    const Certificate analytic = CertifyProp42(Analytic(in));
    if (bnb.verdict() == Verdict::kPassed) {
      RC_ASSERT(analytic.verdict() == Verdict::kPassed);
      RC_ASSERT(analytic.conclusions == bnb.conclusions);
    }
    // Soundness the other way: where the analytic method passes, the branch and bound on the
    // code never finds a counterexample.
    if (analytic.verdict() == Verdict::kPassed) RC_ASSERT(bnb.verdict() != Verdict::kFailed);
    // The analytic decrease is implied by (4.16) and (4.17) with a non-empty annulus: it fails
    // only with them.
    const Obligation& radius = Find(analytic, "decrease_radius_4_17");
    const bool annulus =
        radius.verdict == Verdict::kPassed && 1.05 * radius.enclosure.hi < in.outer_radius;
    RC_ASSERT((analytic.verdict() == Verdict::kPassed) ==
              (Find(analytic, "input_restriction_4_16").verdict == Verdict::kPassed && annulus));
  });
}

TEST_CASE("Prop42: an analytic certificate rechecks, and its method flag cannot be forged",
          "[proofs][prop42][analytic]") {
  const Certificate c = CertifyProp42(Analytic(ThesisGains(0.05, 0.02, 0.02)));
  const std::string text = FormatCertificateJson(c);
  const RecheckResult r =
      RecheckCertificate(ParseCertificateJson(text, "<analytic>"), "<analytic>");
  REQUIRE(r.ok);
  REQUIRE(Find(r.recomputed, "lyapunov_decrease_analytic").verdict == Verdict::kPassed);
  Certificate forged = c;
  forged.inputs["search.analytic"] = {2.0, 2.0};
  REQUIRE_THROWS_WITH(RecheckCertificate(forged, "<forged>"),
                      Catch::Contains("inputs.search.analytic"));
  // The flag removed from an analytic certificate, or added to a branch-and-bound one: the
  // recomputation runs the other method and the obligations differ.
  Certificate removed = c;
  removed.inputs.erase("search.analytic");
  REQUIRE_FALSE(RecheckCertificate(removed, "<removed>").ok);
  Certificate added = CertifyProp42(ThesisGains(0.05, 0.02, 0.02));
  added.inputs["search.analytic"] = {1.0, 1.0};
  REQUIRE_FALSE(RecheckCertificate(added, "<added>").ok);
}

TEST_CASE("Prop42: the typed conclusions are the file's, and only a passed certificate has them",
          "[proofs][prop42]") {
  const Certificate passed = CertifyProp42(ThesisGains(0.05, 0.02, 0.02));
  const std::optional<Prop42Conclusions> c = Prop42ConclusionsOf(passed);
  REQUIRE(c.has_value());
  REQUIRE(c->ultimate_bound_e_prime == passed.conclusions.at("ultimate_bound_e_prime"));
  REQUIRE(c->ultimate_bound_e == passed.conclusions.at("ultimate_bound_e"));
  REQUIRE(c->decrease_radius == passed.conclusions.at("decrease_radius"));
  REQUIRE(c->lambda_min_K == passed.conclusions.at("lambda_min_K"));
  REQUIRE_FALSE(
      Prop42ConclusionsOf(CertifyProp42(ThesisGains(0.5, 0.0, 0.0))).has_value());  // failed
  Certificate cut = passed;
  cut.conclusions.erase("decrease_radius");
  REQUIRE_THROWS_WITH(Prop42ConclusionsOf(cut),
                      Catch::Contains("conclusions.decrease_radius: missing"));
  Certificate other = passed;
  other.proposition = Proposition::kProp46;
  REQUIRE_FALSE(Prop42ConclusionsOf(other).has_value());
  REQUIRE(ParseProposition("4.2", "p") == Proposition::kProp42);
  REQUIRE(std::string(ToString(Proposition::kObserver)) == "5.27");
  REQUIRE_THROWS_WITH(ParseProposition("4.7", "--prop"),
                      "--prop: \"4.7\" is not one shoal certifies (4.2, 4.6, 5.27, closed-loop, "
                      "sampled, sampled-heading-surge)");
}

TEST_CASE("Prop42: bad inputs are errors that name the field", "[proofs][prop42][errors]") {
  Prop42Inputs in = ThesisGains(0.0, 0.0, 0.0);
  in.theta = {1.0, 1.0};
  REQUIRE_THROWS_WITH(CertifyProp42(in), "prop42.theta = [1, 1]: must lie inside (0, 1)");
  in = ThesisGains(-1.0, 0.0, 0.0);
  REQUIRE_THROWS_WITH(CertifyProp42(in), "prop42.bound.u_tilde = -1: must be finite and >= 0");
  in = ThesisGains(0.0, 0.0, 0.0);
  in.k11 = {0.6, 0.4};
  REQUIRE_THROWS_WITH(CertifyProp42(in),
                      "prop42.k11 = [0.6, 0.4]: must be a finite interval with lo <= hi");
  in = ThesisGains(0.0, 0.0, 0.0);
  in.n = {std::nan(""), 1.0};
  REQUIRE_THROWS_WITH(CertifyProp42(in), Catch::Contains("prop42.n = [nan, 1]"));
}

TEST_CASE("Certificate: a written certificate rechecks, and an edited claim does not",
          "[proofs][certificate]") {
  const Certificate c = CertifyProp42(ThesisGains(0.05, 0.02, 0.02));
  const std::string text = FormatCertificateJson(c);
  const RecheckResult good =
      RecheckCertificate(ParseCertificateJson(text, "cert.json"), "cert.json");
  INFO(text);
  REQUIRE(good.ok);
  // Claiming that a failed certificate passed is caught.
  const Certificate bad = CertifyProp42(ThesisGains(0.0, 0.3, 0.0));
  std::string edited = FormatCertificateJson(bad);
  const std::size_t at =
      edited.find("\"verdict\": \"failed\"", edited.find("input_restriction_4_16"));
  REQUIRE(at != std::string::npos);
  edited.replace(at, 19, "\"verdict\": \"passed\"");
  // A passed obligation with a negative margin is refused as the file is read.
  REQUIRE_THROWS_WITH(
      ParseCertificateJson(edited, "edited.json"),
      Catch::Contains("a passed obligation needs a margin whose lower bound is > 0"));
  // With the margin edited too, the file's top-level verdict no longer matches its obligations.
  Certificate forged = bad;
  for (Obligation& o : forged.obligations) {
    if (o.name == "input_restriction_4_16") {
      o.verdict = Verdict::kPassed;
      o.margin = {1.0, 1.0};
    }
  }
  std::string stale = FormatCertificateJson(forged);
  const std::size_t top = stale.find("\"verdict\": \"");
  stale.replace(top, stale.find('"', top + 12) - top + 1, "\"verdict\": \"failed\"");
  REQUIRE_THROWS_WITH(ParseCertificateJson(stale, "stale.json"),
                      Catch::Contains("stale.json: verdict: \"failed\" but the obligations give"));
  // Forged consistently throughout, the recomputation catches it.
  const RecheckResult r = RecheckCertificate(
      ParseCertificateJson(FormatCertificateJson(forged), "edited.json"), "edited.json");
  REQUIRE_FALSE(r.ok);
}

TEST_CASE(
    "Certificate: flipping any digit of an input, enclosure, margin or conclusion fails recheck",
    "[proofs][certificate]") {
  const std::string text = FormatCertificateJson(CertifyProp42(ThesisGains(0.05, 0.02, 0.02)));
  const std::vector<std::size_t> positions = testing::CertificateDigitPositions(text);
  REQUIRE(positions.size() > 100);
  rc::prop("tampering is detected", [&] { testing::CheckTamperingIsDetected(text, positions); });
}

TEST_CASE("Certificate: malformed files get a clear error, never a crash",
          "[proofs][certificate][errors]") {
  const std::string text = FormatCertificateJson(CertifyProp42(ThesisGains(0.05, 0.02, 0.02)));
  REQUIRE_THROWS_WITH(ParseCertificateJson(text.substr(0, text.size() / 2), "half.json"),
                      Catch::StartsWith("half.json: not valid JSON"));
  REQUIRE_THROWS_WITH(
      ParseCertificateJson("{}", "empty.json"),
      "empty.json: shoal_certificate: missing or not 1: not a shoal certificate of this version");
  REQUIRE_THROWS_WITH(ParseCertificateJson("[1, 2]", "list.json"),
                      Catch::Contains("not a shoal certificate"));
  std::string no_inputs = text;
  no_inputs.replace(no_inputs.find("\"inputs\""), 8, "\"inputz\"");
  REQUIRE_THROWS_WITH(ParseCertificateJson(no_inputs, "c.json"),
                      "c.json: inputs: must be an object");
  REQUIRE_THROWS_WITH(ParseCertificateJson(std::string(17 << 20, ' '), "big.json"),
                      Catch::Contains("larger than 16 MiB"));
  std::string missing = text;
  const std::size_t k = missing.find("\"K.k11\"");
  missing.replace(k, 7, "\"K.k99\"");
  REQUIRE_THROWS_WITH(RecheckCertificate(ParseCertificateJson(missing, "m.json"), "m.json"),
                      "m.json: inputs.K.k11: missing");
}

TEST_CASE("Prop42: the certified bound holds along the simulated S1 trajectory",
          "[proofs][prop42][sim]") {
  Scenario s = MakeBuiltinScenario("S1");
  s.output_rate = 100.0;
  const SimulationResult r = Simulate(s);
  // Input bounds measured after the start-up and before the target stops, as `shoal certify S1`
  // does.
  double u_tilde = 0.0, v = 0.0;
  for (std::size_t k = 0; k < r.time.size(); ++k) {
    if (r.time[k] < 60.0 || r.time[k] > r.duration - 2.0)
      continue;  // the window `shoal certify` uses
    u_tilde =
        std::max(u_tilde, std::hypot(r.Column("medusa/u_tilde")[k], r.Column("medusa/r_tilde")[k]));
    v = std::max(v, std::abs(r.Column("medusa/v")[k]));
  }
  const Certificate c = CertifyProp42(ThesisGains(u_tilde, v, 0.0));
  INFO("u_tilde " << u_tilde << ", v " << v);
  REQUIRE(c.verdict() == Verdict::kPassed);
  const double bound = c.conclusions.at("ultimate_bound_e_prime").hi;
  // Once inside the certified ball, |e'| stays inside.
  bool inside = false;
  double worst_after = 0.0;
  for (std::size_t k = 0; k < r.time.size(); ++k) {
    if (r.time[k] < 60.0 || r.time[k] > r.duration - 2.0) continue;
    const double ep = std::hypot(r.Column("medusa/e_x")[k] + 0.02, r.Column("medusa/e_y")[k]);
    inside = inside || ep <= bound;
    if (inside) worst_after = std::max(worst_after, ep);
  }
  REQUIRE(inside);
  REQUIRE(worst_after <= bound);
}

}  // namespace
}  // namespace shoal::proofs
