// Hardening, second round (issue 21): extreme magnitudes and unbounded work are refused up front
// with the field and the allowed range, files are read with a byte cap as they are read, options
// are never silently replaced, and output problems are user errors (exit 2) found before a search.
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <catch2/catch.hpp>

#include "core/common/validate.h"
#include "core/io/atomic_file.h"
#include "core/io/scenario_yaml.h"
#include "core/sim/scenario.h"
#include "tests/common/files.h"
#include "tests/common/shoal_cli.h"

namespace shoal {
namespace {

using testing::ReadText;
using testing::RunShoal;
using testing::TempDir;

std::string Refusal(const std::string& text) {
  try {
    io::ParseScenarioYaml(text, "t.yaml");
  } catch (const ParameterError& e) {
    return e.what();
  }
  return "(accepted)";
}

const char* kBody = "mission: {segments: [{line: 40}]}\nvehicles:\n  - name: a\n";

TEST_CASE("Round2: extreme durations, steps and names are refused with the allowed range",
          "[hardening]") {
  // duration 1e9 reserved rows up front (bad_alloc); now a range.
  REQUIRE_THAT(Refusal(std::string("duration: 1e9\n") + kBody),
               Catch::Contains("t.yaml:1: duration = 1e+09: must be in [0, 1e+06] s"));
  // A subnormal step is a number, just not a step.
  REQUIRE_THAT(Refusal(std::string("dt: 4.9e-324\n") + kBody),
               Catch::Contains("dt = 4.94066e-324: must be a number of seconds in [1e-05, 1]"));
  // Too many steps for the cap: named, with the way to raise it.
  REQUIRE_THAT(Refusal(std::string("dt: 1e-5\nduration: 1e6\n") + kBody),
               Catch::Contains("more than max_steps = 100000000"));
  REQUIRE_NOTHROW(io::ParseScenarioYaml(std::string("dt: 1e-5\nduration: 2000\n") + kBody, "t.yaml",
                                        {}, 300000000));
  // A step longer than the run.
  REQUIRE_THAT(Refusal(std::string("dt: 0.5\noutput_rate: 2\nduration: 0.2\n") + kBody),
               Catch::Contains("must not exceed the run's duration"));
  // A name that would put out/<name> elsewhere.
  for (const char* name : {"../escape", "/abs", ".hidden", "a b"}) {
    INFO(name);
    REQUIRE_THAT(Refusal(std::string("name: \"") + name + "\"\n" + kBody),
                 Catch::Contains("it names the default output folder"));
  }
  REQUIRE_NOTHROW(io::ParseScenarioYaml(std::string("name: my-run_2.b+c\n") + kBody, "t.yaml"));
  // A target faster than any marine vehicle, an offset beyond acoustic range, a list as a key.
  REQUIRE_THAT(Refusal("mission: {speed: 1e300, segments: [{line: 40}]}\nvehicles:\n  - name: a\n"),
               Catch::Contains("mission.speed = 1e+300: must be at most 5 m/s"));
  REQUIRE_THAT(
      Refusal(std::string(kBody) +
              "  - name: b\n    role: relative-position\n    follows: a\n    offset: [1e308, 0]\n"),
      Catch::Contains("offset[0] = 1e+308: must be a finite distance within 1000 m"));
  REQUIRE_THAT(Refusal(std::string(kBody) + "? [a, b]\n: 3\n"),
               Catch::Contains("a key must be a plain name"));
  REQUIRE_THAT(Refusal(std::string("dt: 1e-400\n") + kBody), Catch::Contains("must be a number"));
  // A second YAML document is not ignored.
  REQUIRE_THAT(Refusal(std::string(kBody) + "---\nduration: 5\n"),
               Catch::Contains("holds 2 YAML documents"));
}

TEST_CASE("Round2: reads are capped as the bytes come, and directories are named", "[hardening]") {
  const TempDir tmp("shoal_round2_read");
  const std::string big = tmp / "big.yaml";
  {
    std::ofstream out(big);
    const std::string line(1 << 16, '#');
    for (int i = 0; i < 17 * 16 + 1; ++i) out << line << "\n";
  }
  REQUIRE_THROWS_WITH(io::ReadFileLimited(big, "scenario file"),
                      Catch::Contains("larger than 16 MiB"));
  REQUIRE_THROWS_WITH(io::ReadFileLimited(tmp.path().string(), "scenario file"),
                      Catch::Contains("it is a directory"));
  // /dev/zero has no size to stat: the cap counts bytes as they are read.
  REQUIRE_THROWS_AS(io::ReadFileLimited("/dev/zero", "scenario file", 1 << 20), io::FileError);
  // A FIFO with no writer is refused at once, not waited on.
  const std::string fifo = tmp / "fifo";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  REQUIRE_THROWS_WITH(io::ReadFileLimited(fifo, "scenario file"),
                      Catch::Contains("not a regular file"));
  REQUIRE(RunShoal("simulate /dev/zero --out '" + (tmp / "z") + "'", tmp / "z.log") == 2);
  REQUIRE_THAT(ReadText(tmp / "z.log"), Catch::Contains("larger than 16 MiB"));
  REQUIRE(RunShoal("recheck /dev/zero", tmp / "r.log") == 2);
  REQUIRE(RunShoal("simulate '" + tmp.path().string() + "'", tmp / "d.log") == 2);
  REQUIRE_THAT(ReadText(tmp / "d.log"), Catch::Contains("it is a directory"));
}

TEST_CASE("Round2: empty or zero options are refused, output problems are exit 2 before any search",
          "[hardening][cli]") {
  const TempDir tmp("shoal_round2_cli");
  REQUIRE(RunShoal("simulate S1 --out ''", tmp / "a.log") == 2);
  REQUIRE_THAT(ReadText(tmp / "a.log"), Catch::Contains("--out = '': must not be empty"));
  REQUIRE(RunShoal("certify S1 --max-boxes 0 --out '" + (tmp / "c.json") + "'", tmp / "b.log") ==
          2);
  REQUIRE_THAT(ReadText(tmp / "b.log"), Catch::Contains("--max-boxes = 0: must be >= 1"));
  // An output path under a regular file: exit 2 naming it (was an internal error, exit 3).
  std::ofstream(tmp / "plain") << "x";
  REQUIRE(RunShoal("simulate S1 --out '" + (tmp / "plain") + "/run'", tmp / "c.log") == 2);
  REQUIRE_THAT(ReadText(tmp / "c.log"), Catch::Contains("/plain/run: cannot create the folder") &&
                                            Catch::Contains("(Not a directory)"));
  // tune and worst-case find out before their search.
  REQUIRE(RunShoal("tune S1 --out '" + (tmp / "plain") + "/tune'", tmp / "d.log") == 2);
  REQUIRE_THAT(ReadText(tmp / "d.log"), Catch::Contains("--out = "));
  REQUIRE(ReadText(tmp / "d.log").find("round 0") == std::string::npos);
  REQUIRE(RunShoal("certify S1 --prop 4.6 --out '" + (tmp / "plain") + "/c.json'", tmp / "g.log") ==
          2);
  REQUIRE_THAT(ReadText(tmp / "g.log"), Catch::Contains("/plain: cannot create the folder"));
  REQUIRE(ReadText(tmp / "g.log").find("verdict") == std::string::npos);  // before the search
  REQUIRE(RunShoal("worst-case S1 --out '" + (tmp / "plain") + "/w'", tmp / "e.log") == 2);
  REQUIRE_THAT(ReadText(tmp / "e.log"), Catch::Contains("cannot create the folder"));
  REQUIRE(RunShoal("simulate S1 --max-steps 0", tmp / "f.log") == 2);
  REQUIRE_THAT(ReadText(tmp / "f.log"), Catch::Contains("--max-steps = 0: must be >= 1"));
}

TEST_CASE("Round2: a range-only follower with a degenerate localisation fails the run",
          "[hardening][cli]") {
  const TempDir tmp("shoal_round2_loc");
  // v3 on v2's offset: v4 and v5 range from two leaders at the same point.
  REQUIRE(RunShoal("simulate S3 --set 'vehicles[2].offset=[10, 0]' --no-monitors --out '" +
                       (tmp / "run") + "'",
                   tmp / "a.log") == 1);
  REQUIRE_THAT(ReadText(tmp / "a.log"),
               Catch::Contains("v4's localisation from ranges was degenerate or invalid in"));
  REQUIRE(RunShoal("simulate S3 --no-monitors --out '" + (tmp / "good") + "'", tmp / "b.log") == 0);
}

TEST_CASE("Round2: certify and certify --all write the same bytes run to run", "[hardening][cli]") {
  TempDir tmp("shoal_round2_repeat");
  for (const char* name : {"a", "b"}) {
    REQUIRE(RunShoal("certify S1 --out '" + (tmp / name) + ".json'", tmp / "log") == 0);
    REQUIRE(RunShoal("certify S2 --all --out '" + (tmp / name) + "'", tmp / "log") <= 1);
  }
  const std::string one = ReadText(tmp / "a.json");
  REQUIRE(one == ReadText(tmp / "b.json"));
  REQUIRE(one.find("\"seconds\"") == std::string::npos);  // the wall time is printed, not written
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(tmp / "a")) {
    const std::string name = e.path().filename().string();
    if (name == ".shoal-files") continue;
    ++files;
    INFO(name);
    REQUIRE(ReadText(e.path()) == ReadText(tmp.path() / "b" / name));
  }
  REQUIRE(files >= 2);
  REQUIRE(RunShoal("recheck '" + (tmp / "a.json") + "'", tmp / "log") == 0);
}

}  // namespace
}  // namespace shoal
