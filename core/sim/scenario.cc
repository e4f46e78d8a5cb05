#include "core/sim/scenario.h"

#include <cmath>
#include <functional>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <tuple>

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

std::string_view ToString(VehicleRole role) {
  switch (role) {
    case VehicleRole::kLeader: return "leader";
    case VehicleRole::kRelativePosition: return "relative-position";
    case VehicleRole::kRanges: return "ranges";
  }
  return "?";
}

std::string_view ToString(PathStrategy strategy) {
  switch (strategy) {
    case PathStrategy::kStrategy1: return "strategy-1";
    case PathStrategy::kStrategy2: return "strategy-2";
    case PathStrategy::kStrategy3: return "strategy-3";
  }
  return "?";
}

std::string_view ToString(PerturbationSchedule::Kind kind) {
  switch (kind) {
    case PerturbationSchedule::Kind::kNone: return "none";
    case PerturbationSchedule::Kind::kEstimateError: return "estimate-error";
    case PerturbationSchedule::Kind::kCurrent: return "current";
  }
  return "?";
}

namespace {

// Well-formed UTF-8 (no overlong forms, surrogates or code points past U+10FFFF), and with
// `controls` false no ASCII control characters: names become CSV headers and JSON keys, texts
// go into summary.json, and a JSON writer refuses invalid UTF-8.
bool IsUtf8Text(const std::string& text, bool controls) {
  const auto* bytes = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  for (std::size_t i = 0; i < n;) {
    const unsigned char b = bytes[i];
    if (b < 0x80) {
      if (!controls && (b < 0x20 || b == 0x7f)) return false;
      ++i;
      continue;
    }
    std::size_t length = 0;
    unsigned char lo = 0x80, hi = 0xbf;  // allowed range of the second byte
    if (b >= 0xc2 && b <= 0xdf) {
      length = 2;
    } else if (b >= 0xe0 && b <= 0xef) {
      length = 3;
      if (b == 0xe0) lo = 0xa0;
      if (b == 0xed) hi = 0x9f;
    } else if (b >= 0xf0 && b <= 0xf4) {
      length = 4;
      if (b == 0xf0) lo = 0x90;
      if (b == 0xf4) hi = 0x8f;
    } else {
      return false;
    }
    if (i + length > n || bytes[i + 1] < lo || bytes[i + 1] > hi) return false;
    for (std::size_t k = 2; k < length; ++k) {
      if (bytes[i + k] < 0x80 || bytes[i + k] > 0xbf) return false;
    }
    i += length;
  }
  return true;
}

// Bytes outside printable ASCII as \xNN, so a message about them is itself readable.
std::string EscapeBytes(const std::string& text) {
  static const char* const kHex = "0123456789abcdef";
  std::string out;
  for (const char c : text) {
    const auto b = static_cast<unsigned char>(c);
    if (b >= 0x20 && b < 0x7f) {
      out += c;
    } else {
      out += "\\x";
      out += kHex[b >> 4];
      out += kHex[b & 0xf];
    }
  }
  return out;
}

// Whole multiple of dt, to 1e-6 of a step.
bool IsMultipleOfDt(double value, double dt) {
  const double steps = value / dt;
  return std::abs(steps - std::round(steps)) <= 1e-6;
}

void ValidatePerturbation(const VehicleConfig& v, double dt, const std::string& prefix) {
  const PerturbationSchedule& p = v.perturbation;
  if (p.kind == PerturbationSchedule::Kind::kNone) return;
  if (v.role != VehicleRole::kLeader || v.controller != ControllerKind::kOuterInner || v.control_rate != 0.0) {
    ThrowParameterError(prefix + ".kind", std::string(ToString(p.kind)),
                        "a perturbation needs a leader with the continuous outer-inner controller");
  }
  RequireNonNegative(prefix + ".start", p.start);
  RequirePositive(prefix + ".interval", p.interval);
  if (!IsMultipleOfDt(p.start, dt)) {
    ThrowParameterError(prefix + ".start", FormatValue(p.start), "must be a whole multiple of dt = " + FormatValue(dt) + " s");
  }
  if (!IsMultipleOfDt(p.interval, dt) || p.interval < dt * (1.0 - 1e-9)) {
    ThrowParameterError(prefix + ".interval", FormatValue(p.interval),
                        "must be a whole multiple of dt = " + FormatValue(dt) + " s");
  }
  if (p.values.empty()) ThrowParameterError(prefix + ".values", "[]", "give at least one [x, y] value");
  for (std::size_t j = 0; j < p.values.size(); ++j) {
    RequireFinite(prefix + ".values[" + std::to_string(j) + "][0]", p.values[j](0));
    RequireFinite(prefix + ".values[" + std::to_string(j) + "][1]", p.values[j](1));
  }
}

}  // namespace

double EffectiveDuration(const Scenario& s) {
  return s.duration > 0.0 ? s.duration : Mission(s.mission).duration();
}

void ValidateScenario(const Scenario& s) {
  RequirePositive("dt", s.dt);
  if (s.dt > 1.0) ThrowParameterError("dt", FormatValue(s.dt), "must be <= 1 s");
  RequireNonNegative("duration", s.duration);
  RequirePositive("output_rate", s.output_rate);
  const double steps_per_row = 1.0 / (s.output_rate * s.dt);
  if (steps_per_row < 1.0 - 1e-9 || std::abs(steps_per_row - std::round(steps_per_row)) > 1e-6) {
    ThrowParameterError("output_rate", FormatValue(s.output_rate),
                        "its period must be a whole multiple of dt = " + FormatValue(s.dt) +
                            " s (at most 1/dt = " + FormatValue(1.0 / s.dt) + " Hz)");
  }
  for (const auto& [field, text] : {std::pair<const char*, const std::string*>{"name", &s.name},
                                     {"title", &s.title}, {"description", &s.description}}) {
    const bool multiline = std::string_view(field) != "name";
    if (!IsUtf8Text(*text, multiline)) {
      ThrowParameterError(field, "\"" + EscapeBytes(*text) + "\"",
                          multiline ? "must be UTF-8 text" : "must be UTF-8 text without control characters");
    }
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
    if (!IsUtf8Text(v.name, false)) {
      ThrowParameterError(prefix + ".name", "\"" + EscapeBytes(v.name) + "\"",
                          "must be UTF-8 text without control characters (it names CSV columns and "
                          "JSON keys)");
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
    ValidatePerturbation(v, s.dt, prefix + ".perturbation");
  }
  ValidateFormationGraph(s);
}

int FindVehicle(const Scenario& s, std::string_view name) {
  for (std::size_t i = 0; i < s.vehicles.size(); ++i) {
    if (s.vehicles[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

void ValidateFormationGraph(const Scenario& s) {
  for (std::size_t i = 0; i < s.vehicles.size(); ++i) {
    const VehicleConfig& v = s.vehicles[i];
    if (v.role == VehicleRole::kLeader) continue;
    const std::string prefix = "vehicles[" + std::to_string(i) + "]";
    const FollowerConfig& f = v.follower;
    const std::size_t wanted = v.role == VehicleRole::kRanges ? 2 : 1;
    std::string listed;
    for (const std::string& n : f.follows) listed += (listed.empty() ? "" : ", ") + n;
    if (f.follows.size() != wanted) {
      ThrowParameterError(prefix + ".follows", "[" + listed + "]",
                          v.role == VehicleRole::kRanges
                              ? "a ranges follower follows exactly two vehicles: [leader 1, leader 2]"
                              : "a relative-position follower follows exactly one vehicle");
    }
    for (const std::string& n : f.follows) {
      const int j = FindVehicle(s, n);
      if (j < 0) {
        ThrowParameterError(prefix + ".follows", "\"" + n + "\"", "no vehicle has this name");
      }
      if (j == static_cast<int>(i)) {
        ThrowParameterError(prefix + ".follows", "\"" + n + "\"", "a vehicle cannot follow itself");
      }
      if (v.role == VehicleRole::kRelativePosition &&
          s.vehicles[static_cast<std::size_t>(j)].role != VehicleRole::kLeader) {
        ThrowParameterError(prefix + ".follows", "\"" + n + "\"",
                            "a relative-position follower follows a mission leader (the vehicle that "
                            "broadcasts V_L, chi_L, w_L); \"" + n + "\" is a follower");
      }
    }
    if (wanted == 2 && f.follows[0] == f.follows[1]) {
      ThrowParameterError(prefix + ".follows", "[" + listed + "]", "the two leaders must differ");
    }
    if (!f.relay.empty() && FindVehicle(s, f.relay) < 0) {
      ThrowParameterError(prefix + ".relay", "\"" + f.relay + "\"", "no vehicle has this name");
    }
    if (v.controller != ControllerKind::kOuterInner) {
      ThrowParameterError(prefix + ".controller.type", std::string(ToString(v.controller)),
                          "followers use outer-inner: (4.11) with the observer's estimate, (4.22)");
    }
    RequirePositive(prefix + ".observer.damping", f.observer.damping);
    RequirePositive(prefix + ".observer.w1", f.observer.w1);
    RequirePositive(prefix + ".observer.w2", f.observer.w2);
    if (v.role == VehicleRole::kRelativePosition) {
      RequirePositive(prefix + ".offset[0]", f.dx);
      RequireFinite(prefix + ".offset[1]", f.dy);
    } else {
      RequireFinite(prefix + ".target_M[0]", f.target_M(0));
      RequireFinite(prefix + ".target_M[1]", f.target_M(1));
      RequirePositive(prefix + ".min_baseline", f.min_baseline);
    }
  }
  // Leader-follower graphs must be acyclic (EQUATIONS.md Sec. 7): depth-first search.
  const std::size_t n = s.vehicles.size();
  std::vector<int> mark(n, 0);  // 0 new, 1 on the path, 2 done
  std::vector<std::size_t> path;
  std::function<void(std::size_t)> visit = [&](std::size_t i) {
    mark[i] = 1;
    path.push_back(i);
    if (s.vehicles[i].role != VehicleRole::kLeader) {
      for (const std::string& name : s.vehicles[i].follower.follows) {
        const std::size_t j = static_cast<std::size_t>(FindVehicle(s, name));
        if (mark[j] == 1) {
          std::string cycle;
          bool on = false;
          for (std::size_t k : path) {
            on = on || k == j;
            if (on) cycle += s.vehicles[k].name + " -> ";
          }
          cycle += s.vehicles[j].name;
          ThrowParameterError("vehicles", "a cycle " + cycle,
                              "leader-follower graphs must be acyclic (a cycle is a feedback "
                              "interconnection outside the theory)");
        }
        if (mark[j] == 0) visit(j);
      }
    }
    path.pop_back();
    mark[i] = 2;
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (mark[i] == 0) visit(i);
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

VehicleConfig MakeVehicle(const std::string& name, double x, double y, double psi, double u) {
  VehicleConfig v;
  v.name = name;
  v.initial << x, y, psi, u, 0.0, 0.0;
  return v;
}

VehicleConfig MakeRelativeFollower(const std::string& name, const std::string& leader, double dx,
                                   double dy, double x, double y) {
  VehicleConfig v = MakeVehicle(name, x, y, math::kPi / 2.0, 0.5);
  v.role = VehicleRole::kRelativePosition;
  v.follower.follows = {leader};
  v.follower.dx = dx;
  v.follower.dy = dy;
  return v;
}

// S2 and S3's leader: on the lawnmower at 0.5 m/s from its start, heading East, unaffected by
// the 0.5 m/s current towards North that acts on every other vehicle.
void AddLawnmowerLeader(Scenario* s, const std::string& name) {
  s->current_I = Vector2<double>(0.5, 0.0);
  VehicleConfig leader = MakeVehicle(name, 0.0, 0.0, math::kPi / 2.0, 0.5);
  leader.in_current = false;
  s->vehicles.push_back(leader);
}

// S2 (Sec. 7.2, Fig. 7.2): the MORPH upper segment in a 0.5 m/s current towards North.
Scenario MakeS2() {
  Scenario s;
  s.name = "upper-current";
  s.title = "S2: MORPH upper segment with a current (thesis Sec. 7.2, Fig. 7.2)";
  s.description =
      "The leader tracks the lawnmower at 0.5 m/s, unaffected by the current. Two followers use "
      "the strategy-3 path generator (5.11)/(5.14) with (dx, dy) = (10, 2) and (10, -2) and the "
      "upper-segment observer (5.20) (damping 0.7 at 0.7 and 1.4 rad/s) to estimate the unknown "
      "0.5 m/s current towards North. Gains as in S1.";
  AddLawnmowerLeader(&s, "leader");
  // Targets at t = 0: 10 m behind the leader (West), 2 m right (South) or left (North).
  s.vehicles.push_back(MakeRelativeFollower("follower1", "leader", 10.0, 2.0, -4.0, -12.0));
  s.vehicles.push_back(MakeRelativeFollower("follower2", "leader", 10.0, -2.0, 4.0, -12.0));
  return s;
}

// S3 (Sec. 7.3, Figs. 7.3-7.4): five vehicles, upper and lower segment.
Scenario MakeS3() {
  Scenario s;
  s.name = "morph-5";
  s.title = "S3: five-vehicle MORPH formation, upper and lower segment (thesis Sec. 7.3, Fig. 7.4)";
  s.description =
      "Vehicle 1 leads on the lawnmower at 0.5 m/s in a 0.5 m/s current towards North. Vehicles 2 "
      "and 3 follow it by relative position, (dx, dy) = (10, 0) and (20, 0). Vehicles 4 and 5 "
      "follow vehicles 2 and 3 by ranges only, with targets (0, -2) and (0, 2) in {M}, and "
      "estimate d = pd_dot - Vc with the lower-segment observer (5.43). Vehicle 2 plays the GCV: "
      "it relays the broadcasts and gives psi_M, the baseline and the disambiguation bits.";
  AddLawnmowerLeader(&s, "v1");
  VehicleConfig v2 = MakeRelativeFollower("v2", "v1", 10.0, 0.0, -2.0, -12.0);
  VehicleConfig v3 = MakeRelativeFollower("v3", "v1", 20.0, 0.0, 2.0, -22.0);
  v3.follower.relay = "v2";
  s.vehicles.push_back(v2);
  s.vehicles.push_back(v3);
  // {M}: origin midway between v2 and v3, xM from v3 to v2 (forward), yM to its right.
  for (const auto& [name, side, x] : {std::tuple<const char*, double, double>{"v4", -2.0, 5.0},
                                      std::tuple<const char*, double, double>{"v5", 2.0, -5.0}}) {
    VehicleConfig v = MakeVehicle(name, x, -17.0, math::kPi / 2.0, 0.5);
    v.role = VehicleRole::kRanges;
    v.follower.follows = {"v2", "v3"};
    v.follower.target_M = Vector2<double>(0.0, side);
    v.follower.relay = "v2";
    s.vehicles.push_back(v);
  }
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
      {{"S2", "upper-current", "MORPH upper segment, two followers, unknown current (Sec. 7.2)"},
       &MakeS2},
      {{"S3", "morph-5", "five vehicles, relative-position and range-only followers (Sec. 7.3)"},
       &MakeS3},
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
