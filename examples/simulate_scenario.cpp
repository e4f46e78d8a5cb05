// A scenario from the library: a built-in (or a YAML file given as the first argument) with
// overrides in the `--set` syntax, simulated, and its per-segment summary printed.
#include <cstdio>
#include <string>
#include <vector>

#include "core/io/scenario_yaml.h"
#include "core/sim/simulation.h"

int main(int argc, char** argv) {
  const std::string key = argc > 1 ? argv[1] : "S1";
  const shoal::Scenario scenario = shoal::io::LoadScenario(key, {"duration=120"});
  const shoal::SimulationResult r = shoal::Simulate(scenario);
  std::printf("%s: %zu rows, %zu columns, diverged: %s\n", scenario.name.c_str(), r.time.size(),
              r.columns.size(), r.diverged ? "yes" : "no");
  for (const shoal::VehicleSummary& v : r.vehicles) {
    for (const shoal::SegmentSummary& s : v.segments) {
      std::printf("  %s segment %d (%s, %.0f-%.0f s): max |e| %.4f m, RMS %.4f m\n", v.name.c_str(),
                  s.segment, s.kind.c_str(), s.t_start, s.t_end, s.max_e, s.rms_e);
    }
  }
  return r.diverged ? 1 : 0;
}
