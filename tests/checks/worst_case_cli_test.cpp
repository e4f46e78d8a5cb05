// `shoal worst-case` end to end: the files, the replay of the worst signal through
// `shoal simulate` (same objective), and clear errors for bad configurations.
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "tests/common/files.h"

namespace shoal::checks {
namespace {

using testing::ReadText;
using testing::TempDir;

struct Run {
  int code{-1};
  std::string out;
  std::string err;
};

Run Shoal(const std::string& args, const TempDir& scratch) {
  const std::string command = std::string(SHOAL_CLI) + " " + args + " >" + (scratch / "out.txt") +
                              " 2>" + (scratch / "err.txt") + " </dev/null";
  const int status = std::system(command.c_str());
  REQUIRE(WIFEXITED(status));
  return {WEXITSTATUS(status), ReadText(scratch / "out.txt"), ReadText(scratch / "err.txt")};
}

// max |e'| over the rows of timeseries.csv with start <= t <= end.
double PeakFromCsv(const std::string& csv, double start, double end, double delta) {
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  std::stringstream header(line);
  for (std::string cell; std::getline(header, cell, ',');) names.push_back(cell);
  const auto index = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(names.begin(), names.end(), name) - names.begin());
  };
  const std::size_t ix = index("medusa/e_x"), iy = index("medusa/e_y");
  REQUIRE(ix < names.size());
  double peak = 0.0;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) row.push_back(std::stod(cell));
    if (row[0] < start - 1e-9 || row[0] > end + 1e-9) continue;
    peak = std::max(peak, std::hypot(row[ix] - delta, row[iy]));
  }
  return peak;
}

TEST_CASE(
    "shoal worst-case: a replay of the worst signal through shoal simulate gives the same "
    "objective",
    "[checks][worst_case][cli]") {
  TempDir dir("shoal_worst_case");
  const Run run = Shoal(
      "worst-case S1 --out " + (dir / "wc") +
          " --start 80 --horizon 10 --intervals 5 --starts 1 --max-iterations 15 --budget-s 30",
      dir);
  INFO(run.out << run.err);
  REQUIRE(run.code == 0);
  REQUIRE_THAT(run.out, Catch::Contains("sandwich (measured bounds): worst found") &&
                            Catch::Contains("random search"));
  for (const char* f :
       {"worst.json", "worst-scenario.yaml", "worst-disturbance.svg", "worst-response.svg"}) {
    REQUIRE(std::filesystem::exists(dir / (std::string("wc/") + f)));
  }
  const nlohmann::json report = nlohmann::json::parse(ReadText(dir / "wc/worst.json"));
  const double objective = report["objective"]["value"];
  REQUIRE(report["ipopt"]["starts"][0]["iterations"].get<int>() > 0);
  REQUIRE(report["parameters"] == 10);
  REQUIRE(report["sandwich"]["ratio"].get<double>() <= 1.0);
  const Run replay =
      Shoal("simulate " + (dir / "wc/worst-scenario.yaml") + " --out " + (dir / "replay"), dir);
  REQUIRE(replay.code == 0);
  const double replayed = PeakFromCsv(ReadText(dir / "replay/timeseries.csv"), 80.0, 90.0, -0.02);
  REQUIRE(replayed == Approx(objective).epsilon(1e-12));
}

TEST_CASE(
    "shoal worst-case: the default budget counts work, so worst.json is the same bytes run to run",
    "[checks][worst_case][cli]") {
  TempDir dir("shoal_worst_case_repeat");
  const std::string args =
      " --start 80 --horizon 10 --intervals 5 --starts 2 --max-iterations 10 --screen-samples 8";
  const Run first = Shoal("worst-case S1 --out " + (dir / "a") + args + " --threads 1", dir);
  // On two threads (the screening, the random search, which runs beside Ipopt, and each
  // gradient): the same bytes.
  const Run second = Shoal("worst-case S1 --out " + (dir / "b") + args + " --threads 2", dir);
  INFO(first.out << first.err);
  REQUIRE(first.code == 0);
  REQUIRE(second.code == 0);
  REQUIRE_THAT(first.err, Catch::Contains("no time limit"));
  REQUIRE(ReadText(dir / "a/worst.json") == ReadText(dir / "b/worst.json"));
  REQUIRE(ReadText(dir / "a/worst.json").find("seconds") == std::string::npos);
  // The wall times are in timing.json; the random search had as many simulations as Ipopt's
  // evaluations and gradients took.
  const nlohmann::json timing = nlohmann::json::parse(ReadText(dir / "a/timing.json"));
  REQUIRE(timing["budget_s"] == 0.0);
  REQUIRE(timing["ipopt"]["starts_seconds"].size() == 2);
  const nlohmann::json report = nlohmann::json::parse(ReadText(dir / "a/worst.json"));
  // 10 parameters: one AutoDiff pass (16 directions) per gradient.
  REQUIRE(report["parameters"] == 10);
  REQUIRE(report["random"]["evaluations"].get<int>() ==
          report["ipopt"]["evaluations"].get<int>() + report["ipopt"]["gradients"].get<int>());
  REQUIRE(report["ipopt"]["screening"]["samples"] == 8);
  // A time budget stays available, and a share of no budget is refused.
  for (const auto& [option, message] : std::vector<std::pair<std::string, std::string>>{
           {"--budget-s -1", "budget_s = -1: must be finite and >= 0"},
           {"--threads -1", "--threads = -1: must be >= 1 (0: the hardware's)"},
           {"--random-samples 0", "--random-samples = 0: must be >= 1"},
           {"--screen-fraction 0.25",
            "screening_fraction = 0.25: is a share of budget_s, which is 0"}}) {
    const Run run =
        Shoal("worst-case S1 --out " + (dir / "x") + " --horizon 10 --intervals 2 " + option, dir);
    INFO(option << ": " << run.err);
    REQUIRE(run.code == 2);
    REQUIRE_THAT(run.err, Catch::Contains(message));
  }
}

TEST_CASE("shoal worst-case: bad configurations get clear errors", "[checks][worst_case][cli]") {
  TempDir dir("shoal_worst_case_bad");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--horizon 0", "worst_case.horizon = 0"},
      {"--bound 0", "worst_case.bound = 0"},
      {"--bound -1", "worst_case.bound = -1"},
      {"--vehicle nemo", "worst_case.vehicle = \"nemo\""},
      {"--objective worst", "--objective = worst: must be one of"},
      {"--signal wind", "--signal = wind"},
      {"--starts 0", "starts = 0"},
      {"--manoeuvre 0,0.01", "--manoeuvre DV = 0: must be finite and > 0"},
      {"--manoeuvre 0.1,-1", "--manoeuvre DW = -1"},
      {"--manoeuvre 0.6,0.01", "worst_case.manoeuvre.speed = 0.6: must be below the mission speed"},
      {"--manoeuvre 0.1",
       "--manoeuvre = 0.1: must be DV,DW (two finite numbers separated by a comma)"},
      {"--seed -1", "--seed = -1: must be a decimal integer in [0, 2^53]"},
      {"--seed 1e3", "--seed = 1e3: must be a decimal integer in [0, 2^53]"},
      {"--certificate proof",
       "--certificate = proof: must be one of closed-loop, measured, nominal"},
      {"--certificate closed-loop --objective lyapunov-margin",
       "worst_case.objective = lyapunov-margin: must be peak or final (it bounds |e'|) with "
       "certificate = closed-loop"},
      {"--certificate closed-loop --manoeuvre 0.05,0.01",
       "worst_case.manoeuvre = enabled: is not covered with certificate = closed-loop"},
      {"--signal none", "worst_case.signal = none"},
  };
  for (const auto& [args, message] : cases) {
    const Run run = Shoal("worst-case S1 --out " + (dir / "x") + " " + args, dir);
    INFO(args << ": " << run.err);
    REQUIRE(run.code == 2);
    REQUIRE_THAT(run.err, Catch::Contains(message));
  }
  // A relayed follower is not in the search; screening and vertex steps out of range.
  for (const auto& [args, message] : std::vector<std::pair<std::string, std::string>>{
           {"S3 --vehicle v3", "worst_case.vehicle = \"v3\""},
           {"S2 --vehicle follower1 --certificate closed-loop",
            "worst_case.vehicle = \"follower1\": must be a mission leader with certificate = "
            "closed-loop"},
           {"S1 --horizon 10 --intervals 2 --screen-fraction 0.95", "screening_fraction = 0.95"},
           {"S1 --horizon 10 --intervals 2 --screen-samples -3", "screening_samples = -3"},
           {"S1 --horizon 10 --intervals 2 --vertex-steps -1", "vertex_steps = -1"}}) {
    const Run run = Shoal("worst-case " + args + " --out " + (dir / "x"), dir);
    INFO(args << ": " << run.err);
    REQUIRE(run.code == 2);
    REQUIRE_THAT(run.err, Catch::Contains(message));
  }
}

}  // namespace
}  // namespace shoal::checks
