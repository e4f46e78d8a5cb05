#pragma once
/// @file
/// A simulation scenario as plain data, the built-in thesis scenarios, and their validation.
/// Scenario files (YAML) map one to one onto these fields (core/io/scenario_yaml.h).

#include <string>
#include <string_view>
#include <vector>

#include "core/control/heading_surge.h"
#include "core/control/inner_loop.h"
#include "core/control/outer_loop.h"
#include "core/guidance/mission.h"
#include "core/model/medusa_model.h"

namespace shoal {

enum class ControllerKind {
  kOuterInner,        ///< outer loop (4.11) + inner loop (4.22), continuous time
  kFullInformation,   ///< full-information outer loop (4.8) + inner loop (4.22)
  kHeadingSurge,      ///< heading/surge law (6.2)-(6.5) + PID heading and surge inner loop
};

/// What the vehicle uses as d_hat in (4.11)/(6.2).
enum class DisturbanceSource {
  kExact,           ///< d = pd_dot - Vc, exactly (S1: the current is known)
  kTargetVelocity,  ///< pd_dot only: the current is unknown and ignored
  kZero,            ///< no feedforward at all
};

std::string_view ToString(ControllerKind kind);
std::string_view ToString(DisturbanceSource source);

struct VehicleConfig {
  std::string name{"medusa"};
  MedusaParameters<double> model;
  VehicleState<double> initial{VehicleState<double>::Zero()};  ///< [x, y, psi, u, v, r]
  ControllerKind controller{ControllerKind::kOuterInner};
  DisturbanceSource disturbance{DisturbanceSource::kExact};
  OuterLoopGains<double> outer;
  InnerLoopGains<double> inner;
  HeadingSurgeGains<double> heading;
  HeadingPidGains<double> pid;
  /// Controller rate (Hz). 0 evaluates the laws continuously (at every integrator stage);
  /// > 0 runs them at that rate with a zero-order hold. kHeadingSurge needs a rate.
  double control_rate{0.0};
};

struct Scenario {
  std::string name{"custom"};
  std::string title;
  std::string description;
  MissionSpec mission{MakeLawnmowerSpec()};
  Vector2<double> current_I{0.0, 0.0};  ///< constant current Vc in {I} (m/s)
  double dt{0.01};                       ///< integration step (s)
  double duration{0.0};                  ///< simulated time (s); 0 = the mission's duration
  double output_rate{10.0};              ///< rate of timeseries.csv rows (Hz)
  std::vector<VehicleConfig> vehicles;
};

/// Checks every field; messages use the scenario-file path, e.g. "vehicles[0].controller.n".
/// @throws ParameterError.
void ValidateScenario(const Scenario& scenario);

/// The mission duration when `duration` is 0, else `duration`.
double EffectiveDuration(const Scenario& scenario);

struct BuiltinScenarioInfo {
  std::string id;     ///< "S1"
  std::string name;   ///< "tt-lawnmower"
  std::string title;  ///< one line
};

std::vector<BuiltinScenarioInfo> ListBuiltinScenarios();

/// True if `key` is the id or the name of a built-in scenario.
bool IsBuiltinScenario(std::string_view key);

/// The built-in scenario by id ("S1") or name ("tt-lawnmower").
/// @throws ParameterError for an unknown key, listing the known ones.
Scenario MakeBuiltinScenario(std::string_view key);

}  // namespace shoal
