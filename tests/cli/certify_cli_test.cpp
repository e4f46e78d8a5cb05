// `shoal certify` and `shoal recheck`: exit codes and files.
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <catch2/catch.hpp>

#include "tests/common/shoal_cli.h"

#include "tests/common/files.h"

namespace {

namespace fs = std::filesystem;

using shoal::testing::RunShoal;

using shoal::testing::ReadText;

TEST_CASE("CertifyCli: certify passes, writes a file that recheck accepts, and an edit is rejected",
          "[cli][proofs]") {
  const shoal::testing::TempDir tmp(
      "shoal_certify_cli_test");  // per process: concurrent runs do not collide
  const fs::path& dir = tmp.path();
  const fs::path cert = dir / "cert.json";
  REQUIRE(
      RunShoal("certify S1 --u-tilde 0.05 --v 0.02 --d-tilde 0.02 --out '" + cert.string() + "'",
               dir / "a.log") == 0);
  REQUIRE(ReadText(dir / "a.log").find("verdict: passed") != std::string::npos);
  REQUIRE(RunShoal("recheck '" + cert.string() + "'", dir / "b.log") == 0);
  // recheck also runs the independent checker on the search's leaves (proofs/checker).
  REQUIRE(ReadText(dir / "b.log").find("independent check (MPFI") != std::string::npos);
  REQUIRE(ReadText(dir / "b.log").find("leaves cover the claimed region") != std::string::npos);
  // Edit the stored bound on v (a claim of the file) and its decimal rendering consistently:
  // the file parses, but the recomputed obligations differ.
  std::string text = ReadText(cert);
  const std::size_t block = text.find("\"bound.v\": {");
  REQUIRE(block != std::string::npos);
  const std::size_t close = text.find('}', block);
  std::string edited_block = text.substr(block, close - block);
  char old_decimal[64], new_decimal[64];
  const double bumped = std::nextafter(0.02, 1.0);
  std::snprintf(old_decimal, sizeof(old_decimal), "[%.17g, %.17g]", 0.02, 0.02);
  std::snprintf(new_decimal, sizeof(new_decimal), "[%.17g, %.17g]", bumped, bumped);
  for (const auto& [from, to] :
       {std::pair<std::string, std::string>{"0x1.47ae147ae147bp-6", "0x1.47ae147ae147cp-6"},
        {old_decimal, new_decimal}}) {
    for (std::size_t at = edited_block.find(from); at != std::string::npos;
         at = edited_block.find(from, at + 1)) {
      edited_block.replace(at, from.size(), to);
    }
  }
  REQUIRE(edited_block != text.substr(block, close - block));
  text.replace(block, close - block, edited_block);
  std::ofstream(dir / "edited.json") << text;
  REQUIRE(RunShoal("recheck '" + (dir / "edited.json").string() + "'", dir / "c.log") == 1);
  REQUIRE(ReadText(dir / "c.log").find("REJECTED") != std::string::npos);
  // Garbage is a clear error (exit 2), not a crash.
  std::ofstream(dir / "garbage.json") << "{\"shoal_certificate\": 1, \"proposition\": ";
  REQUIRE(RunShoal("recheck '" + (dir / "garbage.json").string() + "'", dir / "d.log") == 2);
  REQUIRE(ReadText(dir / "d.log").find("not valid JSON") != std::string::npos);
  REQUIRE(RunShoal("recheck '" + (dir / "missing.json").string() + "'", dir / "e.log") == 2);
}

TEST_CASE(
    "CertifyCli: a certificate names the scenario it was made from, and recheck --scenario checks "
    "it",
    "[cli][proofs]") {
  const shoal::testing::TempDir tmp("shoal_certify_binding");
  const fs::path& dir = tmp.path();
  const fs::path cert = dir / "cert.json";
  REQUIRE(
      RunShoal("certify S1 --u-tilde 0.05 --v 0.02 --d-tilde 0.02 --out '" + cert.string() + "'",
               dir / "a.log") == 0);
  REQUIRE(ReadText(cert).find("\"scenario_sha256\": \"") != std::string::npos);
  REQUIRE(RunShoal("recheck '" + cert.string() + "' --scenario S1", dir / "b.log") == 0);
  REQUIRE(ReadText(dir / "b.log").find("made from tt-lawnmower (SHA-256 ") != std::string::npos);
  // One field of the scenario changed: not the scenario the certificate was made from.
  REQUIRE(
      RunShoal("recheck '" + cert.string() + "' --scenario S1 --set 'vehicles[0].controller.n=4'",
               dir / "c.log") == 1);
  REQUIRE(ReadText(dir / "c.log").find("REJECTED, made from another scenario") !=
          std::string::npos);
  REQUIRE(RunShoal("recheck '" + cert.string() + "' --scenario S2", dir / "d.log") == 1);
  // --set without --scenario is bad input.
  REQUIRE(RunShoal("recheck '" + cert.string() + "' --set 'dt=0.02'", dir / "e.log") == 2);
  REQUIRE(ReadText(dir / "e.log").find("--set") != std::string::npos);
}

TEST_CASE("CertifyCli: bounds outside (4.16) make certify exit 1 with a failed obligation",
          "[cli][proofs]") {
  const shoal::testing::TempDir tmp("shoal_certify_cli_fail");
  const fs::path& dir = tmp.path();
  REQUIRE(RunShoal("certify S1 --u-tilde 0 --v 0.3 --d-tilde 0 --out '" +
                       (dir / "c.json").string() + "'",
                   dir / "a.log") == 1);
  const std::string log = ReadText(dir / "a.log");
  REQUIRE(log.find("failed       input_restriction_4_16") != std::string::npos);
  REQUIRE(log.find("verdict: failed") != std::string::npos);
  REQUIRE(RunShoal("certify S1 --theta 1.5 --out '" + (dir / "d.json").string() + "'",
                   dir / "b.log") == 2);
  REQUIRE(ReadText(dir / "b.log").find("prop42.theta = [1.5, 1.5]: must lie inside (0, 1)") !=
          std::string::npos);
  REQUIRE(RunShoal("certify S1 --from nan --out '" + (dir / "e.json").string() + "'",
                   dir / "c.log") == 2);
  REQUIRE(ReadText(dir / "c.log").find("--from = nan: must be finite and >= 0") !=
          std::string::npos);
  REQUIRE(RunShoal("certify S1 --from 400 --out '" + (dir / "f.json").string() + "'",
                   dir / "d.log") == 2);
  REQUIRE_FALSE(fs::exists(dir / "f.json"));
}

TEST_CASE(
    "CertifyCli: --prop 4.6 on S1 reports the certified failure of (4.29), and the file rechecks",
    "[cli][proofs][prop46]") {
  const shoal::testing::TempDir tmp("shoal_certify_cli_prop46");
  const fs::path& dir = tmp.path();
  const fs::path cert = dir / "c46.json";
  REQUIRE(RunShoal("certify S1 --prop 4.6 --out '" + cert.string() + "'", dir / "a.log") == 1);
  const std::string log = ReadText(dir / "a.log");
  REQUIRE(log.find("lyapunov_decrease_on_shell_bnb") != std::string::npos);
  REQUIRE(log.find("V_dot >= ") != std::string::npos);
  REQUIRE(log.find("thesis_style.nu_tilde_radius") != std::string::npos);
  REQUIRE(ReadText(cert).find("\"bound.d_hat\"") != std::string::npos);
  // The stored failure is itself re-checkable: recheck agrees (exit 1: the verdict is failed).
  REQUIRE(RunShoal("recheck '" + cert.string() + "'", dir / "b.log") == 1);
  REQUIRE(ReadText(dir / "b.log").find("every obligation and conclusion rechecks") !=
          std::string::npos);
  // Station keeping with delta = -0.5 and K = I passes at the level given.
  REQUIRE(RunShoal("certify S1 --prop 4.6 --set 'vehicles[0].controller.delta=-0.5' --set "
                   "'vehicles[0].controller.K=[[1,0],[0,1]]' "
                   "--d-hat 0 --d-hat-dot 0 --level 0.05 --out '" +
                       (dir / "sk.json").string() + "'",
                   dir / "c.log") == 0);
  REQUIRE(ReadText(dir / "c.log").find("conclusion bound.e_prime in [0, 0.316228]") !=
          std::string::npos);
  // Bad options are exit 2 with the field named.
  REQUIRE(RunShoal("certify S1 --prop 4.7", dir / "d.log") == 2);
  REQUIRE(RunShoal("certify S1 --prop 4.6 --level -1 --out '" + (dir / "e.json").string() + "'",
                   dir / "e.log") == 2);
  REQUIRE(ReadText(dir / "e.log").find("prop46.level") != std::string::npos);
}

TEST_CASE(
    "CertifyCli: --prop closed-loop on a small budget is inconclusive, concludes nothing, and the "
    "file rechecks",
    "[cli][proofs][closed_loop]") {
  const shoal::testing::TempDir tmp("shoal_certify_cli_closed_loop");
  const fs::path& dir = tmp.path();
  const fs::path cert = dir / "cl.json";
  // 30 boxes a band: every band inconclusive (the whole S1 certificate takes minutes,
  // proofs/closed-loop.md).
  REQUIRE(RunShoal("certify S1 --prop closed-loop --max-boxes 30 --out '" + cert.string() + "'",
                   dir / "a.log") == 1);
  const std::string log = ReadText(dir / "a.log");
  INFO(log);
  REQUIRE(log.find("mode[0].band[0].decrease_bnb") != std::string::npos);
  REQUIRE(log.find("segment[0].entry") != std::string::npos);
  const std::string file = ReadText(cert);
  REQUIRE(file.find("\"proposition\": \"closed-loop\"") != std::string::npos);
  REQUIRE(file.find("\"bound.e_prime\"") == std::string::npos);  // nothing concluded
  REQUIRE(RunShoal("recheck '" + cert.string() + "'", dir / "b.log") == 1);
  REQUIRE(ReadText(dir / "b.log").find("every obligation and conclusion rechecks") !=
          std::string::npos);
  // A follower or a d estimate of zero is refused with the field named, exit 2.
  REQUIRE(RunShoal("certify S2 --prop closed-loop --vehicle follower1", dir / "c.log") == 2);
  REQUIRE(ReadText(dir / "c.log").find("role") != std::string::npos);
  REQUIRE(RunShoal("certify S1 --prop closed-loop --set 'vehicles[0].controller.disturbance=zero'",
                   dir / "d.log") == 2);
  REQUIRE(ReadText(dir / "d.log").find("vehicles[0].controller.disturbance") != std::string::npos);
}

TEST_CASE(
    "CertifyCli: --prop sampled at --rate on a small budget is inconclusive, and the file rechecks "
    "with its period",
    "[cli][proofs][sampled]") {
  const shoal::testing::TempDir tmp("shoal_certify_cli_sampled");
  const fs::path& dir = tmp.path();
  const fs::path cert = dir / "s.json";
  REQUIRE(
      RunShoal("certify S1 --prop sampled --rate 500 --max-boxes 30 --out '" + cert.string() + "'",
               dir / "a.log") == 1);
  const std::string log = ReadText(dir / "a.log");
  INFO(log);
  REQUIRE(log.find("passed       hold.command_rate") != std::string::npos);
  REQUIRE(log.find("passed       hold.state_rate") != std::string::npos);
  const std::string file = ReadText(cert);
  REQUIRE(file.find("\"proposition\": \"sampled\"") != std::string::npos);
  REQUIRE(file.find("\"period\"") != std::string::npos);
  REQUIRE(RunShoal("recheck '" + cert.string() + "'", dir / "b.log") == 1);
  REQUIRE(ReadText(dir / "b.log").find("every obligation and conclusion rechecks") !=
          std::string::npos);
  // The rate is the vehicle's unless given; S1's is 0 (continuous): refused by name.
  REQUIRE(RunShoal("certify S1 --prop sampled --out '" + (dir / "c.json").string() + "'",
                   dir / "c.log") == 2);
  REQUIRE(ReadText(dir / "c.log").find("controller.rate") != std::string::npos);
  REQUIRE(RunShoal("certify S1 --prop sampled --set 'vehicles[0].controller.rate=10' --set "
                   "'vehicles[0].controller.inner_rate=100' --out '" +
                       (dir / "d.json").string() + "'",
                   dir / "d.log") == 2);
  REQUIRE(ReadText(dir / "d.log").find("inner_rate") != std::string::npos);
}

TEST_CASE(
    "CertifyCli: --prop sampled on S4's heading/surge leader fails at the switches with a "
    "certified point, and rechecks",
    "[cli][proofs][sampled_heading]") {
  const shoal::testing::TempDir tmp("shoal_certify_cli_heading");
  const fs::path& dir = tmp.path();
  const fs::path cert = dir / "h.json";
  REQUIRE(RunShoal("certify S4 --prop sampled --out '" + cert.string() + "'", dir / "a.log") == 1);
  const std::string log = ReadText(dir / "a.log");
  INFO(log);
  REQUIRE(log.find("Prop. sampled-heading-surge") != std::string::npos);
  REQUIRE(log.find("passed       mode[0].contraction") != std::string::npos);
  REQUIRE(log.find("failed       segment[0].entry") != std::string::npos);
  REQUIRE(log.find("certified point") != std::string::npos);
  REQUIRE(ReadText(cert).find("\"proposition\": \"sampled-heading-surge\"") != std::string::npos);
  REQUIRE(RunShoal("recheck '" + cert.string() + "'", dir / "b.log") == 1);
  REQUIRE(ReadText(dir / "b.log").find("every obligation and conclusion rechecks") !=
          std::string::npos);
  // One straight: no switch, passed (exit 0); --max-period is for (4.11) only (exit 2).
  REQUIRE(RunShoal("certify S4 --prop sampled --set 'mission.segments=[{line: 75}]'",
                   dir / "c.log") == 0);
  REQUIRE(ReadText(dir / "c.log").find("verdict: passed, proved") != std::string::npos);
  REQUIRE(RunShoal("certify S4 --prop sampled --max-period", dir / "d.log") == 2);
  REQUIRE(ReadText(dir / "d.log").find("--max-period") != std::string::npos);
}

TEST_CASE(
    "CertifyCli: --all certifies every vehicle of S2, the followers' observers (5.27) included",
    "[cli][proofs][observer_cert]") {
  const shoal::testing::TempDir tmp("shoal_certify_cli_all");
  const fs::path& dir = tmp.path();
  // Every bound measured: W is the largest |w(t)| of (4.12) along the run (bound.w), and every
  // vehicle passes. (With the component bounds, |Gamma| u_tilde + v + d_tilde, the followers'
  // yaw-rate spikes at the leader's segment changes would break (4.16).)
  REQUIRE(RunShoal("certify S2 --all --out '" + (dir / "certs").string() + "'", dir / "a.log") ==
          0);
  const std::string log = ReadText(dir / "a.log");
  for (const char* file :
       {"leader-4.2.json", "follower1-4.2.json", "follower1-5.27.json", "follower2-5.27.json"}) {
    INFO(file);
    REQUIRE(fs::exists(dir / "certs" / file));
    REQUIRE(RunShoal("recheck '" + (dir / "certs" / file).string() + "'", dir / "r.log") == 0);
  }
  REQUIRE(ReadText(dir / "certs" / "follower1-4.2.json").find("max |w(t)| of (4.12)") !=
          std::string::npos);
  // A bound given on the command line keeps the component form: the yaw-rate spikes then fail
  // (4.16).
  REQUIRE(RunShoal("certify S2 --vehicle follower1 --d-tilde 0.04 --out '" +
                       (dir / "f.json").string() + "'",
                   dir / "f.log") == 1);
  REQUIRE(ReadText(dir / "f.log").find("failed       input_restriction_4_16") != std::string::npos);
  REQUIRE(log.find("[follower1] Prop. 5.27") != std::string::npos);
  REQUIRE(ReadText(dir / "certs" / "follower1-5.27.json").find("max |d - d_hat|") ==
          std::string::npos);
  REQUIRE(ReadText(dir / "certs" / "follower1-4.2.json").find("max |d - d_hat|") !=
          std::string::npos);
  // One observer certificate with an assumed bound; a leader has no observer.
  REQUIRE(RunShoal("certify S2 --prop 5.27 --vehicle follower1 --v 0.05 --out '" +
                       (dir / "o.json").string() + "'",
                   dir / "b.log") == 0);
  const std::string observer = ReadText(dir / "o.json");
  REQUIRE(observer.find("\"source\": \"assumed\",\n      \"detail\": \"given with --v\"") !=
          std::string::npos);
  REQUIRE(observer.find("\"standing\": \"conditional\"") != std::string::npos);
  REQUIRE(ReadText(dir / "b.log").find("conditional: rests on bound.v (assumed)") !=
          std::string::npos);
  REQUIRE(
      RunShoal("certify S2 --prop 5.27 --vehicle leader --out '" + (dir / "l.json").string() + "'",
               dir / "c.log") == 2);
  REQUIRE(ReadText(dir / "c.log").find("has no observer") != std::string::npos);
  REQUIRE(RunShoal("certify S2 --all --vehicle nobody --out '" + (dir / "n").string() + "'",
                   dir / "d.log") == 2);
}

}  // namespace
