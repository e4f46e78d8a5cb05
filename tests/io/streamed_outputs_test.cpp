// The streamed timeseries.csv (issue 20, part 8): the same bytes as the writer it replaced, for
// every built-in scenario; the figure sets; dropping the columns only the CSV shows.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/common/validate.h"
#include "core/io/atomic_file.h"
#include "core/io/outputs.h"
#include "core/io/scenario_yaml.h"
#include "core/sim/scenario.h"
#include "core/sim/simulation.h"
#include "tests/common/files.h"

namespace shoal::io {
namespace {

namespace fs = std::filesystem;
using testing::ReadText;
using testing::TempDir;

// The writer before streaming (FormatTimeseriesCsv as of commit 15eceb2), kept verbatim as the
// reference: one string with the header and every row.
std::string PreviousTimeseriesCsv(const SimulationResult& r) {
  std::string out = "t";
  for (const std::string& name : r.column_names) {
    out += ',';
    out += name;
  }
  out += '\n';
  out.reserve(out.size() + r.time.size() * (r.columns.size() + 1) * 12);
  for (std::size_t k = 0; k < r.time.size(); ++k) {
    AppendValue(out, r.time[k]);
    for (const std::vector<double>& c : r.columns) {
      out += ',';
      AppendValue(out, c[k]);
    }
    out += '\n';
  }
  return out;
}

TEST_CASE("WriteTimeseriesCsv: the same bytes as the previous writer for every built-in scenario",
          "[io][outputs]") {
  TempDir dir;
  for (const BuiltinScenarioInfo& info : ListBuiltinScenarios()) {
    INFO("scenario " << info.id);
    const SimulationResult r = Simulate(LoadScenario(info.id));
    const std::string expected = PreviousTimeseriesCsv(r);
    const fs::path path = dir.path() / (info.id + ".csv");
    WriteTimeseriesCsv(r, path.string());
    const std::string written = ReadText(path);
    REQUIRE(written.size() == expected.size());
    REQUIRE(written == expected);
    REQUIRE(FormatTimeseriesCsv(r) == expected);
  }
}

TEST_CASE("WriteTimeseriesCsv: a file of many 1 MiB pieces is whole, and no temporary file stays",
          "[io][outputs]") {
  // S3 over its whole mission is about 8.6 MB: eight pieces and a remainder.
  const SimulationResult r = Simulate(LoadScenario("S3"));
  const std::string expected = PreviousTimeseriesCsv(r);
  REQUIRE(expected.size() > (std::size_t{3} << 20));
  TempDir dir;
  const fs::path path = dir.path() / "timeseries.csv";
  WriteTimeseriesCsv(r, path.string());
  REQUIRE(ReadText(path) == expected);
  std::size_t entries = 0;
  for (const fs::directory_entry& e : fs::directory_iterator(dir.path())) {
    (void)e;
    ++entries;
  }
  REQUIRE(entries == 1);
}

TEST_CASE(
    "AtomicFileWriter: nothing appears before Commit, and a writer dropped uncommitted leaves "
    "nothing",
    "[io][outputs]") {
  TempDir dir;
  const fs::path path = dir.path() / "sub" / "file.txt";
  {
    AtomicFileWriter file(path.string());
    file.Append("abc");
    REQUIRE_FALSE(fs::exists(path));
  }
  REQUIRE_FALSE(fs::exists(path));
  REQUIRE(fs::is_empty(path.parent_path()));
  AtomicFileWriter file(path.string());
  file.Append("abc");
  file.Append("");
  file.Append("def\n");
  file.Commit();
  REQUIRE(ReadText(path) ==
          "abc"
          "def\n");
  REQUIRE_THROWS_AS(file.Append("x"), FileError);
  REQUIRE_THROWS_AS(AtomicFileWriter((dir.path() / "no" / "").string()), FileError);
}

TEST_CASE("FigureSet: every vehicle's figures up to ten vehicles, the formation's above",
          "[io][outputs]") {
  REQUIRE(DefaultFigureSet(1) == FigureSet::kAll);
  REQUIRE(DefaultFigureSet(5) == FigureSet::kAll);
  REQUIRE(DefaultFigureSet(kPerVehicleFiguresUpTo) == FigureSet::kAll);
  REQUIRE(DefaultFigureSet(kPerVehicleFiguresUpTo + 1) == FigureSet::kFormation);
  REQUIRE(DefaultFigureSet(1000) == FigureSet::kFormation);
  std::size_t largest = 0;
  for (const BuiltinScenarioInfo& info : ListBuiltinScenarios())
    largest = std::max(largest, LoadScenario(info.id).vehicles.size());
  REQUIRE(largest <= kPerVehicleFiguresUpTo);  // every built-in keeps today's figures by default
  for (const FigureSet f : {FigureSet::kNone, FigureSet::kFormation, FigureSet::kAll}) {
    REQUIRE(ParseFigureSet(std::string(ToString(f))) == f);
  }
  REQUIRE_THROWS_WITH(ParseFigureSet("All"),
                      "--figures = All: must be one of none, formation, all");
  REQUIRE_THROWS_WITH(ParseFigureSet("", "figures"),
                      "figures = : must be one of none, formation, all");
  REQUIRE_THROWS_AS(ParseFigureSet("vehicles"), ParameterError);
}

TEST_CASE("WriteSimulationOutputs: the figure sets of S3 and S1", "[io][outputs]") {
  const auto svgs = [](const fs::path& dir) {
    std::vector<std::string> names;
    for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
      if (e.path().extension() == ".svg") names.push_back(e.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    return names;
  };
  Scenario s3 = LoadScenario("S3");
  s3.duration = 5.0;
  const SimulationResult r3 = Simulate(s3);
  TempDir dir;
  OutputOptions options;
  options.figures = FigureSet::kNone;
  WriteSimulationOutputs(s3, r3, (dir.path() / "none").string(), options);
  REQUIRE(svgs(dir.path() / "none").empty());
  REQUIRE(fs::is_regular_file(dir.path() / "none" / "timeseries.csv"));
  options.figures = FigureSet::kFormation;
  WriteSimulationOutputs(s3, r3, (dir.path() / "formation").string(), options);
  REQUIRE(svgs(dir.path() / "formation") == std::vector<std::string>{"formation.svg"});
  options.figures = FigureSet::kAll;
  WriteSimulationOutputs(s3, r3, (dir.path() / "all").string(), options);
  REQUIRE(svgs(dir.path() / "all").size() == 1 + 5 * 5);
  // The default for five vehicles is every figure, byte for byte the same as kAll.
  WriteSimulationOutputs(s3, r3, (dir.path() / "default").string());
  for (const std::string& name : svgs(dir.path() / "all")) {
    INFO(name);
    REQUIRE(ReadText(dir.path() / "default" / name) == ReadText(dir.path() / "all" / name));
  }
  REQUIRE(svgs(dir.path() / "default") == svgs(dir.path() / "all"));
  // One vehicle is the whole run: formation draws its figures.
  Scenario s1 = LoadScenario("S1");
  s1.duration = 5.0;
  options.figures = FigureSet::kFormation;
  WriteSimulationOutputs(s1, Simulate(s1), (dir.path() / "s1").string(), options);
  REQUIRE(svgs(dir.path() / "s1") == std::vector<std::string>{"speeds.svg", "tracking.svg",
                                                              "tracking_error.svg",
                                                              "trajectory.svg", "yaw_rate.svg"});
}

TEST_CASE("DropSignals: removes the named signals of every vehicle and keeps the others in order",
          "[sim][outputs]") {
  Scenario s = LoadScenario("S3");
  s.duration = 2.0;
  const SimulationResult full = Simulate(s);
  SimulationResult r = full;
  // kEHatX is logged only under realism: dropping a signal no vehicle logs changes nothing.
  const Signal drop[] = {Signal::kTauU, Signal::kMpX, Signal::kEHatX};
  DropSignals(&r, drop);
  REQUIRE(r.columns.size() == r.column_names.size());
  REQUIRE(r.column_names.size() == full.column_names.size() - 5 - 2);
  std::size_t j = 0;
  for (std::size_t i = 0; i < full.column_names.size(); ++i) {
    const std::string& name = full.column_names[i];
    if (name.ends_with("/tau_u") || name.ends_with("/Mp_x")) continue;
    INFO(name);
    REQUIRE(r.column_names[j] == name);
    REQUIRE(r.columns[j] == full.columns[i]);
    ++j;
  }
  REQUIRE(j == r.column_names.size());
  REQUIRE_THROWS_AS(r.Column("v1/tau_u"), std::out_of_range);
  REQUIRE_THROWS_AS(r.Column("v4/Mp_x"), std::out_of_range);
  REQUIRE(r.Column("v4/Mp_y") == full.Column("v4/Mp_y"));
  // The typed reads follow the moved columns, and a dropped series is refused by name.
  for (std::size_t v = 0; v < r.vehicles.size(); ++v) {
    REQUIRE_FALSE(r.HasSeries(v, Signal::kTauU));
    REQUIRE(r.Series(v, Signal::kE) == full.Series(v, Signal::kE));
    REQUIRE(r.Series(v, Signal::kSaturated) == full.Series(v, Signal::kSaturated));
  }
  REQUIRE(r.Series("v4", Signal::kMpY) == full.Series("v4", Signal::kMpY));
  REQUIRE_THROWS_WITH(r.Series("v1", Signal::kTauU),
                      Catch::Contains("\"v1\" has no series \"tau_u\""));
  REQUIRE_THROWS_WITH(r.Series("v9", Signal::kE), Catch::Contains("no vehicle \"v9\""));
  REQUIRE(r.time == full.time);
}

}  // namespace
}  // namespace shoal::io
