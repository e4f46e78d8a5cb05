#include <algorithm>
#include <chrono>
#include <iomanip>
#include <iostream>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "checks/cli/commands.h"
#include "checks/cli/progress.h"
#include "checks/monitors/monitors.h"
#include "core/guidance/range_only.h"
#include "core/io/output_folder.h"
#include "core/io/outputs.h"
#include "core/io/scenario_yaml.h"
#include "core/sim/simulation.h"

namespace shoal::cli {

namespace {
// The share of rows a range-only follower's localisation may be degenerate or invalid in before
// a run is reported as failed (docs/reliability.md).
constexpr double kMaxDegenerateFraction = 0.05;

// The signals only timeseries.csv shows: neither the monitors (checks/monitors, checks/bounds),
// the figures and summary (core/io/outputs.cc) nor the exit code below read them.
constexpr Signal kWrittenOnlySignals[] = {
    Signal::kPsiD,      Signal::kTauU, Signal::kTauR, Signal::kSegment, Signal::kFs,  Signal::kFp,
    Signal::kSaturated, Signal::kMpX,  Signal::kMpY,  Signal::kUMeas,   Signal::kMode};
}  // namespace

Action AddScenariosCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("scenarios", "List the built-in scenarios");
  (void)cmd;
  return [] {
    const std::vector<BuiltinScenarioInfo> list = ListBuiltinScenarios();
    std::size_t id_width = 0;
    std::size_t name_width = 0;
    for (const BuiltinScenarioInfo& info : list) {
      id_width = std::max(id_width, info.id.size());
      name_width = std::max(name_width, info.name.size());
    }
    for (const BuiltinScenarioInfo& info : list) {
      std::cout << std::left << std::setw(static_cast<int>(id_width + 2)) << info.id
                << std::setw(static_cast<int>(name_width + 2)) << info.name << info.title << "\n";
    }
    return 0;
  };
}

Action AddSimulateCommand(CLI::App& app) {
  struct Options {
    std::string scenario;
    std::string out;
    std::vector<std::string> overrides;
    bool print_scenario = false;
    double theta = 0.5;
    std::string certificate;
    double certificate_from = 0.0;
    bool no_monitors = false;
    long max_steps = Scenario{}.max_steps;
    std::string figures;  // not given: io::DefaultFigureSet
  };
  auto options = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("simulate", "Simulate a built-in scenario or a scenario file");
  cmd->add_option("scenario", options->scenario,
                  "Built-in id or name (see `shoal scenarios`), or a YAML file")
      ->required();
  cmd->add_option("--out", options->out, "Output folder (default: out/<scenario name>)");
  cmd->add_option("--set", options->overrides,
                  "Override a scenario field, e.g. --set vehicles[0].controller.n=4 (repeatable)");
  cmd->add_flag("--print-scenario", options->print_scenario,
                "Write the complete scenario as YAML to standard output and exit");
  cmd->add_option("--theta", options->theta,
                  "theta of (4.16)-(4.17) for the monitors (docs/monitors.md)");
  cmd->add_option(
      "--certificate", options->certificate,
      "A Prop. 4.2 certificate (shoal certify): the monitors check the run against its bounds");
  cmd->add_option("--certificate-from", options->certificate_from,
                  "Check the certificate's bounds from this time on (s; default 0)");
  cmd->add_flag("--no-monitors", options->no_monitors, "Skip the Lyapunov and ISS monitors");
  cmd->add_option("--max-steps", options->max_steps,
                  "The most integration steps (duration / dt) the run may take (default 1e8, about "
                  "a minute of work "
                  "per vehicle)");
  CLI::Option* figures_option = cmd->add_option("--figures", options->figures,
                                                "SVG figures: none, formation (the run as a whole: "
                                                "formation.svg, trial.svg, monitors-V.svg), "
                                                "all (also five per vehicle). Default: all up to " +
                                                    std::to_string(io::kPerVehicleFiguresUpTo) +
                                                    " vehicles, formation above");
  return [options, figures_option] {
    if (options->max_steps < 1)
      ThrowParameterError("--max-steps", std::to_string(options->max_steps), "must be >= 1");
    const std::optional<io::FigureSet> figures =
        figures_option->count() == 0
            ? std::nullopt
            : std::optional<io::FigureSet>(io::ParseFigureSet(options->figures));
    const Scenario scenario =
        io::LoadScenario(options->scenario, options->overrides, options->max_steps);
    if (options->print_scenario) {
      std::cout << io::EmitScenarioYaml(scenario);
      return 0;
    }
    const std::string out = options->out.empty() ? "out/" + scenario.name : options->out;
    io::OutputFolder folder(
        out, "simulate");  // locked and staged before the run; replaced as a whole below
    const auto start = std::chrono::steady_clock::now();
    // Long runs say where they are on stderr, once a second after the first second.
    ProgressLine bar("simulate", 1.0);
    const SimulationProgress progress = [&bar](double t, double duration) {
      if (!(t > 0.0) || !(t < duration)) return;  // the end is the run's summary
      std::ostringstream label;
      label << std::fixed << std::setprecision(1) << "t = " << t << " of " << duration << " s";
      bar.Fraction(t / duration, label.str());
    };
    SimulationResult result = Simulate(scenario, progress);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    // timeseries.csv first (streamed), then the columns nothing after it reads are freed: for
    // 1000 vehicles they are 30 % of the run's memory.
    std::vector<std::string> files;
    files.push_back(folder.staging() + "/timeseries.csv");
    io::WriteTimeseriesCsv(result, files.back());
    DropSignals(&result, kWrittenOnlySignals);
    io::OutputOptions output;
    checks::MonitorReport monitors;
    if (!options->no_monitors) {
      checks::MonitorOptions m;
      m.theta = options->theta;
      if (!options->certificate.empty()) {
        m.has_certificate = true;
        m.certificate =
            checks::LoadCertifiedBounds(options->certificate, options->certificate_from);
      }
      monitors = checks::RunMonitors(scenario, result, m);
      output.sections["monitors"] = checks::FormatMonitorsJson(monitors);
    }
    output.figures = figures;
    output.timeseries = false;
    for (std::string& file :
         io::WriteSimulationOutputs(scenario, result, folder.staging(), output)) {
      files.push_back(std::move(file));
    }
    if (!options->no_monitors &&
        figures.value_or(io::DefaultFigureSet(result.vehicles.size())) != io::FigureSet::kNone) {
      const std::string figure = checks::WriteMonitorFigure(monitors, folder.staging());
      if (!figure.empty()) files.push_back(figure);
    }
    folder.Commit();
    std::cout << scenario.name << ": simulated " << result.duration << " s of "
              << scenario.vehicles.size() << " vehicle(s) in " << std::setprecision(3) << seconds
              << " s\n";
    for (const VehicleSummary& v : result.vehicles) {
      std::cout << "  " << v.name << " (" << v.controller << ": " << v.outer_loop << "; "
                << v.inner_loop << ")\n";
      std::cout << "    segment kind  t_start   t_end   max|e|   rms|e| final|e|\n";
      for (const SegmentSummary& s : v.segments) {
        std::cout << std::fixed << std::setprecision(3) << "    " << std::setw(7) << s.segment
                  << " " << std::setw(4) << s.kind << " " << std::setw(8) << s.t_start
                  << std::setw(8) << s.t_end << std::setw(9) << s.max_e << std::setw(9) << s.rms_e
                  << std::setw(9) << s.final_e << "\n";
      }
      std::cout.unsetf(std::ios::fixed);
    }
    for (const checks::VehicleMonitor& m : monitors.vehicles) {
      if (!m.applicable) continue;
      std::cout << "  monitors " << m.vehicle << ": (4.16) held " << std::setprecision(3)
                << 100.0 * m.input_restriction_fraction << "% of the time; "
                << m.decrease_violations << " decrease, " << m.model_violations << " model"
                << (m.certificate_checked
                        ? ", " + std::to_string(m.certificate_violations) + " certificate"
                        : "")
                << (m.has_observer ? ", " +
                                         std::to_string(m.observer_violations +
                                                        m.observer_decrease_violations) +
                                         " observer"
                                   : "")
                << " violation(s)\n";
    }
    std::cout << "wrote " << files.size() << " files to " << out << "/\n";
    if (result.diverged) {
      std::cerr << "shoal: the closed loop diverged: " << result.diverged_vehicle
                << " left the finite range at t = " << result.diverged_time
                << " s; the outputs stop at t = " << result.duration << " s\n";
      return 1;
    }
    // A range-only follower whose localisation (5.33)-(5.34) is degenerate or invalid in more than
    // kMaxDegenerateFraction of the rows holds a stale fix most of the time: its errors say
    // nothing of the formation (issue 21: coincident leaders ran with exit 0).
    int code = 0;
    for (const VehicleConfig& v : scenario.vehicles) {
      if (v.role != VehicleRole::kRanges) continue;
      const std::vector<double>& status = result.Series(v.name, Signal::kLocStatus);
      long bad = 0;
      for (const double s : status) {
        bad += (s == static_cast<double>(LocalisationStatus::kDegenerate) ||
                s == static_cast<double>(LocalisationStatus::kInvalid))
                   ? 1
                   : 0;
      }
      const double fraction =
          status.empty() ? 0.0 : static_cast<double>(bad) / static_cast<double>(status.size());
      if (fraction > kMaxDegenerateFraction) {
        std::cerr << "shoal: " << v.name
                  << "'s localisation from ranges was degenerate or invalid in "
                  << std::setprecision(3) << 100.0 * fraction << "% of the rows (more than "
                  << 100.0 * kMaxDegenerateFraction
                  << "%): its leaders are closer than min_baseline, so its errors "
                  << "are not meaningful\n";
        code = 1;
      }
    }
    return code;
  };
}

}  // namespace shoal::cli
