// `shoal tune`: outputs, the recheck of its certificate, replay of the tuned scenario, bad input.
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include <catch2/catch.hpp>

#include "tests/common/shoal_cli.h"

#include "tests/common/files.h"

namespace {

namespace fs = std::filesystem;

using shoal::testing::RunShoal;

TEST_CASE(
    "TuneCli: tune writes certified gains whose certificate rechecks and whose scenario replays",
    "[tune][cli]") {
  const shoal::testing::TempDir tmp("shoal_tune_cli");
  const fs::path dir = tmp.path() / "tune";
  REQUIRE(
      RunShoal("tune S1 --k 0.6,0.604 --n 4.98,5.02 --delta=-0.0201,-0.0199 --u-tilde 0.2 --v 0.03 "
               "--divisions 1 --refinements 1 --out '" +
                   dir.string() + "'",
               tmp.path() / "a.log") == 0);
  const std::string log = shoal::testing::ReadText(tmp.path() / "a.log");
  REQUIRE(log.find("tuned: k = 0.603") != std::string::npos);
  REQUIRE(RunShoal("recheck '" + (dir / "certificate.json").string() + "'", tmp.path() / "b.log") ==
          0);
  // The tuned certificate binds the scenario it was tuned on.
  REQUIRE(RunShoal("recheck '" + (dir / "certificate.json").string() + "' --scenario S1",
                   tmp.path() / "b1.log") == 0);
  REQUIRE(RunShoal("recheck '" + (dir / "certificate.json").string() + "' --scenario S2",
                   tmp.path() / "b2.log") == 1);
  REQUIRE(shoal::testing::ReadText(tmp.path() / "b2.log").find("made from another scenario") !=
          std::string::npos);
  REQUIRE(shoal::testing::ReadText(dir / "tune.json").find("\"bounds_hold_in_simulation\": true") !=
          std::string::npos);
  REQUIRE(RunShoal("simulate '" + (dir / "tuned-scenario.yaml").string() + "' --out '" +
                       (tmp.path() / "sim").string() + "'",
                   tmp.path() / "c.log") == 0);
  // Assumed bounds that the tuned gains break in simulation: reported, exit 1.
  // (The measured |Gamma u~| / |Gamma| of S1 is about 0.004.)
  REQUIRE(
      RunShoal(
          "tune S1 --k 0.6,0.604 --n 4.98,5.02 --delta=-0.0201,-0.0199 --u-tilde 0.001 --v 0.02 "
          "--divisions 1 --refinements 0 --out '" +
              (tmp.path() / "t2").string() + "'",
          tmp.path() / "d.log") == 1);
  REQUIRE(shoal::testing::ReadText(tmp.path() / "d.log").find("exceeds the assumed bounds") !=
          std::string::npos);
  // Bad bounds: exit 2, the field named.
  REQUIRE(RunShoal("tune S1 --k 0.6 --out '" + (tmp.path() / "t3").string() + "'",
                   tmp.path() / "e.log") == 2);
  REQUIRE(shoal::testing::ReadText(tmp.path() / "e.log").find("--k = 0.6: must be LO,HI") !=
          std::string::npos);
  REQUIRE(RunShoal("tune S1 --delta=-0.1,0.1 --out '" + (tmp.path() / "t4").string() + "'",
                   tmp.path() / "f.log") == 2);
  REQUIRE(shoal::testing::ReadText(tmp.path() / "f.log").find("tune.delta") != std::string::npos);
  REQUIRE(RunShoal("tune S1 --objective fastest --out '" + (tmp.path() / "t5").string() + "'",
                   tmp.path() / "g.log") == 2);
  REQUIRE(shoal::testing::ReadText(tmp.path() / "g.log")
              .find("--objective = fastest: must be bound, tracking") != std::string::npos);
  // Options of a mode that is not on are refused, not silently ignored.
  REQUIRE(RunShoal("tune S1 --weights 1 0 0 --out '" + (tmp.path() / "t6").string() + "'",
                   tmp.path() / "h.log") == 2);
  REQUIRE(shoal::testing::ReadText(tmp.path() / "h.log")
              .find("--weights = 1,0,0: only with --objective mix") != std::string::npos);
  REQUIRE(RunShoal("tune S1 --max-tau-u 50 --out '" + (tmp.path() / "t7").string() + "'",
                   tmp.path() / "i.log") == 2);
  REQUIRE(shoal::testing::ReadText(tmp.path() / "i.log")
              .find("--max-tau-u = 50: limits the inner-loop stage") != std::string::npos);
}

TEST_CASE("TuneCli: the effort objective and an actuator limit choose among the certified boxes",
          "[tune][cli]") {
  const shoal::testing::TempDir tmp("shoal_tune_objective");
  const std::string box =
      "tune S1 --k 0.56,0.6 --n 4.98,5.02 --delta=-0.0201,-0.0199 --u-tilde 0.2 --v 0.03 "
      "--divisions 2 --refinements 0 --threads 2 ";
  REQUIRE(RunShoal(box + "--objective effort --out '" + (tmp.path() / "effort").string() + "'",
                   tmp.path() / "a.log") == 0);
  const std::string effort = shoal::testing::ReadText(tmp.path() / "effort" / "tune.json");
  REQUIRE(effort.find("\"name\": \"effort\"") != std::string::npos);
  REQUIRE(effort.find("\"simulated\": {") !=
          std::string::npos);  // every certified box was simulated
  REQUIRE(shoal::testing::ReadText(tmp.path() / "a.log").find("tuned: k = 0.57,") !=
          std::string::npos);  // the softer half
  // A limit on |r_d| below what every box's centre commands: certified boxes, none chosen, exit 1.
  REQUIRE(RunShoal(box + "--max-r-d 0.01 --out '" + (tmp.path() / "limited").string() + "'",
                   tmp.path() / "b.log") == 1);
  REQUIRE(shoal::testing::ReadText(tmp.path() / "b.log").find("within the actuator limits") !=
          std::string::npos);
  const std::string limited = shoal::testing::ReadText(tmp.path() / "limited" / "tune.json");
  REQUIRE(limited.find("\"within_limits\": false") != std::string::npos);
  REQUIRE(limited.find("\"chosen\": null") != std::string::npos);
}

TEST_CASE("TuneCli: the geometry constraints (certified separation margin, acoustic reach) on S3",
          "[tune][cli]") {
  // S3's leader: its box's centre gives a certified separation margin of about 1.19 m for the
  // formation (the balls from the input-bound policy's measured |w|, docs/input-bounds.md) and
  // v1 at 12 m from the GCV at the start.
  const shoal::testing::TempDir tmp("shoal_tune_geometry");
  const std::string box =
      "tune S3 --k 0.6,0.604 --n 4.98,5.02 --delta=-0.0201,-0.0199 --divisions 1 --refinements 0 ";
  REQUIRE(RunShoal(box + "--safety-radius 0.1 --acoustic-range 50 --out '" +
                       (tmp.path() / "ok").string() + "'",
                   tmp.path() / "a.log") == 0);
  const std::string ok = shoal::testing::ReadText(tmp.path() / "ok" / "tune.json");
  REQUIRE(ok.find("\"separation_margin\": 1.19") != std::string::npos);
  REQUIRE(ok.find("\"acoustic_violations\": 0") != std::string::npos);
  // A safety radius above the certified margin: nothing chosen.
  REQUIRE(RunShoal(box + "--safety-radius 1.2 --out '" + (tmp.path() / "close").string() + "'",
                   tmp.path() / "b.log") == 1);
  REQUIRE(shoal::testing::ReadText(tmp.path() / "b.log").find("geometry constraints") !=
          std::string::npos);
  // An acoustic range the formation leaves.
  REQUIRE(RunShoal(box + "--acoustic-range 9 --out '" + (tmp.path() / "far").string() + "'",
                   tmp.path() / "c.log") == 1);
  REQUIRE(
      shoal::testing::ReadText(tmp.path() / "far" / "tune.json").find("\"within_limits\": false") !=
      std::string::npos);
  // Bad constraints name the field.
  REQUIRE(RunShoal(box + "--safety-radius -1 --out '" + (tmp.path() / "bad").string() + "'",
                   tmp.path() / "d.log") == 2);
  REQUIRE(shoal::testing::ReadText(tmp.path() / "d.log")
              .find("--safety-radius = -1: must be finite and >= 0") != std::string::npos);
}

TEST_CASE(
    "TuneCli: the inner-loop and observer stages choose gains and poles before the certified "
    "search",
    "[tune][cli]") {
  const shoal::testing::TempDir tmp("shoal_tune_stages");
  const std::string box =
      "--k 0.6,0.604 --n 4.98,5.02 --delta=-0.0201,-0.0199 --divisions 1 --refinements 0 --threads "
      "2 ";
  // Inner loop on S1: a stiffer k_r leaves a smaller inner-loop error (the certificate's u_tilde).
  REQUIRE(RunShoal("tune S1 " + box + "--k-r 5,20 --inner-divisions 2 --out '" +
                       (tmp.path() / "inner").string() + "'",
                   tmp.path() / "a.log") == 0);
  REQUIRE(shoal::testing::ReadText(tmp.path() / "a.log")
              .find("inner-loop stage: 2 points, chosen k_r = 20") != std::string::npos);
  REQUIRE(shoal::testing::ReadText(tmp.path() / "inner" / "tuned-scenario.yaml").find("k_r: 20") !=
          std::string::npos);
  // A torque limit the stiff gain breaks (its peak |tau_r| is about 3.3 N m, the soft one's 2.3):
  // the soft gain is chosen, and its larger inner-loop error still leaves the box certified (the
  // measured |w| of (4.12) weighs the yaw-rate error by |delta|).
  REQUIRE(RunShoal("tune S1 " + box + "--k-r 5,20 --inner-divisions 2 --max-tau-r 3 --out '" +
                       (tmp.path() / "limited").string() + "'",
                   tmp.path() / "b.log") == 0);
  REQUIRE(shoal::testing::ReadText(tmp.path() / "b.log").find("chosen k_r = 5") !=
          std::string::npos);
  REQUIRE(
      shoal::testing::ReadText(tmp.path() / "limited" / "tune.json").find("exceeds its limit") !=
      std::string::npos);
  // Observer poles of S2's follower: chosen by its measured estimate error |d - d_hat| (the
  // input-bound policy's d~: the observer's current error and the generator's pd_dot error) among
  // those whose observer certificate passes; that error (x 1.2) is the certificate's d_tilde.
  REQUIRE(RunShoal("tune S2 --vehicle follower1 " + box +
                       "--observer-w1 0.4,1.0 --observer-divisions 2 --u-tilde 0.1 "
                       "--v 0.03 --out '" +
                       (tmp.path() / "observer").string() + "'",
                   tmp.path() / "c.log") != 2);
  REQUIRE(shoal::testing::ReadText(tmp.path() / "c.log")
              .find("observer stage: 2 points, chosen damping = 0.7 w1 = 1 ") != std::string::npos);
  REQUIRE(shoal::testing::ReadText(tmp.path() / "observer" / "certificate.json")
              .find("the stages' choices") != std::string::npos);
  REQUIRE(
      shoal::testing::ReadText(tmp.path() / "observer" / "tuned-scenario.yaml").find("w1: 1,") !=
      std::string::npos);
  // Limits no grid point meets: nothing chosen, the stages written, exit 1.
  REQUIRE(RunShoal("tune S1 " + box + "--k-r 5,20 --inner-divisions 2 --max-tau-r 1 --out '" +
                       (tmp.path() / "none").string() + "'",
                   tmp.path() / "e.log") == 1);
  REQUIRE(shoal::testing::ReadText(tmp.path() / "e.log").find("no inner-loop gains of the grid") !=
          std::string::npos);
  REQUIRE(shoal::testing::ReadText(tmp.path() / "none" / "tune.json").find("\"chosen\": null") !=
          std::string::npos);
  // A leader has no observer to tune.
  REQUIRE(RunShoal("tune S1 --observer-w1 0.4,1.0 --out '" + (tmp.path() / "bad").string() + "'",
                   tmp.path() / "d.log") == 2);
  REQUIRE(
      shoal::testing::ReadText(tmp.path() / "d.log").find("needs a relative-position follower") !=
      std::string::npos);
}

TEST_CASE(
    "TuneCli: the worst-case constraint holds for covered estimate errors and fails past the "
    "assumed bounds",
    "[tune][cli]") {
  const shoal::testing::TempDir tmp("shoal_tune_worst");
  const std::string box =
      "tune S1 --k 0.6,0.604 --n 4.98,5.02 --delta=-0.0201,-0.0199 --divisions 1 --refinements 0 "
      "--worst-case-iterations 15 ";
  // Assumed d_tilde = 0.02 m/s and a search within it: the worst |e'| (about 0.31 m) stays far
  // under the tuned certificate's bound (about 6.4 m), and the sandwich has no counterexample.
  REQUIRE(RunShoal(box + "--u-tilde 0.2 --v 0.03 --d-tilde 0.02 --out '" +
                       (tmp.path() / "ok").string() + "'",
                   tmp.path() / "a.log") == 0);
  const std::string ok = shoal::testing::ReadText(tmp.path() / "ok" / "tune.json");
  REQUIRE(ok.find("\"stays_under_tuned_bound\": true") != std::string::npos);
  REQUIRE(ok.find("\"counterexample\": false") != std::string::npos);
  // Bounds assumed for an exact d estimate, searched with an error of 0.2 m/s: the worst |e'|
  // (about 1.9 m) leaves the tuned bound (about 1.3 m): the constraint fails, exit 1.
  REQUIRE(RunShoal(box + "--u-tilde 0.05 --v 0.02 --d-tilde 0 --worst-case-bound 0.2 --out '" +
                       (tmp.path() / "past").string() + "'",
                   tmp.path() / "b.log") == 1);
  REQUIRE(shoal::testing::ReadText(tmp.path() / "b.log")
              .find("the worst case leaves the tuned certificate's bound") != std::string::npos);
  REQUIRE(shoal::testing::ReadText(tmp.path() / "past" / "tune.json")
              .find("\"stays_under_tuned_bound\": false") != std::string::npos);
  // Repeatable: the same command writes the same tune.json.
  REQUIRE(RunShoal(box + "--u-tilde 0.2 --v 0.03 --d-tilde 0.02 --threads 2 --out '" +
                       (tmp.path() / "again").string() + "'",
                   tmp.path() / "d.log") == 0);
  REQUIRE(shoal::testing::ReadText(tmp.path() / "again" / "tune.json") == ok);
  // A ranges follower is not in the worst-case search: said before the search.
  REQUIRE(RunShoal("tune S3 --vehicle v4 --d-tilde 0.05 --worst-case-iterations 5 --out '" +
                       (tmp.path() / "bad").string() + "'",
                   tmp.path() / "c.log") == 2);
  REQUIRE(shoal::testing::ReadText(tmp.path() / "c.log").find("worst_case.vehicle") !=
          std::string::npos);
}

}  // namespace

namespace {

// --rate (issue 16, part 5): the sampled-data certificate of the chosen box's centre gains.
TEST_CASE(
    "TuneCli: --rate refuses every box whose sampled certificate does not pass, and vehicles the "
    "certificate does not cover",
    "[tune][cli][sampled]") {
  const shoal::testing::TempDir tmp("shoal_tune_rate");
  const fs::path dir = tmp.path() / "tune";
  // A budget of 20 boxes a band leaves every band inconclusive, and with k near 0.6 the arcs'
  // entry time is longer than the arcs (segment[1].dwell fails, whatever the budget): no box is
  // chosen.
  REQUIRE(RunShoal("tune S1 --k 0.6,0.604 --n 4.98,5.02 --delta=-0.0201,-0.0199 --u-tilde 0.2 "
                   "--v 0.03 --divisions 1 --refinements 1 --rate 500 --rate-max-boxes 20 "
                   "--rate-tries 2 --out '" +
                       dir.string() + "'",
                   tmp.path() / "a.log") == 1);
  const std::string log = shoal::testing::ReadText(tmp.path() / "a.log");
  INFO(log);
  REQUIRE(log.find("no certified box's centre gains passed the sampled certificate at 500 Hz (2 "
                   "tried") != std::string::npos);
  REQUIRE(log.find("sampled certificate failed (segment[1].dwell: failed; 14 obligation(s) not "
                   "passed)") != std::string::npos);
  const std::string json = shoal::testing::ReadText(dir / "tune.json");
  REQUIRE(json.find("\"rate_hz\": 500") != std::string::npos);
  REQUIRE(json.find("\"accepted\": false") != std::string::npos);
  REQUIRE(json.find("\"chosen\": null") != std::string::npos);
  REQUIRE_FALSE(fs::exists(dir / "tuned-scenario.yaml"));
  REQUIRE_FALSE(fs::exists(dir / "sampled-certificate.json"));
  // Refused before the search: a rate that is not one, a follower (the closed-loop certificate is a
  // mission leader's), a budget out of range.
  for (const auto& [args, needle] :
       {std::pair<std::string, std::string>{"tune S1 --rate 0",
                                            "--rate = 0: must be finite and > 0"},
        {"tune S2 --vehicle follower1 --rate 10",
         "--rate = 10: needs a vehicle the sampled certificate covers"},
        {"tune S1 --rate nan", "--rate = nan: must be finite and > 0"},
        {"tune S1 --set 'vehicles[0].controller.rate=100' --rate 500",
         "--rate = 500: must be the vehicle's own controller.rate (100 Hz)"},
        {"tune S1 --rate 10 --rate-tries 0", "--rate-tries = 0: must be in [1, 100]"},
        {"tune S1 --rate 10 --rate-max-boxes 0", "--rate-max-boxes = 0: must be in [1, 1e9]"}}) {
    INFO(args);
    REQUIRE(RunShoal(args + " --out '" + (tmp.path() / "bad").string() + "'",
                     tmp.path() / "bad.log") == 2);
    REQUIRE(shoal::testing::ReadText(tmp.path() / "bad.log").find(needle) != std::string::npos);
  }
}

// A box whose sampled certificate passes (one straight, so one mode: about a minute on 2 threads).
TEST_CASE(
    "TuneCli: --rate chooses a box whose centre gains pass the sampled certificate, bound to the "
    "tuned scenario",
    "[tune][cli][sampled][.slow]") {
  const shoal::testing::TempDir tmp("shoal_tune_rate_pass");
  const fs::path dir = tmp.path() / "tune";
  REQUIRE(RunShoal("tune S1 --set 'mission.segments=[{line: 75}]' --k 0.6,0.604 --n 4.98,5.02 "
                   "--delta=-0.0201,-0.0199 --u-tilde 0.2 --v 0.03 --divisions 1 --refinements 0 "
                   "--rate 1000 --threads 2 --out '" +
                       dir.string() + "'",
                   tmp.path() / "a.log") == 0);
  INFO(shoal::testing::ReadText(tmp.path() / "a.log"));
  REQUIRE(shoal::testing::ReadText(tmp.path() / "a.log")
              .find("the tuned gains' sampled certificate at 1000 Hz passed (proved)") !=
          std::string::npos);
  REQUIRE(RunShoal("recheck '" + (dir / "sampled-certificate.json").string() + "' --scenario '" +
                       (dir / "tuned-scenario.yaml").string() + "'",
                   tmp.path() / "b.log") == 0);
  REQUIRE(shoal::testing::ReadText(dir / "sampled-certificate.json").find("\"rate_hz\"") !=
          std::string::npos);
  REQUIRE(RunShoal("recheck '" + (dir / "sampled-certificate.json").string() + "' --scenario S1",
                   tmp.path() / "c.log") == 1);
}

}  // namespace
