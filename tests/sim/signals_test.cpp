#include "core/sim/signals.h"

#include <catch2/catch.hpp>

#include <set>
#include <string>

#include "core/sim/scenario.h"
#include "core/sim/simulation.h"

namespace shoal {
namespace {

TEST_CASE("Signals: every signal has one name and the name gives it back", "[sim][signals]") {
  std::set<std::string> names;
  for (std::size_t i = 0; i < kSignalCount; ++i) {
    const auto s = static_cast<Signal>(i);
    const std::string name(SignalName(s));
    INFO("signal " << i << " " << name);
    REQUIRE_FALSE(name.empty());
    REQUIRE(names.insert(name).second);
    REQUIRE(SignalFromName(name) == s);
  }
  REQUIRE_FALSE(SignalFromName("E").has_value());
  REQUIRE_FALSE(SignalFromName("").has_value());
  REQUIRE_FALSE(SignalFromName("medusa/e").has_value());
}

TEST_CASE("Signals: each role's columns are its lists in order, and Series reads them typed",
          "[sim][signals]") {
  Scenario s = MakeBuiltinScenario("S3");
  s.duration = 1.0;
  const SimulationResult r = Simulate(s);
  REQUIRE(r.signal_columns.size() == s.vehicles.size());
  std::size_t column = 0;
  for (std::size_t v = 0; v < s.vehicles.size(); ++v) {
    const VehicleConfig& config = s.vehicles[v];
    std::set<Signal> logged;
    for (const auto& list : {VehicleSignals(), FollowerSignals(config.role)}) {
      for (const Signal sig : list) {
        INFO(config.name << "/" << SignalName(sig));
        REQUIRE(r.column_names[column] == config.name + "/" + std::string(SignalName(sig)));
        REQUIRE(&r.Series(v, sig) == &r.columns[column]);
        REQUIRE(&r.Series(config.name, sig) == &r.columns[column]);
        REQUIRE(&r.Column(r.column_names[column]) == &r.columns[column]);
        logged.insert(sig);
        ++column;
      }
    }
    for (std::size_t i = 0; i < kSignalCount; ++i) {
      const auto sig = static_cast<Signal>(i);
      REQUIRE(r.HasSeries(v, sig) == (logged.count(sig) == 1));
    }
  }
  REQUIRE(column == r.column_names.size());
  REQUIRE_FALSE(r.HasSeries(s.vehicles.size(), Signal::kE));
  REQUIRE_THROWS_AS(r.Series(s.vehicles.size(), Signal::kE), std::out_of_range);
}

TEST_CASE("Signals: a sea trial adds its trial signals per role", "[sim][signals]") {
  Scenario s = MakeBuiltinScenario("S4");
  s.duration = 1.0;
  const SimulationResult r = Simulate(s);
  for (std::size_t v = 0; v < s.vehicles.size(); ++v) {
    for (const Signal sig : TrialSignals(s.vehicles[v].role)) {
      INFO(s.vehicles[v].name << "/" << SignalName(sig));
      REQUIRE(r.HasSeries(v, sig));
      REQUIRE(r.Series(v, sig).size() == r.time.size());
    }
  }
  for (std::size_t v = 0; v < s.vehicles.size(); ++v) {
    REQUIRE(r.FindVehicle(s.vehicles[v].name) == static_cast<int>(v));
    // Only a follower logs the error it believes.
    REQUIRE(r.HasSeries(v, Signal::kEHatX) == (s.vehicles[v].role != VehicleRole::kLeader));
  }
  REQUIRE(r.FindVehicle("no such vehicle") == -1);
}

}  // namespace
}  // namespace shoal
