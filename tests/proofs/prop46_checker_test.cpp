// The independent checker of Prop. 4.6 certificates (proofs/checker/checker.h,
// CheckProp46Certificate): it confirms what CertifyProp46 writes, passed (by its own branch and
// bound) and failed (at the file's certified point), and rejects a passed file whose claim is
// false, a failed file whose point is moved off the failure, inputs changed under the verdict,
// and files it does not check.
#include <chrono>
#include <cmath>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "proofs/certificate.h"
#include "proofs/checker/checker.h"
#include "proofs/prop46.h"
#include "tests/common/check_findings.h"
#include "tests/common/prop46_inputs.h"

namespace shoal::proofs {
namespace {

using checker::CheckProp46Certificate;
using checker::CheckResult;
using nlohmann::json;
using shoal::testing::Hex;
using shoal::testing::Mentions;

// The shared inputs (tests/common/prop46_inputs.h).
Prop46Inputs StationKeeping(double level) { return shoal::testing::Prop46StationKeeping(level); }
Prop46Inputs S1Inputs(double level) { return shoal::testing::Prop46S1Inputs(level); }

std::string File(const Certificate& c) { return FormatCertificateJson(c); }

// The file with inputs.key set to the point v.
std::string EditInput(const std::string& text, const std::string& key, double v) {
  json j = json::parse(text);
  j["inputs"][key]["lo"] = Hex(v);
  j["inputs"][key]["hi"] = Hex(v);
  return j.dump(2);
}

TEST_CASE("Prop46Checker: a passed station-keeping certificate is confirmed by its own search",
          "[proofs][prop46][checker]") {
  const Certificate c = CertifyProp46(StationKeeping(0.05));
  REQUIRE(c.verdict() == Verdict::kPassed);
  const CheckResult r = CheckProp46Certificate(File(c));
  for (const std::string& f : r.failures) UNSCOPED_INFO(f);
  INFO(r.method << ": " << r.evaluations << " enclosures, " << r.seconds << " s");
  REQUIRE(r.ok);
  REQUIRE(r.leaves > 0);
  REQUIRE(r.evaluations >= r.leaves);
}

TEST_CASE(
    "Prop46Checker: the thesis's S1 gains fail, and the checker confirms the certified point on "
    "the level set",
    "[proofs][prop46][checker]") {
  const Certificate c = CertifyProp46(S1Inputs(1.0));
  REQUIRE(c.verdict() == Verdict::kFailed);
  const CheckResult r = CheckProp46Certificate(File(c));
  for (const std::string& f : r.failures) UNSCOPED_INFO(f);
  REQUIRE(r.ok);
  REQUIRE(r.evaluations == 1);
  // Without the d_hat_dot input the point's V_dot is negative (the 5.5 of the r_d_dot feedforward
  // term is what makes it positive; proofs/prop46.md): the same file claims a failure the checker
  // does not find.
  const CheckResult moved = CheckProp46Certificate(EditInput(File(c), "bound.d_hat_dot", 0.0));
  REQUIRE_FALSE(moved.ok);
  REQUIRE(Mentions(moved, "the worst V_dot is not >= 0"));
  // A point moved off the cube's faces, or out of the input disk.
  json j = json::parse(File(c));
  for (json& o : j["obligations"]) {
    std::string d = o["detail"].get<std::string>();
    const std::size_t at = d.find("[1, 1]");
    REQUIRE(at != std::string::npos);
    o["detail"] = d.replace(at, 6, "[0.5, 0.5]");
  }
  REQUIRE(Mentions(CheckProp46Certificate(j.dump()), "not on a face"));
  json k = json::parse(File(c));
  for (json& o : k["obligations"]) o["detail"] = "V_dot >= 1 somewhere";
  REQUIRE(Mentions(CheckProp46Certificate(k.dump()), "names no point"));
}

TEST_CASE(
    "Prop46Checker: a passed file whose claim is false is rejected, the same inputs certified as "
    "failed are confirmed, and malformed files are refused",
    "[proofs][prop46][checker]") {
  const std::string passed = File(CertifyProp46(StationKeeping(0.05)));
  // The certifier's negative controls (tests/proofs/prop46_test.cpp) with the verdict kept:
  // an estimate error the set cannot absorb (the certifier fails it at a point), and a d_hat_dot
  // the inner loop cannot absorb (it does not pass).
  for (const auto& [key, value] :
       {std::pair<const char*, double>{"bound.d_tilde", 0.05}, {"bound.d_hat_dot", 0.01}}) {
    INFO(key << " = " << value);
    const CheckResult r = CheckProp46Certificate(EditInput(passed, key, value), 300000);
    REQUIRE_FALSE(r.ok);
    // Decided, not by the budget: at the u~ face's centre, V_dot >= 0.0081551 (the certifier's
    // point for the first, and the same value for the second: there |B K a| / n D~ = |a| D_dot).
    REQUIRE(Mentions(r, "the file says passed, but V_dot >= 0.00815514592038"));
  }
  // The first, certified as failed, is confirmed as failed at the certifier's point.
  Prop46Inputs absorbing = StationKeeping(0.05);
  absorbing.d_tilde = 0.05;
  const Certificate failed = CertifyProp46(absorbing);
  REQUIRE(failed.verdict() == Verdict::kFailed);
  REQUIRE(CheckProp46Certificate(File(failed)).ok);
  // Conclusions past what the level gives (the checker's own sqrt(2c / M_ii), 128-bit): a bound
  // on v just below sqrt(0.1 / 47), a lower end above 0, another invariant level.
  const auto edit_conclusion = [&](const char* key, double lo, double hi) {
    json j = json::parse(passed);
    j["conclusions"][key]["lo"] = Hex(lo);
    j["conclusions"][key]["hi"] = Hex(hi);
    return j.dump();
  };
  const double v_bound = std::sqrt(0.1 / 47.0);
  REQUIRE(Mentions(CheckProp46Certificate(
                       edit_conclusion("bound.v", 0.0, std::nextafter(v_bound, 0.0) * (1 - 1e-15))),
                   "conclusions.bound.v"));
  REQUIRE(Mentions(CheckProp46Certificate(edit_conclusion("bound.e_prime", 0.1, 1.0)),
                   "conclusions.bound.e_prime: lower end"));
  REQUIRE(Mentions(CheckProp46Certificate(edit_conclusion("bound.nu_tilde", 0.0, v_bound)),
                   "conclusions.bound.nu_tilde"));  // r~'s sqrt(2c / m_r) is larger
  REQUIRE(Mentions(CheckProp46Certificate(edit_conclusion("invariant_level", 0.05, 0.06)),
                   "conclusions.invariant_level"));
  // A gain that is not a point, a negative delta turned positive, another proposition.
  json j = json::parse(passed);
  j["inputs"]["n"]["hi"] = Hex(6.0);
  REQUIRE(Mentions(CheckProp46Certificate(j.dump()), "inputs.n: must be a point"));
  REQUIRE(Mentions(CheckProp46Certificate(EditInput(passed, "delta", 0.5)),
                   "inputs.delta: must be < 0"));
  json p = json::parse(passed);
  p["proposition"] = "4.2";
  REQUIRE(Mentions(CheckProp46Certificate(p.dump()), "not a Prop. 4.6 certificate"));
  json q = json::parse(passed);
  q["verdict"] = "inconclusive";
  REQUIRE(Mentions(CheckProp46Certificate(q.dump()), "claims nothing"));
  REQUIRE(Mentions(CheckProp46Certificate("{"), "not JSON"));
}

}  // namespace
}  // namespace shoal::proofs
