// Proved versus conditional (docs/what-is-proved.md): a passed certificate is proved only when
// every hypothesis is exogenous, proved or a choice of the claim; otherwise conditional, listing
// what it rests on. The file's own verdict and standing must be what its contents give.
#include <catch2/catch.hpp>
#include <rapidcheck.h>
#include <rapidcheck/catch.h>

#include <algorithm>
#include <cfenv>
#include <cmath>
#include <string>

#include "proofs/certificate.h"
#include "proofs/prop42.h"
#include "proofs/recheck.h"

namespace shoal::proofs {
namespace {

Certificate PassedProp42() {
  Prop42Inputs in;  // the thesis's S1 gains (Sec. 7.1)
  in.u_tilde = 0.05;
  in.v = 0.02;
  in.d_tilde = 0.02;
  return CertifyProp42(in);
}

TEST_CASE("Standing: measured or assumed hypotheses make a passed certificate conditional",
          "[proofs][certificate][standing]") {
  Certificate c = PassedProp42();
  REQUIRE(c.verdict() == Verdict::kPassed);
  // No provenance at all: every bound is unaccounted for.
  REQUIRE(c.standing() == Standing::kConditional);
  REQUIRE(c.RestsOn().size() == 3);
  REQUIRE(c.RestsOn()[0] == "bound.d_tilde (no provenance)");
  c.provenance["bound.d_tilde"] = {Source::kExogenous,
                                   "0: the scenario gives the vehicle the exact d"};
  c.provenance["bound.u_tilde"] = {Source::kMeasured, "measured from a simulation"};
  c.provenance["bound.v"] = {Source::kAssumed, "given with --v"};
  REQUIRE(c.standing() == Standing::kConditional);
  REQUIRE(c.RestsOn() == std::vector<std::string>{"bound.u_tilde (measured)", "bound.v (assumed)"});
  // Proved once the loop's states are bounded by a proof.
  c.provenance["bound.u_tilde"] = {Source::kProved, "closed-loop certificate cl.json"};
  c.provenance["bound.v"] = {Source::kProved, "closed-loop certificate cl.json"};
  REQUIRE(c.standing() == Standing::kProved);
  REQUIRE(c.RestsOn().empty());
  // A choice (a level) is not a hypothesis.
  c.provenance["level"] = {Source::kChoice, "given with --level"};
  REQUIRE(c.standing() == Standing::kProved);
}

TEST_CASE("Standing: a certificate that did not pass has no standing",
          "[proofs][certificate][standing]") {
  Prop42Inputs in;
  in.v = 0.3;  // |w| >= theta lambda_min(K): (4.16) fails
  const Certificate c = CertifyProp42(in);
  REQUIRE(c.verdict() == Verdict::kFailed);
  REQUIRE(c.standing() == Standing::kNone);
  const std::string text = FormatCertificateJson(c);
  REQUIRE(text.find("\"standing\": \"none\"") != std::string::npos);
}

TEST_CASE("Standing: the written standing and provenance round-trip and are checked as read",
          "[proofs][certificate][standing]") {
  Certificate c = PassedProp42();
  c.provenance["bound.d_tilde"] = {Source::kExogenous, "given with --d-tilde"};
  c.provenance["bound.u_tilde"] = {Source::kMeasured, "measured"};
  c.provenance["bound.v"] = {Source::kMeasured, "measured"};
  const std::string text = FormatCertificateJson(c);
  REQUIRE(text.find("\"standing\": \"conditional\"") != std::string::npos);
  REQUIRE(
      text.find(
          "\"rests_on\": [\n    \"bound.u_tilde (measured)\",\n    \"bound.v (measured)\"\n  ]") !=
      std::string::npos);
  const Certificate back = ParseCertificateJson(text, "c.json");
  REQUIRE(back.provenance == c.provenance);
  REQUIRE(RecheckCertificate(back, "c.json").ok);
  // A file that claims to be proved while it rests on a measurement is refused.
  std::string forged = text;
  forged.replace(forged.find("\"standing\": \"conditional\""), 25, "\"standing\": \"proved\"");
  REQUIRE_THROWS_WITH(
      ParseCertificateJson(forged, "f.json"),
      Catch::Contains(
          "f.json: standing: \"proved\" but the verdict and provenance give \"conditional\""));
  // Relabelling a measurement as proved changes the standing, and the file must say so.
  std::string relabelled = text;
  for (std::size_t at = relabelled.find("\"source\": \"measured\""); at != std::string::npos;
       at = relabelled.find("\"source\": \"measured\"")) {
    relabelled.replace(at, 20, "\"source\": \"proved\"");
  }
  REQUIRE_THROWS_WITH(ParseCertificateJson(relabelled, "r.json"),
                      Catch::Contains("r.json: standing"));
  // An unknown source is named.
  std::string unknown = text;
  unknown.replace(unknown.find("\"source\": \"exogenous\""), 21, "\"source\": \"trust me\"");
  REQUIRE_THROWS_WITH(
      ParseCertificateJson(unknown, "u.json"),
      Catch::Contains("u.json: provenance.bound.d_tilde.source: \"trust me\": allowed: exogenous"));
  // A provenance that is not an object is named.
  std::string flat = text;
  const std::size_t at = flat.find("\"bound.d_tilde\": {\n      \"source\"");
  REQUIRE(at != std::string::npos);
  flat.replace(at, flat.find('}', at) - at + 1, "\"bound.d_tilde\": \"exact\"");
  REQUIRE_THROWS_WITH(ParseCertificateJson(flat, "x.json"),
                      Catch::Contains("x.json: provenance.bound.d_tilde: must be an object"));
}

}  // namespace
}  // namespace shoal::proofs

namespace shoal::proofs {
namespace {

TEST_CASE("Certificate: the certifiers refuse to run unless the FPU rounds to nearest",
          "[proofs][certificate]") {
  Prop42Inputs in;
  in.u_tilde = 0.05;
  REQUIRE(std::fesetround(FE_UPWARD) == 0);
  std::string message;
  try {
    CertifyProp42(in);
  } catch (const ParameterError& e) {
    message = e.what();
  }
  REQUIRE(std::fesetround(FE_TONEAREST) == 0);
  REQUIRE(message ==
          "prop42.rounding = upward: the certifier needs the FPU to round to nearest "
          "(fesetround(FE_TONEAREST)): its outward rounding is built on that mode");
  REQUIRE(CertifyProp42(in).verdict() == Verdict::kPassed);
}

TEST_CASE(
    "Certificate: a passed obligation without a positive margin, or a detail that is not text, is "
    "refused",
    "[proofs][certificate]") {
  Certificate c = PassedProp42();
  Certificate zero = c;
  zero.obligations[0].margin = {0.0, 0.0};
  REQUIRE_THROWS_WITH(ParseCertificateJson(FormatCertificateJson(zero), "z.json"),
                      Catch::Contains("z.json: obligations[0].margin: a passed obligation needs a "
                                      "margin whose lower bound is > 0, not 0"));
  std::string text = FormatCertificateJson(c);
  const std::size_t at = text.find("\"detail\": \"");
  REQUIRE(at != std::string::npos);
  text.replace(at, text.find('"', at + 11) - at + 1, "\"detail\": 7");
  REQUIRE_THROWS_WITH(ParseCertificateJson(text, "d.json"),
                      Catch::Contains("d.json: obligations[0].detail: must be a string"));
}

TEST_CASE("Certificate: an inconclusive Prop. 4.2 search concludes nothing",
          "[proofs][certificate][prop42]") {
  Prop42Inputs in = [] {
    Prop42Inputs x;
    x.u_tilde = 0.05;
    x.v = 0.02;
    x.d_tilde = 0.02;
    return x;
  }();
  REQUIRE_FALSE(CertifyProp42(in).conclusions.empty());
  in.max_boxes = 1;
  const Certificate c = CertifyProp42(in);
  REQUIRE(c.verdict() == Verdict::kInconclusive);
  REQUIRE(c.conclusions.empty());
  REQUIRE(
      RecheckCertificate(ParseCertificateJson(FormatCertificateJson(c), "c.json"), "c.json").ok);
}

TEST_CASE("Prop42: with W = 0 the ultimate bound is the radius the search left out, not 0",
          "[proofs][prop42]") {
  Prop42Inputs in;  // u_tilde = v = d_tilde = 0: rho = 0, the search starts at r_in = 1e-9
  const Certificate c = CertifyProp42(in);
  REQUIRE(c.verdict() == Verdict::kPassed);
  REQUIRE(c.conclusions.at("decrease_radius").hi == 0.0);
  REQUIRE(c.conclusions.at("ultimate_bound_e_prime").hi == 1e-9);
  REQUIRE(c.conclusions.at("ultimate_bound_e").hi >= 0.02 + 1e-9);
}

// Issue 15's mutation survivor: replacing |Gamma| = max(1, |delta|) by 1 in W passed every test.
TEST_CASE(
    "Prop42: |Gamma| = max(1, |delta|) enters W, a long lever fails where |Gamma| = 1 would pass",
    "[proofs][prop42]") {
  Prop42Inputs in;
  in.delta = {-2.0, -2.0};
  in.u_tilde = 0.12;
  in.v = 0.02;
  in.d_tilde = 0.02;
  const Certificate c = CertifyProp42(in);
  // W = 2 x 0.12 + 0.02 + 0.02 = 0.28 >= theta lambda_min(K) = 0.25 (with |Gamma| = 1: 0.16).
  REQUIRE(c.verdict() == Verdict::kFailed);
  for (const Obligation& o : c.obligations) {
    if (o.name == "input_restriction_4_16") {
      REQUIRE(o.verdict == Verdict::kFailed);
      REQUIRE(o.enclosure.lo <= 0.28);
      REQUIRE(o.enclosure.hi >= 0.28);
    }
  }
}

TEST_CASE("Prop42: W encloses |Gamma| u_tilde + v + d_tilde for every delta", "[proofs][prop42]") {
  rc::prop("W's enclosure contains the formula", [] {
    Prop42Inputs in;
    const double delta = -*rc::gen::inRange(1, 300) / 100.0;  // [-3, -0.01]
    in.delta = {delta, delta};
    in.u_tilde = *rc::gen::inRange(0, 100) / 1000.0;
    in.v = *rc::gen::inRange(0, 100) / 1000.0;
    in.d_tilde = *rc::gen::inRange(0, 100) / 1000.0;
    in.max_boxes = 1;  // only the enclosure of W matters here
    const Certificate c = CertifyProp42(in);
    const double expected = std::max(1.0, std::abs(delta)) * in.u_tilde + in.v + in.d_tilde;
    bool found = false;
    for (const Obligation& o : c.obligations) {
      if (o.name != "input_restriction_4_16") continue;
      found = true;
      RC_ASSERT(o.enclosure.lo <= expected * (1.0 + 1e-15));
      RC_ASSERT(o.enclosure.hi >= expected * (1.0 - 1e-15));
      RC_ASSERT(o.enclosure.hi - o.enclosure.lo <= 1e-15 * (1.0 + expected));
    }
    RC_ASSERT(found);
  });
}

TEST_CASE("Certificate: a duplicate key or an inexact hex literal is refused",
          "[proofs][certificate][errors]") {
  const std::string text = FormatCertificateJson(PassedProp42());
  // "theta" twice in the inputs: the last would win.
  std::string twice = text;
  const std::size_t at = twice.find("\"theta\": {");
  REQUIRE(at != std::string::npos);
  const std::string entry = twice.substr(at, twice.find('}', at) - at + 1);
  twice.insert(at, entry + ",\n    ");
  REQUIRE_THROWS_WITH(ParseCertificateJson(twice, "t.json"),
                      "t.json: \"theta\": appears twice in one object; each key once");
  // 0.5 written with 56 significant bits reads as 0x1p-1 after rounding: refused.
  std::string long_hex = text;
  const std::size_t lo = long_hex.find("\"lo\": \"0x1p-1\"");
  REQUIRE(lo != std::string::npos);
  long_hex.replace(lo, 16, "\"lo\": \"0x1.00000000000001p-1\"");
  REQUIRE_THROWS_WITH(
      ParseCertificateJson(long_hex, "h.json"),
      Catch::Contains(
          "\"0x1.00000000000001p-1\" is not the exact hex form of a double (it reads as 0x1p-1)"));
  std::string decimal = text;
  decimal.replace(lo, 16, "\"lo\": \"0.5\"");
  REQUIRE_THROWS_WITH(ParseCertificateJson(decimal, "d.json"),
                      Catch::Contains("\"0.5\" is not the exact hex form"));
}

}  // namespace
}  // namespace shoal::proofs

namespace shoal::proofs {
namespace {

// Issue 15's mutation survivor: dropping the outer-radius check turned this failed certificate
// into an inconclusive one with decrease_radius_4_17 "passed" at margin -325.85.
TEST_CASE(
    "Prop42: a decrease radius past the search's outer radius fails, and passed means a positive "
    "margin",
    "[proofs][prop42]") {
  Prop42Inputs in;
  in.n = {100.0, 100.0};
  in.v = 0.2499;  // rho = 100 artanh(0.2499 / 0.25) = 425.85 > outer_radius = 100
  const Certificate c = CertifyProp42(in);
  REQUIRE(c.verdict() == Verdict::kFailed);
  bool radius_checked = false;
  for (const Obligation& o : c.obligations) {
    if (o.name == "decrease_radius_4_17") {
      radius_checked = true;
      REQUIRE(o.verdict == Verdict::kFailed);
      REQUIRE(o.margin.hi < 0.0);
    }
    if (o.verdict == Verdict::kPassed) REQUIRE(o.margin.lo > 0.0);
  }
  REQUIRE(radius_checked);
  for (const Obligation& o : PassedProp42().obligations) REQUIRE(o.margin.lo > 0.0);
}

}  // namespace
}  // namespace shoal::proofs
