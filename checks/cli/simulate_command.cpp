#include <chrono>
#include <iomanip>
#include <iostream>
#include <string>
#include <vector>

#include "checks/cli/commands.h"
#include "core/io/outputs.h"
#include "core/io/scenario_yaml.h"
#include "core/sim/simulation.h"

namespace shoal::cli {

Action AddScenariosCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("scenarios", "List the built-in scenarios");
  (void)cmd;
  return [] {
    for (const BuiltinScenarioInfo& info : ListBuiltinScenarios()) {
      std::cout << std::left << std::setw(4) << info.id << std::setw(16) << info.name << info.title
                << "\n";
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
  };
  auto options = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("simulate", "Simulate a built-in scenario or a scenario file");
  cmd->add_option("scenario", options->scenario, "Built-in id or name (see `shoal scenarios`), or a YAML file")
      ->required();
  cmd->add_option("--out", options->out, "Output folder (default: out/<scenario name>)");
  cmd->add_option("--set", options->overrides,
                  "Override a scenario field, e.g. --set vehicles[0].controller.n=4 (repeatable)");
  cmd->add_flag("--print-scenario", options->print_scenario,
                "Write the complete scenario as YAML to standard output and exit");
  return [options] {
    const Scenario scenario = io::LoadScenario(options->scenario, options->overrides);
    if (options->print_scenario) {
      std::cout << io::EmitScenarioYaml(scenario);
      return 0;
    }
    const std::string out = options->out.empty() ? "out/" + scenario.name : options->out;
    const auto start = std::chrono::steady_clock::now();
    const SimulationResult result = Simulate(scenario);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const std::vector<std::string> files = io::WriteSimulationOutputs(scenario, result, out);
    std::cout << scenario.name << ": simulated " << result.duration << " s of "
              << scenario.vehicles.size() << " vehicle(s) in " << std::setprecision(3) << seconds
              << " s\n";
    for (const VehicleSummary& v : result.vehicles) {
      std::cout << "  " << v.name << " (" << v.controller << ")\n";
      std::cout << "    segment kind  t_start   t_end   max|e|   rms|e| final|e|\n";
      for (const SegmentSummary& s : v.segments) {
        std::cout << std::fixed << std::setprecision(3) << "    " << std::setw(7) << s.segment << " "
                  << std::setw(4) << s.kind << " " << std::setw(8) << s.t_start << std::setw(8)
                  << s.t_end << std::setw(9) << s.max_e << std::setw(9) << s.rms_e << std::setw(9)
                  << s.final_e << "\n";
      }
      std::cout.unsetf(std::ios::fixed);
    }
    std::cout << "wrote " << files.size() << " files to " << out << "/\n";
    if (result.diverged) {
      std::cerr << "shoal: the closed loop diverged: " << result.diverged_vehicle << " left the finite range at t = "
                << result.diverged_time << " s; the outputs stop at t = " << result.duration << " s\n";
      return 1;
    }
    return 0;
  };
}

}  // namespace shoal::cli
