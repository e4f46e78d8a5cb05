// `shoal report` (checks/report/report.h, docs/report.md) on a reduced configuration: the tables,
// the figures, numbers that agree with the stages' JSON files, and a failing stage.
#include <filesystem>
#include <regex>
#include <sstream>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "tests/common/files.h"
#include "tests/common/shoal_cli.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using shoal::testing::ReadText;
using shoal::testing::RunShoal;

// As the report prints numbers: 4 significant digits.
std::string Num(double x) {
  std::ostringstream s;
  s.precision(4);
  s << x;
  return s.str();
}

json ReadJson(const fs::path& path) { return json::parse(ReadText(path)); }

// The markdown row whose first cell starts with `label`.
std::string Row(const std::string& md, const std::string& label) {
  const std::size_t at = md.find("| " + label);
  REQUIRE(at != std::string::npos);
  return md.substr(at, md.find('\n', at) - at);
}

// A reduced configuration: one tune box without refinement, one short Ipopt start, no S4.
const char* kReduced =
    "--realism none --tune-refinements 0 --worst-starts 1 --worst-iterations 3 --worst-intervals "
    "10 --threads 2";

TEST_CASE(
    "ReportCli: the report has a table per stage, every figure, and the numbers of the stages' "
    "files",
    "[cli][report]") {
  const shoal::testing::TempDir tmp("shoal_report");
  const fs::path out = tmp.path() / "out";
  REQUIRE(RunShoal("report --out '" + out.string() + "' " + kReduced, tmp.path() / "report.log") ==
          0);
  const std::string md = ReadText(out / "report.md");
  for (const char* heading :
       {"## The thesis's gains against the tuned gains", "## 1. Simulation: S3",
        "## 2. Simulation with the Ch. 6 realism: none", "## 3. Certificates", "## 4. Worst case",
        "## 5. Geometry", "## 6. Tune", "## 7. The tuned scenario in simulation", "## Reproduce"}) {
    INFO(heading);
    REQUIRE(md.find(heading) != std::string::npos);
  }
  // The Ch. 6 scenario that is not built in is skipped, in words.
  REQUIRE(md.find("Skipped: none (the sea-trial scenario with the Ch. 6 realism) is not a built-in "
                  "scenario") != std::string::npos);
  // No wall time in the report (it is the same bytes on every run).
  REQUIRE(md.find("seconds") == std::string::npos);

  // Numbers against the stages' files.
  const json tune = ReadJson(out / "S3/tune/tune.json");
  const json report = ReadJson(out / "report.json");
  const json& cmp = report["comparison"];
  REQUIRE(cmp["tune_bound_e"]["thesis"] == tune["scenario_gains"]["bound_e"]);
  REQUIRE(cmp["tune_bound_e"]["tuned"] == tune["chosen"]["box"]["bound_e"]);
  REQUIRE(cmp["k"]["tuned"] == tune["chosen"]["k"]);
  const std::string bound_row =
      Row(md, "certified \\|e\\| bound, input bounds measured with the thesis's gains");
  // One input-bound policy: tune's bound for the thesis's gains is certify's, widened only by the
  // tuned box's deltas (-0.0201 to -0.0199 against -0.02).
  REQUIRE(cmp["tune_bound_e"]["thesis"].get<double>() >=
          cmp["certify_bound_e"]["thesis"].get<double>());
  REQUIRE(cmp["tune_bound_e"]["thesis"].get<double>() <=
          1.01 * cmp["certify_bound_e"]["thesis"].get<double>());
  REQUIRE(bound_row.find("| " + Num(tune["scenario_gains"]["bound_e"].get<double>()) + " | " +
                         Num(tune["chosen"]["box"]["bound_e"].get<double>()) + " |") !=
          std::string::npos);
  const json geometry = ReadJson(out / "S3/geometry/geometry.json");
  const json tuned_geometry = ReadJson(out / "S3-tuned/geometry/geometry.json");
  REQUIRE(cmp["min_separation"]["thesis"] == geometry["separation"]["minimum"]["distance"]);
  REQUIRE(cmp["certified_separation_margin"]["tuned"] ==
          tuned_geometry["certified_separation"]["proof"]["certified_margin"]);
  const json worst = ReadJson(out / "S3/worst-case/worst.json");
  REQUIRE(cmp["worst_peak_e_prime"]["thesis"] == worst["objective"]["value"]);
  REQUIRE(Row(md, "worst peak \\|e'\\| found (m)")
              .find("| " + Num(worst["objective"]["value"].get<double>()) + " |") !=
          std::string::npos);
  // The certificate's bound, read back from the certificate file.
  const std::string cert = ReadText(out / "S3/certificates/v1-4.2.json");
  const std::size_t at = cert.find("\"ultimate_bound_e\"");
  REQUIRE(at != std::string::npos);
  const std::string decimal = cert.substr(cert.find("\"decimal\"", at), 80);
  const double hi = std::stod(decimal.substr(decimal.find(',') + 1));
  REQUIRE(cmp["certify_bound_e"]["thesis"].get<double>() == Approx(hi).epsilon(1e-12));
  REQUIRE(Row(md, "v1 | 4.2 | passed").find("ultimate_bound_e <= " + Num(hi)) != std::string::npos);
  // Every candidate of tune.json has its row.
  REQUIRE(tune["candidates"].size() == 1);
  REQUIRE(md.find("| 0 | [0.6, 0.604] | [4.98, 5.02] | [-0.0201, -0.0199] | passed | " +
                  Num(tune["candidates"][0]["bound_e"].get<double>()) + " |") != std::string::npos);

  // Every figure the report links exists, and every SVG of the simulation is linked.
  const std::regex link(R"(\]\(([^)]+\.svg)\))");
  int figures = 0;
  for (std::sregex_iterator it(md.begin(), md.end(), link), end; it != end; ++it, ++figures) {
    INFO((*it)[1].str());
    REQUIRE(fs::exists(out / (*it)[1].str()));
  }
  REQUIRE(figures > 20);
  for (const fs::directory_entry& e : fs::directory_iterator(out / "S3")) {
    if (e.path().extension() == ".svg")
      REQUIRE(md.find("(S3/" + e.path().filename().string() + ")") != std::string::npos);
  }
}

TEST_CASE(
    "ReportCli: a failing stage stops the report with a message naming the stage and its error",
    "[cli][report][errors]") {
  const shoal::testing::TempDir tmp("shoal_report_fail");
  const fs::path out = tmp.path() / "out";
  // A tune box that reaches delta = 0: the tune stage exits 2.
  REQUIRE(RunShoal("report --out '" + out.string() + "' --no-worst-case --tune-delta=-0.01,0.01 " +
                       kReduced,
                   tmp.path() / "report.log") == 1);
  const std::string log = ReadText(tmp.path() / "report.log");
  INFO(log);
  REQUIRE(log.find("stage 'tune-S3' failed with exit code 2") != std::string::npos);
  REQUIRE(log.find("the report was not written") != std::string::npos);
  REQUIRE(log.find("tune.delta") != std::string::npos);  // the stage's own error, from its log
  REQUIRE(!fs::exists(out / "report.md"));
  // Bad options of the report itself.
  REQUIRE(RunShoal("report --out '' --realism none", tmp.path() / "bad.log") == 2);
  REQUIRE(ReadText(tmp.path() / "bad.log").find("--out") != std::string::npos);
}

}  // namespace
