// `shoal simulate` as a call (checks/commands/commands.h).
#include <chrono>
#include <exception>
#include <iomanip>
#include <ostream>
#include <sstream>
#include <string>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

#include "checks/commands/command_line.h"
#include "checks/commands/commands.h"
#include "checks/commands/progress.h"
#include "checks/monitors/monitors.h"
#include "core/guidance/range_only.h"
#include "core/io/output_folder.h"
#include "core/io/outputs.h"
#include "core/io/scenario_yaml.h"
#include "core/sim/simulation.h"

namespace shoal::commands {

namespace {

// The share of rows a range-only follower's localisation may be degenerate or invalid in before
// a run is reported as failed (docs/reliability.md).
constexpr double kMaxDegenerateFraction = 0.05;

// The signals only timeseries.csv shows: neither the monitors (checks/monitors, checks/bounds),
// the figures and summary (core/io/outputs.cc) nor the exit code below read them.
constexpr Signal kWrittenOnlySignals[] = {
    Signal::kPsiD,      Signal::kTauU, Signal::kTauR, Signal::kSegment, Signal::kFs,  Signal::kFp,
    Signal::kSaturated, Signal::kMpX,  Signal::kMpY,  Signal::kUMeas,   Signal::kMode};

void PrintSummary(const Scenario& scenario, const SimulationResult& result,
                  const checks::MonitorReport& monitors, double seconds, std::ostream& out) {
  out << scenario.name << ": simulated " << result.duration << " s of " << scenario.vehicles.size()
      << " vehicle(s) in " << std::setprecision(3) << seconds << " s\n";
  for (const VehicleSummary& v : result.vehicles) {
    out << "  " << v.name << " (" << v.controller << ": " << v.outer_loop << "; " << v.inner_loop
        << ")\n";
    out << "    segment kind  t_start   t_end   max|e|   rms|e| final|e|\n";
    for (const SegmentSummary& s : v.segments) {
      out << std::fixed << std::setprecision(3) << "    " << std::setw(7) << s.segment << " "
          << std::setw(4) << s.kind << " " << std::setw(8) << s.t_start << std::setw(8) << s.t_end
          << std::setw(9) << s.max_e << std::setw(9) << s.rms_e << std::setw(9) << s.final_e
          << "\n";
    }
    out.unsetf(std::ios::fixed);
  }
  for (const checks::VehicleMonitor& m : monitors.vehicles) {
    if (!m.applicable) continue;
    out << "  monitors " << m.vehicle << ": (4.16) held " << std::setprecision(3)
        << 100.0 * m.input_restriction_fraction << "% of the time; " << m.decrease_violations
        << " decrease, " << m.model_violations << " model"
        << (m.certificate_checked ? ", " + std::to_string(m.certificate_violations) + " certificate"
                                  : "")
        << (m.has_observer
                ? ", " + std::to_string(m.observer_violations + m.observer_decrease_violations) +
                      " observer"
                : "")
        << " violation(s)\n";
  }
}

// A range-only follower whose localisation (5.33)-(5.34) is degenerate or invalid in more than
// kMaxDegenerateFraction of the rows holds a stale fix most of the time: its errors say nothing of
// the formation (issue 21: coincident leaders ran with exit 0). Returns 1 when one did.
int CheckRangeLocalisation(const Scenario& scenario, const SimulationResult& result,
                           std::ostream& err) {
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
      err << "shoal: " << v.name << "'s localisation from ranges was degenerate or invalid in "
          << std::setprecision(3) << 100.0 * fraction << "% of the rows (more than "
          << 100.0 * kMaxDegenerateFraction
          << "%): its leaders are closer than min_baseline, so its errors "
          << "are not meaningful\n";
      code = 1;
    }
  }
  return code;
}

}  // namespace

std::vector<std::string> SimulateRequest::CommandLine() const {
  CommandLineBuilder line("simulate", *this);
  const SimulateRequest defaults;
  line.Number("--theta", theta, defaults.theta);
  line.Text("--certificate", certificate);
  line.Number("--certificate-from", certificate_from, defaults.certificate_from);
  line.Flag("--no-monitors", !monitors);
  line.Integer("--max-steps", max_steps, defaults.max_steps);
  if (figures) line.Text("--figures", std::string(io::ToString(*figures)));
  line.Flag("--print-scenario", print_scenario);
  return line.Take();
}

int RunSimulate(const SimulateRequest& request, const CommandIo& io) {
  const FormatGuard guard(io);
  std::ostream& out = *io.out;
  std::ostream& err = *io.err;
  if (request.max_steps < 1)
    ThrowParameterError("--max-steps", std::to_string(request.max_steps), "must be >= 1");
  const Scenario scenario =
      io::LoadScenario(request.scenario, request.overrides, request.max_steps);
  if (request.print_scenario) {
    out << io::EmitScenarioYaml(scenario);
    return 0;
  }
  const std::string dir = request.out.empty() ? "out/" + scenario.name : request.out;
  io::OutputFolder folder(dir, "simulate");  // locked and staged before the run
  // The monitors' options and certificate are checked before the run, not after it.
  checks::MonitorOptions monitor_options;
  if (request.monitors) {
    monitor_options.theta = request.theta;
    if (!request.certificate.empty()) {
      monitor_options.has_certificate = true;
      monitor_options.certificate =
          checks::LoadCertifiedBounds(request.certificate, request.certificate_from);
    }
    checks::ValidateMonitorOptions(monitor_options);
  }
  const auto start = std::chrono::steady_clock::now();
  // Long runs say where they are, once a second after the first second.
  ProgressLine bar("simulate", 1.0, io.progress ? &err : nullptr);
  const SimulationProgress progress = [&bar](double t, double duration) {
    if (!(t > 0.0) || !(t < duration)) return;  // the end is the run's summary
    std::ostringstream label;
    label << std::fixed << std::setprecision(1) << "t = " << t << " of " << duration << " s";
    bar.Fraction(t / duration, label.str());
  };
  SimulationResult result = Simulate(scenario, progress);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // timeseries.csv (streamed). For a large formation it is written first and then the columns
  // nothing after it reads are freed: for 1000 vehicles they are 30 % of the run's memory. For up
  // to kPerVehicleFiguresUpTo vehicles, where memory does not matter, it is written on a second
  // thread while the monitors and the figures are made from the same (unchanged) result: the
  // same files, sooner.
  std::vector<std::string> files;
  files.push_back(folder.staging() + "/timeseries.csv");
  checks::MonitorReport monitors;
  std::exception_ptr csv_error;
  std::thread csv;  // joined on every path below before it goes out of scope
  if (result.vehicles.size() <= io::kPerVehicleFiguresUpTo) {
    try {
      csv = std::thread([&result, &csv_error, path = files.back()] {
        try {
          io::WriteTimeseriesCsv(result, path);
        } catch (...) {
          csv_error = std::current_exception();
        }
      });
    } catch (const std::system_error&) {  // no thread to be had: in order, as below
      io::WriteTimeseriesCsv(result, files.back());
    }
  } else {
    io::WriteTimeseriesCsv(result, files.back());
    DropSignals(&result, kWrittenOnlySignals);
  }
  // The CSV thread joined, and its own error first, as when it was written before the rest.
  const auto finish_csv = [&] {
    if (csv.joinable()) csv.join();
    if (csv_error) std::rethrow_exception(csv_error);
  };
  try {
    io::OutputOptions output;
    if (request.monitors) {
      monitors = checks::RunMonitors(scenario, result, monitor_options);
      output.sections["monitors"] = checks::FormatMonitorsJson(monitors);
    }
    output.figures = request.figures;
    output.timeseries = false;
    for (std::string& file : io::WriteSimulationOutputs(scenario, result, folder.staging(), output))
      files.push_back(std::move(file));
    if (request.monitors && request.figures.value_or(io::DefaultFigureSet(
                                result.vehicles.size())) != io::FigureSet::kNone) {
      const std::string figure = checks::WriteMonitorFigure(monitors, folder.staging());
      if (!figure.empty()) files.push_back(figure);
    }
  } catch (...) {
    finish_csv();
    throw;
  }
  finish_csv();
  folder.Commit();
  PrintSummary(scenario, result, monitors, seconds, out);
  out << "wrote " << files.size() << " files to " << dir << "/\n";
  if (result.diverged) {
    err << "shoal: the closed loop diverged: " << result.diverged_vehicle
        << " left the finite range at t = " << result.diverged_time
        << " s; the outputs stop at t = " << result.duration << " s\n";
    return 1;
  }
  return CheckRangeLocalisation(scenario, result, err);
}

}  // namespace shoal::commands
