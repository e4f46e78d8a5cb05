// End-to-end tests of the `shoal` tool (SHOAL_CLI), run as a child process.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <catch2/catch.hpp>

#include "core/common/version.h"
#include "tests/common/files.h"
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/io/scenario_yaml.h"
#include "core/sim/scenario.h"

namespace shoal::io {
namespace {

namespace fs = std::filesystem;
using testing::ReadText;
using testing::TempDir;

const std::string kCorpus = std::string(SHOAL_SOURCE_DIR) + "/tests/data/scenarios/";

std::string Quote(const std::string& arg) {
  std::string out = "'";
  for (char c : arg) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

struct Run {
  int code{-1};
  std::string out;
  std::string err;
};

// Runs `shoal args...`, capturing both streams through files in `scratch`.
Run Shoal(const std::vector<std::string>& args, const TempDir& scratch) {
  std::string command = Quote(SHOAL_CLI);
  for (const std::string& a : args) command += " " + Quote(a);
  const std::string out = scratch / "stdout.txt";
  const std::string err = scratch / "stderr.txt";
  command += " >" + Quote(out) + " 2>" + Quote(err) + " </dev/null";
  const int status = std::system(command.c_str());
  REQUIRE(status != -1);
  REQUIRE(WIFEXITED(status));
  Run run;
  run.code = WEXITSTATUS(status);
  run.out = ReadText(out);
  run.err = ReadText(err);
  return run;
}

// "" if the texts are equal, else the first line where they differ (whole files are too long
// to print).
std::string FirstDifference(const std::string& a, const std::string& b) {
  if (a == b) return "";
  std::istringstream in_a(a), in_b(b);
  std::string line_a, line_b;
  for (int number = 1;; ++number) {
    const bool more_a = static_cast<bool>(std::getline(in_a, line_a));
    const bool more_b = static_cast<bool>(std::getline(in_b, line_b));
    if (!more_a || !more_b || line_a != line_b) {
      return "line " + std::to_string(number) + ": \"" + (more_a ? line_a : "(end)") + "\" vs \"" +
             (more_b ? line_b : "(end)") + "\"";
    }
  }
}

std::size_t CountEntries(const fs::path& dir) {
  return static_cast<std::size_t>(
      std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}

const std::vector<std::string> kOutputFiles = {
    "timeseries.csv",     "summary.json", "scenario.yaml", "trajectory.svg",
    "tracking_error.svg", "speeds.svg",   "yaw_rate.svg"};

TEST_CASE("Cli: `shoal scenarios` lists S1", "[cli]") {
  TempDir scratch;
  const Run run = Shoal({"scenarios"}, scratch);
  INFO(run.err);
  REQUIRE(run.code == 0);
  REQUIRE_THAT(run.out, Catch::Contains("S1") && Catch::Contains("tt-lawnmower"));
  for (const BuiltinScenarioInfo& info : ListBuiltinScenarios()) {
    REQUIRE_THAT(run.out, Catch::Contains(info.id + " ") && Catch::Contains(info.name));
  }
}

TEST_CASE("Cli: `shoal simulate S1` writes the time series, summary, scenario and figures",
          "[cli]") {
  TempDir scratch;
  const std::string out = scratch / "run";
  const Run run = Shoal({"simulate", "S1", "--out", out, "--set", "duration=10"}, scratch);
  INFO(run.err);
  REQUIRE(run.code == 0);
  REQUIRE(run.err.empty());
  REQUIRE_THAT(run.out, Catch::Contains("simulated 10 s"));
  for (const std::string& file : kOutputFiles) {
    INFO("file " << file);
    REQUIRE(fs::is_regular_file(fs::path(out) / file));
    REQUIRE(fs::file_size(fs::path(out) / file) > 0);
  }
  // 10 s at 10 Hz: a header and 101 rows.
  const std::string csv = ReadText(fs::path(out) / "timeseries.csv");
  REQUIRE(std::count(csv.begin(), csv.end(), '\n') == 102);
  REQUIRE_THAT(csv, Catch::StartsWith("t,medusa/x,"));
  REQUIRE(LoadScenarioFile((fs::path(out) / "scenario.yaml").string()).duration == 10.0);
}

TEST_CASE("Cli: --print-scenario writes a scenario that parses back to the same one", "[cli]") {
  TempDir scratch;
  SECTION("S1 as built in") {
    const Run run = Shoal({"simulate", "S1", "--print-scenario"}, scratch);
    INFO(run.err);
    REQUIRE(run.code == 0);
    const Scenario printed = ParseScenarioYaml(run.out, "stdout");
    REQUIRE(printed.name == "tt-lawnmower");
    REQUIRE(printed.vehicles.size() == 1);
    REQUIRE(printed.mission.segments.size() == MakeBuiltinScenario("S1").mission.segments.size());
    REQUIRE(EmitScenarioYaml(printed) == EmitScenarioYaml(MakeBuiltinScenario("S1")));
    REQUIRE(run.out == EmitScenarioYaml(MakeBuiltinScenario("S1")));
  }
  SECTION("with overrides, and nothing is simulated or written") {
    const std::string out = scratch / "never";
    const Run run = Shoal({"simulate", "tt-lawnmower", "--print-scenario", "--out", out, "--set",
                           "vehicles[0].controller.n=4", "--set", "mission.speed=0.3"},
                          scratch);
    INFO(run.err);
    REQUIRE(run.code == 0);
    const Scenario printed = ParseScenarioYaml(run.out, "stdout");
    REQUIRE(printed.vehicles[0].outer.n == 4.0);
    REQUIRE(printed.mission.speed == 0.3);
    REQUIRE(
        EmitScenarioYaml(printed) ==
        EmitScenarioYaml(LoadScenario("S1", {"vehicles[0].controller.n=4", "mission.speed=0.3"})));
    REQUIRE_FALSE(fs::exists(out));
  }
}

TEST_CASE("Cli: a bad scenario file exits with code 2, names file:line and writes nothing",
          "[cli]") {
  TempDir scratch;
  const std::string bad = scratch / "bad.yaml";
  fs::copy_file(kCorpus + "bad_n_zero.yaml", bad);
  SECTION("into a folder that does not exist yet") {
    const std::string out = scratch / "run";
    const Run run = Shoal({"simulate", bad, "--out", out}, scratch);
    REQUIRE(run.code == 2);
    REQUIRE_THAT(run.err, Catch::Contains(
                              bad + ":19: vehicles[0].controller.n = 0: must be finite and > 0"));
    REQUIRE(run.out.empty());
    REQUIRE_FALSE(fs::exists(out));
  }
  SECTION("into an existing empty folder") {
    const std::string out = scratch / "run";
    fs::create_directories(out);
    const Run run = Shoal({"simulate", bad, "--out", out}, scratch);
    REQUIRE(run.code == 2);
    REQUIRE_THAT(run.err, Catch::Contains(bad + ":19: "));
    REQUIRE(CountEntries(out) == 0);
  }
  SECTION("malformed YAML") {
    const std::string out = scratch / "run";
    const Run run = Shoal({"simulate", kCorpus + "bad_truncated.yaml", "--out", out}, scratch);
    REQUIRE(run.code == 2);
    REQUIRE_THAT(run.err, Catch::Contains(kCorpus + "bad_truncated.yaml:13: not valid YAML"));
    REQUIRE_FALSE(fs::exists(out));
  }
}

TEST_CASE("Cli: bad input is exit code 2 with a message, never an internal error", "[cli]") {
  TempDir scratch;
  const std::string out = scratch / "run";
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{"simulate", "S1", "--out", out, "--set", "vehicles[0].controller.n=0"},
       "--set vehicles[0].controller.n=0: vehicles[0].controller.n = 0"},
      {{"simulate", "S1", "--out", out, "--set", "duration"}, "--set duration: expected key=value"},
      {{"simulate", "S1", "--out", out, "--set", "vehicles[7].name=x"},
       "vehicles[7] does not exist"},
      {{"simulate", "S1", "--out", out, "--set", "name.x.y=1"},
       "--set name.x.y=1: name is not a mapping"},
      {{"simulate", (scratch.path() / "missing.yaml").string(), "--out", out},
       "missing.yaml: not a built-in scenario and no such scenario file; the built-ins are S1 "
       "(tt-lawnmower)"},
      {{"simulate", "S9", "--out", out},
       "S9: not a built-in scenario and no such scenario file; the built-ins are S1"},
      // A folder is a file name that exists but cannot be read as a scenario.
      {{"simulate", scratch.path().string(), "--out", out}, "cannot read the scenario file"},
      {{"simulate"}, "scenario"},
      {{"simulate", "S1", "--no-such-option"}, "no-such-option"},
      // The monitors' options and certificate, checked before the run (and so before the CSV is
      // written on its own thread).
      {{"simulate", "S1", "--out", out, "--theta", "1.5"},
       "monitors.theta = 1.5: must be in (0, 1)"},
      {{"simulate", "S1", "--out", out, "--certificate", (scratch.path() / "none.json").string()},
       "none.json: cannot read the certificate of --certificate"},
  };
  for (const Case& c : cases) {
    const Run run = Shoal(c.args, scratch);
    INFO("shoal " << c.args.front() << " ... " << c.args.back() << "\nstderr: " << run.err);
    REQUIRE(run.code == 2);
    REQUIRE_THAT(run.err, Catch::Contains(c.message));
    REQUIRE_THAT(run.err, !Catch::Contains("internal error"));
    REQUIRE_FALSE(fs::exists(out));
  }
}

TEST_CASE("Cli: the usage line names shoal and --version prints the version", "[cli]") {
  TempDir scratch;
  const Run version = Shoal({"--version"}, scratch);
  REQUIRE(version.code == 0);
  REQUIRE_THAT(version.out + version.err,
               Catch::Contains(std::string("shoal ") + shoal::Version()));
  const Run help = Shoal({"--help"}, scratch);
  REQUIRE(help.code == 0);
  REQUIRE_THAT(help.out, Catch::Contains("Usage: shoal [OPTIONS] SUBCOMMAND"));
}

TEST_CASE("Cli: replaying the written scenario.yaml reproduces timeseries.csv bit for bit",
          "[cli]") {
  TempDir scratch;
  for (const std::vector<std::string>& first :
       {std::vector<std::string>{"S1", "--set", "duration=10", "--set", "current=[0.05, -0.1]"},
        // Angles in degrees that are not multiples of 90 must replay exactly too.
        std::vector<std::string>{kCorpus + "good_heading_surge.yaml", "--set",
                                 "mission.course_deg=33.3", "--set",
                                 "mission.segments[0].arc.angle_deg=-77.7", "--set",
                                 "vehicles[1].initial.psi_deg=-171.7"}}) {
    DYNAMIC_SECTION(first.front()) {
      const std::string a = scratch / "a";
      const std::string b = scratch / "b";
      std::vector<std::string> args = {"simulate"};
      args.insert(args.end(), first.begin(), first.end());
      args.insert(args.end(), {"--out", a});
      const Run run_a = Shoal(args, scratch);
      INFO(run_a.err);
      REQUIRE(run_a.code == 0);
      const Run run_b = Shoal({"simulate", a + "/scenario.yaml", "--out", b}, scratch);
      INFO(run_b.err);
      REQUIRE(run_b.code == 0);
      const std::string csv_a = ReadText(fs::path(a) / "timeseries.csv");
      REQUIRE(csv_a.size() > 1000);
      for (const char* file : {"timeseries.csv", "summary.json", "scenario.yaml"}) {
        INFO("file " << file);
        REQUIRE(
            FirstDifference(ReadText(fs::path(a) / file), ReadText(fs::path(b) / file)).empty());
      }
      // And a second run of the same command writes the same bytes again.
      const Run run_c = Shoal({"simulate", a + "/scenario.yaml", "--out", b}, scratch);
      REQUIRE(run_c.code == 0);
      REQUIRE(FirstDifference(csv_a, ReadText(fs::path(b) / "timeseries.csv")).empty());
      fs::remove_all(a);
      fs::remove_all(b);
    }
  }
}

}  // namespace
}  // namespace shoal::io
