#pragma once
/// @file
/// Scenario files (YAML): strict parsing with errors that name the file, line, key and value;
/// `--set key=value` overrides; and emission of a complete, commented scenario file.
/// The schema is documented in docs/scenario-files.md.

#include <string>
#include <vector>

#include "core/common/validate.h"
#include "core/sim/scenario.h"

namespace shoal::io {

/// A bad scenario file or override: "<file>:<line>: <key> = <value>: <what is allowed>".
class ScenarioFileError : public ParameterError {
 public:
  using ParameterError::ParameterError;
};

/// Parses scenario YAML. `source` names the text in messages (a file path).
/// @param overrides "key=value" strings applied before parsing; keys are dotted paths with
/// indices, e.g. "vehicles[0].controller.n=4", "mission.speed=0.3" or "current=[0.5, 0]".
/// @throws ScenarioFileError for malformed YAML, unknown keys, wrong types, out-of-range
/// values (everything ValidateScenario rejects) and bad overrides.
/// @param max_steps the cap on the run's integration steps it is validated against
/// (Scenario::max_steps, kept in the result; not a key of the file).
Scenario ParseScenarioYaml(const std::string& text, const std::string& source,
                           const std::vector<std::string>& overrides = {},
                           long max_steps = Scenario{}.max_steps);

/// Reads and parses a scenario file. @throws ScenarioFileError (also if it cannot be read).
Scenario LoadScenarioFile(const std::string& path, const std::vector<std::string>& overrides = {},
                          long max_steps = Scenario{}.max_steps);

/// A built-in scenario by id or name, or else a scenario file path, with overrides applied.
/// @throws ScenarioFileError or ParameterError.
Scenario LoadScenario(const std::string& key_or_path,
                      const std::vector<std::string>& overrides = {},
                      long max_steps = Scenario{}.max_steps);

/// The complete scenario as YAML, every field written out with a comment, so that
/// ParseScenarioYaml(EmitScenarioYaml(s)) reproduces s.
std::string EmitScenarioYaml(const Scenario& scenario);

}  // namespace shoal::io
