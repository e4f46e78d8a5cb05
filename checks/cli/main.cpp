// The `shoal` command-line tool. Exit codes: 0 success, 1 a check or run failed,
// 2 bad input (a bad scenario, parameter or option), 3 an unexpected internal error.
#include <exception>
#include <iostream>
#include <map>
#include <string>

#include "checks/cli/commands.h"
#include "core/common/validate.h"

int main(int argc, char** argv) {
  CLI::App app{"shoal: leader-follower formation control of marine vehicles, with proofs and checks"};
  app.require_subcommand(1);
  std::map<const CLI::App*, shoal::cli::Action> actions;
  auto add = [&](shoal::cli::Action (*adder)(CLI::App&)) {
    const std::size_t before = app.get_subcommands({}).size();
    shoal::cli::Action action = adder(app);
    actions[app.get_subcommands({})[before]] = std::move(action);
  };
  add(&shoal::cli::AddScenariosCommand);
  add(&shoal::cli::AddSimulateCommand);
  add(&shoal::cli::AddCertifyCommand);
  add(&shoal::cli::AddRecheckCommand);
  add(&shoal::cli::AddGeometryCommand);
  add(&shoal::cli::AddWorstCaseCommand);
  add(&shoal::cli::AddTuneCommand);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    for (const auto& [command, action] : actions) {
      if (command->parsed()) return action();
    }
  } catch (const shoal::ParameterError& e) {
    std::cerr << "shoal: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "shoal: internal error: " << e.what() << "\n";
    return 3;
  }
  return 2;
}
