#include "checks/cli/parse.h"

#include <catch2/catch.hpp>

#include <map>
#include <string>

namespace shoal::cli {
namespace {

TEST_CASE("CLI parse: a pair is two numbers and one comma", "[cli][parse]") {
  REQUIRE(ParsePair("--k", "0.5,1", "LO,HI") == std::pair<double, double>(0.5, 1.0));
  REQUIRE(ParsePair("--k", "-2e-1,3", "LO,HI") == std::pair<double, double>(-0.2, 3.0));
  REQUIRE(ParsePair("--k", "+1,2E1", "LO,HI") == std::pair<double, double>(1.0, 20.0));
  for (const char* bad :
       {"",        "0.5",     "0.5,",     ",1",    "0.5,1,2", "0.5;1",  "a,1",   "0.5,1x",
        "0.5 1",   " 1,2",    "1, 2",     "1 ,2",  "1,2 ",    "nan,1",  "inf,1", "1,-inf",
        "0x1p3,1", "1e400,1", "1e-400,1", "++1,2", "1,+-2",   "1..2,3", "+,1"}) {
    INFO(bad);
    REQUIRE_THROWS_WITH(ParsePair("--manoeuvre", bad, "DV,DW"),
                        "--manoeuvre = " + std::string(bad) +
                            ": must be DV,DW (two finite numbers separated by a comma)");
  }
}

TEST_CASE("CLI parse: a seed is a decimal integer in [0, 2^53]", "[cli][parse]") {
  REQUIRE(ParseSeed("--seed", "0") == 0);
  REQUIRE(ParseSeed("--seed", "1") == 1);
  REQUIRE(ParseSeed("--seed", "9007199254740992") == kMaxSeed);
  for (const char* bad : {"", "-1", "+1", "1e3", "0x10", " 1", "9007199254740993",
                          "18446744073709551616", "99999999999999999999999"}) {
    INFO(bad);
    REQUIRE_THROWS_WITH(ParseSeed("--seed", bad), "--seed = " + std::string(bad) +
                                                      ": must be a decimal integer in [0, 2^53]");
  }
}

TEST_CASE("CLI parse: a choice is one of its words", "[cli][parse]") {
  enum class Kind { kA, kB };
  const std::map<std::string, Kind> choices = {{"alpha", Kind::kA}, {"beta", Kind::kB}};
  REQUIRE(ParseChoice("--kind", "beta", choices) == Kind::kB);
  REQUIRE_THROWS_WITH(ParseChoice("--kind", "Beta", choices),
                      "--kind = Beta: must be one of alpha, beta");
}

}  // namespace
}  // namespace shoal::cli
