// The independent checker of observer certificates (proofs/checker/checker.h,
// CheckObserverCertificate): it accepts what CertifyObserver writes for both segments, and
// rejects a moved P entry, eigenvalue bounds past the true ones, a radius or an ultimate bound
// below the true one, inputs changed under the conclusions, an indefinite Q and files it does not
// check.
#include <cmath>
#include <cstdio>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "proofs/certificate.h"
#include "proofs/checker/checker.h"
#include "tests/common/check_findings.h"
#include "proofs/observer_cert.h"

namespace shoal::proofs {
namespace {

using checker::CheckObserverCertificate;
using checker::CheckResult;
using nlohmann::json;

using shoal::testing::Hex;
using shoal::testing::Mentions;

double Read(const json& j, const char* end) {
  return std::strtod(j[end].get<std::string>().c_str(), nullptr);
}

// The certificate's text with group.key's bounds replaced.
std::string Edit(const std::string& text, const char* group, const std::string& key, double lo,
                 double hi) {
  json j = json::parse(text);
  j[group][key]["lo"] = Hex(lo);
  j[group][key]["hi"] = Hex(hi);
  return j.dump(2);
}

std::string Certificate(ObserverKind kind) {
  ObserverCertInputs in = MakeObserverCertInputs(kind, 0.7, 0.7, 1.4);
  in.v = 0.03;
  in.pd_ddot = kind == ObserverKind::kLowerDisturbance ? 0.02 : 0.0;
  const proofs::Certificate c = CertifyObserver(in);
  REQUIRE(c.verdict() == Verdict::kPassed);
  return FormatCertificateJson(c);
}

TEST_CASE("ObserverChecker: accepts the certificates of both segments", "[proofs][checker]") {
  for (const ObserverKind kind : {ObserverKind::kUpperCurrent, ObserverKind::kLowerDisturbance}) {
    const CheckResult r = CheckObserverCertificate(Certificate(kind));
    INFO((r.failures.empty() ? std::string() : r.failures[0]));
    REQUIRE(r.ok);
    REQUIRE_THAT(r.method, Catch::Contains("MPFI") && Catch::Contains("GMP"));
  }
  // A full gain and a full Q (every cross-axis coefficient of (5.24) in play).
  for (const ObserverKind kind : {ObserverKind::kUpperCurrent, ObserverKind::kLowerDisturbance}) {
    ObserverCertInputs in = MakeObserverCertInputs(kind, 0.7, 0.7, 1.4);
    in.Ko(0, 1) = 0.05;
    in.Ko(1, 0) = -0.03;
    in.Ko(2, 1) = 0.02;
    in.Ko(3, 0) = -0.01;
    in.Q << 2.0, 0.3, 0.1, 0.0, 0.3, 1.5, 0.0, 0.2, 0.1, 0.0, 1.0, 0.1, 0.0, 0.2, 0.1, 0.8;
    in.v = 0.04;
    in.pd_ddot = 0.01;
    const proofs::Certificate c = CertifyObserver(in);
    REQUIRE(c.verdict() == Verdict::kPassed);
    const CheckResult r = CheckObserverCertificate(FormatCertificateJson(c));
    INFO((r.failures.empty() ? std::string() : r.failures[0]));
    REQUIRE(r.ok);
  }
  // Other designs: two independent computations agree wherever the certifier passes.
  for (const ObserverKind kind : {ObserverKind::kUpperCurrent, ObserverKind::kLowerDisturbance}) {
    for (const double damping : {0.4, 0.7, 1.0}) {
      for (const double w : {0.3, 1.1, 2.5}) {
        ObserverCertInputs in = MakeObserverCertInputs(kind, damping, w, 1.7 * w);
        in.v = 0.05;
        in.pd_ddot = 0.01;
        in.theta = 0.3;
        const proofs::Certificate c = CertifyObserver(in);
        REQUIRE(c.verdict() == Verdict::kPassed);
        const CheckResult r = CheckObserverCertificate(FormatCertificateJson(c));
        INFO(damping << " " << w << ": " << (r.failures.empty() ? std::string() : r.failures[0]));
        REQUIRE(r.ok);
      }
    }
  }
}

TEST_CASE("ObserverChecker: rejects conclusions the inputs do not give", "[proofs][checker]") {
  for (const ObserverKind kind : {ObserverKind::kUpperCurrent, ObserverKind::kLowerDisturbance}) {
    const std::string text = Certificate(kind);
    const json j = json::parse(text);
    auto bounds = [&](const char* key) {
      return std::pair{Read(j["conclusions"][key], "lo"), Read(j["conclusions"][key], "hi")};
    };
    // A P entry moved off the solution of (5.24) by a relative 1e-12.
    const auto [p_lo, p_hi] = bounds("P[0][0]");
    const CheckResult moved = CheckObserverCertificate(
        Edit(text, "conclusions", "P[0][0]", p_lo * (1 + 1e-12), p_hi * (1 + 1e-12)));
    REQUIRE_FALSE(moved.ok);
    REQUIRE(Mentions(moved, "conclusions.P[0][0]"));
    // lambda_min(P) claimed above the true one, lambda_max(P) below it.
    const auto [min_lo, min_hi] = bounds("lambda_min_P");
    REQUIRE(Mentions(CheckObserverCertificate(Edit(text, "conclusions", "lambda_min_P",
                                                   min_lo * (1 + 1e-12), min_hi * (1 + 1e-12))),
                     "conclusions.lambda_min_P"));
    const auto [max_lo, max_hi] = bounds("lambda_max_P");
    REQUIRE(Mentions(CheckObserverCertificate(Edit(text, "conclusions", "lambda_max_P",
                                                   max_lo * (1 - 1e-12), max_hi * (1 - 1e-12))),
                     "conclusions.lambda_max_P"));
    // The radius (5.27) and the ultimate bound a relative 1e-12 below the true ones.
    for (const char* key : {"decrease_radius", "ultimate_bound"}) {
      const auto [lo, hi] = bounds(key);
      INFO(key);
      REQUIRE(Mentions(CheckObserverCertificate(
                           Edit(text, "conclusions", key, lo * (1 - 1e-12), hi * (1 - 1e-12))),
                       std::string("conclusions.") + key));
    }
    // An input changed under the same conclusions: another gain, a larger sway bound.
    const double ko = Read(j["inputs"]["Ko[0][0]"], "lo");
    REQUIRE(
        Mentions(CheckObserverCertificate(Edit(text, "inputs", "Ko[0][0]", ko * 1.01, ko * 1.01)),
                 "conclusions.P"));
    REQUIRE(Mentions(CheckObserverCertificate(Edit(text, "inputs", "bound.v", 0.031, 0.031)),
                     "conclusions.b_norm"));
    // The other side of each enclosure: a lower bound raised above the true value.
    for (const char* key :
         {"lambda_max_P", "b_norm", "decrease_radius", "invariant_level", "ultimate_bound"}) {
      const auto [lo, hi] = bounds(key);
      INFO(key);
      REQUIRE(Mentions(CheckObserverCertificate(
                           Edit(text, "conclusions", key, hi * (1 + 1e-12), hi * (1 + 2e-12))),
                       std::string("conclusions.") + key));
    }
    // lambda_min(P) and lambda_min(Q) claimed below their true values (an upper bound too low).
    for (const char* key : {"lambda_min_P", "lambda_min_Q"}) {
      const auto [lo, hi] = bounds(key);
      INFO(key);
      REQUIRE(Mentions(CheckObserverCertificate(
                           Edit(text, "conclusions", key, lo * (1 - 2e-12), lo * (1 - 1e-12))),
                       std::string("conclusions.") + key));
    }
    // max Re eig(L): claimed more negative than it is, or less.
    const auto [re_lo, re_hi] = bounds("max_re_eig_L");
    REQUIRE(Mentions(CheckObserverCertificate(
                         Edit(text, "conclusions", "max_re_eig_L", 2.0 * re_lo, 1.5 * re_lo)),
                     "conclusions.max_re_eig_L"));
    REQUIRE(Mentions(CheckObserverCertificate(
                         Edit(text, "conclusions", "max_re_eig_L", 0.5 * re_hi, 0.25 * re_hi)),
                     "conclusions.max_re_eig_L"));
  }
}

TEST_CASE("ObserverChecker: an indefinite Q, an unstable gain and files it does not check fail",
          "[proofs][checker]") {
  const std::string text = Certificate(ObserverKind::kUpperCurrent);
  // Q with a negative entry on its diagonal: not positive definite.
  REQUIRE(Mentions(CheckObserverCertificate(Edit(text, "inputs", "Q[0][0]", -1.0, -1.0)),
                   "Q_positive_definite"));
  // A gain of the wrong sign: L is not Hurwitz, so (5.24)'s solution is not positive definite
  // (and the file's P is not it).
  const CheckResult unstable = CheckObserverCertificate(
      Edit(Edit(text, "inputs", "Ko[0][0]", -0.98, -0.98), "inputs", "Ko[2][0]", -0.49, -0.49));
  REQUIRE_FALSE(unstable.ok);
  REQUIRE(Mentions(unstable, "P_positive_definite"));
  json failed = json::parse(text);
  failed["verdict"] = "failed";
  REQUIRE(Mentions(CheckObserverCertificate(failed.dump()), "passed certificates only"));
  json other = json::parse(text);
  other["proposition"] = "4.2";
  REQUIRE(Mentions(CheckObserverCertificate(other.dump()), "not an observer certificate"));
  REQUIRE_FALSE(CheckObserverCertificate("{").ok);
  // Inputs outside what the certificate allows, each named.
  REQUIRE(
      Mentions(CheckObserverCertificate(Edit(text, "inputs", "theta", 1.0, 1.0)), "inputs.theta"));
  REQUIRE(
      Mentions(CheckObserverCertificate(Edit(text, "inputs", "kind", 2.0, 2.0)), "inputs.kind"));
  REQUIRE(Mentions(CheckObserverCertificate(Edit(text, "inputs", "bound.v", 0.0, 0.1)),
                   "inputs.bound.v: must be a point"));
  REQUIRE(Mentions(CheckObserverCertificate(Edit(text, "inputs", "Q[0][1]", 0.1, 0.1)),
                   "inputs.Q[0][1]"));
  json missing = json::parse(text);
  missing["conclusions"].erase("P[1][2]");
  REQUIRE(Mentions(CheckObserverCertificate(missing.dump()), "conclusions.P[1][2]"));
}

}  // namespace
}  // namespace shoal::proofs
