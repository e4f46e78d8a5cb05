// Bad certificate files (issue 9): truncated, edited, with missing or mistyped fields, with
// absurd sizes. Each must end in a CertificateError naming the source and the field (exit 2
// from `shoal recheck`) or a rejected recheck (exit 1); never a crash, never an accepted file.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <catch2/catch.hpp>

#include "proofs/certificate.h"
#include "proofs/recheck.h"
#include "tests/common/files.h"
#include "tests/common/shoal_cli.h"
#include "tests/common/tamper.h"

namespace shoal {
namespace {

using testing::ReadText;
using testing::TempDir;
const auto& Shoal = testing::RunShoal;

// A passing Prop. 4.2 certificate for S1, made once by `shoal certify`.
const std::string& GoodCertificate() {
  static const std::string text = [] {
    TempDir dir("shoal_cert_faults");
    REQUIRE(Shoal("certify S1 --out '" + dir / "s1.json" + "'", dir / "log") == 0);
    return ReadText(dir / "s1.json");
  }();
  return text;
}

// The message of the CertificateError that parsing and rechecking `text` throws ("" if none).
std::string CertificateErrorOf(const std::string& text) {
  try {
    const proofs::Certificate c = proofs::ParseCertificateJson(text, "bad.json");
    proofs::RecheckCertificate(c, "bad.json");
  } catch (const proofs::CertificateError& e) {
    return e.what();
  }
  return "";
}

// `edit` applied to the good certificate's JSON must be refused with every fragment.
void CheckRefused(const std::function<void(nlohmann::json*)>& edit,
                  const std::vector<std::string>& fragments) {
  nlohmann::json j = nlohmann::json::parse(GoodCertificate());
  edit(&j);
  const std::string message = CertificateErrorOf(j.dump(2));
  INFO("message: " << message);
  REQUIRE(message.rfind("bad.json: ", 0) == 0);
  for (const std::string& f : fragments) REQUIRE_THAT(message, Catch::Contains(f));
}

// An exact input written consistently (hex and decimal), so only its value is wrong.
nlohmann::json Point(const std::string& hex, const std::string& decimal) {
  return {{"lo", hex}, {"hi", hex}, {"decimal", "[" + decimal + ", " + decimal + "]"}};
}

struct CertificateCase {
  std::string name;
  std::function<void(nlohmann::json*)> edit;
  std::vector<std::string> fragments;
};

TEST_CASE("CertificateFaults: the good certificate rechecks (the control)", "[hardening][proofs]") {
  const proofs::Certificate c = proofs::ParseCertificateJson(GoodCertificate(), "good.json");
  REQUIRE(proofs::RecheckCertificate(c, "good.json").ok);
}

TEST_CASE("CertificateFaults: a truncated certificate is not valid JSON, wherever it is cut",
          "[hardening][proofs]") {
  const std::string& text = GoodCertificate();
  for (const std::size_t keep : {std::size_t{0}, std::size_t{1}, text.size() / 10, text.size() / 3,
                                 text.size() / 2, text.size() - 2}) {
    INFO("kept " << keep << " of " << text.size() << " bytes");
    const std::string message = CertificateErrorOf(text.substr(0, keep));
    REQUIRE_THAT(message, Catch::StartsWith("bad.json: not valid JSON"));
  }
}

TEST_CASE("CertificateFaults: missing, mistyped and out-of-range fields are named",
          "[hardening][proofs]") {
  const std::vector<CertificateCase> cases = {
      {"no shoal_certificate",
       [](nlohmann::json* j) { j->erase("shoal_certificate"); },
       {"shoal_certificate: missing or not 1"}},
      {"shoal_certificate 2",
       [](nlohmann::json* j) { (*j)["shoal_certificate"] = 2; },
       {"shoal_certificate: missing or not 1"}},
      {"no proposition",
       [](nlohmann::json* j) { j->erase("proposition"); },
       {"proposition: must be a string"}},
      {"unknown proposition",
       [](nlohmann::json* j) { (*j)["proposition"] = "9.9"; },
       {"proposition: \"9.9\" is not one shoal certifies"}},
      {"no inputs", [](nlohmann::json* j) { j->erase("inputs"); }, {"inputs"}},
      {"input n missing",
       [](nlohmann::json* j) { (*j)["inputs"].erase("n"); },
       {"inputs.n: missing"}},
      {"no obligations",
       [](nlohmann::json* j) { j->erase("obligations"); },
       {"obligations: must be a list"}},
      {"obligations an object",
       [](nlohmann::json* j) { (*j)["obligations"] = nlohmann::json::object(); },
       {"obligations: must be a list"}},
      {"an obligation without margin",
       [](nlohmann::json* j) { (*j)["obligations"][0].erase("margin"); },
       {"obligations[0].margin: missing"}},
      {"an obligation without a verdict",
       [](nlohmann::json* j) { (*j)["obligations"][0].erase("verdict"); },
       {"obligations[0].verdict"}},
      {"a number instead of a hex string",
       [](nlohmann::json* j) { (*j)["inputs"]["n"]["lo"] = 5; },
       {"inputs.n.lo: must be a hex-float string"}},
      {"a word instead of a number",
       [](nlohmann::json* j) { (*j)["inputs"]["n"]["lo"] = "five"; },
       {"inputs.n.lo: \"five\" is not a number"}},
      {"lo above hi",
       [](nlohmann::json* j) {
         (*j)["inputs"]["n"] = {{"lo", "0x1p+2"}, {"hi", "0x1p+1"}, {"decimal", "[4, 2]"}};
       },
       {"inputs.n: lo must be <= hi"}},
      {"NaN bounds",
       [](nlohmann::json* j) {
         (*j)["inputs"]["n"] = {{"lo", "nan"}, {"hi", "nan"}, {"decimal", "x"}};
       },
       {"inputs.n"}},
      {"a hex value that disagrees with its decimal",
       [](nlohmann::json* j) { (*j)["inputs"]["n"]["lo"] = "0x1p+1"; },
       {"inputs.n"}},
      {"an absurd number of boxes (2^60)",
       [](nlohmann::json* j) {
         (*j)["inputs"]["search.max_boxes"] = Point("0x1p+60", "1.152921504606847e+18");
       },
       {"inputs.search.max_boxes: must be in [1, 1e8]"}},
      {"a number of a million digits",
       [](nlohmann::json* j) {
         (*j)["inputs"]["n"]["lo"] = "0x1.4p+2" + std::string(1000000, '0');
       },
       {"inputs.n"}},
  };
  for (const CertificateCase& c : cases) {
    DYNAMIC_SECTION(c.name) { CheckRefused(c.edit, c.fragments); }
  }
}

TEST_CASE("CertificateFaults: absurd files are refused before they are read",
          "[hardening][proofs]") {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {std::string(17 << 20, ' '), "bad.json: (file): larger than 16 MiB"},
      {std::string(100000, '[') + std::string(100000, ']'),
       "bad.json: shoal_certificate: missing or not 1"},
      {"{\"shoal_certificate\": 1, \"proposition\": \"4.2\", \"inputs\": " +
           std::string(50000, '[') + std::string(50000, ']') + "}",
       "bad.json: inputs"},
      {"\xff\xfe{}", "bad.json: not valid JSON"},
      {"null", "bad.json: shoal_certificate: missing or not 1"},
  };
  for (const auto& [text, expected] : cases) {
    INFO("expected " << expected);
    REQUIRE_THAT(CertificateErrorOf(text), Catch::StartsWith(expected));
  }
}

TEST_CASE(
    "CertificateFaults: an input moved far out of range is rejected by the recheck, not accepted",
    "[hardening][proofs]") {
  nlohmann::json j = nlohmann::json::parse(GoodCertificate());
  j["inputs"]["search.outer_radius"] = Point("0x1p+1000", "1.0715086071862673e+301");
  const proofs::RecheckResult r =
      proofs::RecheckCertificate(proofs::ParseCertificateJson(j.dump(), "far.json"), "far.json");
  REQUIRE_FALSE(r.ok);
  REQUIRE_FALSE(r.mismatches.empty());
}

TEST_CASE("CertificateFaults: every 97th digit edited is rejected by parse or recheck",
          "[hardening][proofs]") {
  const std::string& text = GoodCertificate();
  const std::vector<std::size_t> digits = testing::CertificateDigitPositions(text);
  REQUIRE(digits.size() > 100);
  int edits = 0;
  for (std::size_t i = 0; i < digits.size(); i += 97) {
    const std::string edited = testing::FlipDigit(text, digits[i]);
    if (!testing::ChangesTheFile(text, edited)) continue;
    INFO("digit at byte " << digits[i]);
    REQUIRE(testing::RecheckRejects(edited));
    ++edits;
  }
  REQUIRE(edits > 0);
}

TEST_CASE("CertificateFaults: shoal recheck exits 2 on a malformed file and 1 on an edited one",
          "[hardening][proofs][cli]") {
  TempDir dir("shoal_recheck_faults");
  const std::string& text = GoodCertificate();
  std::ofstream(dir / "truncated.json") << text.substr(0, text.size() / 2);
  REQUIRE(Shoal("recheck '" + dir / "truncated.json" + "'", dir / "a.log") == 2);
  REQUIRE_THAT(ReadText(dir / "a.log"), Catch::Contains("truncated.json: not valid JSON"));
  nlohmann::json j = nlohmann::json::parse(text);
  j["inputs"]["search.max_boxes"] = Point("0x1p+60", "1.152921504606847e+18");
  std::ofstream(dir / "absurd.json") << j.dump(2);
  REQUIRE(Shoal("recheck '" + dir / "absurd.json" + "'", dir / "b.log") == 2);
  REQUIRE_THAT(ReadText(dir / "b.log"),
               Catch::Contains("inputs.search.max_boxes: must be in [1, 1e8]"));
  j = nlohmann::json::parse(text);
  j["inputs"]["search.outer_radius"] = Point("0x1p+1000", "1.0715086071862673e+301");
  std::ofstream(dir / "far.json") << j.dump(2);
  REQUIRE(Shoal("recheck '" + dir / "far.json" + "'", dir / "c.log") == 1);
  REQUIRE_THAT(ReadText(dir / "c.log"), Catch::Contains("REJECTED"));
  REQUIRE(Shoal("recheck '" + dir / "absent.json" + "'", dir / "d.log") == 2);
  REQUIRE_THAT(ReadText(dir / "d.log"), Catch::Contains("cannot read the certificate"));
}

// Optional text fields (and the time) of the wrong type are named, not an internal error.
TEST_CASE("CertificateFaults: an optional text field of the wrong type is named",
          "[hardening][proofs]") {
  for (const char* field : {"title", "tool_version", "library_versions", "seconds"}) {
    INFO("field " << field);
    CheckRefused(
        [&](nlohmann::json* j) {
          (*j)[field] = std::string(field) == "seconds" ? nlohmann::json("x") : nlohmann::json(5);
        },
        {field});
  }
}

}  // namespace
}  // namespace shoal
