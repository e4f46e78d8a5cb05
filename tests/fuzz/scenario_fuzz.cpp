// libFuzzer harness: any bytes as a scenario file. A ScenarioFileError is the only allowed
// outcome besides success; any other exception, a crash, a leak or undefined behaviour is a
// finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/io/scenario_yaml.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const shoal::Scenario s = shoal::io::ParseScenarioYaml(text, "fuzz.yaml");
    // What parses must also write back and parse again (the emitter sees every field).
    shoal::io::ParseScenarioYaml(shoal::io::EmitScenarioYaml(s), "emitted.yaml");
  } catch (const shoal::io::ScenarioFileError&) {}
  return 0;
}
