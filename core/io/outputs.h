#pragma once
/// @file
/// What `shoal simulate` writes: timeseries.csv, summary.json, the effective scenario.yaml and
/// SVG figures like the thesis's panels. Every file is written atomically.

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/sim/scenario.h"
#include "core/sim/simulation.h"

namespace shoal::io {

/// "t,<vehicle>/<signal>,..." then one row per sample; numbers round-trip exactly.
std::string FormatTimeseriesCsv(const SimulationResult& result);

/// Writes FormatTimeseriesCsv(result)'s bytes to `path` (atomically) in pieces of about 1 MiB,
/// never holding the whole text (1.1 GB for 1000 vehicles over S3's 366 s).
/// @throws FileError naming the path if it cannot be written.
void WriteTimeseriesCsv(const SimulationResult& result, const std::string& path);

/// Which SVG figures WriteSimulationOutputs draws (`shoal simulate --figures`).
enum class FigureSet {
  kNone,  ///< no SVG at all
  /// The run as a whole: formation.svg (more than one vehicle), trial.svg (under the realism)
  /// and, in `shoal simulate`, the monitors' figure; a single vehicle's own figures, since it is
  /// the whole run.
  kFormation,
  kAll,  ///< kFormation plus every vehicle's five figures (`<vehicle>_tracking.svg`, ...)
};

/// The most vehicles a run draws every vehicle's figures for by default (every built-in
/// scenario has at most 5): above it the default is FigureSet::kFormation.
inline constexpr std::size_t kPerVehicleFiguresUpTo = 10;

/// kAll for at most kPerVehicleFiguresUpTo vehicles, kFormation above.
FigureSet DefaultFigureSet(std::size_t vehicles);

/// "none", "formation", "all".
std::string_view ToString(FigureSet figures);

/// The inverse of ToString. @throws ParameterError "<option> = <value>: must be one of none,
/// formation, all".
FigureSet ParseFigureSet(const std::string& value, const std::string& option = "--figures");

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

/// What WriteSimulationOutputs writes besides summary.json and scenario.yaml.
struct OutputOptions {
  /// JSON texts added to summary.json under their keys (FormatSummaryJson).
  std::map<std::string, std::string> sections;
  /// The SVG figures; not given: DefaultFigureSet of the run's vehicles.
  std::optional<FigureSet> figures;
  /// Write timeseries.csv (WriteTimeseriesCsv); false when the caller has written it already
  /// (`shoal simulate` writes it first and then drops the columns nothing else reads).
  bool timeseries = true;
};

/// Writes timeseries.csv (streamed, WriteTimeseriesCsv), summary.json, scenario.yaml and the
/// figures `options` selects into `dir` (created if missing). Returns the paths written.
/// @throws std::runtime_error if a file cannot be written.
std::vector<std::string> WriteSimulationOutputs(const Scenario& scenario,
                                                const SimulationResult& result,
                                                const std::string& dir,
                                                const OutputOptions& options);

/// The same with `sections` and the default figures.
std::vector<std::string> WriteSimulationOutputs(
    const Scenario& scenario, const SimulationResult& result, const std::string& dir,
    const std::map<std::string, std::string>& sections = {});

}  // namespace shoal::io
