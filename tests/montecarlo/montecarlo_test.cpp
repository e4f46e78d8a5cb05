// shoal montecarlo (checks/montecarlo/montecarlo.h, docs/montecarlo.md): the statistics against
// hand-computed and table values, the coverage of the confidence interval (with a too-narrow
// negative control), thread and MPI-rank invariance, bad options and a small S4 Monte Carlo.
#include "checks/montecarlo/montecarlo.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <rapidcheck/catch.h>

#include "core/common/validate.h"
#include "core/comms/random.h"
#include "core/sim/scenario.h"
#include "tests/common/files.h"
#include "tests/common/shoal_cli.h"

namespace {

namespace fs = std::filesystem;
namespace mc = shoal::montecarlo;
using Catch::Matchers::Contains;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// S4 truncated to `duration` seconds.
shoal::Scenario ShortS4(double duration) {
  shoal::Scenario s = shoal::MakeBuiltinScenario("S4");
  s.duration = duration;
  return s;
}

TEST_CASE("MonteCarlo: Student-t quantiles match the tables", "[montecarlo]") {
  // Two-sided 95% (p = 0.975) and one-sided 95% (p = 0.95) critical values, from the standard
  // tables (e.g. NIST/SEMATECH e-Handbook 1.3.6.7.2), to the tables' digits.
  struct Row {
    double p, dof, t;
  };
  const Row rows[] = {{0.975, 1, 12.706}, {0.975, 2, 4.303},  {0.975, 3, 3.182},
                      {0.975, 5, 2.571},  {0.975, 10, 2.228}, {0.975, 20, 2.086},
                      {0.975, 30, 2.042}, {0.975, 49, 2.010}, {0.975, 100, 1.984},
                      {0.95, 1, 6.314},   {0.95, 10, 1.812},  {0.95, 100, 1.660},
                      {0.995, 5, 4.032},  {0.995, 30, 2.750}, {0.9995, 1, 636.619}};
  for (const Row& r : rows) {
    INFO("p = " << r.p << ", dof = " << r.dof);
    REQUIRE(std::abs(mc::StudentTQuantile(r.p, r.dof) - r.t) < 6e-4 * std::max(1.0, r.t / 10.0));
  }
  // Closed forms: dof 1 is Cauchy, t = tan(pi (p - 1/2)); dof 2: t = (2p - 1) sqrt(2 / (4p(1 -
  // p))).
  for (double p : {0.6, 0.9, 0.975, 0.999}) {
    REQUIRE(std::abs(mc::StudentTQuantile(p, 1) - std::tan(M_PI * (p - 0.5))) <
            1e-9 * std::tan(M_PI * (p - 0.5)));
    const double t2 = (2 * p - 1) * std::sqrt(2.0 / (4 * p * (1 - p)));
    REQUIRE(std::abs(mc::StudentTQuantile(p, 2) - t2) < 1e-10 * t2);
  }
  // A high-precision table (mpmath, 40 digits: the root of 1 - I_{n/(n+t^2)}(n/2, 1/2)/2 = p).
  const Row exact[] = {{0.975, 19, 2.0930240544083097692},
                       {0.975, 1, 12.706204736174704646},
                       {0.975, 4, 2.7764451051977943578},
                       {0.95, 9, 1.8331129326562371687},
                       {0.995, 29, 2.7563859036706054886},
                       {0.9995, 2, 31.599054576443620733},
                       {0.975, 49, 2.0095752371292396723},
                       {0.9, 100, 1.2900747613465159692},
                       // The lower tail, where 1 - p rounds: full precision there too.
                       {0.025, 19, -2.0930240544083097692},
                       {1e-12, 10, -40.532096178662596601}};
  for (const Row& r : exact) {
    INFO("p = " << r.p << ", dof = " << r.dof);
    REQUIRE(std::abs(mc::StudentTQuantile(r.p, r.dof) - r.t) <= 1e-13 * std::abs(r.t));
    REQUIRE(std::abs(mc::StudentTCdf(r.t, r.dof) - r.p) <= (r.p < 0.5 ? 1e-13 * r.p : 1e-14));
  }
  // Symmetry, the median, and the normal limit (z_0.975 = 1.959963984540054).
  REQUIRE(mc::StudentTQuantile(0.025, 7) == -mc::StudentTQuantile(0.975, 7));
  REQUIRE(mc::StudentTQuantile(0.5, 7) == 0.0);
  REQUIRE(std::abs(mc::StudentTQuantile(0.975, 1e7) - 1.959963984540054) < 1e-6);
  // The CDF inverts the quantile.
  for (double dof : {1.0, 3.0, 49.0})
    REQUIRE(std::abs(mc::StudentTCdf(mc::StudentTQuantile(0.9, dof), dof) - 0.9) < 1e-12);
  REQUIRE_THROWS_AS(mc::StudentTQuantile(1.0, 5), shoal::ParameterError);
  REQUIRE_THROWS_AS(mc::StudentTQuantile(0.9, 0.5), shoal::ParameterError);
}

TEST_CASE("MonteCarlo: statistics of a small sample against hand-computed values", "[montecarlo]") {
  // 2, 4, 4, 4, 5, 5, 7, 9: mean 5, sum of squares 32, sd sqrt(32 / 7).
  const std::vector<double> x = {9, 4, 2, 4, 5, 7, 4, 5, kNaN};
  const mc::Statistics s = mc::Summarise(x);
  REQUIRE(s.count == 8);
  REQUIRE(s.mean == 5.0);
  REQUIRE(std::abs(s.stddev - std::sqrt(32.0 / 7.0)) < 1e-14);
  // t_{0.975, 7} = 2.364624251592785 (R: qt(0.975, 7)).
  const double half = 2.364624251592785 * std::sqrt(32.0 / 7.0) / std::sqrt(8.0);
  REQUIRE(s.has_interval);
  REQUIRE(std::abs(s.ci_low - (5.0 - half)) < 1e-12);
  REQUIRE(std::abs(s.ci_high - (5.0 + half)) < 1e-12);
  // Type 7 quantiles (R's quantile(x, c(0.05, 0.5, 0.95))): h = 7 p.
  REQUIRE(s.median == 4.5);
  REQUIRE(std::abs(s.q05 - (2.0 + 0.35 * 2.0)) < 1e-14);  // h = 0.35: 2 + 0.35 (4 - 2)
  REQUIRE(std::abs(s.q95 - (7.0 + 0.65 * 2.0)) < 1e-14);  // h = 6.65: 7 + 0.65 (9 - 7)
  REQUIRE(s.min == 2.0);
  REQUIRE(s.max == 9.0);
  // One sample: no interval; none: count 0.
  const mc::Statistics one = mc::Summarise({3.0});
  REQUIRE(one.count == 1);
  REQUIRE(!one.has_interval);
  REQUIRE(one.median == 3.0);
  REQUIRE(mc::Summarise({kNaN, kNaN}).count == 0);
  REQUIRE_THROWS_AS(mc::Summarise({1.0, std::numeric_limits<double>::infinity()}),
                    shoal::ParameterError);
  REQUIRE_THROWS_AS(mc::Summarise({1.0, 2.0}, 1.0), shoal::ParameterError);
  REQUIRE_THROWS_AS(mc::Quantile({}, 0.5), shoal::ParameterError);
}

// Fraction of `trials` samples of size n from N(mu, sigma^2) whose interval mean -+ scale *
// t_{0.975, n-1} sd / sqrt(n) covers mu.
double Coverage(std::uint64_t seed, int trials, int n, double scale) {
  shoal::Random rng(seed);
  const double mu = 3.0, sigma = 2.0;
  int covered = 0;
  for (int k = 0; k < trials; ++k) {
    std::vector<double> x;
    x.reserve(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) x.push_back(mu + rng.Normal(sigma));
    const mc::Statistics s = mc::Summarise(x);
    const double half = scale * 0.5 * (s.ci_high - s.ci_low);
    if (std::abs(s.mean - mu) <= half) ++covered;
  }
  return static_cast<double>(covered) / trials;
}

// Coverage within 4.5 binomial standard deviations of 0.95.
bool CoverageAsStated(double coverage, int trials) {
  return std::abs(coverage - 0.95) <= 4.5 * std::sqrt(0.95 * 0.05 / trials);
}

TEST_CASE(
    "MonteCarlo: the 95% CI covers the true mean at about the stated rate, and a too-narrow one "
    "does not",
    "[montecarlo]") {
  constexpr int kTrials = 400;
  rc::prop("coverage over seeded samples", [](std::uint64_t seed) {
    const int n = *rc::gen::inRange(3, 20);
    RC_ASSERT(CoverageAsStated(Coverage(seed, kTrials, n, 1.0), kTrials));
    // Negative control: an interval of half the width (for n = 3 about the normal quantile's
    // 1.96 instead of t = 4.30) covers 84% or less, which the check must reject.
    RC_ASSERT(!CoverageAsStated(Coverage(seed, kTrials, n, 0.5), kTrials));
  });
}

TEST_CASE("MonteCarlo: run seeds are a fixed function of the base seed and the run index",
          "[montecarlo]") {
  std::uint64_t x = 7;
  for (std::size_t i = 0; i < 5; ++i) REQUIRE(mc::RunSeed(7, i) == shoal::SplitMix64(&x) >> 11);
  // Within a scenario file's realism.seed range, [0, 2^53].
  for (std::size_t i = 0; i < 100; ++i)
    REQUIRE(mc::RunSeed(0xffffffffffffffffULL, i) < (1ULL << 53));
  REQUIRE(mc::RunSeed(1, 0) != mc::RunSeed(2, 0));
  REQUIRE(mc::RunSeed(1, 1) != mc::RunSeed(2, 0));
}

TEST_CASE("MonteCarlo: a run survives the exchange between MPI ranks exactly",
          "[montecarlo][mpi]") {
  mc::RunResult run;
  run.seed = 18446744073709551615ULL;
  run.duration = 0.1;
  run.vehicles.push_back({0.1 + 0.2, 1.0 / 3.0, kNaN, 0.25, 3, 4, 12, 1, 0, 99});
  run.vehicles.push_back({1e-300, 5.0, 2.0 / 7.0, kNaN, 0, 0, 0, 0, 2, 0});
  const mc::RunResult back = mc::ParseRun(mc::SerialiseRun(run), 2);
  REQUIRE(mc::SerialiseRun(back) == mc::SerialiseRun(run));
  REQUIRE(back.seed == run.seed);
  REQUIRE(back.vehicles[0].rms_e == 0.1 + 0.2);
  REQUIRE(std::isnan(back.vehicles[0].estimate_rms));
  REQUIRE(back.vehicles[1].reinitialisations == 2);
  REQUIRE_THROWS(mc::ParseRun(mc::SerialiseRun(run), 3));
  REQUIRE_THROWS(mc::ParseRun(mc::SerialiseRun(run) + " 1", 2));
}

TEST_CASE("MonteCarlo: bad options and scenarios without realism get their messages",
          "[montecarlo]") {
  const shoal::Scenario s4 = ShortS4(200);
  auto message = [&](const mc::MonteCarloOptions& o, const shoal::Scenario& s) {
    try {
      mc::PrepareScenario(s, o);
    } catch (const shoal::ParameterError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  mc::MonteCarloOptions o;
  o.runs = 1;
  REQUIRE_THAT(message(o, s4), Contains("--runs = 1") && Contains("[2, 1000000]"));
  o = {};
  o.threads = -1;
  REQUIRE_THAT(message(o, s4), Contains("--threads = -1"));
  o = {};
  o.loss = 1.5;
  REQUIRE_THAT(message(o, s4), Contains("--loss = 1.5") && Contains("[0, 1]"));
  o = {};
  o.outliers = kNaN;
  REQUIRE_THAT(message(o, s4), Contains("--outliers"));
  o = {};
  o.transient = 200;
  REQUIRE_THAT(message(o, s4),
               Contains("--transient = 200") && Contains("below the run's duration (200 s)"));
  o = {};
  o.confidence = 0;
  REQUIRE_THAT(message(o, s4), Contains("--confidence = 0"));
  REQUIRE_THAT(message({}, shoal::MakeBuiltinScenario("S1")),
               Contains("realism.enabled = false") && Contains("no random draws"));
  // The shortcuts reach the scenario.
  o = {};
  o.loss = 0.2;
  o.outliers = 0.05;
  const shoal::Scenario p = mc::PrepareScenario(s4, o);
  REQUIRE(p.realism.acoustic.loss_probability == 0.2);
  for (const shoal::VehicleConfig& v : p.vehicles)
    REQUIRE(v.sensors.usbl_outlier_probability == 0.05);
}

TEST_CASE("MonteCarlo: a small S4 Monte Carlo is sane and does not depend on the thread count",
          "[montecarlo]") {
  mc::MonteCarloOptions o;
  o.runs = 8;
  o.base_seed = 11;
  o.threads = 1;
  o.loss = 0.1;
  const shoal::Scenario s4 = ShortS4(200);
  const mc::MonteCarloResult one = mc::RunMonteCarlo(s4, o);
  o.threads = 3;
  const mc::MonteCarloResult three = mc::RunMonteCarlo(s4, o);
  REQUIRE(mc::FormatJson(one) == mc::FormatJson(three));
  REQUIRE(mc::FormatMarkdown(one) == mc::FormatMarkdown(three));

  REQUIRE(one.runs.size() == 8);
  REQUIRE(one.diverged_runs == 0);
  REQUIRE(one.vehicles.size() == 3);
  for (std::size_t k = 0; k < one.runs.size(); ++k) REQUIRE(one.runs[k].seed == mc::RunSeed(11, k));
  for (std::size_t i = 0; i < one.vehicles.size(); ++i) {
    const mc::VehicleStatistics& v = one.vehicles[i];
    INFO(v.name);
    const bool leader = v.role == "leader";
    REQUIRE(v.rms_e.count == 8);
    REQUIRE(v.peak_e.count == 8);
    REQUIRE(v.estimate_rms.count == (leader ? 0 : 8));
    for (const mc::Statistics* s : {&v.rms_e, &v.peak_e}) {
      REQUIRE(std::isfinite(s->mean));
      REQUIRE(s->has_interval);
      // The mean and its interval sit within the single-run bounds.
      REQUIRE(s->min <= s->ci_low + 1e-12);
      REQUIRE(s->ci_low <= s->mean);
      REQUIRE(s->mean <= s->ci_high);
      REQUIRE(s->q05 <= s->median);
      REQUIRE(s->median <= s->q95);
      REQUIRE(s->min <= s->q05);
      REQUIRE(s->q95 <= s->max);
      REQUIRE(s->min > 0.0);
      REQUIRE(s->max < 3.0);  // a formation that tracks: below 3 m on the straights after 120 s
    }
    REQUIRE(v.rms_e.mean <= v.peak_e.mean);
    for (const mc::RunResult& run : one.runs) {
      REQUIRE(run.vehicles[i].rms_e <= run.vehicles[i].peak_e);
      REQUIRE(run.vehicles[i].samples > 0);
    }
    if (!leader) {
      REQUIRE(v.estimate_rms.max < 0.2);  // m/s
      // 10% loss: the fraction lost is about 0.1.
      REQUIRE(v.lost_fraction.count == 8);
      REQUIRE(v.lost_fraction.mean > 0.02);
      REQUIRE(v.lost_fraction.mean < 0.25);
    }
  }
  // The runs differ (the seeds drive the draws).
  REQUIRE(one.vehicles[1].rms_e.stddev > 0.0);

  // The outputs.
  const shoal::testing::TempDir tmp("shoal_montecarlo");
  const std::vector<std::string> files = mc::WriteOutputs(one, tmp.path().string());
  REQUIRE(fs::exists(tmp.path() / "montecarlo.json"));
  REQUIRE(fs::exists(tmp.path() / "montecarlo.md"));
  REQUIRE(fs::exists(tmp.path() / (one.vehicles[1].name + "_rms_e_hist.svg")));
  REQUIRE(fs::exists(tmp.path() / (one.vehicles[1].name + "_estimate_hist.svg")));
  REQUIRE(!fs::exists(tmp.path() / (one.vehicles[0].name + "_estimate_hist.svg")));
  REQUIRE_THAT(shoal::testing::ReadText(tmp.path() / "montecarlo.md"),
               Contains("95% CI of the mean"));
}

// The CLI, and the CLI under mpirun against one process.
const std::string kArgs = "montecarlo S4 --runs 4 --seed 5 --set duration=150 --loss 0.1";

TEST_CASE("MonteCarloCli: bad options are named, and a scenario without realism is refused",
          "[montecarlo][cli]") {
  const shoal::testing::TempDir tmp("shoal_montecarlo_cli");
  const fs::path log = tmp.path() / "log";
  struct Case {
    std::string args, expected;
  };
  const Case cases[] = {
      {"montecarlo S1 --runs 3", "realism.enabled = false"},
      {"montecarlo S4 --runs 0", "--runs = 0"},
      {"montecarlo S4 --seed -3", "--seed = -3: must be a decimal integer"},
      {"montecarlo S4 --seed 18446744073709551616", "--seed = 18446744073709551616"},
      {"montecarlo S4 --seed 9007199254740993",
       "--seed = 9007199254740993: must be a decimal integer in [0, 2^53]"},
      {"montecarlo S4 --loss 2", "--loss = 2: must be a probability in [0, 1]"},
      {"montecarlo S4 --threads 5000", "--threads = 5000"},
      {"montecarlo S4 --transient 1e6", "--transient = 1e+06: must be below the run's duration"},
  };
  for (const Case& c : cases) {
    INFO(c.args);
    REQUIRE(shoal::testing::RunShoal(c.args + " --out '" + (tmp.path() / "out").string() + "'",
                                     log) == 2);
    REQUIRE_THAT(shoal::testing::ReadText(log), Contains(c.expected));
  }
  REQUIRE(!fs::exists(tmp.path() / "out"));
}

TEST_CASE(
    "MonteCarloMpi: mpirun -np 2 shoal montecarlo writes the single-process files byte for byte",
    "[montecarlo][mpi][cli]") {
  const shoal::testing::TempDir tmp("shoal_montecarlo_mpi");
  const fs::path one = tmp.path() / "one", two = tmp.path() / "two";
  REQUIRE(shoal::testing::RunShoal(kArgs + " --threads 2 --out '" + one.string() + "'",
                                   tmp.path() / "one.log") == 0);
  INFO(shoal::testing::ReadText(tmp.path() / "one.log"));
  REQUIRE_THAT(shoal::testing::ReadText(tmp.path() / "one.log"), Contains("wrote"));
  std::string skipped;
  const auto run = shoal::testing::RunShoalUnderMpirun(kArgs + " --out '" + two.string() + "'",
                                                       tmp.path() / "two.log", 2, &skipped);
  if (!run) {
    WARN(skipped);
    return;
  }
  const std::string& text = run->output;
  INFO(text);
  REQUIRE(run->code == 0);
  REQUIRE(text.find("montecarlo: 2 MPI ranks") != std::string::npos);
  std::size_t files = 0;
  for (const fs::directory_entry& entry : fs::directory_iterator(one)) {
    INFO(entry.path().filename());
    REQUIRE(shoal::testing::ReadText(two / entry.path().filename()) ==
            shoal::testing::ReadText(entry.path()));
    ++files;
  }
  REQUIRE(files >= 2 + 3 * 2);  // json, md, and two or three histograms per vehicle
  std::size_t written = 0;
  for (const fs::directory_entry& entry : fs::directory_iterator(two))
    written += entry.is_regular_file() ? 1 : 0;
  REQUIRE(written == files);
  // Only rank 0 prints the result.
  std::size_t lines = 0;
  for (std::size_t p = text.find("wrote "); p != std::string::npos; p = text.find("wrote ", p + 1))
    ++lines;
  REQUIRE(lines == 1);
}

TEST_CASE(
    "MonteCarlo: the documented 50-run S4-improved Monte Carlo (shoal montecarlo S4-improved "
    "--runs 50 --seed 1)",
    "[montecarlo][.slow]") {
  mc::MonteCarloOptions o;
  o.runs = 50;
  o.threads = 2;
  const mc::MonteCarloResult r = mc::RunMonteCarlo(shoal::MakeBuiltinScenario("S4-improved"), o);
  REQUIRE(r.diverged_runs == 0);
  for (const mc::VehicleStatistics& v : r.vehicles) {
    INFO(v.name);
    REQUIRE(v.rms_e.count == 50);
    REQUIRE(v.peak_e.max < 2.0);
  }
}

}  // namespace
