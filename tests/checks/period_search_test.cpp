// The period sandwich of the sampled certificate (issue 16, part 3; proofs/sampled.md): the
// bisection on a known threshold, S1's simulated divergence against docs/sampled.md's critical
// period, and the CLI's refusals. The full search (minutes of certificates) is under [.slow].
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "checks/sampled/period_search.h"
#include "core/sim/scenario.h"
#include "tests/common/files.h"
#include "tests/common/shoal_cli.h"

namespace shoal::checks {
namespace {

TEST_CASE("PeriodSearch: the bisection brackets a known threshold from below within its tolerance",
          "[checks][sampled]") {
  PeriodSearchOptions o;
  o.tolerance = 0.05;
  for (const double threshold : {0.0031, 0.02, 0.079}) {
    std::vector<PeriodTrial> trials;
    const auto passes = [&](double h) {
      return h <= threshold ? proofs::Verdict::kPassed : proofs::Verdict::kInconclusive;
    };
    const double found = BisectPeriod(passes, 0.09 / 64.0, 0.09, o, &trials);
    INFO("threshold " << threshold << " found " << found << " after " << trials.size()
                      << " certificates");
    REQUIRE(found <= threshold);
    REQUIRE(found > threshold / (1.0 + o.tolerance) / (1.0 + o.tolerance));
    REQUIRE(trials.size() < 20);
  }
  // Nothing passes: 0, after halving down to min_period.
  std::vector<PeriodTrial> none;
  REQUIRE(BisectPeriod([](double) { return proofs::Verdict::kFailed; }, 0.09 / 64.0, 0.09, o,
                       &none) == 0.0);
  REQUIRE(none.back().period < 2.0 * o.min_period);
  // Values that would never end the search are refused by name.
  const auto never = [](double) { return proofs::Verdict::kFailed; };
  REQUIRE_THROWS_WITH(BisectPeriod(never, NAN, 0.09, o, &none),
                      Catch::Contains("period_search.start"));
  o.tolerance = 0.0;
  REQUIRE_THROWS_WITH(BisectPeriod(never, 0.001, 0.09, o, &none),
                      Catch::Contains("period_search.tolerance"));
}

TEST_CASE("PeriodSearch: S1's simulation diverges just above the linearised critical period",
          "[checks][sampled]") {
  const PeriodSandwich s = FindDivergingPeriod(MakeBuiltinScenario("S1"), 0, {});
  INFO("diverging " << s.diverging << " s, stable " << s.stable << " s, max |e| "
                    << s.diverging_max_error);
  // docs/sampled.md: 12.5 Hz (0.080 s) keeps the track, 12.35 Hz (0.081 s) loses it.
  REQUIRE(s.diverging == Approx(0.081).margin(1e-9));
  REQUIRE(s.stable == Approx(0.080).margin(1e-9));
  REQUIRE(s.continuous_max_error < 0.3);
  REQUIRE(s.diverging_max_error > 10.0 * s.continuous_max_error);
  // The witness replays in `shoal simulate` and diverges there.
  REQUIRE(s.witness.find("shoal simulate tt-lawnmower --set dt=") == 0);  // S1 by its name
  const shoal::testing::TempDir tmp("shoal_period_search_witness");
  const std::string args = s.witness.substr(std::string("shoal ").size()) +
                           " --no-monitors --figures none --out '" + (tmp.path() / "run").string() +
                           "'";
  REQUIRE(shoal::testing::RunShoal(args, tmp.path() / "run.log") == 0);
  const nlohmann::json summary =
      nlohmann::json::parse(shoal::testing::ReadText(tmp.path() / "run" / "summary.json"));
  REQUIRE(summary["vehicles"][0]["max_e"].get<double>() > 10.0);
}

TEST_CASE("PeriodSearch: the screen allows S1's certified 500 Hz and rules out 100 Hz",
          "[checks][sampled]") {
  const Scenario s1 = MakeBuiltinScenario("S1");
  PeriodSearchOptions o;
  o.screen_points = 2000;
  const PeriodScreen fast = ScreenSampledPeriod(s1, 0, 0.002, o);
  INFO("500 Hz: worst g/V " << fast.worst << " (mode " << fast.mode << ", band " << fast.band
                            << ")");
  REQUIRE(fast.passes());
  const PeriodScreen slow = ScreenSampledPeriod(s1, 0, 0.01, o);
  INFO("100 Hz: worst g/V " << slow.worst);
  REQUIRE(!slow.passes());
}

TEST_CASE("PeriodSearch: the CLI refuses --max-period off sampled and --rate with it",
          "[checks][sampled][cli]") {
  const shoal::testing::TempDir tmp("shoal_period_search_cli");
  const std::filesystem::path& dir = tmp.path();
  using shoal::testing::ReadText;
  using shoal::testing::RunShoal;
  REQUIRE(RunShoal("certify S1 --prop closed-loop --max-period", dir / "a.log") == 2);
  REQUIRE(ReadText(dir / "a.log").find("--max-period") != std::string::npos);
  REQUIRE(RunShoal("certify S1 --prop sampled --max-period --rate 100", dir / "b.log") == 2);
  REQUIRE(ReadText(dir / "b.log").find("--rate") != std::string::npos);
  REQUIRE(RunShoal("certify S1 --prop sampled", dir / "c.log") == 2);
  REQUIRE(ReadText(dir / "c.log").find("vehicles[0].controller.rate") != std::string::npos);
  REQUIRE(RunShoal("certify S1 --prop closed-loop --rate 100", dir / "d.log") == 2);
  REQUIRE(ReadText(dir / "d.log").find("--rate") != std::string::npos);
}

}  // namespace
}  // namespace shoal::checks
