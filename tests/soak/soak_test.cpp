// The fault-injection soak of issue 9 (checks/soak/soak.h, docs/soak.md).
#include <sys/wait.h>

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "checks/soak/soak.h"
#include "core/comms/random.h"
#include "core/common/validate.h"
#include "core/sim/simulation.h"
#include "tests/common/files.h"

namespace shoal::soak {
namespace {

const LevelResult& Find(const SoakReport& r, const std::string& formation, FaultKind kind,
                        double level) {
  for (const LevelResult& l : r.levels) {
    if (l.formation == formation && l.fault.kind == kind && std::abs(l.fault.level - level) < 1e-12)
      return l;
  }
  FAIL("no level " << formation << " " << ToString(kind) << " " << level);
  throw std::logic_error("unreachable");
}

SoakOptions Short() {
  SoakOptions o = ShortSoakOptions();
  o.threads = 2;
  return o;
}

TEST_CASE(
    "Soak: the short soak on S4 meets the 2 m bound under 20% loss and 5% outliers, and recovers "
    "after a "
    "60 s dropout, never a NaN or a divergence",
    "[soak]") {
  const SoakReport r = RunSoak(Short());
  REQUIRE(r.levels.size() == 1 + ShortSoakOptions().faults.size());
  for (const LevelResult& l : r.levels) {
    INFO(l.formation << " " << ToString(l.fault.kind) << " " << l.fault.level);
    REQUIRE_FALSE(l.nan);
    REQUIRE_FALSE(l.diverged);
    for (const RunMetrics& run : l.runs) {
      REQUIRE(run.invalid_commands == 0);
      REQUIRE(std::isfinite(run.peak_e));
    }
  }
  const double cycle = MakeSoakFormation("S4").scenario.realism.acoustic.cycle;
  for (const auto& [kind, level] : {std::pair{FaultKind::kLoss, 0.2},
                                    {FaultKind::kOutliers, 0.05},
                                    {FaultKind::kCombined, 60.0},
                                    {FaultKind::kBaseline, 0.0}}) {
    const LevelResult& l = Find(r, "S4", kind, level);
    INFO(ToString(kind) << " " << level << ": peak " << l.peak_e << " m");
    REQUIRE(l.peak_e < 2.0);
  }
  const LevelResult& dropout = Find(r, "S4", FaultKind::kDropout, 60.0);
  REQUIRE(dropout.recovered);
  REQUIRE(dropout.recovery_time <= 2.0 * cycle);
  // The faults were injected: messages were lost, outliers drawn and gated.
  REQUIRE(Find(r, "S4", FaultKind::kLoss, 0.2).messages_lost > 0);
  REQUIRE(Find(r, "S4", FaultKind::kDropout, 60.0).messages_lost > 0);
  REQUIRE(Find(r, "S4", FaultKind::kOutliers, 0.05).runs[0].outliers_injected > 0);
  REQUIRE(Find(r, "S4", FaultKind::kOutliers, 0.05).rejected_outlier >
          Find(r, "S4", FaultKind::kBaseline, 0.0).rejected_outlier);
  // A current step is a real disturbance. The short soak's 0.2 m/s raises the LSV's peak well
  // above its baseline (0.93 against 0.56 m on this seed) but keeps it within its 1 m band, so
  // its recovery is 0 s; 0.3 m/s takes the followers out of their bands (about 6 m), and they
  // come back within the run.
  const LevelResult& current = Find(r, "S4", FaultKind::kCurrentStep, 0.2);
  REQUIRE(current.peak_e > 1.3 * Find(r, "S4", FaultKind::kBaseline, 0.0).peak_e);
  SoakOptions step = Short();
  step.faults = {{FaultKind::kCurrentStep, 0.3}};
  const SoakReport stepped = RunSoak(step);
  const LevelResult& big = Find(stepped, "S4", FaultKind::kCurrentStep, 0.3);
  INFO("0.3 m/s: peak " << big.peak_e << " m, recovered in " << big.recovery_time << " s");
  REQUIRE(big.peak_e > 2.0);
  REQUIRE(big.recovered);
  REQUIRE(big.recovery_time > 0.0);
  // The combined case (20% loss and 5% outliers throughout, a 60 s dropout): on this seed the
  // LSV stays within its threshold (max(1 m, 1.5 x its baseline peak)) through the dropout, so its
  // recovery is 0 s; the bound checked is the acceptance's two TDMA cycles. The whole acceptance
  // holds.
  const LevelResult& combined = Find(r, "S4", FaultKind::kCombined, 60.0);
  INFO("combined: recovered " << combined.recovered << " in " << combined.recovery_time << " s");
  REQUIRE(combined.recovered);
  REQUIRE(combined.recovery_time <= 2.0 * cycle);
  REQUIRE(r.acceptance.checked.size() == 7);
  for (const std::string& failure : r.acceptance.failures) FAIL(failure);
  REQUIRE(r.acceptance.passed);
}

TEST_CASE(
    "Soak: negative controls: total loss, a dropout to the end and a tight threshold make the "
    "checks fail",
    "[soak]") {
  SoakOptions o = Short();
  o.faults = {{FaultKind::kLoss, 1.0}, {FaultKind::kDropout, 1000.0}};
  o.acceptance.max_loss = 1.0;
  o.acceptance.dropout = 1000.0;
  const SoakReport r = RunSoak(o);
  const LevelResult& lost = Find(r, "S4", FaultKind::kLoss, 1.0);
  INFO("100% loss: peak " << lost.peak_e << " m");
  REQUIRE(lost.peak_e > 10.0);  // the followers never get a fix: zero thrust, far behind
  REQUIRE_FALSE(lost.nan);
  REQUIRE_FALSE(lost.diverged);
  const LevelResult& forever = Find(r, "S4", FaultKind::kDropout, 1000.0);
  REQUIRE(forever.has_recovery);
  REQUIRE_FALSE(forever.recovered);  // the dropout outlasts the run
  REQUIRE_FALSE(r.acceptance.passed);
  REQUIRE(r.acceptance.failures.size() == 2);
  REQUIRE_THAT(r.acceptance.failures[0], Catch::Contains("S4 loss 1: peak"));
  REQUIRE_THAT(r.acceptance.failures[1], Catch::Contains("recovered never"));

  // A threshold below the noise: a 60 s dropout never "recovers" (the check can fail), while the
  // default threshold sees it recover at once.
  SoakOptions tight = Short();
  tight.faults = {{FaultKind::kDropout, 60.0}};
  tight.threshold_floor = 0.05;
  tight.threshold_factor = 0.0;
  const SoakReport t = RunSoak(tight);
  REQUIRE_FALSE(Find(t, "S4", FaultKind::kDropout, 60.0).recovered);
  REQUIRE_FALSE(t.acceptance.passed);
}

TEST_CASE(
    "Soak: the same base seed gives an identical soak.json whatever the thread count, another seed "
    "does not",
    "[soak]") {
  SoakOptions o = Short();
  o.formations = {"S4", "S3"};
  o.duration = 160.0;
  o.faults = {
      {FaultKind::kLoss, 0.3}, {FaultKind::kCombined, 20.0}, {FaultKind::kCompassBias, 5.0}};
  o.threads = 1;
  o.seeds = 2;
  const SoakReport report = RunSoak(o);
  const std::string one = FormatSoakJson(report);
  // The one seeding rule (core/comms/random.h), as Monte Carlo's: run j of every level uses
  // RunSeed(base, j), the same for every fault (common random numbers).
  for (const LevelResult& l : report.levels) {
    REQUIRE(l.runs.size() == 2);
    for (std::size_t j = 0; j < l.runs.size(); ++j) REQUIRE(l.runs[j].seed == RunSeed(1, j));
  }
  o.threads = 3;
  const std::string three = FormatSoakJson(RunSoak(o));
  REQUIRE(one == three);
  o.base_seed = 2;
  REQUIRE(FormatSoakJson(RunSoak(o)) != one);
  // The zero level of a fault is the baseline, bit for bit (common random numbers).
  SoakOptions zero = Short();
  zero.faults = {{FaultKind::kLoss, 0.0}, {FaultKind::kOutliers, 0.0}};
  const SoakReport z = RunSoak(zero);
  REQUIRE(z.levels[1].peak_e == z.levels[0].peak_e);
  REQUIRE(z.levels[2].rms_e == z.levels[0].rms_e);
}

TEST_CASE("Soak: the outputs are written atomically: soak.json, soak.md with the table, soak.svg",
          "[soak][io]") {
  SoakOptions o = Short();
  o.faults = {{FaultKind::kLoss, 0.2}, {FaultKind::kDropout, 60.0}};
  const SoakReport r = RunSoak(o);
  const testing::TempDir dir;
  const std::vector<std::string> files = WriteSoakOutputs(r, dir / "soak");
  REQUIRE(files.size() == 3);
  const std::string md = testing::ReadText(files[1]);
  REQUIRE_THAT(md, Catch::Contains("| S4 | loss | 20% |"));
  REQUIRE_THAT(md, Catch::Contains("| S4 | dropout | 60 s |"));
  REQUIRE_THAT(testing::ReadText(files[0]), Catch::Contains("\"recovery_time\""));
  REQUIRE_THAT(testing::ReadText(files[2]), Catch::Contains("<svg") && Catch::Contains("</svg>"));
  // JSON has no NaN: a non-finite number would be null.
  REQUIRE(testing::ReadText(files[0]).find(": NaN") == std::string::npos);
  for (const auto& entry : std::filesystem::directory_iterator(dir / "soak")) {
    REQUIRE(entry.path().filename().string().rfind(".soak", 0) ==
            std::string::npos);  // no temporaries left
  }
}

TEST_CASE("Soak: bad options name the option, the value and what is allowed", "[soak][errors]") {
  auto expect = [](const SoakOptions& o, const std::string& needle) {
    INFO(needle);
    REQUIRE_THROWS_WITH(RunSoak(o), Catch::Contains(needle));
  };
  SoakOptions o = Short();
  o.seeds = 0;
  expect(o, "--seeds = 0: must be in [1, 1000]");
  // The base seed is a scenario file's seed: within [0, 2^53] (each run's RunSeed always is).
  o = Short();
  o.base_seed = (1ULL << 53) + 1;
  expect(o, "--seed = 9007199254740993: must be in [0, 2^53]");
  o = Short();
  o.formations = {"S9"};
  expect(o, "--formation = S9: unknown soak formation; allowed: S4, S4-morph, S3");
  o = Short();
  o.faults = {{FaultKind::kLoss, 1.5}};
  expect(o, "--fault = loss=1.5: a probability in [0, 1]");
  o.faults = {{FaultKind::kDropout, -5.0}};
  expect(o, "--fault = dropout=-5: a duration > 0 s");
  o.faults = {{FaultKind::kCurrentStep, std::nan("")}};
  expect(o, "the level must be finite");
  o = Short();
  o.duration = 3.0;
  expect(o, "--duration = 3: must be 0 (the whole mission) or >= 10 s");
  o = Short();
  o.threads = -1;
  expect(o, "--threads = -1");
  o = Short();
  o.threshold_floor = 0.0;
  expect(o, "--threshold-floor = 0: must be > 0 m");
  REQUIRE_THROWS_WITH(ParseFaultKind("drop", "--fault"),
                      Catch::Contains("--fault = drop: unknown fault kind"));
  REQUIRE_THROWS_AS(MakeSoakFormation("S1"), ParameterError);
}

struct CliRun {
  int code{-1};
  std::string out, err;
};

CliRun Shoal(const std::string& args, const testing::TempDir& scratch) {
  const std::string out = scratch / "stdout.txt";
  const std::string err = scratch / "stderr.txt";
  const std::string command =
      std::string("'") + SHOAL_CLI + "' " + args + " >'" + out + "' 2>'" + err + "' </dev/null";
  const int status = std::system(command.c_str());
  REQUIRE(WIFEXITED(status));
  return {WEXITSTATUS(status), testing::ReadText(out), testing::ReadText(err)};
}

TEST_CASE("SoakCli: shoal soak --short writes the table, bad options exit 2 naming the option",
          "[soak][cli]") {
  const testing::TempDir dir;
  const std::string out = dir / "soak";
  // Exit 0 or 1 with the acceptance's verdict (the combined case's recovery, docs/soak.md); the
  // outputs are written either way.
  const CliRun run = Shoal("soak --short --threads 2 --out '" + out + "'", dir);
  INFO(run.out << run.err);
  REQUIRE((run.code == 0 || run.code == 1));
  REQUIRE((run.code == 0) == (run.out.find("Acceptance (passed)") != std::string::npos));
  REQUIRE_THAT(run.out, Catch::Contains("| S4 | baseline |"));
  REQUIRE(std::filesystem::exists(out + "/soak.json"));
  REQUIRE(std::filesystem::exists(out + "/soak.svg"));
  // A soak whose acceptance holds exits 0.
  const CliRun ok =
      Shoal("soak --short --fault loss=0.1,0.2 --fault dropout=60 --out '" + out + "'", dir);
  INFO(ok.out << ok.err);
  REQUIRE(ok.code == 0);
  // A threshold below the noise: the dropout never recovers, the acceptance fails, exit 1.
  const CliRun tight =
      Shoal("soak --short --fault dropout=60 --threshold-floor 0.05 --threshold-factor 0 --out '" +
                out + "'",
            dir);
  INFO(tight.out << tight.err);
  REQUIRE(tight.code == 1);
  REQUIRE_THAT(tight.out, Catch::Contains("FAIL: S4 dropout 60 s: recovered never"));
  for (const auto& [args, needle] : std::vector<std::pair<std::string, std::string>>{
           {"soak --short --seeds 0", "--seeds = 0: must be in [1, 1000]"},
           {"soak --short --fault loss=2", "--fault = loss=2: a probability in [0, 1]"},
           {"soak --short --fault los=0.1",
            "--fault = los: unknown fault kind; allowed: loss, outliers"},
           {"soak --short --fault loss=abc", "--fault = loss=abc: must be KIND=LEVEL"},
           {"soak --short --formation S4,S7", "--formation = S7: unknown soak formation"},
           {"soak --short --duration -3", "--duration = -3"},
           {"soak --short --seeds x", "--seeds"},
           {"soak --short --seed -1", "--seed = -1: must be a decimal integer in [0, 2^53]"}}) {
    INFO(args);
    const CliRun bad = Shoal(args + " --out '" + out + "-bad'", dir);
    REQUIRE(bad.code == 2);
    REQUIRE_THAT(bad.err, Catch::Contains(needle));
    REQUIRE_FALSE(std::filesystem::exists(out + "-bad"));
  }
}

TEST_CASE("Soak: the full soak (build/bin/shoal soak --out out/soak, docs/soak.md)",
          "[soak][.slow]") {
  const SoakReport r = RunSoak(FullSoakOptions());
  REQUIRE(r.runs == static_cast<long>(3 * 10 * (1 + FullSoakOptions().faults.size())));
  // Degradation without NaN or divergence, whatever the fault and the level.
  for (const LevelResult& l : r.levels) {
    INFO(l.formation << " " << ToString(l.fault.kind) << " " << l.fault.level);
    REQUIRE_FALSE(l.nan);
    REQUIRE_FALSE(l.diverged);
  }
  REQUIRE(Find(r, "S4", FaultKind::kDropout, 60.0).recovered);
  // Issue 9's acceptance on S4 over all ten seeds (docs/soak.md). It passes since the relay
  // forwards its current estimate (9911c55); before, the 60 s dropout's worst seed recovered in
  // 10.4 s and one seed of the combined case reached 8.8 m, always the relayed LSV.
  std::string failures;
  for (const std::string& f : r.acceptance.failures) failures += f + "\n";
  INFO(failures);
  REQUIRE(r.acceptance.passed);
}

}  // namespace
}  // namespace shoal::soak
