// `shoal geometry`: files, exit codes and bad input.
#include <sys/wait.h>

#include <catch2/catch.hpp>

#include "tests/common/shoal_cli.h"
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/common/files.h"

namespace {

namespace fs = std::filesystem;
using shoal::testing::ReadText;
using shoal::testing::TempDir;

using shoal::testing::RunShoal;

TEST_CASE("GeometryCli: S3 writes geometry.json and the figures and exits 0", "[cli][geometry]") {
  const TempDir dir("shoal_geometry_cli");
  REQUIRE(RunShoal("geometry S3 --out '" + dir / "out" + "'", dir / "a.log") == 0);
  const std::string log = ReadText(dir / "a.log");
  REQUIRE(log.find("verdict: passed") != std::string::npos);
  for (const char* file :
       {"geometry.json", "geometry.svg", "closest_approaches.svg", "conditioning.svg"}) {
    REQUIRE(fs::exists(fs::path(dir / "out") / file));
  }
  const nlohmann::json j = nlohmann::json::parse(ReadText(fs::path(dir / "out") / "geometry.json"));
  REQUIRE(j["scenario"] == "morph-5");
  REQUIRE(j["separation"]["pairs"].size() == 10);
  REQUIRE(j["separation"]["minimum"]["a"] == "v4");
  REQUIRE(j["certified_separation"]["verdict"] == "passed");
  REQUIRE(j["certified_separation"]["proof"]["certified_margin"].get<double>() > 0.0);
  REQUIRE(j["acoustic_reach"]["gcv"] == "v2");
  REQUIRE(j["range_only"]["followers"].size() == 2);
  REQUIRE(j["range_only"]["followers"][0]["along_mission"]["t"].size() > 300);
  REQUIRE(j["range_only"]["followers"][0]["weak_stretches"].empty());
  REQUIRE(j["exit_code"] == 0);
  const std::string svg = ReadText(fs::path(dir / "out") / "geometry.svg");
  REQUIRE(svg.find("closest approach per pair") != std::string::npos);
}

TEST_CASE("GeometryCli: a violated safety radius exits 1, naming the pair", "[cli][geometry]") {
  const TempDir dir("shoal_geometry_cli");
  REQUIRE(RunShoal("geometry S3 --no-certify --min-separation 3.5 --out '" + dir / "out" + "'",
                   dir / "a.log") == 1);
  const std::string log = ReadText(dir / "a.log");
  REQUIRE(log.find("safety radius 3.500 m: VIOLATED") != std::string::npos);
  REQUIRE(log.find("v4-v5 from t = ") != std::string::npos);
  REQUIRE(RunShoal("geometry S3 --no-certify --min-separation 2 --out '" + dir / "b" + "'",
                   dir / "b.log") == 0);
}

TEST_CASE("GeometryCli: bad input exits 2 with the field, the value and the rule",
          "[cli][geometry]") {
  const TempDir dir("shoal_geometry_cli");
  const std::string out = " --out '" + dir / "out" + "'";
  REQUIRE(RunShoal("geometry S3 --footprint -1x0.45" + out, dir / "a.log") == 2);
  REQUIRE(ReadText(dir / "a.log").find("--footprint.length = -1: must be finite and >= 0") !=
          std::string::npos);
  REQUIRE(RunShoal("geometry S3 --vehicle-footprint v2=1.0x-0.2" + out, dir / "b.log") == 2);
  REQUIRE(ReadText(dir / "b.log")
              .find("--vehicle-footprint v2.width = -0.2: must be finite and >= 0") !=
          std::string::npos);
  REQUIRE(RunShoal("geometry S3 --footprint 1.0by0.45" + out, dir / "c.log") == 2);
  REQUIRE(ReadText(dir / "c.log").find("--footprint = 1.0by0.45: must be LENGTHxWIDTH") !=
          std::string::npos);
  REQUIRE(RunShoal("geometry S3 --min-separation nan" + out, dir / "d.log") == 2);
  REQUIRE(ReadText(dir / "d.log").find("--min-separation = nan: must be finite and >= 0") !=
          std::string::npos);
  REQUIRE(RunShoal("geometry S3 --min-separation inf" + out, dir / "e.log") == 2);
  REQUIRE(ReadText(dir / "e.log").find("--min-separation = inf: must be finite and >= 0") !=
          std::string::npos);
  const std::string no_vehicles =
      std::string(SHOAL_SOURCE_DIR) + "/tests/data/scenarios/bad_no_vehicles.yaml";
  REQUIRE(RunShoal("geometry '" + no_vehicles + "'" + out, dir / "f.log") == 2);
  REQUIRE(ReadText(dir / "f.log").find("vehicles = []: a scenario needs at least one vehicle") !=
          std::string::npos);
  REQUIRE(RunShoal("geometry S3 --vehicle-bounds v7=0.1,0.1,0.1" + out, dir / "g.log") == 2);
  REQUIRE(ReadText(dir / "g.log").find("--vehicle-bounds = v7: no vehicle has this name") !=
          std::string::npos);
  REQUIRE_FALSE(fs::exists(fs::path(dir / "out") / "geometry.json"));
}

}  // namespace
