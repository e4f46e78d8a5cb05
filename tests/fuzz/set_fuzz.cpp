// libFuzzer harness: any bytes as `--set` expressions (one per line, at most 16) applied to the
// built-in S1, as `shoal simulate S1 --set ...` does (io::LoadScenario). The allowed outcomes are
// a scenario or a ParameterError (ScenarioFileError is one) naming the --set; an accepted
// scenario must survive its canonical YAML: emitted, parsed again and emitted, the same bytes.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/common/validate.h"
#include "core/io/scenario_yaml.h"
#include "core/sim/scenario.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> overrides;
  std::size_t begin = 0;
  while (begin <= text.size() && overrides.size() < 16) {
    const std::size_t end = std::min(text.find('\n', begin), text.size());
    overrides.push_back(text.substr(begin, end - begin));
    begin = end + 1;
  }
  shoal::Scenario scenario;
  try {
    scenario = shoal::io::LoadScenario("S1", overrides);
  } catch (const shoal::ParameterError&) {
    return 0;
  }
  const std::string yaml = shoal::io::EmitScenarioYaml(scenario);
  const shoal::Scenario again =
      shoal::io::ParseScenarioYaml(yaml, "emitted.yaml");  // must not throw
  if (shoal::io::EmitScenarioYaml(again) != yaml) __builtin_trap();
  return 0;
}
