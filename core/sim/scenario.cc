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
    case ControllerKind::kOuterInner:
      return "outer-inner";
    case ControllerKind::kFullInformation:
      return "full-information";
    case ControllerKind::kHeadingSurge:
      return "heading-surge";
  }
  return "?";
}

std::string_view ToString(DisturbanceSource source) {
  switch (source) {
    case DisturbanceSource::kExact:
      return "exact";
    case DisturbanceSource::kTargetVelocity:
      return "target-velocity";
    case DisturbanceSource::kZero:
      return "zero";
  }
  return "?";
}

std::string_view ToString(VehicleRole role) {
  switch (role) {
    case VehicleRole::kLeader:
      return "leader";
    case VehicleRole::kRelativePosition:
      return "relative-position";
    case VehicleRole::kRanges:
      return "ranges";
  }
  return "?";
}

std::string_view ToString(PathStrategy strategy) {
  switch (strategy) {
    case PathStrategy::kStrategy1:
      return "strategy-1";
    case PathStrategy::kStrategy2:
      return "strategy-2";
    case PathStrategy::kStrategy3:
      return "strategy-3";
  }
  return "?";
}

std::string_view ToString(BroadcastSource source) {
  switch (source) {
    case BroadcastSource::kNominal:
      return "nominal";
    case BroadcastSource::kEkf:
      return "ekf";
  }
  return "?";
}

std::string_view ToString(PerturbationSchedule::Kind kind) {
  switch (kind) {
    case PerturbationSchedule::Kind::kNone:
      return "none";
    case PerturbationSchedule::Kind::kEstimateError:
      return "estimate-error";
    case PerturbationSchedule::Kind::kCurrent:
      return "current";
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

// A rate (Hz) whose period is at least one step and a whole multiple of dt.
void RequirePeriodMultipleOfDt(const std::string& field, double rate, double dt) {
  const double steps = 1.0 / (rate * dt);
  if (steps < 1.0 - 1e-9 || std::abs(steps - std::round(steps)) > 1e-6) {
    ThrowParameterError(field, FormatValue(rate),
                        "its period must be a whole multiple of dt = " + FormatValue(dt) + " s");
  }
}

void ValidatePerturbation(const VehicleConfig& v, double dt, const std::string& prefix) {
  const PerturbationSchedule& p = v.perturbation;
  if (p.kind == PerturbationSchedule::Kind::kNone && p.manoeuvre.empty()) return;
  // Continuous or sampled (4.11): the schedule is held over integration steps either way.
  const bool outer_inner_leader =
      v.role == VehicleRole::kLeader && v.controller == ControllerKind::kOuterInner;
  // A time-varying current also acts on a relative-position follower (its loop does not know
  // it), and an estimate error on its d_hat (FollowerInputs::estimate_error).
  const bool follower_signal = v.role == VehicleRole::kRelativePosition &&
                               p.kind != PerturbationSchedule::Kind::kNone && p.manoeuvre.empty();
  if (!outer_inner_leader && !follower_signal) {
    ThrowParameterError(
        prefix + ".kind", std::string(ToString(p.kind)),
        "a perturbation needs a leader with the outer-inner controller (a "
        "relative-position follower: kind current or estimate_error, no manoeuvre)");
  }
  for (std::size_t j = 0; j < p.manoeuvre.size(); ++j) {
    RequireFinite(prefix + ".manoeuvre[" + std::to_string(j) + "][0]", p.manoeuvre[j](0));
    RequireFinite(prefix + ".manoeuvre[" + std::to_string(j) + "][1]", p.manoeuvre[j](1));
  }
  RequireNonNegative(prefix + ".start", p.start);
  RequirePositive(prefix + ".interval", p.interval);
  if (!IsMultipleOfDt(p.start, dt)) {
    ThrowParameterError(prefix + ".start", FormatValue(p.start),
                        "must be a whole multiple of dt = " + FormatValue(dt) + " s");
  }
  if (!IsMultipleOfDt(p.interval, dt) || p.interval < dt * (1.0 - 1e-9)) {
    ThrowParameterError(prefix + ".interval", FormatValue(p.interval),
                        "must be a whole multiple of dt = " + FormatValue(dt) + " s");
  }
  if (p.values.empty() && p.kind != PerturbationSchedule::Kind::kNone) {
    ThrowParameterError(prefix + ".values", "[]", "give at least one [x, y] value");
  }
  for (std::size_t j = 0; j < p.values.size(); ++j) {
    RequireFinite(prefix + ".values[" + std::to_string(j) + "][0]", p.values[j](0));
    RequireFinite(prefix + ".values[" + std::to_string(j) + "][1]", p.values[j](1));
  }
}

// The Ch. 6 realism: the control period is a whole number of steps and the TDMA slots fit.
void ValidateRealism(const Scenario& s) {
  const RealismConfig& r = s.realism;
  RequirePositive("realism.control_rate", r.control_rate);
  RequirePeriodMultipleOfDt("realism.control_rate", r.control_rate, s.dt);
  ValidateAcousticConfig(r.acoustic, "realism.acoustic");
  if (r.acoustic.cycle < 1.0 / r.control_rate) {
    ThrowParameterError(
        "realism.acoustic.cycle", FormatValue(r.acoustic.cycle),
        "must be at least one control period (" + FormatValue(1.0 / r.control_rate) + " s)");
  }
  const FilterTuning& f = r.filters;
  RequirePositive("realism.filters.q_position", f.q_position);
  RequirePositive("realism.filters.q_current", f.q_current);
  RequirePositive("realism.filters.q_disturbance", f.q_disturbance);
  RequirePositive("realism.filters.q_speed", f.q_speed);
  RequirePositive("realism.filters.q_course", f.q_course);
  RequirePositive("realism.filters.q_rate", f.q_rate);
  RequirePositive("realism.filters.relay_current_sigma", f.relay_current_sigma);
  RequireFinite("realism.filters.gate_probability", f.gate_probability);
  if (!(f.gate_probability > 0.0 && f.gate_probability < 1.0)) {
    ThrowParameterError("realism.filters.gate_probability", FormatValue(f.gate_probability),
                        "must be in (0, 1), e.g. 0.9973");
  }
  const FaultConfig& faults = r.faults;
  RequireNonNegative("realism.faults.current_step_time", faults.current_step_time);
  RequireFinite("realism.faults.current_step[0]", faults.current_step(0));
  RequireFinite("realism.faults.current_step[1]", faults.current_step(1));
  RequireNonNegative("realism.faults.leader_stop_time", faults.leader_stop_time);
  RequireNonNegative("realism.faults.leader_stop_duration", faults.leader_stop_duration);
  for (std::size_t i = 0; i < s.vehicles.size(); ++i) {
    const VehicleConfig& v = s.vehicles[i];
    if (v.perturbation.kind != PerturbationSchedule::Kind::kNone) {
      ThrowParameterError(
          "vehicles[" + std::to_string(i) + "].perturbation.kind",
          std::string(ToString(v.perturbation.kind)),
          "perturbation schedules replay the continuous simulation; turn realism off");
    }
    if (v.role == VehicleRole::kRelativePosition &&
        v.follower.strategy != PathStrategy::kStrategy3) {
      ThrowParameterError(
          "vehicles[" + std::to_string(i) + "].strategy",
          std::string(ToString(v.follower.strategy)),
          "under realism relative-position followers use strategy-3, as in the trials");
    }
    if (v.role == VehicleRole::kLeader && v.controller == ControllerKind::kFullInformation) {
      ThrowParameterError("vehicles[" + std::to_string(i) + "].controller.type", "full-information",
                          "needs the true sway speed: not available under realism");
    }
  }
}

}  // namespace

double EffectiveDuration(const Scenario& s) {
  if (s.duration > 0.0) return s.duration;
  // A leader that stops (fault injection) finishes its mission that much later.
  const double stop =
      s.realism.enabled ? std::max(0.0, s.realism.faults.leader_stop_duration) : 0.0;
  return Mission(s.mission).duration() + stop;
}

void ValidateScenario(const Scenario& s) {
  // Physical ranges (issue 21): an integration step between 10 us and 1 s, a run of at most
  // 10^6 s (11.6 days), and no more steps than max_steps (a cap on the work, raised with
  // `shoal simulate --max-steps`).
  RequirePositive("dt", s.dt);
  RequireNonNegative("duration", s.duration);
  if (!(s.dt >= kMinDt && s.dt <= 1.0)) {
    ThrowParameterError("dt", FormatValue(s.dt), "must be a number of seconds in [1e-05, 1]");
  }
  if (!(s.duration >= 0.0 && s.duration <= kMaxDuration)) {
    ThrowParameterError("duration", FormatValue(s.duration),
                        "must be in [0, 1e+06] s (0: the mission's duration)");
  }
  RequirePositive("output_rate", s.output_rate);
  const double steps_per_row = 1.0 / (s.output_rate * s.dt);
  if (steps_per_row < 1.0 - 1e-9 || std::abs(steps_per_row - std::round(steps_per_row)) > 1e-6) {
    ThrowParameterError("output_rate", FormatValue(s.output_rate),
                        "its period must be a whole multiple of dt = " + FormatValue(s.dt) +
                            " s (at most 1/dt = " + FormatValue(1.0 / s.dt) + " Hz)");
  }
  // The name is a folder under out/ by default: it must not leave it.
  if (s.name.empty() || s.name.size() > 100 || s.name.front() == '.' ||
      s.name.find_first_not_of(
          "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789._+-") !=
          std::string::npos) {
    ThrowParameterError("name", "\"" + EscapeBytes(s.name) + "\"",
                        "must be 1 to 100 letters, digits, '.', '_', '+' or '-', not starting with "
                        "'.' (it names the "
                        "default output folder out/<name>)");
  }
  for (const auto& [field, text] : {std::pair<const char*, const std::string*>{"name", &s.name},
                                    {"title", &s.title},
                                    {"description", &s.description}}) {
    const bool multiline = std::string_view(field) != "name";
    if (!IsUtf8Text(*text, multiline)) {
      ThrowParameterError(
          field, "\"" + EscapeBytes(*text) + "\"",
          multiline ? "must be UTF-8 text" : "must be UTF-8 text without control characters");
    }
  }
  RequireFinite("current[0]", s.current_I(0));
  RequireFinite("current[1]", s.current_I(1));
  const Mission mission(s.mission, "mission");
  // A marine vehicle's target: at most 5 m/s (the MEDUSA's top surge is about 1.5 m/s).
  if (!(s.mission.speed <= kMaxMissionSpeed)) {
    ThrowParameterError("mission.speed", FormatValue(s.mission.speed), "must be at most 5 m/s");
  }
  const double effective = EffectiveDuration(s);
  if (!(effective <= kMaxDuration)) {
    ThrowParameterError(
        "duration", FormatValue(effective),
        "the run (the mission's duration when duration is 0) must be at most 1e+06 s");
  }
  if (!(s.dt <= effective)) {
    ThrowParameterError("dt", FormatValue(s.dt),
                        "must not exceed the run's duration (" + FormatValue(effective) + " s)");
  }
  if (!(effective / s.dt <= static_cast<double>(s.max_steps))) {
    ThrowParameterError("dt", FormatValue(s.dt),
                        "gives " + FormatValue(std::ceil(effective / s.dt)) + " steps for " +
                            FormatValue(effective) +
                            " s, more than max_steps = " + std::to_string(s.max_steps) +
                            " (raise it with shoal simulate --max-steps)");
  }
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
      ValidateModel(v.model);
    } catch (const ParameterError& e) {
      throw ParameterError(prefix + "." + e.what());
    }
    ValidateThrusterConfig(v.thrusters, prefix + ".thrusters");
    for (int k = 0; k < 6; ++k) {
      static const char* kState[] = {"x", "y", "psi", "u", "v", "r"};
      RequireFinite(prefix + ".initial." + kState[k], v.initial(k));
    }
    const std::string controller = prefix + ".controller";
    RequireNonNegative(controller + ".rate", v.control_rate);
    if (v.controller == ControllerKind::kHeadingSurge) {
      ValidateHeadingSurgeGains(v.heading, controller);
      ValidateHeadingPidGains(v.pid, controller + ".pid");
      if (v.role != VehicleRole::kLeader && !s.realism.enabled) {
        ThrowParameterError(controller + ".type", "heading-surge",
                            "followers in the continuous simulation use outer-inner; heading-surge "
                            "followers need realism.enabled (the Ch. 6 implementation)");
      }
      if (v.control_rate == 0.0 && !s.realism.enabled) {
        ThrowParameterError(controller + ".rate", "0",
                            "the heading-surge controller is discrete: give a rate > 0 Hz");
      }
    } else {
      ValidateOuterLoopGains(v.outer, controller);
      ValidateInnerLoopGains(v.inner, controller);
    }
    if (v.controller == ControllerKind::kFullInformation && v.role != VehicleRole::kLeader) {
      // A follower's loop runs (4.11) on its path generator's error with its estimate: it has
      // neither the true d = pd_dot - Vc nor the true sway (4.8) feeds forward.
      ThrowParameterError(controller + ".type", "full-information",
                          "followers use outer-inner (4.11) on their estimate (or heading-surge "
                          "under realism); the full-information law (4.8) needs the true d and "
                          "sway");
    }
    if (v.control_rate > 0.0) {
      RequirePeriodMultipleOfDt(controller + ".rate", v.control_rate, s.dt);
    }
    RequireNonNegative(controller + ".inner_rate", v.inner_rate);
    if (v.inner_rate > 0.0) {
      if (v.controller == ControllerKind::kHeadingSurge) {
        ThrowParameterError(controller + ".inner_rate", FormatValue(v.inner_rate),
                            "the heading-surge PID runs at the controller's rate: omit inner_rate");
      }
      if (v.control_rate == 0.0) {
        ThrowParameterError(
            controller + ".inner_rate", FormatValue(v.inner_rate),
            "a sampled inner loop needs a sampled outer loop: give rate > 0 Hz too");
      }
      RequirePeriodMultipleOfDt(controller + ".inner_rate", v.inner_rate, s.dt);
      // The outer samples fall on inner ticks: the inner period divides the outer one.
      const double ratio = v.inner_rate / v.control_rate;
      if (ratio < 1.0 - 1e-9 || std::abs(ratio - std::round(ratio)) > 1e-6) {
        ThrowParameterError(controller + ".inner_rate", FormatValue(v.inner_rate),
                            "must be a whole multiple of rate = " + FormatValue(v.control_rate) +
                                " Hz (the inner period divides the outer one)");
      }
    }
    ValidatePerturbation(v, s.dt, prefix + ".perturbation");
    if (s.realism.enabled) ValidateSensorConfig(v.sensors, prefix + ".sensors");
  }
  if (s.realism.enabled) ValidateRealism(s);
  ValidateFormationGraph(s);
}

ControllerTiming DescribeControllerTiming(const Scenario& scenario, const VehicleConfig& v) {
  const bool heading = v.controller == ControllerKind::kHeadingSurge;
  const std::string outer_law = heading                                            ? "(6.2)-(6.5)"
                                : v.controller == ControllerKind::kFullInformation ? "(4.8)"
                                                                                   : "(4.11)";
  const std::string inner_law = heading ? "PID heading and surge" : "(4.22)";
  auto at = [](double rate) { return " at " + FormatValue(rate) + " Hz, zero-order hold"; };
  if (scenario.realism.enabled) {
    const std::string r = at(scenario.realism.control_rate);
    return {outer_law + r + " (realism.control_rate)", inner_law + r};
  }
  if (v.role != VehicleRole::kLeader) {
    const std::string r =
        " once per integration step (dt = " + FormatValue(scenario.dt) + " s), held";
    return {outer_law + r, inner_law + r};
  }
  if (v.control_rate == 0.0) return {outer_law + " continuous", inner_law + " continuous"};
  if (heading) return {outer_law + at(v.control_rate), inner_law + at(v.control_rate)};
  return {outer_law + " sampled" + at(v.control_rate),
          v.inner_rate > 0.0 ? inner_law + " sampled" + at(v.inner_rate)
                             : inner_law + " continuous, on the held u_d, r_d"};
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
      ThrowParameterError(
          prefix + ".follows", "[" + listed + "]",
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
        ThrowParameterError(
            prefix + ".follows", "\"" + n + "\"",
            "a relative-position follower follows a mission leader (the vehicle that "
            "broadcasts V_L, chi_L, w_L); \"" +
                n + "\" is a follower");
      }
    }
    if (wanted == 2 && f.follows[0] == f.follows[1]) {
      ThrowParameterError(prefix + ".follows", "[" + listed + "]", "the two leaders must differ");
    }
    if (!f.relay.empty() && FindVehicle(s, f.relay) < 0) {
      ThrowParameterError(prefix + ".relay", "\"" + f.relay + "\"", "no vehicle has this name");
    }
    const bool discrete_heading =
        s.realism.enabled && v.controller == ControllerKind::kHeadingSurge;
    if (v.controller != ControllerKind::kOuterInner && !discrete_heading) {
      ThrowParameterError(
          prefix + ".controller.type", std::string(ToString(v.controller)),
          s.realism.enabled
              ? "followers use outer-inner or heading-surge (6.2)-(6.5)"
              : "followers use outer-inner: (4.11) with the observer's estimate, (4.22); "
                "heading-surge needs realism.enabled");
    }
    RequirePositive(prefix + ".observer.damping", f.observer.damping);
    RequirePositive(prefix + ".observer.w1", f.observer.w1);
    RequirePositive(prefix + ".observer.w2", f.observer.w2);
    // Formation offsets of vehicles that talk by acoustic modem: within 1 km (issue 21).
    const auto within_km = [](const std::string& field, double x) {
      if (!(std::abs(x) <= kMaxFormationOffset)) {
        ThrowParameterError(field, FormatValue(x), "must be a finite distance within 1000 m");
      }
    };
    if (v.role == VehicleRole::kRelativePosition) {
      RequirePositive(prefix + ".offset[0]", f.dx);
      RequireFinite(prefix + ".offset[1]", f.dy);
      within_km(prefix + ".offset[0]", f.dx);
      within_km(prefix + ".offset[1]", f.dy);
    } else {
      RequireFinite(prefix + ".target_M[0]", f.target_M(0));
      RequireFinite(prefix + ".target_M[1]", f.target_M(1));
      within_km(prefix + ".target_M[0]", f.target_M(0));
      within_km(prefix + ".target_M[1]", f.target_M(1));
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
      "top-left corner, at rest (the text: the mission \"starts near the top left corner of the "
      "trajectory plots\"; the 10 m and the rest state are inferred from Fig. 7.1b, whose error "
      "axis "
      "runs to 15 m).";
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
      "0.5 m/s current towards North. Gains as in S1. The followers start about 3 m from their "
      "targets: inferred (the text gives no initial conditions; Fig. 7.2b's error axis, -2 to 12 "
      "m, "
      "may hint at larger start-up errors, which do not change the turns).";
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
      "it relays the broadcasts and gives psi_M, the baseline and the disambiguation bits. The "
      "starts "
      "(3-4 m from the targets) are inferred: the text gives none, and Fig. 7.4c's error axis (to "
      "18 m) may hint at larger start-up errors than these.";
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

// The sea trials of Ch. 7 (S4-S6) run the implementation of Ch. 6: every vehicle on the
// heading/surge law (6.2)-(6.5) with the PID inner loop at 5 Hz, the TDMA network and the
// Kalman filters (RealismConfig). Geometry the thesis gives in words is used as given; the
// rest is inferred from its figures (../shared/spec/SCENARIOS.md, docs/realism.md).
VehicleConfig MakeTrialVehicle(const std::string& name, double x, double y, double psi, double u) {
  VehicleConfig v = MakeVehicle(name, x, y, psi, u);
  v.controller = ControllerKind::kHeadingSurge;
  v.control_rate = 0.0;  // the realism's control rate applies
  // The MEDUSAs at sea run on their two thrusters (Sec. 3.5), limits inferred. S1-S3, the thesis's
  // simulations, apply tau to the model as it is (ThrusterConfig's default): its analysis has no
  // saturation, and neither do its simulations as far as the text says (an inference); with the
  // limits S2's followers would saturate at every segment change (docs/realism.md, "Thrusters").
  v.thrusters.enabled = true;
  return v;
}

VehicleConfig MakeTrialFollower(const std::string& name, const std::string& leader, double dx,
                                double dy, double x, double y, double psi, double u) {
  VehicleConfig v = MakeTrialVehicle(name, x, y, psi, u);
  v.role = VehicleRole::kRelativePosition;
  v.follower.follows = {leader};
  v.follower.dx = dx;
  v.follower.dy = dy;
  return v;
}

// The lower segment of MORPH added to a trial: C1V and C2V follow GCV and LSV by ranges
// (Sec. 5.2), with psi_M, the baseline and the bits from the GCV, as in S3.
void AddLowerSegment(Scenario* s, const std::string& gcv, const std::string& lsv, double spacing) {
  const int g = FindVehicle(*s, gcv);
  const int l = FindVehicle(*s, lsv);
  const Vector2<double> pg = s->vehicles[static_cast<std::size_t>(g)].initial.head<2>();
  const Vector2<double> pl = s->vehicles[static_cast<std::size_t>(l)].initial.head<2>();
  const Vector2<double> mid = 0.5 * (pg + pl);
  const Vector2<double> xM = (pg - pl).normalized();
  const Vector2<double> yM(-xM(1), xM(0));  // to the right of xM in NED
  const double psi = s->vehicles[static_cast<std::size_t>(g)].initial(2);
  for (const auto& [name, side] : {std::pair<const char*, double>{"C1V", -spacing},
                                   std::pair<const char*, double>{"C2V", spacing}}) {
    const Vector2<double> p0 = mid + yM * (side * 1.5);
    VehicleConfig v = MakeTrialVehicle(name, p0(0), p0(1), psi, 0.2);
    v.role = VehicleRole::kRanges;
    v.follower.follows = {gcv, lsv};
    v.follower.target_M = Vector2<double>(0.0, side);
    v.follower.relay = gcv;
    s->vehicles.push_back(v);
  }
}

// The trials as flown (Secs. 7.4-7.6): the strategy of Sec. 5.1.2 "had not yet been implemented"
// (Sec. 7.4; Sec. 7.6 reports the deviations at the turns "as happened in the previous missions"),
// and the messages are those of Sec. 6.2, which carry no current: no relayed current.
void FlyAsFlown(Scenario* s) {
  s->realism.filters.relay_current = false;
  for (VehicleConfig& v : s->vehicles) v.follower.avoid_discontinuities = false;
}

// shoal's improvements over the trials, one word away (S4-improved, ...): the recorded-path
// discontinuity avoidance for every relative-position follower and the relayed current
// (docs/realism.md).
Scenario Improved(Scenario s, const char* name_suffix) {
  s.name += name_suffix;
  s.title += ", with shoal's improvements (discontinuity avoidance, relayed current)";
  s.description +=
      " This variant runs shoal's improvements instead: the recorded-path discontinuity avoidance "
      "for "
      "every follower and the relay's current estimate forwarded with the broadcast.";
  s.realism.filters.relay_current = true;
  for (VehicleConfig& v : s.vehicles) {
    if (v.role == VehicleRole::kRelativePosition) v.follower.avoid_discontinuities = true;
  }
  return s;
}

// S4 (Sec. 7.4, Fig. 7.5): the U mission in Lisbon with three MEDUSAs.
Scenario MakeS4Scenario(bool morph) {
  Scenario s;
  s.name = morph ? "lisbon-medusa-morph" : "lisbon-medusa";
  s.title = std::string("S4: sea trial with three MEDUSAs in Lisbon (thesis Sec. 7.4, Fig. 7.5)") +
            (morph ? ", with the lower segment added" : "");
  s.description =
      "The SSV leads a U at 0.3 m/s: 75 m West, a 180 deg right turn of radius 20 m, 75 m East "
      "(inferred from Fig. 7.5). The GCV follows at (dx, dy) = (17, 5) and the LSV at (2, 5), both "
      "with strategy 3. Implementation of Ch. 6: 5 Hz heading/surge law and PID inner loops, a 5 s "
      "TDMA cycle with delayed, quantised broadcasts and USBL fixes, the Kalman filters "
      "(6.20)-(6.26). "
      "The GCV carries a DVL and relays the LSV's fixes. No current. The heading/surge law's K = "
      "0.5 I "
      "and n = 5 and the PID gains are inferred (the thesis gives none); so are the thrusters' "
      "21.6 N. "
      "As flown (Sec. 7.4): without the "
      "discontinuity avoidance of Sec. 5.1.2 (the trial flew without it), nominal broadcasts, "
      "the messages of Sec. 6.2 (no relayed current); S4-improved runs shoal's improvements." +
      std::string(morph ? " C1V and C2V follow GCV and LSV by ranges (the MORPH lower segment)."
                        : "");
  s.mission.start_I = Vector2<double>(0.0, 0.0);
  s.mission.course = -math::kPi / 2.0;  // West
  s.mission.speed = 0.3;
  s.mission.segments = {SegmentSpec::Line(75.0), SegmentSpec::Arc(20.0, math::kPi),
                        SegmentSpec::Line(75.0)};
  s.dt = 0.02;
  s.output_rate = 5.0;
  s.realism.enabled = true;
  s.vehicles.push_back(MakeTrialVehicle("SSV", 0.0, 0.0, -math::kPi / 2.0, 0.3));
  // Targets at t = 0 (heading West, right = North): GCV 17 m East and 5 m North, LSV 2 m East.
  VehicleConfig gcv = MakeTrialFollower("GCV", "SSV", 17.0, 5.0, 3.0, 19.0, -math::kPi / 2.0, 0.3);
  gcv.sensors.dvl = true;
  VehicleConfig lsv = MakeTrialFollower("LSV", "SSV", 2.0, 5.0, 7.0, 3.0, -math::kPi / 2.0, 0.3);
  lsv.follower.relay = "GCV";
  s.vehicles.push_back(gcv);
  s.vehicles.push_back(lsv);
  if (morph) AddLowerSegment(&s, "GCV", "LSV", 3.0);
  FlyAsFlown(&s);
  return s;
}

// S5 (Sec. 7.5, Fig. 7.6): S4's mission with a SeaCat as the only follower, which ran without
// the discontinuity-avoidance algorithm (S5-improved turns it on).
Scenario MakeS5Scenario(bool morph) {
  Scenario s = MakeS4Scenario(false);
  s.name = morph ? "lisbon-seacat-morph" : "lisbon-seacat";
  s.title =
      std::string("S5: sea trial with a SeaCat follower in Lisbon (thesis Sec. 7.5, Fig. 7.6)") +
      (morph ? ", in the full five-vehicle formation" : "");
  s.description =
      "As S4 with one follower, an Atlas Elektronik SeaCat in the GCV role, without the "
      "discontinuity-avoidance algorithm (Sec. 5.1.2): the error peaks at the turn's entry and "
      "exit. "
      "The thesis gives no SeaCat model: it is the MEDUSA model with a heading loop half as stiff "
      "and a 0.15 rad/s heading slew limit, for its lower manoeuvrability (Sec. 7.6)." +
      std::string(morph ? " LSV, C1V and C2V complete the MORPH formation." : "");
  s.vehicles.resize(2);
  VehicleConfig& seacat = s.vehicles[1];
  seacat.name = "SeaCat";
  seacat.follower.avoid_discontinuities = false;
  // Not a MEDUSA: the thesis gives no model of the SeaCat's actuators, so no thruster limits.
  seacat.thrusters.enabled = false;
  seacat.heading.max_heading_rate = 0.15;
  seacat.pid.kp_psi *= 0.5;
  seacat.pid.kd_psi *= 0.5;
  if (morph) {
    VehicleConfig lsv = MakeTrialFollower("LSV", "SSV", 2.0, 5.0, 7.0, 3.0, -math::kPi / 2.0, 0.3);
    lsv.follower.relay = "SeaCat";
    s.vehicles.push_back(lsv);
    AddLowerSegment(&s, "SeaCat", "LSV", 3.0);
  }
  FlyAsFlown(&s);
  return s;
}

// S6 (Sec. 7.6, Figs. 7.7-7.8): the Azores, loops offset by 2 m, a surface current on the SSV.
Scenario MakeS6Scenario(bool morph) {
  Scenario s;
  s.name = morph ? "azores-morph" : "azores";
  s.title = std::string(
                "S6: sea trial with three MEDUSAs in the Azores (thesis Sec. 7.6, Figs. 7.7-7.8)") +
            (morph ? ", with the lower segment added (Fig. 7.9)" : "");
  s.description =
      "The SSV runs three loops offset by 2 m (the text: \"several loops offset by 2 m\"; the 40 m "
      "straights and turns of radius 10 m and 11 m are inferred from Fig. 7.7, whose axes span "
      "about "
      "80 m East by 70 m North against the simulated 26 m by 61 m: no dimension is in the text) at "
      "0.3 m/s (inferred: the text gives no speed). A 0.1 m/s surface current (with the wind) acts "
      "on "
      "the SSV only; there is no current underwater (the text: \"no considerable underwater "
      "currents\", "
      "\"some currents and wind ... at the surface\"; the 0.1 m/s is inferred). GCV at (dx, dy) = "
      "(10, 4) and LSV at (10, -4) (inferred). Gains and thrusters as in S4. The surge speed comes "
      "from the thruster RPM (Remark 6). As flown (Sec. 7.6): without the discontinuity avoidance "
      "of "
      "Sec. 5.1.2 (deviations at the turns' entry and exit), nominal broadcasts, no relayed "
      "current; "
      "S6-improved runs shoal's improvements." +
      std::string(morph ? " C1V and C2V follow GCV and LSV by ranges (Fig. 7.9)." : "");
  s.mission.start_I = Vector2<double>(0.0, 0.0);
  s.mission.course = 0.0;  // North
  s.mission.speed = 0.3;
  s.mission.segments.clear();
  for (int loop = 0; loop < 3; ++loop) {
    s.mission.segments.push_back(SegmentSpec::Line(40.0));
    s.mission.segments.push_back(SegmentSpec::Arc(10.0, -math::kPi));
    s.mission.segments.push_back(SegmentSpec::Line(40.0));
    s.mission.segments.push_back(SegmentSpec::Arc(11.0, -math::kPi));
  }
  s.current_I = Vector2<double>(0.0, 0.1);
  s.dt = 0.02;
  s.output_rate = 5.0;
  s.realism.enabled = true;
  VehicleConfig ssv = MakeTrialVehicle("SSV", 0.0, 0.0, 0.0, 0.3);
  s.vehicles.push_back(ssv);
  // Targets at t = 0 (heading North, right = East): 10 m South, 4 m East or West.
  for (const auto& [name, dy, y] : {std::tuple<const char*, double, double>{"GCV", 4.0, 5.0},
                                    std::tuple<const char*, double, double>{"LSV", -4.0, -5.0}}) {
    VehicleConfig v = MakeTrialFollower(name, "SSV", 10.0, dy, -12.0, y, 0.0, 0.3);
    v.in_current = false;
    if (std::string(name) == "GCV") {
      v.sensors.dvl = true;
    } else {
      v.follower.relay = "GCV";
    }
    s.vehicles.push_back(v);
  }
  if (morph) {
    AddLowerSegment(&s, "GCV", "LSV", 3.0);
    for (VehicleConfig& v : s.vehicles) {
      if (v.role == VehicleRole::kRanges) v.in_current = false;
    }
  }
  FlyAsFlown(&s);
  return s;
}

Scenario MakeS4() { return MakeS4Scenario(false); }
Scenario MakeS4Morph() { return MakeS4Scenario(true); }
Scenario MakeS5() { return MakeS5Scenario(false); }
Scenario MakeS5Morph() { return MakeS5Scenario(true); }
Scenario MakeS6() { return MakeS6Scenario(false); }
Scenario MakeS6Morph() { return MakeS6Scenario(true); }
Scenario MakeS4Improved() { return Improved(MakeS4Scenario(false), "-improved"); }
Scenario MakeS4MorphImproved() { return Improved(MakeS4Scenario(true), "-improved"); }
Scenario MakeS5Improved() { return Improved(MakeS5Scenario(false), "-improved"); }
Scenario MakeS6Improved() { return Improved(MakeS6Scenario(false), "-improved"); }
Scenario MakeS6MorphImproved() { return Improved(MakeS6Scenario(true), "-improved"); }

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
      {{"S4", "lisbon-medusa",
        "sea trial, three MEDUSAs, Ch. 6 implementation, as flown (Sec. 7.4)"},
       &MakeS4},
      {{"S4-morph", "lisbon-medusa-morph", "S4 with the lower segment: five vehicles"},
       &MakeS4Morph},
      {{"S5", "lisbon-seacat",
        "sea trial, SeaCat follower without discontinuity avoidance (Sec. 7.5)"},
       &MakeS5},
      {{"S5-morph", "lisbon-seacat-morph", "S5 in the full five-vehicle formation"}, &MakeS5Morph},
      {{"S6", "azores",
        "sea trial, three MEDUSAs, loops and a surface current, as flown (Sec. 7.6)"},
       &MakeS6},
      {{"S6-morph", "azores-morph", "S6 with the lower segment: five vehicles (Fig. 7.9)"},
       &MakeS6Morph},
      {{"S4-improved", "lisbon-medusa-improved",
        "S4 with shoal's discontinuity avoidance and relayed current"},
       &MakeS4Improved},
      {{"S4-morph-improved", "lisbon-medusa-morph-improved", "S4-morph with shoal's improvements"},
       &MakeS4MorphImproved},
      {{"S5-improved", "lisbon-seacat-improved", "S5 with shoal's discontinuity avoidance"},
       &MakeS5Improved},
      {{"S6-improved", "azores-improved",
        "S6 with shoal's discontinuity avoidance and relayed current"},
       &MakeS6Improved},
      {{"S6-morph-improved", "azores-morph-improved", "S6-morph with shoal's improvements"},
       &MakeS6MorphImproved},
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
  ThrowParameterError("scenario", "\"" + std::string(key) + "\"",
                      "unknown; built-ins are " + known);
}

}  // namespace shoal
