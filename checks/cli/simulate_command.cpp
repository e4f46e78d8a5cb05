// `shoal scenarios` and `shoal simulate` (the work: checks/commands/simulate.cc).
#include <algorithm>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "checks/cli/commands.h"
#include "checks/commands/commands.h"
#include "core/io/outputs.h"
#include "core/sim/scenario.h"

namespace shoal::cli {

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
    commands::SimulateRequest request;
    std::string figures;  // not given: io::DefaultFigureSet
    bool no_monitors = false;
  };
  auto options = std::make_shared<Options>();
  commands::SimulateRequest& r = options->request;
  CLI::App* cmd = app.add_subcommand("simulate", "Simulate a built-in scenario or a scenario file");
  cmd->add_option("scenario", r.scenario,
                  "Built-in id or name (see `shoal scenarios`), or a YAML file")
      ->required();
  cmd->add_option("--out", r.out, "Output folder (default: out/<scenario name>)");
  cmd->add_option("--set", r.overrides,
                  "Override a scenario field, e.g. --set vehicles[0].controller.n=4 (repeatable)");
  cmd->add_flag("--print-scenario", r.print_scenario,
                "Write the complete scenario as YAML to standard output and exit");
  cmd->add_option("--theta", r.theta, "theta of (4.16)-(4.17) for the monitors (docs/monitors.md)");
  cmd->add_option(
      "--certificate", r.certificate,
      "A Prop. 4.2 certificate (shoal certify): the monitors check the run against its bounds");
  cmd->add_option("--certificate-from", r.certificate_from,
                  "Check the certificate's bounds from this time on (s; default 0)");
  cmd->add_flag("--no-monitors", options->no_monitors, "Skip the Lyapunov and ISS monitors");
  cmd->add_option("--max-steps", r.max_steps,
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
    commands::SimulateRequest request = options->request;
    request.monitors = !options->no_monitors;
    if (figures_option->count() > 0) request.figures = io::ParseFigureSet(options->figures);
    return commands::RunSimulate(request, {&std::cout, &std::cerr});
  };
}

}  // namespace shoal::cli
