#pragma once
// The `shoal` command line of a request (checks/commands/commands.h, each request's
// CommandLine()): the command, the scenario, each --set, the options that differ from the tool's
// defaults, then --out. Numbers in their shortest round-trip form, so that the line makes the
// same request. Internal to checks/commands.

#include <cmath>
#include <ios>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "checks/commands/commands.h"
#include "core/common/validate.h"

namespace shoal::commands {

// Restores the format (precision, flags, fill) of a call's two streams when the call ends.
class FormatGuard {
 public:
  explicit FormatGuard(const CommandIo& io) : out_(io.out), err_(io.err) {
    out_state_.copyfmt(*out_);
    err_state_.copyfmt(*err_);
  }
  ~FormatGuard() {
    out_->copyfmt(out_state_);
    err_->copyfmt(err_state_);
  }
  FormatGuard(const FormatGuard&) = delete;
  FormatGuard& operator=(const FormatGuard&) = delete;

 private:
  std::ostream* out_;
  std::ostream* err_;
  std::ios out_state_{nullptr};
  std::ios err_state_{nullptr};
};

class CommandLineBuilder {
 public:
  CommandLineBuilder(const char* command, const ScenarioSource& source) {
    args_.emplace_back(command);
    args_.push_back(source.scenario);
    for (const std::string& o : source.overrides) {
      args_.emplace_back("--set");
      args_.push_back(o);
    }
    out_ = source.out;
  }
  /// `option value` when value differs from the default (NaN: not given).
  void Number(const char* option, double value, double default_value) {
    if (value == default_value || (std::isnan(value) && std::isnan(default_value))) return;
    Always(option, FormatValue(value));
  }
  void Integer(const char* option, long value, long default_value) {
    if (value != default_value) Always(option, std::to_string(value));
  }
  /// `option value` when value is not empty.
  void Text(const char* option, const std::string& value) {
    if (!value.empty()) Always(option, value);
  }
  void Flag(const char* option, bool given) {
    if (given) args_.emplace_back(option);
  }
  /// `option=value`: a value that may begin with '-' (a negative range) is joined to its option.
  void Always(const char* option, const std::string& value) {
    if (!value.empty() && value[0] == '-') {
      args_.push_back(std::string(option) + "=" + value);
    } else {
      args_.emplace_back(option);
      args_.push_back(value);
    }
  }
  /// `option v1 v2 ...` (an option of several values).
  void List(const char* option, const std::vector<std::string>& values) {
    args_.emplace_back(option);
    args_.insert(args_.end(), values.begin(), values.end());
  }
  std::vector<std::string> Take() {
    Text("--out", out_);
    return std::move(args_);
  }

 private:
  std::vector<std::string> args_;
  std::string out_;
};

}  // namespace shoal::commands
