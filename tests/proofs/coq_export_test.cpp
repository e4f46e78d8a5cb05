// The Coq export of a Prop. 4.2 leaf cover (proofs/checker/coq_export.h): coqc with CoqInterval
// accepts a small certificate's whole cover, and rejects the file when the inputs are moved past
// what the leaves prove, when the cover stops short of 2 pi, or when a conclusion is below the
// cover; the export itself refuses a cover with a hole. coqc is installed by `make deps`.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "proofs/certificate.h"
#include "proofs/checker/coq_export.h"
#include "proofs/prop42.h"
#include "tests/proofs/thesis_inputs.h"

namespace shoal::proofs {
namespace {

using checker::CoqExport;
using checker::ExportProp42ToCoq;

// The thesis's S1 gains with a small outer radius, so the cover is small (tens of leaves).
Prop42Inputs SmallInputs() {
  Prop42Inputs in = testing::ThesisProp42Inputs();
  in.outer_radius = 0.85;
  in.inner_factor = 1.5;
  return in;
}

std::string Hex(double v) {
  char buffer[40];
  std::snprintf(buffer, sizeof(buffer), "%a", v);
  return buffer;
}

struct CoqRun {
  int status{-1};
  std::string output;
};

// Writes the file into a fresh folder and runs coqc on it; its output is captured.
CoqRun RunCoqc(const std::string& text, const std::string& tag) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("shoal-coq-" + tag + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::filesystem::path file = dir / "prop42_cover.v";
  std::ofstream(file) << text;
  const std::filesystem::path log = dir / "coqc.log";
  CoqRun run;
  run.status =
      std::system(("coqc -q '" + file.string() + "' > '" + log.string() + "' 2>&1").c_str());
  std::ostringstream os;
  os << std::ifstream(log).rdbuf();
  run.output = os.str();
  std::filesystem::remove_all(dir);
  return run;
}

// The file with every leaf lemma admitted: for a negative control whose failure is elsewhere, so
// coqc does not spend its time on the leaves.
std::string WithLeavesAdmitted(std::string text) {
  for (std::size_t at = text.find("Lemma leaf_"); at != std::string::npos;
       at = text.find("Lemma leaf_", at + 1)) {
    const std::size_t proof = text.find("Proof.", at);
    const std::size_t qed = text.find("Qed.", proof);
    text.replace(proof, qed + 4 - proof, "Admitted.");
  }
  return text;
}

TEST_CASE("Coq export: coqc accepts a small certificate's whole cover and the cover lemma",
          "[proofs][checker][coq]") {
  const Certificate cert = CertifyProp42(SmallInputs());
  REQUIRE(cert.verdict() == Verdict::kPassed);
  REQUIRE(cert.cover.leaves.size() >= 4);
  REQUIRE(cert.cover.leaves.size() <= 200);
  const CoqExport coq = ExportProp42ToCoq(FormatCertificateJson(cert), "small.json");
  INFO((coq.failures.empty() ? std::string() : coq.failures[0]));
  REQUIRE(coq.ok);
  REQUIRE(coq.leaves == static_cast<long>(cert.cover.leaves.size()));
  REQUIRE(coq.cuts >= coq.leaves - 1);
  REQUIRE(coq.text.find("Theorem prop42_decrease") != std::string::npos);
  REQUIRE(coq.text.find("Admitted") == std::string::npos);
  // The claim is for the bounds as stated: assumed here, so conditional, and the file says so.
  REQUIRE(coq.standing.rfind("conditional", 0) == 0);
  REQUIRE(coq.text.find("the bounds themselves are conditional") != std::string::npos);
  const CoqRun run = RunCoqc(coq.text, "pass");
  INFO(run.output);
  REQUIRE(run.status == 0);
  // Print Assumptions: the proof rests on the axioms of Coq's reals only, none of the file's
  // lemmas.
  REQUIRE(run.output.find("Axioms:") != std::string::npos);
  REQUIRE(run.output.find("leaf_") == std::string::npos);
  REQUIRE(run.output.find("node_") == std::string::npos);
}

TEST_CASE("Coq export: coqc rejects moved inputs, a cover short of 2 pi and a low conclusion",
          "[proofs][checker][coq]") {
  const Certificate cert = CertifyProp42(SmallInputs());
  REQUIRE(cert.verdict() == Verdict::kPassed);
  const nlohmann::json j = nlohmann::json::parse(FormatCertificateJson(cert));
  const auto export_of = [](const nlohmann::json& edited) {
    const CoqExport coq = ExportProp42ToCoq(edited.dump(), "edited.json");
    INFO((coq.failures.empty() ? std::string() : coq.failures[0]));
    REQUIRE(coq.ok);
    return coq.text;
  };
  SECTION("a larger v: (4.16) holds, but f >= 0 on the innermost leaves") {
    nlohmann::json moved = j;
    // W = u_tilde + v = 0.025 -> 0.04: rho = n artanh(W / (theta lambda)) = 0.50 -> 0.81 m, past
    // the cover's inner radius 1.5 x 0.50 = 0.75 m.
    moved["inputs"]["bound.v"]["lo"] = Hex(0.035);
    moved["inputs"]["bound.v"]["hi"] = Hex(0.035);
    const std::string coq_text = export_of(moved);
    const CoqRun run = RunCoqc(coq_text, "moved");
    INFO(run.output);
    REQUIRE(run.status != 0);
    // An innermost leaf: its interval tactic fails.
    REQUIRE(checker::CoqFailedLemma(coq_text, run.output).rfind("leaf_", 0) == 0);
  }
  SECTION("a region and leaves cut at 6.28 < 2 pi") {
    nlohmann::json short_of = j;
    const auto cut = [](const std::string& intervals) {
      std::istringstream in(intervals);
      std::vector<std::string> parts;
      for (std::string x; in >> x;) parts.push_back(x);
      if (std::strtod(parts[3].c_str(), nullptr) > 6.28) parts[3] = Hex(6.28);
      std::string out;
      for (const std::string& p : parts) out += (out.empty() ? "" : " ") + p;
      return out;
    };
    short_of["cover"]["region"][1] = "0x0p+0 " + Hex(6.28);
    for (auto& leaf : short_of["cover"]["leaves"]) leaf = cut(leaf.get<std::string>());
    const std::string coq_text = WithLeavesAdmitted(export_of(short_of));
    const CoqRun run = RunCoqc(coq_text, "short");
    INFO(run.output);
    REQUIRE(run.status != 0);
    REQUIRE(checker::CoqFailedLemma(coq_text, run.output) == "prop42_decrease");
  }
  SECTION("an ultimate bound below the cover's inner radius") {
    nlohmann::json low = j;
    low["conclusions"]["ultimate_bound_e_prime"]["hi"] = Hex(0.9 * cert.cover.region[0].lo);
    const std::string coq_text = WithLeavesAdmitted(export_of(low));
    const CoqRun run = RunCoqc(coq_text, "low");
    INFO(run.output);
    REQUIRE(run.status != 0);
    REQUIRE(checker::CoqFailedLemma(coq_text, run.output) == "ultimate_bounds_cover");
  }
}

TEST_CASE("Coq export: a dropped leaf, a failed verdict and a bare file are refused",
          "[proofs][checker][coq]") {
  const nlohmann::json j =
      nlohmann::json::parse(FormatCertificateJson(CertifyProp42(SmallInputs())));
  nlohmann::json dropped = j;
  dropped["cover"]["leaves"].erase(dropped["cover"]["leaves"].begin() + 2);
  CoqExport a = ExportProp42ToCoq(dropped.dump(), "dropped.json");
  REQUIRE_FALSE(a.ok);
  REQUIRE(a.failures.at(0).find("cover: the leaves leave a hole") != std::string::npos);
  nlohmann::json failed = j;
  failed["verdict"] = "failed";
  REQUIRE_FALSE(ExportProp42ToCoq(failed.dump(), "failed.json").ok);
  nlohmann::json bare = j;
  bare.erase("cover");
  const CoqExport c = ExportProp42ToCoq(bare.dump(), "bare.json");
  REQUIRE_FALSE(c.ok);
  REQUIRE(c.failures.at(0).find("cover: missing") != std::string::npos);
  REQUIRE(c.text.empty());
}

}  // namespace
}  // namespace shoal::proofs
