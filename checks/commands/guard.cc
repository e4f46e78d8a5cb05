// The tool's exit codes for what a command throws (checks/commands/commands.h).
#include <exception>
#include <functional>
#include <ostream>

#include "checks/commands/commands.h"
#include "core/common/validate.h"

namespace shoal::commands {

int RunGuarded(const std::function<int()>& command, std::ostream& err) {
  try {
    return command();
  } catch (const ParameterError& e) {
    err << "shoal: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    err << "shoal: internal error: " << e.what() << "\n";
    return 3;
  }
}

}  // namespace shoal::commands
