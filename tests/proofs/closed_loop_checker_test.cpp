// The independent checker of continuous closed-loop certificates (CheckClosedLoopCertificate,
// proofs/checker/checker.h): it accepts what CertifyClosedLoop writes, and rejects a split tree
// that ends early or runs on, a root that misses the band, a rate or a centre the bands do not
// prove, a dwell or an entry that does not hold, and a conclusion below the sets.
#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <rapidcheck/catch.h>
#include <nlohmann/json.hpp>

#include "checks/closed_loop/plan.h"
#include "core/sim/simulation.h"
#include "proofs/certificate.h"
#include "proofs/checker/checker.h"
#include "proofs/closed_loop.h"
#include "proofs/recheck.h"
#include "tests/common/check_findings.h"
#include "tests/common/files.h"
#include "tests/common/shoal_cli.h"

namespace shoal::proofs {
namespace {

using checker::CheckClosedLoopCertificate;
using checker::CheckResult;
using shoal::testing::Hex;
using shoal::testing::Mentions;

// S1's plan with one mode (the straight), one band and one segment, as closed_loop_test.cpp's.
ClosedLoopInputs OneBand() {
  const ClosedLoopInputs plan = checks::PlanClosedLoop(MakeBuiltinScenario("S1"), 0);
  ClosedLoopInputs one = plan;
  one.modes = {plan.modes[0]};
  one.modes[0].levels = {0.0003, 0.001};
  one.modes[0].rates = {0.0388};
  one.segments = {{0, 80.0}};
  one.max_boxes = 100000;
  return one;
}

std::string Describe(const CheckResult& r) {
  std::string out = r.method + ": " + std::to_string(r.leaves) + " boxes of the trees, " +
                    std::to_string(r.evaluations) + " enclosures, " + std::to_string(r.subdivided) +
                    " bisected, " + std::to_string(r.seconds) + " s";
  for (const std::string& f : r.failures) out += "\n  " + f;
  return out;
}

// The file with inputs[key] set to the point v.
std::string WithInput(nlohmann::json j, const std::string& key, double v) {
  REQUIRE(j["inputs"].contains(key));
  j["inputs"][key]["lo"] = Hex(v);
  j["inputs"][key]["hi"] = Hex(v);
  return j.dump();
}

TEST_CASE(
    "Checker: a closed-loop certificate's bands, conclusions and split tree check independently, "
    "and an edited tree, rate, centre or conclusion is rejected",
    "[proofs][checker][closed_loop]") {
  // Made and checked once; the sections edit the file (Catch runs the case once a section).
  static const Certificate cert = CertifyClosedLoop(OneBand());
  REQUIRE(cert.verdict() == Verdict::kPassed);
  REQUIRE(cert.trees.size() == 1);
  const SplitTree& tree = cert.trees.front();
  REQUIRE(tree.obligation == "mode[0].band[0].decrease_bnb");
  REQUIRE(tree.root.size() == 6);
  // The tree describes the search: one code a box taken, at least one decided box.
  REQUIRE(tree.codes.find('L') != std::string::npos);
  const std::string text = FormatCertificateJson(cert);
  static const CheckResult ok = CheckClosedLoopCertificate(text, 2);
  INFO(Describe(ok));
  REQUIRE(ok.ok);
  // Every decided box of the tree was proved again, each on its own: the checker's forms decide
  // them without a bisection of their own.
  const auto decided = static_cast<long>(std::count(tree.codes.begin(), tree.codes.end(), 'L'));
  REQUIRE(ok.leaves ==
          decided + static_cast<long>(std::count(tree.codes.begin(), tree.codes.end(), 'O')));
  REQUIRE(ok.evaluations >= decided);
  REQUIRE(ok.subdivided == 0);

  const nlohmann::json j = nlohmann::json::parse(text);
  SECTION("the tree reads back and rechecks (it is recomputed, byte for byte)") {
    const Certificate read = ParseCertificateJson(text, "t.json");
    REQUIRE(read.trees == cert.trees);
    REQUIRE(RecheckCertificate(read, "t.json").ok);
    nlohmann::json edited = j;
    edited["split_trees"][0]["codes"] = "L" + tree.codes.substr(1);
    const RecheckResult r = RecheckCertificate(ParseCertificateJson(edited.dump(), "e.json"), "e");
    REQUIRE_FALSE(r.ok);
    REQUIRE(r.mismatches.back().find("split_trees[0]") != std::string::npos);
    edited["split_trees"][0]["codes"] = "X" + tree.codes.substr(1);
    REQUIRE_THROWS_WITH(ParseCertificateJson(edited.dump(), "e.json"),
                        Catch::Contains("split_trees[0].codes") &&
                            Catch::Contains("allowed: L (decided), O (outside), 0..5"));
  }
  SECTION("shoal recheck runs the checker and says so") {
    const shoal::testing::TempDir dir("shoal_closed_loop_checker_test");
    const std::string file = (dir.path() / "cl.json").string();
    {
      std::ofstream out(file);
      out << text;
    }
    REQUIRE(shoal::testing::RunShoal("recheck '" + file + "'", dir.path() / "r.log") == 0);
    const std::string log = shoal::testing::ReadText(dir.path() / "r.log");
    INFO(log);
    REQUIRE(log.find("independent check (MPFI") != std::string::npos);
    REQUIRE(log.find("V_dot + rate V < 0 on every band, over the " + std::to_string(ok.leaves) +
                     " boxes of its split trees") != std::string::npos);
  }
  SECTION("codes that end early or run on") {
    nlohmann::json shorter = j;
    shorter["split_trees"][0]["codes"] = tree.codes.substr(0, tree.codes.size() / 2);
    const CheckResult a = CheckClosedLoopCertificate(shorter.dump());
    INFO(Describe(a));
    REQUIRE_FALSE(a.ok);
    REQUIRE(Mentions(a, "the codes end before the tree does"));
    nlohmann::json longer = j;
    longer["split_trees"][0]["codes"] = tree.codes + "L";
    const CheckResult b = CheckClosedLoopCertificate(longer.dump(), 2);
    REQUIRE_FALSE(b.ok);
    REQUIRE(Mentions(b, "1 codes left after the tree ended"));
    nlohmann::json none = j;
    none.erase("split_trees");
    REQUIRE(Mentions(CheckClosedLoopCertificate(none.dump()), "split_trees: no tree for"));
  }
  SECTION("a root that misses part of the band") {
    nlohmann::json shrunk = j;
    shrunk["split_trees"][0]["root"][1] = Hex(tree.root[1].lo * 0.5) + " " + Hex(tree.root[1].hi);
    const CheckResult r = CheckClosedLoopCertificate(shrunk.dump());
    INFO(Describe(r));
    REQUIRE_FALSE(r.ok);
    REQUIRE(Mentions(r, ".root[1]: "));
    REQUIRE(Mentions(r, "does not hold the band's"));
  }
  SECTION("a rate the band does not decrease at") {
    // At 0.3 (the certifier's own negative control, closed_loop_test.cpp) some boxes straddle where
    // g changes sign, and the checker may stop on one as undecided; far above every decay, at 5,
    // the first box has a certified point.
    const CheckResult r = CheckClosedLoopCertificate(WithInput(j, "mode[0].rate[0]", 0.3));
    INFO(Describe(r));
    REQUIRE_FALSE(r.ok);
    REQUIRE(Mentions(r, "mode[0].band[0].decrease_bnb"));
    const CheckResult fast = CheckClosedLoopCertificate(WithInput(j, "mode[0].rate[0]", 5.0));
    INFO(Describe(fast));
    REQUIRE_FALSE(fast.ok);
    REQUIRE(Mentions(fast, "V_dot + rate V >= "));  // a certified point, not just undecided
  }
  SECTION("a centre moved off the equilibrium") {
    const double v = cert.inputs.at("mode[0].centre[3]").lo;
    const CheckResult r = CheckClosedLoopCertificate(WithInput(j, "mode[0].centre[3]", v + 0.05));
    INFO(Describe(r));
    REQUIRE_FALSE(r.ok);
    REQUIRE(Mentions(r, "mode[0].band[0].decrease_bnb"));
  }
  SECTION("a conclusion below what the set holds") {
    nlohmann::json edited = j;
    const std::vector<std::string> keys = {"mode[0].bound.e_prime",
                                           "mode[0].bound.e_inner",
                                           "bound.e",
                                           "bound.v",
                                           "bound.r",
                                           "range.u"};
    for (const std::string& key : keys) {
      const Bounds b = cert.conclusions.at(key);
      edited["conclusions"][key]["hi"] = Hex(key == "range.u" ? b.hi - 0.01 : b.hi * 0.9);
    }
    // A bound claims its interval: a lower end above 0 is not what the set proves.
    edited["conclusions"]["bound.phi"]["lo"] = Hex(0.01);
    const CheckResult r = CheckClosedLoopCertificate(edited.dump(), 2);
    INFO(Describe(r));
    REQUIRE_FALSE(r.ok);
    for (const std::string& key : keys) REQUIRE(Mentions(r, "conclusions." + key));
    REQUIRE(Mentions(r, "conclusions.bound.phi: a lower end above 0"));
    REQUIRE(r.failures.size() == keys.size() + 1);  // the bands still hold: only these
  }
  SECTION("a file that is not a passed continuous closed-loop certificate") {
    nlohmann::json failed = j;
    failed["verdict"] = "failed";
    REQUIRE(Mentions(CheckClosedLoopCertificate(failed.dump()), "checks passed certificates"));
    nlohmann::json sampled = j;
    sampled["inputs"]["period"] = {{"lo", Hex(0.002)}, {"hi", Hex(0.002)}};
    REQUIRE(Mentions(CheckClosedLoopCertificate(sampled.dump()), "a sampled certificate"));
    REQUIRE(Mentions(CheckClosedLoopCertificate("{"), "not JSON"));
    // A field of the wrong type is a finding, not an exception.
    nlohmann::json typed = j;
    typed["obligations"][0]["name"] = 3;
    REQUIRE(Mentions(CheckClosedLoopCertificate(typed.dump()), "a field of the wrong type"));
    nlohmann::json massless = j;
    massless["inputs"]["model.X_udot"] = massless["inputs"]["model.m"];
    REQUIRE(Mentions(CheckClosedLoopCertificate(massless.dump()), "is not positive"));
  }
}

TEST_CASE(
    "Checker: its band function is the certifier's at points, with the inputs anywhere in their "
    "boxes, and its bound over a box holds the function at the box's points",
    "[proofs][checker][closed_loop]") {
  // The statement alone is read: an inconclusive file (one box) with a current and d~ will do.
  ClosedLoopInputs in = OneBand();
  in.current = 0.002;
  in.d_tilde = 0.003;
  in.max_boxes = 1;
  const std::string text = FormatCertificateJson(CertifyClosedLoop(in));
  const ClosedLoopMode& mode = in.modes[0];
  const double gamma = mode.rates[0];
  rc::prop("point and box", [&] {
    // A point near the band: each |z_i| up to 0.04 (sqrt(level[1]) = 0.032); r from z_5.
    std::array<double, 6> z{};
    for (double& x : z) x = *rc::gen::inRange(-1000, 1001) * 1e-3 * 0.04;
    std::array<double, 6> y = z;
    y[5] = mode.centre(5) + z[5] / mode.factor(5, 5);
    const std::array<double, 4> inputs{
        *rc::gen::inRange(-100, 101) * 2e-5, *rc::gen::inRange(-100, 101) * 2e-5,
        *rc::gen::inRange(-100, 101) * 3e-5, *rc::gen::inRange(-100, 101) * 3e-5};
    const double half = *rc::gen::inRange(1, 31) * 1e-4;
    const checker::ClosedLoopProbe p = checker::ProbeClosedLoopBand(text, 0, gamma, y, half);
    const double tol = 1e-12;
    const double nominal = ClosedLoopBandFunction(in, 0, gamma, y);
    const double moved = ClosedLoopBandFunction(in, 0, gamma, y, {}, inputs);
    RC_ASSERT(p.point_lo <= nominal + tol);
    RC_ASSERT(nominal - tol <= p.point_hi);
    RC_ASSERT(p.point_lo <= moved + tol);
    RC_ASSERT(moved - tol <= p.point_hi);
    if (std::isnan(p.box_upper)) return;  // the box straddles r = 0
    for (int k = 0; k < 16; ++k) {
      std::array<double, 6> q = y;
      for (double& x : q) x += *rc::gen::inRange(-100, 101) * 1e-2 * half;
      RC_ASSERT(ClosedLoopBandFunction(in, 0, gamma, q, {}, inputs) <= p.box_upper + tol);
    }
  });
}

TEST_CASE("Checker: a closed-loop certificate's dwell and entry at a switch check independently",
          "[proofs][checker][closed_loop]") {
  // Two copies of the straight's mode, one segment each: the switch's entry holds
  // (|I|_2 sqrt(0.0003) <= sqrt(0.001)) and so does the dwell (31 s of the 80 s).
  ClosedLoopInputs in = OneBand();
  in.modes.push_back(in.modes.front());
  in.segments = {{0, 80.0}, {1, 80.0}};
  const Certificate cert = CertifyClosedLoop(in);
  REQUIRE(cert.verdict() == Verdict::kPassed);
  REQUIRE(cert.trees.size() == 2);
  const std::string text = FormatCertificateJson(cert);
  const CheckResult ok = CheckClosedLoopCertificate(text, 2);
  INFO(Describe(ok));
  REQUIRE(ok.ok);
  const nlohmann::json j = nlohmann::json::parse(text);
  // A segment shorter than the entry time: the dwell fails.
  const CheckResult dwell =
      CheckClosedLoopCertificate(WithInput(j, "segment[0].duration", 20.0), 2);
  INFO(Describe(dwell));
  REQUIRE_FALSE(dwell.ok);
  REQUIRE(Mentions(dwell, "segment[0].dwell"));
  // The second mode's centre moved 0.02 along z_0: |U (centre_0 - centre_1)| = 0.02 is more than
  // sqrt(0.001) - sqrt(0.0003) = 0.0143, so the entry no longer holds.
  nlohmann::json moved = j;
  const double x0 = cert.inputs.at("mode[1].centre[0]").lo;
  const double u00 = cert.inputs.at("mode[1].U[0][0]").lo;
  moved = nlohmann::json::parse(WithInput(moved, "mode[1].centre[0]", x0 + 0.02 / u00));
  const CheckResult entry = CheckClosedLoopCertificate(moved.dump(), 2);
  INFO(Describe(entry));
  REQUIRE_FALSE(entry.ok);
  REQUIRE(Mentions(entry, "segment[0].entry"));
}

}  // namespace
}  // namespace shoal::proofs
