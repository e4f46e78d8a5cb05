// The commands as calls (checks/commands/commands.h) and the report's stages built on them
// (checks/report/report.h): the call and the `shoal` command line of its request make the same
// files; the command lines say what differs from the tool's defaults; errors map to the tool's
// exit codes.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "checks/commands/commands.h"
#include "checks/report/report.h"
#include "core/common/validate.h"
#include "tests/common/files.h"
#include "tests/common/shoal_cli.h"

namespace {

namespace fs = std::filesystem;
using shoal::testing::ReadText;
using shoal::testing::RunShoal;
using shoal::testing::TempDir;
namespace commands = shoal::commands;

// The command line as the shell reads it (every word quoted).
std::string Shell(const std::vector<std::string>& args) {
  std::string s;
  for (const std::string& a : args) s += (s.empty() ? "'" : " '") + a + "'";
  return s;
}

// Runs `request` as a call into `dir/call` and through `shoal` with its CommandLine() into
// `dir/cli`; both must exit with `code`. Returns the two folders.
template <class Request>
std::pair<fs::path, fs::path> RunBothWays(Request request,
                                          int (*call)(const Request&, const commands::CommandIo&),
                                          const TempDir& dir, const std::string& leaf = "",
                                          int code = 0) {
  const fs::path via_call = dir.path() / "call", via_cli = dir.path() / "cli";
  std::ostringstream out, err;
  request.out = (via_call / leaf).string();
  REQUIRE(call(request, {&out, &err, false, nullptr}) == code);
  request.out = (via_cli / leaf).string();
  INFO(Shell(request.CommandLine()));
  REQUIRE(RunShoal(Shell(request.CommandLine()), dir.path() / "cli.log") == code);
  return {via_call, via_cli};
}

void RequireSameFile(const std::pair<fs::path, fs::path>& dirs, const std::string& file) {
  INFO(file);
  REQUIRE(fs::exists(dirs.first / file));
  REQUIRE(ReadText(dirs.first / file) == ReadText(dirs.second / file));
}

}  // namespace

TEST_CASE("Commands: simulate as a call and as its command line write the same bytes",
          "[cli][commands]") {
  const TempDir dir("shoal_commands_sim");
  commands::SimulateRequest r;
  r.scenario = "S1";
  r.overrides = {"vehicles[0].controller.n=4"};
  r.figures = shoal::io::FigureSet::kNone;
  const auto dirs = RunBothWays(r, &commands::RunSimulate, dir);
  RequireSameFile(dirs, "timeseries.csv");
  RequireSameFile(dirs, "summary.json");
  REQUIRE_FALSE(fs::exists(dirs.first / "formation.svg"));
}

TEST_CASE("Commands: certify --all, geometry and worst-case as calls match their command lines",
          "[cli][commands]") {
  SECTION("certify") {
    const TempDir dir("shoal_commands_cert");
    commands::CertifyCommandRequest r;
    r.scenario = "S1";
    r.certify.all = true;
    r.certify.theta = 0.6;
    const auto dirs = RunBothWays(r, &commands::RunCertify, dir, "certificates");
    RequireSameFile(dirs, "certificates/medusa-4.2.json");
  }
  SECTION("geometry") {
    const TempDir dir("shoal_commands_geometry");
    commands::GeometryCommandRequest r;
    r.scenario = "S1";
    r.options.footprint = {1.2, 0.5};
    r.options.certify.enabled = false;
    const auto dirs = RunBothWays(r, &commands::RunGeometry, dir);
    RequireSameFile(dirs, "geometry.json");
  }
  SECTION("geometry, a per-vehicle bound left to fall back") {
    // NaN: the measured v; the command line leaves that item empty.
    const TempDir dir("shoal_commands_geometry_gap");
    commands::GeometryCommandRequest r;
    r.scenario = "S1";
    r.options.certify.per_vehicle["medusa"] = {0.1, NAN, 0.0};
    const std::vector<std::string> line = r.CommandLine();
    const auto at = std::find(line.begin(), line.end(), "--vehicle-bounds");
    REQUIRE(at != line.end());
    REQUIRE(*(at + 1) == "medusa=0.1,,0");
    const auto dirs = RunBothWays(r, &commands::RunGeometry, dir);
    RequireSameFile(dirs, "geometry.json");
    const std::string json = shoal::testing::ReadText(dirs.first / "geometry.json");
    REQUIRE(json.find("--vehicle-bounds medusa") != std::string::npos);  // u~ and d~: given
  }
  SECTION("worst-case") {
    const TempDir dir("shoal_commands_worst");
    commands::WorstCaseCommandRequest r;
    r.scenario = "S1";
    r.search.compare_random = false;
    r.search.search.starts = 1;
    r.search.search.max_iterations = 3;
    r.search.search.screening_samples = 4;
    r.search.search.threads = 1;
    r.intervals = 10;
    r.search.config.bound = 0.015;
    const auto dirs = RunBothWays(r, &commands::RunWorstCase, dir);
    RequireSameFile(dirs, "worst.json");
  }
}

TEST_CASE("Commands: tune as a call matches its command line, negative ranges included",
          "[cli][commands]") {
  const TempDir dir("shoal_commands_tune");
  commands::TuneCommandRequest r;
  r.scenario = "S1";
  r.options.k = shoal::tune::Range{0.6, 0.604};
  r.options.n = shoal::tune::Range{4.98, 5.02};
  r.options.delta = shoal::tune::Range{-0.0201, -0.0199};
  r.options.divisions = 1;
  r.options.refinements = 0;
  r.options.threads = 1;
  const std::vector<std::string> line = r.CommandLine();
  REQUIRE(std::find(line.begin(), line.end(), "--delta=-0.0201,-0.0199") != line.end());
  const auto dirs = RunBothWays(r, &commands::RunTune, dir);
  RequireSameFile(dirs, "tuned-scenario.yaml");
  RequireSameFile(dirs, "certificate.json");
}

TEST_CASE("Commands: a request's command line names what differs from the tool's defaults",
          "[cli][commands]") {
  commands::WorstCaseCommandRequest w;
  w.scenario = "S2";
  w.out = "o";
  REQUIRE(w.CommandLine() == std::vector<std::string>{"worst-case", "S2", "--out", "o"});
  w.start = 70.0;
  w.signal = shoal::PerturbationSchedule::Kind::kCurrent;
  w.search.config.vehicle = "f1";
  w.search.config.manoeuvre.speed = 0.05;
  w.search.config.manoeuvre.rate = 0.01;
  REQUIRE(w.CommandLine() == std::vector<std::string>{"worst-case", "S2", "--vehicle", "f1",
                                                      "--signal", "current", "--start", "70",
                                                      "--manoeuvre", "0.05,0.01", "--out", "o"});
  commands::SimulateRequest s;
  s.scenario = "my scenario.yaml";
  s.overrides = {"current=[0.1, 0]"};
  s.monitors = false;
  REQUIRE(s.CommandLine() == std::vector<std::string>{"simulate", "my scenario.yaml", "--set",
                                                      "current=[0.1, 0]", "--no-monitors"});
  commands::CertifyCommandRequest c;
  c.scenario = "S1";
  c.certify.prop = shoal::proofs::Proposition::kClosedLoop;
  c.certify.threads = 2;
  REQUIRE(c.CommandLine() ==
          std::vector<std::string>{"certify", "S1", "--prop", "closed-loop", "--threads", "2"});
}

TEST_CASE("Commands: command lines the review found short: a screening fraction, a weak angle",
          "[cli][commands]") {
  // With --screen-fraction the tool screens by the fraction unless the count is given too.
  commands::WorstCaseCommandRequest w;
  w.scenario = "S1";
  w.search.search.budget_s = 10.0;
  w.search.search.screening_fraction = 0.5;
  const std::vector<std::string> line = w.CommandLine();
  const auto at = std::find(line.begin(), line.end(), "--screen-samples");
  REQUIRE(at != line.end());
  REQUIRE(*(at + 1) == "256");
  // The weak angle in degrees converts back to the request's radians (the tool's kDeg) whenever
  // some degree value does: every angle typed in degrees, and within an ulp otherwise (d * kDeg
  // does not reach every double).
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  auto degrees_of = [](double radians) {
    commands::GeometryCommandRequest g;
    g.scenario = "S1";
    g.options.weak_angle = radians;
    const std::vector<std::string> args = g.CommandLine();
    const auto it = std::find(args.begin(), args.end(), "--weak-angle");
    REQUIRE(it != args.end());
    return std::stod(*(it + 1));
  };
  for (const double typed : {0.1, 7.5, 22.5, 45.0, 73.92961488749027, 89.9}) {
    INFO(typed);
    REQUIRE(degrees_of(typed * kDeg) * kDeg == typed * kDeg);
  }
  const double review = 1.2903151945181224;  // no degree value gives it exactly
  REQUIRE(std::abs(degrees_of(review) * kDeg - review) <= std::nextafter(review, 2.0) - review);
}

TEST_CASE("Commands: a call leaves its streams' format as it found it", "[cli][commands]") {
  const TempDir dir("shoal_commands_format");
  std::ostringstream out, err;
  out << std::scientific;
  out.precision(10);
  const std::ios::fmtflags flags = out.flags();
  commands::SimulateRequest r;
  r.scenario = "S1";
  r.out = dir / "s";
  r.figures = shoal::io::FigureSet::kNone;
  REQUIRE(commands::RunSimulate(r, {&out, &err, false, nullptr}) == 0);
  REQUIRE(out.precision() == 10);
  REQUIRE(out.flags() == flags);
}

TEST_CASE("Commands: a bad request throws as the tool refuses it, and RunGuarded maps the codes",
          "[cli][commands]") {
  std::ostringstream out, err;
  commands::SimulateRequest s;
  s.scenario = "S1";
  s.max_steps = 0;
  REQUIRE_THROWS_WITH(commands::RunSimulate(s, {&out, &err, false, nullptr}),
                      Catch::Contains("--max-steps") && Catch::Contains("must be >= 1"));
  REQUIRE(commands::RunGuarded([&] { return commands::RunSimulate(s, {&out, &err}); }, err) == 2);
  REQUIRE_THAT(err.str(), Catch::Contains("shoal: error: --max-steps = 0"));
  std::ostringstream err3;
  REQUIRE(commands::RunGuarded([]() -> int { throw std::runtime_error("boom"); }, err3) == 3);
  REQUIRE(err3.str() == "shoal: internal error: boom\n");
  REQUIRE(commands::RunGuarded([] { return 1; }, err3) == 1);
}

TEST_CASE(
    "Commands: a report whose tune search is interrupted (Ctrl-C) stops with exit 130, the tune "
    "stage's partial report and no report",
    "[cli][commands][report][tune]") {
  const TempDir dir("shoal_commands_report_interrupt");
  shoal::report::ReportOptions o;
  o.out = (dir.path() / "out").string();
  o.worst_case = false;
  // What the tool's SIGINT handler does (checks/cli/interrupt.h), as the search starts: the flag.
  std::atomic<bool> stop{false};
  int searches = 0;
  const shoal::report::StageLogRunner runner{&stop, [&](bool searching) {
                                               if (searching) {
                                                 ++searches;
                                                 stop.store(true);
                                               }
                                             }};
  int code = 0;
  std::string what;
  try {
    (void)shoal::report::RunReport(o, runner);
  } catch (const shoal::report::StageError& e) {
    code = e.exit_code();
    what = e.what();
  }
  INFO(what);
  REQUIRE(code == shoal::report::kInterruptedExitCode);
  REQUIRE_THAT(what, Catch::Contains("interrupted during stage 'tune-S3'") &&
                         Catch::Contains("the report was not written"));
  REQUIRE(searches == 1);
  REQUIRE_FALSE(fs::exists(dir.path() / "out" / "report.md"));
  REQUIRE_FALSE(fs::exists(dir.path() / "out" / "report.json"));
  const std::string tune = ReadText(dir.path() / "out" / "S3" / "tune" / "tune.json");
  REQUIRE_THAT(tune, Catch::Contains("\"interrupted\": true"));
  REQUIRE_THAT(ReadText(dir.path() / "out" / "logs" / "tune-S3.log"),
               Catch::Contains("tune: interrupted after 0 candidates"));
  // A stage that fails otherwise is exit 1 (the tool's), as before.
  try {
    (void)shoal::report::RunReport(o, [](const shoal::report::Stage&) { return 2; });
    FAIL("no StageError");
  } catch (const shoal::report::StageError& e) {
    REQUIRE(e.exit_code() == 1);
  }
}

TEST_CASE("Commands: the report's stages are calls whose command lines are the tool's",
          "[cli][commands][report]") {
  const TempDir dir("shoal_commands_report");
  shoal::report::ReportOptions o;
  o.out = (dir.path() / "out").string();
  o.worst_case = false;
  const std::vector<shoal::report::Stage> stages = shoal::report::PlanStages(o);
  REQUIRE(stages.size() == 7);
  for (const shoal::report::Stage& s : stages) {
    INFO(s.name);
    REQUIRE(s.run);
    REQUIRE(s.args.size() >= 4);
    REQUIRE(s.name.rfind(s.args[0] + "-", 0) == 0);  // "certify-S3" runs `shoal certify`
    REQUIRE(s.args[s.args.size() - 2] == "--out");
  }
  REQUIRE(stages[1].args ==
          std::vector<std::string>{"certify", "S3", "--all", "--out", o.out + "/S3/certificates"});
  // A stage that fails writes the tool's message to its log and returns the tool's code.
  fs::create_directories(dir.path() / "out" / "logs");
  shoal::report::Stage bad = stages[0];
  bad.run = [](const commands::CommandIo& io) {
    commands::SimulateRequest r;
    r.scenario = "S9";
    return commands::RunSimulate(r, io);
  };
  REQUIRE(shoal::report::RunStageToLog(bad) == 2);
  REQUIRE_THAT(ReadText(bad.log), Catch::Contains("shoal: error: S9: not a built-in scenario"));
}
