#include "core/io/outputs.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <catch2/catch.hpp>

#include "tests/common/files.h"
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/common/validate.h"
#include "core/io/scenario_yaml.h"
#include "core/sim/simulation.h"

namespace shoal::io {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::ReadText;
using testing::TempDir;

std::vector<std::string> Split(const std::string& line, char separator) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, separator)) cells.push_back(cell);
  if (!line.empty() && line.back() == separator) cells.push_back("");
  return cells;
}

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  std::size_t Column(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    REQUIRE(it != header.end());
    return static_cast<std::size_t>(it - header.begin());
  }
};

// Parses the CSV strictly: every row has as many cells as the header, every cell is a number.
Csv ParseCsv(const std::string& text) {
  REQUIRE(!text.empty());
  REQUIRE(text.back() == '\n');
  std::istringstream in(text);
  std::string line;
  Csv csv;
  REQUIRE(std::getline(in, line));
  csv.header = Split(line, ',');
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = Split(line, ',');
    REQUIRE(cells.size() == csv.header.size());
    std::vector<double> row;
    for (const std::string& cell : cells) {
      std::size_t used = 0;
      row.push_back(std::stod(cell, &used));
      REQUIRE(used == cell.size());
    }
    csv.rows.push_back(row);
  }
  return csv;
}

// True if the text spells a non-finite number as a word: nan, inf, infinity (any case).
bool HasNonFiniteToken(const std::string& text) {
  static const std::regex kToken("(^|[^A-Za-z_])(nan|inf|infinity)([^A-Za-z_]|$)",
                                 std::regex::icase);
  return std::regex_search(text, kToken);
}

bool SameBits(double a, double b) {
  std::uint64_t x = 0;
  std::uint64_t y = 0;
  std::memcpy(&x, &a, sizeof a);
  std::memcpy(&y, &b, sizeof b);
  return x == y;
}

const std::vector<std::string> kTrackingSignals = {"x",   "y",   "psi", "u", "v",    "r",   "u_d",
                                                   "r_d", "e_x", "e_y", "e", "pd_x", "pd_y"};

TEST_CASE("Outputs: the CSV header is t, then <vehicle>/<signal> for every tracking signal",
          "[io][outputs]") {
  const Scenario s = LoadScenario("S1", {"duration=20"});
  const SimulationResult result = Simulate(s);
  const Csv csv = ParseCsv(FormatTimeseriesCsv(result));
  REQUIRE(csv.header.front() == "t");
  REQUIRE(csv.header.size() == 1 + VehicleSignals().size());
  for (std::size_t i = 1; i < csv.header.size(); ++i) {
    REQUIRE_THAT(csv.header[i], Catch::StartsWith("medusa/"));
    REQUIRE(csv.header[i] == "medusa/" + std::string(SignalName(VehicleSignals()[i - 1])));
  }
  for (const std::string& signal : kTrackingSignals) {
    INFO("signal " << signal);
    REQUIRE(std::count(csv.header.begin(), csv.header.end(), "medusa/" + signal) == 1);
  }
}

TEST_CASE("Outputs: two vehicles get their own columns, in vehicle order", "[io][outputs]") {
  const Scenario s = LoadScenarioFile(std::string(SHOAL_SOURCE_DIR) +
                                      "/tests/data/scenarios/good_heading_surge.yaml");
  const Csv csv = ParseCsv(FormatTimeseriesCsv(Simulate(s)));
  const std::size_t n = VehicleSignals().size();
  REQUIRE(csv.header.size() == 1 + 2 * n);
  REQUIRE(csv.header[1] == "hs/x");
  REQUIRE(csv.header[n] == "hs/saturated");  // the last signal: the thrusters' flag
  REQUIRE(csv.header[n + 1] == "oi/x");
  for (const std::string& signal : kTrackingSignals) {
    REQUIRE(csv.Column("hs/" + signal) < csv.Column("oi/" + signal));
  }
}

TEST_CASE("Outputs: CSV rows come at output_rate and read back to the same doubles",
          "[io][outputs]") {
  // duration 20 s at dt = 0.01 s; rates whose period is a whole number of steps.
  for (const auto& [rate, rows] :
       std::vector<std::pair<double, std::size_t>>{{10.0, 201}, {4.0, 81}, {100.0, 2001}}) {
    DYNAMIC_SECTION("output_rate " << rate) {
      const Scenario s = LoadScenario("S1", {"duration=20", "output_rate=" + FormatValue(rate)});
      const SimulationResult result = Simulate(s);
      const std::string text = FormatTimeseriesCsv(result);
      const Csv csv = ParseCsv(text);
      REQUIRE(csv.rows.size() == rows);
      REQUIRE(csv.rows.front()[0] == 0.0);
      REQUIRE(csv.rows.back()[0] == Approx(20.0).margin(1e-9));
      for (std::size_t k = 0; k < csv.rows.size(); ++k) {
        REQUIRE(csv.rows[k][0] == Approx(static_cast<double>(k) / rate).margin(1e-9));
        REQUIRE(SameBits(csv.rows[k][0], result.time[k]));
        for (std::size_t c = 0; c < result.columns.size(); ++c) {
          if (!SameBits(csv.rows[k][c + 1], result.columns[c][k])) {
            FAIL("row " << k << " column " << csv.header[c + 1] << " does not read back exactly");
          }
        }
      }
    }
  }
}

TEST_CASE("Outputs: CSV signals agree with each other and with the mission", "[io][outputs]") {
  const Scenario s = LoadScenario("S1", {"duration=20"});
  const Csv csv = ParseCsv(FormatTimeseriesCsv(Simulate(s)));
  const std::size_t x = csv.Column("medusa/x"), y = csv.Column("medusa/y"),
                    psi = csv.Column("medusa/psi");
  const std::size_t e_x = csv.Column("medusa/e_x"), e_y = csv.Column("medusa/e_y"),
                    e = csv.Column("medusa/e");
  const std::size_t pd_x = csv.Column("medusa/pd_x"), pd_y = csv.Column("medusa/pd_y");
  // The first row is the scenario's initial state, and the target at the mission start.
  REQUIRE(csv.rows[0][x] == s.vehicles[0].initial(0));
  REQUIRE(csv.rows[0][y] == s.vehicles[0].initial(1));
  REQUIRE(csv.rows[0][psi] == s.vehicles[0].initial(2));
  REQUIRE(csv.rows[0][pd_x] == s.mission.start_I(0));
  REQUIRE(csv.rows[0][pd_y] == s.mission.start_I(1));
  const Mission mission(s.mission);
  for (const std::vector<double>& row : csv.rows) {
    // e = R(psi)^T (p - pd) (4.1), and the target moves along the mission.
    const Vector2<double> e_B =
        Rotation(row[psi]).transpose() *
        (Vector2<double>(row[x], row[y]) - Vector2<double>(row[pd_x], row[pd_y]));
    REQUIRE(row[e_x] == Approx(e_B(0)).margin(1e-9));
    REQUIRE(row[e_y] == Approx(e_B(1)).margin(1e-9));
    REQUIRE(row[e] == Approx(std::hypot(row[e_x], row[e_y])).margin(1e-12));
    const PathSample<double> target = mission.Evaluate(row[0]);
    REQUIRE(row[pd_x] == Approx(target.pd_I(0)).margin(1e-9));
    REQUIRE(row[pd_y] == Approx(target.pd_I(1)).margin(1e-9));
  }
}

TEST_CASE("Outputs: the summary has per-segment statistics consistent with the CSV",
          "[io][outputs]") {
  // 300 s reach the fifth and last segment of the lawnmower (the whole mission is 365.66 s).
  const Scenario s = LoadScenario("S1", {"duration=300"});
  const SimulationResult result = Simulate(s);
  const Csv csv = ParseCsv(FormatTimeseriesCsv(result));
  const json j = json::parse(FormatSummaryJson(s, result));
  REQUIRE(j.at("scenario") == "tt-lawnmower");
  REQUIRE(j.at("title") == s.title);
  REQUIRE(j.at("dt").get<double>() == s.dt);
  REQUIRE(j.at("duration").get<double>() == Approx(300.0).margin(1e-9));
  REQUIRE(csv.rows.back()[0] == Approx(300.0).margin(1e-9));
  REQUIRE(j.at("vehicles").size() == 1);
  const json& v = j.at("vehicles").at(0);
  REQUIRE(v.at("name") == "medusa");
  REQUIRE(v.at("controller") == "outer-inner");
  const json& segments = v.at("segments");
  REQUIRE(segments.size() == s.mission.segments.size());

  const std::size_t t_col = 0, e_col = csv.Column("medusa/e"),
                    seg_col = csv.Column("medusa/segment");
  double overall_max = 0.0;
  for (std::size_t i = 0; i < segments.size(); ++i) {
    INFO("segment " << i);
    const json& seg = segments.at(i);
    REQUIRE(seg.at("segment").get<int>() == static_cast<int>(i));
    REQUIRE(seg.at("kind") ==
            (s.mission.segments[i].kind == SegmentSpec::Kind::kLine ? "line" : "arc"));
    const double t_start = seg.at("t_start"), t_end = seg.at("t_end");
    const double max_e = seg.at("max_e"), rms_e = seg.at("rms_e"), final_e = seg.at("final_e");
    REQUIRE(t_start < t_end);
    if (i == 0) REQUIRE(t_start == 0.0);
    if (i > 0)
      REQUIRE(t_start == Approx(segments.at(i - 1).at("t_end").get<double>() + s.dt).margin(1e-9));
    if (i + 1 == segments.size()) REQUIRE(t_end == Approx(csv.rows.back()[0]).margin(1e-9));
    // The rows of this segment (the CSV samples every 10th step of the statistics).
    std::vector<double> e;
    for (const std::vector<double>& row : csv.rows) {
      if (row[seg_col] != static_cast<double>(i)) continue;
      REQUIRE(row[t_col] >= t_start - 1e-9);
      REQUIRE(row[t_col] <= t_end + 1e-9);
      e.push_back(row[e_col]);
    }
    REQUIRE(e.size() >= 10);
    // |e| moves at most this much between two rows of the segment, hence also between a row
    // and the integration steps next to it.
    double max_step = 0.0;
    for (std::size_t k = 1; k < e.size(); ++k)
      max_step = std::max(max_step, std::abs(e[k] - e[k - 1]));
    const double rows_max = *std::max_element(e.begin(), e.end());
    const double rows_min = *std::min_element(e.begin(), e.end());
    double sum2 = 0.0;
    for (double value : e) sum2 += value * value;
    const double rows_rms = std::sqrt(sum2 / static_cast<double>(e.size()));
    REQUIRE(max_e >= rows_max);
    REQUIRE(max_e <= rows_max + max_step);
    REQUIRE(rms_e >= rows_min);
    REQUIRE(rms_e <= max_e);
    REQUIRE(rms_e == Approx(rows_rms).epsilon(0.005));
    REQUIRE(std::abs(final_e - e.back()) <= max_step);
    if (i + 1 == segments.size()) REQUIRE(final_e == csv.rows.back()[e_col]);
    overall_max = std::max(overall_max, max_e);
  }
  REQUIRE(v.at("max_e").get<double>() == overall_max);
  REQUIRE(v.at("final_e").get<double>() == segments.back().at("final_e").get<double>());
  // S1 converges: the tracking error at the end is a fraction of the initial 10 m.
  REQUIRE(segments.at(0).at("max_e").get<double>() > 10.0);
  REQUIRE(v.at("final_e").get<double>() < 0.1);
}

// The summary's t_end and final_e are taken at the last step, so that instant must be a row even
// when the duration is not a whole number of output periods (S1's own mission: 365.66 s, 36567
// steps of 0.01 s, ends at 365.67 s).
TEST_CASE("Outputs: the last CSV row is the end of the run, whatever the duration",
          "[io][outputs]") {
  for (const char* duration : {"0", "10.05"}) {
    DYNAMIC_SECTION("duration " << duration) {
      const Scenario s = LoadScenario("S1", {std::string("duration=") + duration});
      const SimulationResult result = Simulate(s);
      const Csv csv = ParseCsv(FormatTimeseriesCsv(result));
      REQUIRE(csv.rows.back()[0] == Approx(result.duration).margin(1e-9));
      REQUIRE(csv.rows.back()[0] == Approx(result.vehicles[0].segments.back().t_end).margin(1e-9));
      REQUIRE(csv.rows.back()[csv.Column("medusa/e")] ==
              result.vehicles[0].segments.back().final_e);
    }
  }
}

TEST_CASE("Outputs: a non-finite statistic is written as JSON null, never as a number",
          "[io][outputs]") {
  SimulationResult r;
  r.dt = 0.01;
  r.duration = 1.0;
  SegmentSummary seg;
  seg.kind = "line";
  seg.t_end = 1.0;
  seg.max_e = std::numeric_limits<double>::quiet_NaN();
  seg.rms_e = std::numeric_limits<double>::infinity();
  seg.final_e = 0.5;
  VehicleSummary vehicle;
  vehicle.name = "a";
  vehicle.controller = "outer-inner";
  vehicle.segments = {seg};
  r.vehicles.push_back(vehicle);
  const std::string text = FormatSummaryJson(MakeBuiltinScenario("S1"), r);
  REQUIRE_FALSE(HasNonFiniteToken(text));
  const json j = json::parse(text);
  const json& s = j.at("vehicles").at(0).at("segments").at(0);
  REQUIRE(s.at("max_e").is_null());
  REQUIRE(s.at("rms_e").is_null());
  REQUIRE(s.at("final_e").get<double>() == 0.5);
}

TEST_CASE("Outputs: the non-finite check finds nan and inf and nothing else", "[io][outputs]") {
  REQUIRE(HasNonFiniteToken("t,a\n0,nan\n"));
  REQUIRE(HasNonFiniteToken("t,a\n0,-inf\n"));
  REQUIRE(HasNonFiniteToken("{\"max_e\": NaN}"));
  REQUIRE(HasNonFiniteToken("<text>Infinity</text>"));
  REQUIRE_FALSE(HasNonFiniteToken("t,medusa/x\n0,1e-300\n"));
  REQUIRE_FALSE(HasNonFiniteToken("Northing, Easting, info, finance, inflow"));
}

TEST_CASE("Outputs: WriteSimulationOutputs writes every file, none with a NaN or an infinity",
          "[io][outputs]") {
  const std::vector<std::string> expected = {
      "timeseries.csv",     "summary.json", "scenario.yaml", "trajectory.svg",
      "tracking_error.svg", "speeds.svg",   "yaw_rate.svg",  "tracking.svg"};
  SECTION("S1, outer-inner, continuous") {
    TempDir dir;
    const Scenario s = LoadScenario("S1", {"duration=20"});
    const SimulationResult result = Simulate(s);
    const std::vector<std::string> written = WriteSimulationOutputs(s, result, dir.path().string());
    std::set<std::string> names;
    for (const std::string& path : written) names.insert(fs::path(path).filename().string());
    for (const std::string& file : expected) {
      INFO("file " << file);
      REQUIRE(names.count(file) == 1);
      REQUIRE(fs::file_size(dir.path() / file) > 0);
      REQUIRE_FALSE(HasNonFiniteToken(ReadText(dir.path() / file)));
    }
    // Every file in the folder is one it reported; no temporary file is left behind.
    for (const fs::directory_entry& entry : fs::directory_iterator(dir.path())) {
      INFO("file " << entry.path());
      REQUIRE(names.count(entry.path().filename().string()) == 1);
    }
    REQUIRE(names.size() == written.size());
    REQUIRE(ReadText(dir.path() / "timeseries.csv") == FormatTimeseriesCsv(result));
    REQUIRE(ReadText(dir.path() / "summary.json") == FormatSummaryJson(s, result));
    // The scenario written is the one that ran, overrides included.
    const Scenario back = LoadScenarioFile((dir.path() / "scenario.yaml").string());
    REQUIRE(back.duration == 20.0);
    REQUIRE(EmitScenarioYaml(back) == EmitScenarioYaml(s));
  }
  SECTION("two vehicles, heading-surge and full-information, discrete, with a current") {
    TempDir dir;
    const Scenario s = LoadScenarioFile(std::string(SHOAL_SOURCE_DIR) +
                                        "/tests/data/scenarios/good_heading_surge.yaml");
    WriteSimulationOutputs(s, Simulate(s), dir.path().string());
    // Three shared files, then five figures per vehicle, prefixed with its name.
    std::set<std::string> names;
    for (const fs::directory_entry& entry : fs::directory_iterator(dir.path())) {
      names.insert(entry.path().filename().string());
      INFO("file " << entry.path());
      REQUIRE_FALSE(HasNonFiniteToken(ReadText(entry.path())));
    }
    for (const std::string& name : names) REQUIRE(name.front() != '.');  // no temporary file left
    for (const char* file : {"timeseries.csv", "summary.json", "scenario.yaml"})
      REQUIRE(names.count(file) == 1);
    for (const std::string vehicle : {"hs", "oi"}) {
      for (const char* file :
           {"trajectory.svg", "tracking_error.svg", "speeds.svg", "yaw_rate.svg", "tracking.svg"}) {
        INFO("file " << vehicle + "_" + file);
        REQUIRE(names.count(vehicle + "_" + file) == 1);
      }
    }
    const json j = json::parse(ReadText(dir.path() / "summary.json"));
    REQUIRE(j.at("vehicles").size() == 2);
    REQUIRE(j.at("vehicles").at(0).at("controller") == "heading-surge");
    REQUIRE(j.at("vehicles").at(1).at("controller") == "full-information");
  }
}

TEST_CASE("Outputs: headings are drawn unwrapped, from a start between 0 and 360 deg",
          "[io][outputs]") {
  // Through North (0 / 360 deg) and back, twice around, with a gap: no jump of 360.
  constexpr double kDeg = math::kPi / 180.0;
  const std::vector<double> psi{350 * kDeg,  10 * kDeg, -20 * kDeg,  170 * kDeg,
                                -170 * kDeg, NAN,       -150 * kDeg, 2 * 360 * kDeg};
  const std::vector<double> d = UnwrappedDegrees(psi);
  REQUIRE(d.size() == psi.size());
  const std::vector<double> expected{350, 370, 340, 170, 190, NAN, 210, 360};
  for (std::size_t k = 0; k < d.size(); ++k) {
    CAPTURE(k);
    if (std::isnan(expected[k])) {
      CHECK(std::isnan(d[k]));
    } else {
      CHECK(d[k] == Approx(expected[k]).margin(1e-9));
    }
  }
  CHECK(UnwrappedDegrees({-90 * kDeg}).front() == Approx(270.0));
  CHECK(UnwrappedDegrees({}).empty());
}

TEST_CASE("Outputs: the formation figure draws the vehicles' outlines with a legend entry",
          "[io][outputs]") {
  const Scenario scenario = LoadScenario("S2");
  const SimulationResult r = Simulate(scenario);
  const fs::path dir = fs::temp_directory_path() / "shoal_outlines_test";
  fs::remove_all(dir);
  WriteSimulationOutputs(scenario, r, dir.string());
  std::ifstream in(dir / "formation.svg");
  const std::string svg((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK(svg.find(">vehicles at t = 73, 146, 219, 293 s<") != std::string::npos);
  // Three vehicles at four instants: 12 closed black outlines.
  std::size_t outlines = 0;
  for (std::size_t pos = svg.find("stroke=\"#000000\""); pos != std::string::npos;
       pos = svg.find("stroke=\"#000000\"", pos + 1)) {
    ++outlines;
  }
  CHECK(outlines == 12 + 1);  // and the legend's sample
  fs::remove_all(dir);
}

}  // namespace
}  // namespace shoal::io
