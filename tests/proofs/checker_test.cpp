// The independent checker (proofs/checker/checker.h): it accepts what CertifyProp42 writes, for a
// point gain set and a gain box, and rejects a dropped leaf, a shrunk leaf, an edited enclosure,
// inputs moved past what the leaves prove and a conclusion below the cover.
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "proofs/certificate.h"
#include "proofs/checker/checker.h"
#include "tests/common/check_findings.h"
#include "proofs/prop42.h"
#include "proofs/recheck.h"
#include "tests/proofs/thesis_inputs.h"

namespace shoal::proofs {
namespace {

using checker::CheckProp42Certificate;
using checker::CheckResult;

Prop42Inputs ThesisInputs() { return testing::ThesisProp42Inputs(); }

using shoal::testing::Hex;
using shoal::testing::Mentions;

std::vector<std::string> Split(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> out;
  for (std::string x; in >> x;) out.push_back(x);
  return out;
}

std::string Join(const std::vector<std::string>& parts) {
  std::string out;
  for (const std::string& p : parts) out += (out.empty() ? "" : " ") + p;
  return out;
}

TEST_CASE("Checker: accepts Prop. 4.2 certificates for a point gain set and a gain box",
          "[proofs][checker]") {
  const Certificate point = CertifyProp42(ThesisInputs());
  REQUIRE(point.verdict() == Verdict::kPassed);
  REQUIRE_FALSE(point.cover.empty());
  REQUIRE(point.cover.dims == std::vector<std::string>{"r", "phi"});
  const CheckResult a = CheckProp42Certificate(FormatCertificateJson(point));
  INFO((a.failures.empty() ? std::string() : a.failures[0]));
  REQUIRE(a.ok);
  REQUIRE(a.leaves == static_cast<long>(point.cover.leaves.size()));
  REQUIRE(a.method.find("MPFI") != std::string::npos);
  // A box of gains: six dimensions.
  Prop42Inputs box = ThesisInputs();
  box.k11 = {0.5, 0.502};
  box.k22 = {0.5, 0.502};
  box.n = {4.98, 5.0};
  box.delta = {-0.0201, -0.0199};
  const Certificate boxed = CertifyProp42(box);
  REQUIRE(boxed.verdict() == Verdict::kPassed);
  REQUIRE(boxed.cover.dims.size() == 6);
  const CheckResult b = CheckProp42Certificate(FormatCertificateJson(boxed));
  INFO((b.failures.empty() ? std::string() : b.failures[0]));
  REQUIRE(b.ok);
  // recheck stores and compares the cover too.
  REQUIRE(
      RecheckCertificate(ParseCertificateJson(FormatCertificateJson(boxed), "boxed"), "boxed").ok);
}

TEST_CASE("Checker: a dropped or shrunk leaf leaves a hole", "[proofs][checker]") {
  const std::string text = FormatCertificateJson(CertifyProp42(ThesisInputs()));
  nlohmann::json j = nlohmann::json::parse(text);
  nlohmann::json dropped = j;
  dropped["cover"]["leaves"].erase(dropped["cover"]["leaves"].begin() + 7);
  const CheckResult a = CheckProp42Certificate(dropped.dump());
  REQUIRE_FALSE(a.ok);
  REQUIRE(Mentions(a, "cover: the leaves leave a hole"));
  // Shrink one leaf's r interval to its lower half.
  nlohmann::json shrunk = j;
  std::vector<std::string> leaf = Split(shrunk["cover"]["leaves"][3].get<std::string>());
  const double lo = std::strtod(leaf[0].c_str(), nullptr),
               hi = std::strtod(leaf[1].c_str(), nullptr);
  leaf[1] = Hex(0.5 * lo + 0.5 * hi);
  shrunk["cover"]["leaves"][3] = Join(leaf);
  const CheckResult b = CheckProp42Certificate(shrunk.dump());
  REQUIRE_FALSE(b.ok);
  REQUIRE(Mentions(b, "hole"));
  // The certifier's own recheck rejects both as well: the cover is deterministic.
  for (const nlohmann::json& edited : {dropped, shrunk}) {
    REQUIRE_FALSE(RecheckCertificate(ParseCertificateJson(edited.dump(), "edited"), "edited").ok);
  }
}

TEST_CASE("Checker: an edited leaf enclosure is disjoint from the checker's", "[proofs][checker]") {
  nlohmann::json j = nlohmann::json::parse(FormatCertificateJson(CertifyProp42(ThesisInputs())));
  std::vector<std::string> leaf = Split(j["cover"]["leaves"][0].get<std::string>());
  leaf[leaf.size() - 2] = Hex(-1e6);
  leaf[leaf.size() - 1] = Hex(-9e5);
  j["cover"]["leaves"][0] = Join(leaf);
  const CheckResult r = CheckProp42Certificate(j.dump());
  REQUIRE_FALSE(r.ok);
  REQUIRE(Mentions(r, "cover.leaves[0]: the file's enclosure"));
  REQUIRE(Mentions(r, "is disjoint from the checker's"));
}

TEST_CASE("Checker: inputs past what the leaves prove, and a conclusion below the cover, fail",
          "[proofs][checker]") {
  const Certificate cert = CertifyProp42(ThesisInputs());
  const std::string text = FormatCertificateJson(cert);
  nlohmann::json j = nlohmann::json::parse(text);
  // A larger v: (4.16) still holds, but rho moves past the cover's inner radius, so f >= 0 on the
  // innermost leaves (and the file's decrease radius is no longer the checker's).
  nlohmann::json moved = j;
  const double v = 0.02 + 0.002;
  moved["inputs"]["bound.v"]["lo"] = Hex(v);
  moved["inputs"]["bound.v"]["hi"] = Hex(v);
  const CheckResult a = CheckProp42Certificate(moved.dump());
  REQUIRE_FALSE(a.ok);
  REQUIRE(Mentions(a, "f < 0 is not established"));
  // Past the input restriction (4.16) altogether.
  nlohmann::json restricted = j;
  restricted["inputs"]["bound.v"]["lo"] = Hex(0.3);
  restricted["inputs"]["bound.v"]["hi"] = Hex(0.3);
  REQUIRE(Mentions(CheckProp42Certificate(restricted.dump()), "input_restriction_4_16"));
  // A conclusion smaller than the cover's inner radius.
  nlohmann::json small = j;
  const double r_in = cert.cover.region[0].lo;
  small["conclusions"]["ultimate_bound_e_prime"]["hi"] = Hex(0.9 * r_in);
  REQUIRE(Mentions(CheckProp42Certificate(small.dump()), "conclusions.ultimate_bound_e_prime"));
  // A negative component bound, or another outer radius than the cover's.
  nlohmann::json negative = j;
  negative["inputs"]["bound.v"]["lo"] = Hex(-1.0);
  negative["inputs"]["bound.v"]["hi"] = Hex(-1.0);
  REQUIRE(Mentions(CheckProp42Certificate(negative.dump()), "a component bound is negative"));
  nlohmann::json wider = j;
  wider["inputs"]["search.outer_radius"]["lo"] = Hex(200.0);
  wider["inputs"]["search.outer_radius"]["hi"] = Hex(200.0);
  REQUIRE(Mentions(CheckProp42Certificate(wider.dump()),
                   "the outer radius is not inputs.search.outer_radius"));
  // Not a covered Prop. 4.2 file: said, not thrown.
  nlohmann::json bare = j;
  bare.erase("cover");
  REQUIRE(Mentions(CheckProp42Certificate(bare.dump()), "cover: missing"));
  REQUIRE(Mentions(CheckProp42Certificate("{"), "not valid JSON"));
  // An inconclusive search keeps no cover.
  Prop42Inputs starved = ThesisInputs();
  starved.max_boxes = 1;
  REQUIRE(CertifyProp42(starved).cover.empty());
}

}  // namespace
}  // namespace shoal::proofs
