#pragma once
/// @file
/// What `shoal simulate` writes: timeseries.csv, summary.json, the effective scenario.yaml and
/// SVG figures like the thesis's panels. Every file is written atomically.

#include <map>
#include <string>
#include <vector>

#include "core/sim/scenario.h"
#include "core/sim/simulation.h"

namespace shoal::io {

/// "t,<vehicle>/<signal>,..." then one row per sample; numbers round-trip exactly.
std::string FormatTimeseriesCsv(const SimulationResult& result);

/// A heading series (rad) in degrees without the jumps of wrapping, as the figures draw it: the
/// first finite value in [0, 360), then each step the wrapped difference in (-180, 180]. A
/// non-finite value gives NaN (a gap) and the next finite one continues from the last.
std::vector<double> UnwrappedDegrees(const std::vector<double>& psi);

/// Per vehicle and per mission segment: kind, time span, max, RMS and final |e|, max
/// inner-loop errors; plus the scenario's name and the run's dt and duration.
/// `sections` are JSON texts added under their keys (e.g. "monitors" from checks/monitors, which
/// core cannot depend on). @throws nlohmann's parse error for a section that is not JSON.
std::string FormatSummaryJson(const Scenario& scenario, const SimulationResult& result,
                              const std::map<std::string, std::string>& sections = {});

/// Writes timeseries.csv, summary.json, scenario.yaml and the figures into `dir` (created if
/// missing). Returns the paths written. @throws std::runtime_error if a file cannot be written.
std::vector<std::string> WriteSimulationOutputs(const Scenario& scenario,
                                                const SimulationResult& result,
                                                const std::string& dir,
                                                const std::map<std::string, std::string>& sections = {});

}  // namespace shoal::io
