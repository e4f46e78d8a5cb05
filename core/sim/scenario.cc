#include "core/sim/scenario.h"

#include <cmath>
#include <set>

#include "core/common/validate.h"

namespace shoal {

std::string_view ToString(ControllerKind kind) {
  switch (kind) {
    case ControllerKind::kOuterInner: return "outer-inner";
    case ControllerKind::kFullInformation: return "full-information";
    case ControllerKind::kHeadingSurge: return "heading-surge";
  }
  return "?";
}

std::string_view ToString(DisturbanceSource source) {
  switch (source) {
    case DisturbanceSource::kExact: return "exact";
    case DisturbanceSource::kTargetVelocity: return "target-velocity";
    case DisturbanceSource::kZero: return "zero";
  }
  return "?";
}

double EffectiveDuration(const Scenario& s) {
  return s.duration > 0.0 ? s.duration : Mission(s.mission).duration();
}

void ValidateScenario(const Scenario& s) {
  RequirePositive("dt", s.dt);
  if (s.dt > 1.0) ThrowParameterError("dt", FormatValue(s.dt), "must be <= 1 s");
  RequireNonNegative("duration", s.duration);
  RequirePositive("output_rate", s.output_rate);
  if (s.output_rate * s.dt > 1.0 + 1e-9) {
    ThrowParameterError("output_rate", FormatValue(s.output_rate),
                        "must be <= 1/dt = " + FormatValue(1.0 / s.dt) + " Hz");
  }
  RequireFinite("current[0]", s.current_I(0));
  RequireFinite("current[1]", s.current_I(1));
  const Mission mission(s.mission, "mission");
  if (s.vehicles.empty()) {
    ThrowParameterError("vehicles", "[]", "a scenario needs at least one vehicle");
  }
  std::set<std::string> names;
  for (std::size_t i = 0; i < s.vehicles.size(); ++i) {
    const VehicleConfig& v = s.vehicles[i];
    const std::string prefix = "vehicles[" + std::to_string(i) + "]";
    if (v.name.empty() || v.name.find_first_of("/,\"\n ") != std::string::npos) {
      ThrowParameterError(prefix + ".name", "\"" + v.name + "\"",
                          "must be non-empty, without spaces, '/', ',' or quotes");
    }
    if (!names.insert(v.name).second) {
      ThrowParameterError(prefix + ".name", "\"" + v.name + "\"", "vehicle names must be unique");
    }
    try {
      ValidateMedusaParameters(v.model);
    } catch (const ParameterError& e) {
      throw ParameterError(prefix + "." + e.what());
    }
    for (int k = 0; k < 6; ++k) {
      static const char* kState[] = {"x", "y", "psi", "u", "v", "r"};
      RequireFinite(prefix + ".initial." + kState[k], v.initial(k));
    }
    const std::string controller = prefix + ".controller";
    RequireNonNegative(controller + ".rate", v.control_rate);
    if (v.controller == ControllerKind::kHeadingSurge) {
      ValidateHeadingSurgeGains(v.heading, controller);
      ValidateHeadingPidGains(v.pid, controller + ".pid");
      if (v.control_rate == 0.0) {
        ThrowParameterError(controller + ".rate", "0",
                            "the heading-surge controller is discrete: give a rate > 0 Hz");
      }
    } else {
      ValidateOuterLoopGains(v.outer, controller);
      ValidateInnerLoopGains(v.inner, controller);
    }
    if (v.control_rate > 0.0) {
      const double steps = 1.0 / (v.control_rate * s.dt);
      if (steps < 1.0 - 1e-9 || std::abs(steps - std::round(steps)) > 1e-6) {
        ThrowParameterError(controller + ".rate", FormatValue(v.control_rate),
                            "its period must be a whole multiple of dt = " + FormatValue(s.dt) + " s");
      }
    }
  }
}

namespace {

Scenario MakeS1() {
  Scenario s;
  s.name = "tt-lawnmower";
  s.title = "S1: single-vehicle trajectory tracking on the lawnmower (thesis Sec. 7.1, Fig. 7.1)";
  s.description =
      "One MEDUSA (Table 3.2) tracks a virtual target moving along the lawnmower at 0.5 m/s with "
      "10 m turns, no current. Outer loop (4.11) with exact d, inner loop (4.22); delta = -0.02 m, "
      "K = diag(0.5, 0.5), n = 5, k_u = k_r = 10. The vehicle starts 10 m behind the target at the "
      "top-left corner, at rest.";
  s.mission = MakeLawnmowerSpec(0.5, 40.0, 10.0);
  VehicleConfig v;
  v.name = "medusa";
  v.initial << 0.0, -10.0, math::kPi / 2.0, 0.0, 0.0, 0.0;
  s.vehicles.push_back(v);
  return s;
}

struct Builtin {
  BuiltinScenarioInfo info;
  Scenario (*make)();
};

const std::vector<Builtin>& Builtins() {
  static const std::vector<Builtin> kBuiltins = {
      {{"S1", "tt-lawnmower", "single-vehicle trajectory tracking on the lawnmower (Sec. 7.1)"},
       &MakeS1},
  };
  return kBuiltins;
}

}  // namespace

std::vector<BuiltinScenarioInfo> ListBuiltinScenarios() {
  std::vector<BuiltinScenarioInfo> out;
  for (const Builtin& b : Builtins()) out.push_back(b.info);
  return out;
}

bool IsBuiltinScenario(std::string_view key) {
  for (const Builtin& b : Builtins()) {
    if (key == b.info.id || key == b.info.name) return true;
  }
  return false;
}

Scenario MakeBuiltinScenario(std::string_view key) {
  std::string known;
  for (const Builtin& b : Builtins()) {
    if (key == b.info.id || key == b.info.name) return b.make();
    known += (known.empty() ? "" : ", ") + b.info.id + " (" + b.info.name + ")";
  }
  ThrowParameterError("scenario", "\"" + std::string(key) + "\"", "unknown; built-ins are " + known);
}

}  // namespace shoal
