// The `shoal` command-line tool. Exit codes: 0 success, 1 a check or run failed,
// 2 bad input (a bad scenario, parameter or option), 3 an unexpected internal error.
#include <optional>
#include <exception>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "checks/cli/commands.h"
#include "checks/commands/commands.h"
#include "checks/parallel/mpi_shard.h"
#include "core/common/validate.h"
#include "core/common/version.h"

namespace shoal::cli {

int RunCommandLine(const std::vector<std::string>& args) {
  CLI::App app{
      "shoal: leader-follower formation control of marine vehicles, with proofs and checks",
      "shoal"};
  app.set_version_flag("--version", ToolVersion());
  app.option_defaults()->always_capture_default();  // every --help shows each option's default
  app.require_subcommand(1);
  std::map<const CLI::App*, Action> actions;
  auto add = [&](Action (*adder)(CLI::App&)) {
    const std::size_t before = app.get_subcommands({}).size();
    Action action = adder(app);
    actions[app.get_subcommands({})[before]] = std::move(action);
  };
  add(&AddScenariosCommand);
  add(&AddSimulateCommand);
  add(&AddCertifyCommand);
  add(&AddRecheckCommand);
  add(&AddExportCoqCommand);
  add(&AddGeometryCommand);
  add(&AddWorstCaseCommand);
  add(&AddTuneCommand);
  add(&AddMonteCarloCommand);
  add(&AddReportCommand);
  add(&AddSoakCommand);
  // A NaN or infinite default means "not given" (measured, unlimited: the option's text says
  // which); --help shows no number for it.
  for (CLI::App* command : app.get_subcommands({})) {
    for (CLI::Option* option : command->get_options()) {
      const std::string shown = option->get_default_str();
      if (shown == "nan" || shown == "inf" || shown == "-inf") option->default_str("");
    }
  }
  try {
    // CLI11 parses a reversed vector of the arguments after the program name.
    std::vector<std::string> reversed(args.rbegin(), args.rend());
    if (!reversed.empty()) reversed.pop_back();
    app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  return commands::RunGuarded(
      [&] {
        // An option given with an empty value never silently means its default (issue 21).
        for (const auto& [command, action] : actions) {
          if (!command->parsed()) continue;
          for (const CLI::Option* option : command->get_options()) {
            if (option->count() == 0 || option->get_expected_min() == 0) continue;
            for (const std::string& value : option->results()) {
              if (value.empty()) {
                ThrowParameterError(option->get_name(), "''",
                                    "must not be empty (leave the option out for its default)");
              }
            }
          }
        }
        for (const auto& [command, action] : actions) {
          if (command->parsed()) return action();
        }
        return 2;
      },
      std::cerr);
}

}  // namespace shoal::cli

int main(int argc, char** argv) {
  // MPI is initialised only under an MPI launcher (mpirun, srun); checks/parallel/mpi_shard.h.
  std::optional<shoal::parallel::MpiSession> mpi;
  try {
    mpi.emplace(&argc, &argv);
  } catch (const std::exception& e) {
    std::cerr << "shoal: error: " << e.what() << "\n";
    return 3;
  }
  try {
    return shoal::cli::RunCommandLine(std::vector<std::string>(argv, argv + argc));
  } catch (const std::exception& e) {
    // Building the command line itself failed (RunCommandLine catches what the commands throw).
    std::cerr << "shoal: internal error: " << e.what() << "\n";
  } catch (...) {
    std::cerr << "shoal: internal error: an unknown exception\n";
  }
  return 3;
}
