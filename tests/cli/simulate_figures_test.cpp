// `shoal simulate --figures none|formation|all` (issue 20, part 8), run as a child process.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "core/io/atomic_file.h"
#include "core/io/scenario_yaml.h"
#include "core/sim/scenario.h"
#include "tests/common/files.h"
#include "tests/common/shoal_cli.h"

namespace shoal::io {
namespace {

namespace fs = std::filesystem;
using testing::ReadText;
using testing::RunShoal;
using testing::TempDir;

std::vector<std::string> Svgs(const fs::path& dir) {
  std::vector<std::string> names;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".svg") names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

// S3's five vehicles `copies` times (`c<k>_` before each name, the links within the copy), as
// bench/big_formation.py builds the 1000-vehicle run, over 3 s; written to `path`.
void WriteCopiesOfS3(int copies, const fs::path& path) {
  const Scenario s3 = LoadScenario("S3");
  Scenario s = s3;
  s.name = "morph-5-x" + std::to_string(copies);
  s.duration = 3.0;
  s.vehicles.clear();
  for (int k = 0; k < copies; ++k) {
    const std::string prefix = "c" + std::to_string(k) + "_";
    for (VehicleConfig v : s3.vehicles) {
      v.name = prefix + v.name;
      for (std::string& f : v.follower.follows) f = prefix + f;
      if (!v.follower.relay.empty()) v.follower.relay = prefix + v.follower.relay;
      v.initial(0) += 7.0 * k;
      s.vehicles.push_back(v);
    }
  }
  WriteFileAtomically(path.string(), EmitScenarioYaml(s));
}

TEST_CASE(
    "SimulateFigures: none writes no SVG, formation only the formation's, all every vehicle's",
    "[cli]") {
  TempDir scratch;
  const fs::path log = scratch.path() / "log.txt";
  const auto run = [&](const std::string& figures, const fs::path& out) {
    const int code = RunShoal("simulate S3 --set duration=3 --out '" + out.string() + "'" +
                                  (figures.empty() ? "" : " --figures " + figures),
                              log);
    INFO(ReadText(log));
    REQUIRE(code == 0);
  };
  run("none", scratch.path() / "none");
  REQUIRE(Svgs(scratch.path() / "none").empty());
  REQUIRE(fs::is_regular_file(scratch.path() / "none" / "timeseries.csv"));
  REQUIRE(fs::is_regular_file(scratch.path() / "none" / "summary.json"));
  run("formation", scratch.path() / "formation");
  REQUIRE(Svgs(scratch.path() / "formation") ==
          std::vector<std::string>{"formation.svg", "monitors-V.svg"});
  run("all", scratch.path() / "all");
  const std::vector<std::string> all = Svgs(scratch.path() / "all");
  REQUIRE(all.size() == 2 + 5 * 5);
  REQUIRE(std::find(all.begin(), all.end(), "v4_tracking.svg") != all.end());
  // Five vehicles: the default is today's, every figure.
  run("", scratch.path() / "default");
  REQUIRE(Svgs(scratch.path() / "default") == all);
  // The CSV does not depend on the figures.
  const std::string csv = ReadText(scratch.path() / "all" / "timeseries.csv");
  for (const char* other : {"none", "formation", "default"}) {
    REQUIRE(ReadText(scratch.path() / other / "timeseries.csv") == csv);
  }
}

TEST_CASE(
    "SimulateFigures: above ten vehicles the default is the formation's figures, all adds every "
    "vehicle's",
    "[cli]") {
  TempDir scratch;
  const fs::path scenario = scratch.path() / "copies.yaml";
  WriteCopiesOfS3(3, scenario);  // 15 vehicles
  const fs::path log = scratch.path() / "log.txt";
  const fs::path by_default = scratch.path() / "default";
  int code =
      RunShoal("simulate '" + scenario.string() + "' --out '" + by_default.string() + "'", log);
  INFO(ReadText(log));
  REQUIRE(code == 0);
  REQUIRE(Svgs(by_default) == std::vector<std::string>{"formation.svg", "monitors-V.svg"});
  const fs::path all = scratch.path() / "all";
  code = RunShoal("simulate '" + scenario.string() + "' --figures all --out '" + all.string() + "'",
                  log);
  REQUIRE(code == 0);
  REQUIRE(Svgs(all).size() == 2 + 15 * 5);
  REQUIRE(ReadText(all / "formation.svg") == ReadText(by_default / "formation.svg"));
  REQUIRE(ReadText(all / "timeseries.csv") == ReadText(by_default / "timeseries.csv"));
}

TEST_CASE(
    "SimulateFigures: a bad --figures value is exit code 2 naming the option, the value and the "
    "choices",
    "[cli]") {
  TempDir scratch;
  const fs::path log = scratch.path() / "log.txt";
  const fs::path out = scratch.path() / "run";
  for (const char* value : {"some", "All", "formation,all"}) {
    INFO(value);
    const int code = RunShoal(
        std::string("simulate S1 --figures ") + value + " --out '" + out.string() + "'", log);
    const std::string text = ReadText(log);
    INFO(text);
    REQUIRE(code == 2);
    REQUIRE_THAT(text, Catch::Contains("--figures = ") &&
                           Catch::Contains("must be one of none, formation, all"));
    REQUIRE_THAT(text, !Catch::Contains("internal error"));
    REQUIRE_FALSE(fs::exists(out));
  }
  REQUIRE(RunShoal("simulate S1 --figures some --out '" + out.string() + "'", log) == 2);
  REQUIRE_THAT(ReadText(log),
               Catch::Contains("--figures = some: must be one of none, formation, all"));
  // Empty is not the default (issue 21: every option).
  REQUIRE(RunShoal("simulate S1 --figures '' --out '" + out.string() + "'", log) == 2);
  REQUIRE_THAT(ReadText(log), Catch::Contains("--figures = '': must not be empty"));
  REQUIRE_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace shoal::io
