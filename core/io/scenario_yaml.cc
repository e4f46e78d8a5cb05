#include "core/io/scenario_yaml.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <filesystem>
#include <cstdlib>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/yaml.h>

#include "core/io/atomic_file.h"

namespace shoal::io {

namespace {

// Degrees in files, radians inside. (deg / 180) pi is exact for multiples of 90 deg, and
// DegreesText below picks a decimal that converts back to the very same double, so that an
// emitted scenario replays bit for bit.
double DegToRad(double deg) { return deg / 180.0 * math::kPi; }

// The node's position; a null mark for an absent key (YAML::Node::Mark() throws on those).
YAML::Mark MarkOf(const YAML::Node& node) {
  return node.IsDefined() ? node.Mark() : YAML::Mark::null_mark();
}

std::string Describe(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "(empty)";
  if (node.IsScalar()) return "\"" + node.Scalar() + "\"";
  YAML::Emitter out;
  out << YAML::Flow << node;
  std::string text = out.c_str();
  if (text.size() > 60) text = text.substr(0, 57) + "...";
  return text;
}

// Where each field came from: a file line, or a --set override.
class Locations {
 public:
  explicit Locations(std::string source) : source_(std::move(source)) {}
  void Record(const std::string& path, const YAML::Mark& mark) {
    if (!lines_.count(path) && !mark.is_null()) lines_[path] = mark.line + 1;
  }
  void RecordOverride(const std::string& path, const std::string& text) { overrides_[path] = text; }
  // "file:12" or "--set a.b=1", for the field or its nearest recorded parent.
  std::string Where(std::string path) const {
    while (true) {
      if (auto it = overrides_.find(path); it != overrides_.end()) return "--set " + it->second;
      if (auto it = lines_.find(path); it != lines_.end()) {
        return source_ + ":" + std::to_string(it->second);
      }
      const std::size_t cut = path.find_last_of(".[");
      if (cut == std::string::npos || cut == 0) return source_;
      path = path.substr(0, cut);
    }
  }
  const std::string& source() const { return source_; }

 private:
  std::string source_;
  std::map<std::string, int> lines_;
  std::map<std::string, std::string> overrides_;
};

[[noreturn]] void Fail(const Locations& where, const std::string& path, const std::string& value,
                       const std::string& allowed) {
  throw ScenarioFileError(where.Where(path) + ": " + path + " = " + value + ": " + allowed);
}

// A strict reader of one YAML mapping: every key must be read, or it is an error.
class MapReader {
 public:
  MapReader(const YAML::Node& node, std::string path, Locations* where)
      : node_(node), path_(std::move(path)), where_(where) {
    if (!node_.IsMap()) {
      Fail(*where_, path_.empty() ? "(document)" : path_, Describe(node_),
           "must be a mapping of keys to values");
    }
    for (const auto& kv : node_) {
      // A key is a plain name: a list or a mapping as a key ("? [a, b]") is refused by name.
      if (!kv.first.IsScalar()) {
        throw ScenarioFileError(where_->source() + ":" + std::to_string(kv.first.Mark().line + 1) +
                                ": " + (path_.empty() ? std::string("(document)") : path_) +
                                ": a key must be a plain name (not empty, a list or a mapping)");
      }
      const std::string key = kv.first.Scalar();
      if (keys_.count(key)) {
        // yaml-cpp keeps duplicate keys and node[key] finds the first: the second would be lost.
        throw ScenarioFileError(where_->source() + ":" + std::to_string(kv.first.Mark().line + 1) +
                                ": " + Child(key) + " = " + Describe(kv.second) +
                                ": duplicate key; it is already given at " +
                                where_->Where(Child(key)));
      }
      where_->Record(Child(key), kv.first.Mark());
      keys_.insert(key);
    }
  }

  std::string Child(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
  }
  bool Has(const std::string& key) const { return keys_.count(key) > 0; }
  YAML::Node Get(const std::string& key) {
    allowed_.insert(key);
    return node_[key];
  }

  double Double(const std::string& key, double fallback) {
    const YAML::Node n = Get(key);
    if (!n.IsDefined()) return fallback;
    return AsDouble(n, Child(key));
  }
  std::string String(const std::string& key, const std::string& fallback) {
    const YAML::Node n = Get(key);
    if (!n.IsDefined()) return fallback;
    if (!n.IsScalar()) Fail(*where_, Child(key), Describe(n), "must be a string");
    return n.Scalar();
  }
  bool Bool(const std::string& key, bool fallback) {
    const YAML::Node n = Get(key);
    if (!n.IsDefined()) return fallback;
    if (n.IsScalar() && (n.Scalar() == "true" || n.Scalar() == "false"))
      return n.Scalar() == "true";
    Fail(*where_, Child(key), Describe(n), "must be true or false");
  }
  Vector2<double> Pair(const std::string& key, const Vector2<double>& fallback,
                       const std::string& form = "[North, East]") {
    const YAML::Node n = Get(key);
    if (!n.IsDefined()) return fallback;
    if (!n.IsSequence() || n.size() != 2) {
      Fail(*where_, Child(key), Describe(n), "must be a list of two numbers " + form);
    }
    return {AsDouble(n[0], Child(key) + "[0]"), AsDouble(n[1], Child(key) + "[1]")};
  }
  // Ends the reading: any key not read is an error listing the allowed keys.
  void Finish() const {
    for (const std::string& key : keys_) {
      if (!allowed_.count(key)) {
        std::string list;
        for (const std::string& a : allowed_) list += (list.empty() ? "" : ", ") + a;
        Fail(*where_, Child(key), Describe(node_[key]), "unknown key; allowed here: " + list);
      }
    }
  }

  double AsDouble(const YAML::Node& n, const std::string& path) const {
    where_->Record(path, n.Mark());
    if (!n.IsScalar()) Fail(*where_, path, Describe(n), "must be a number");
    const std::string& s = n.Scalar();
    // YAML's own spellings of the non-finite values; they are read so that range checks name them.
    if (s == ".nan" || s == ".NaN" || s == ".NAN" || s == "nan" || s == "NaN") return std::nan("");
    if (s == ".inf" || s == ".Inf" || s == "+.inf" || s == "inf") return INFINITY;
    if (s == "-.inf" || s == "-.Inf" || s == "-inf") return -INFINITY;
    // strtod, not stod (which throws on ERANGE): a subnormal literal is still a number, so that
    // the range check names what is wrong with it. A literal that overflows (1e400) or underflows
    // to 0 (1e-400) names no double and is refused.
    char* end = nullptr;
    errno = 0;
    const double value = s.empty() || std::isspace(static_cast<unsigned char>(s[0]))
                             ? 0.0
                             : std::strtod(s.c_str(), &end);
    if (end == nullptr || end == s.c_str() || end != s.c_str() + s.size() ||
        (errno == ERANGE && (std::isinf(value) || value == 0.0))) {
      Fail(*where_, path, Describe(n), "must be a number");
    }
    return value;
  }

  Locations* where() const { return where_; }

 private:
  YAML::Node node_;
  std::string path_;
  Locations* where_;
  std::set<std::string> keys_;
  std::set<std::string> allowed_;
};

YAML::Node RequireSequence(const YAML::Node& n, const std::string& path, const Locations& where) {
  if (!n.IsSequence()) Fail(where, path, Describe(n), "must be a list");
  return n;
}

Matrix2<double> ReadGainMatrix(MapReader& r, const std::string& key,
                               const Matrix2<double>& fallback) {
  const YAML::Node n = r.Get(key);
  if (!n.IsDefined()) return fallback;
  const std::string path = r.Child(key);
  Matrix2<double> K = Matrix2<double>::Zero();
  if (n.IsScalar()) {
    K(0, 0) = K(1, 1) = r.AsDouble(n, path);
  } else if (n.IsSequence() && n.size() == 2 && n[0].IsScalar() && n[1].IsScalar()) {
    K(0, 0) = r.AsDouble(n[0], path + "[0]");
    K(1, 1) = r.AsDouble(n[1], path + "[1]");
  } else if (n.IsSequence() && n.size() == 2 && n[0].IsSequence() && n[0].size() == 2 &&
             n[1].IsSequence() && n[1].size() == 2) {
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < 2; ++j) {
        K(i, j) =
            r.AsDouble(n[i][j], path + "[" + std::to_string(i) + "][" + std::to_string(j) + "]");
      }
    }
  } else {
    Fail(*r.where(), path, Describe(n),
         "must be a number k (K = k I), a diagonal [k_x, k_y], or a matrix [[a, b], [c, d]]");
  }
  return K;
}

template <typename Enum>
Enum ReadEnum(MapReader& r, const std::string& key, Enum fallback,
              const std::vector<std::pair<std::string_view, Enum>>& options) {
  const YAML::Node n = r.Get(key);
  if (!n.IsDefined()) return fallback;
  std::string list;
  for (const auto& [name, value] : options) {
    if (n.IsScalar() && n.Scalar() == name) return value;
    list += (list.empty() ? "" : ", ") + std::string(name);
  }
  Fail(*r.where(), r.Child(key), Describe(n), "must be one of " + list);
}

MissionSpec ReadMission(const YAML::Node& node, Locations* where) {
  MapReader r(node, "mission", where);
  MissionSpec m;
  m.start_I = r.Pair("start", Vector2<double>(0.0, 0.0));
  where->Record("mission.course", MarkOf(node["course_deg"]));
  m.course = DegToRad(r.Double("course_deg", 0.0));
  m.speed = r.Double("speed", 0.5);
  const YAML::Node segs = r.Get("segments");
  if (!segs.IsDefined()) {
    Fail(*where, "mission.segments", "(missing)", "a mission needs a list of segments");
  }
  RequireSequence(segs, "mission.segments", *where);
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const std::string path = "mission.segments[" + std::to_string(i) + "]";
    where->Record(path, segs[i].Mark());
    MapReader s(segs[i], path, where);
    if (s.Has("line") == s.Has("arc")) {
      Fail(*where, path, Describe(segs[i]),
           "a segment is either {line: LENGTH} or {arc: {radius: R, angle_deg: A}}");
    }
    if (s.Has("line")) {
      where->Record(path + ".length", segs[i]["line"].Mark());
      m.segments.push_back(SegmentSpec::Line(s.AsDouble(s.Get("line"), path + ".length")));
    } else {
      MapReader a(s.Get("arc"), path, where);
      where->Record(path + ".angle", MarkOf(segs[i]["arc"]["angle_deg"]));
      const double radius = a.Double("radius", NAN);
      const double angle = DegToRad(a.Double("angle_deg", NAN));
      a.Finish();
      m.segments.push_back(SegmentSpec::Arc(radius, angle));
    }
    s.Finish();
  }
  r.Finish();
  return m;
}

VehicleModel<double> ReadModel(const YAML::Node& node, const std::string& path, Locations* where) {
  if (!node.IsDefined()) return {};
  MapReader r(node, path, where);
  // `type` picks a registered model (core/model/vehicle_model.h); its defaults fill what is not
  // given, and its own keys are the only others allowed.
  VehicleModel<double> model = MakeVehicleModel(
      r.String("type", std::string(MedusaParameters<double>::kName)), path + ".type");
  // A map with every key of the default model (the MEDUSA, as shoal writes it) and none of the
  // chosen model's own is the default's numbers under another type (`--set ...model.type=X` on a
  // written scenario): refused, since it would silently mix the two models' coefficients.
  if (MixesDefaultModel(model, [&r](std::string_view key) { return r.Has(std::string(key)); })) {
    Fail(*where, path + ".type", std::string(model.name()),
         "the map holds the MEDUSA's coefficients and none of " + std::string(model.name()) +
             "'s own, so they would mix the two models: replace the whole map, e.g. --set '" +
             path + "={type: " + std::string(model.name()) + "}'");
  }
  model.Visit([&r](auto& p) {
    p.ForEachField(p, [&r](const char* name, double& value) { value = r.Double(name, value); });
  });
  r.Finish();
  return model;
}

void ReadController(const YAML::Node& node, const std::string& path, VehicleConfig* v,
                    Locations* where) {
  if (!node.IsDefined()) return;
  MapReader r(node, path, where);
  v->controller = ReadEnum<ControllerKind>(r, "type", v->controller,
                                           {{"outer-inner", ControllerKind::kOuterInner},
                                            {"full-information", ControllerKind::kFullInformation},
                                            {"heading-surge", ControllerKind::kHeadingSurge}});
  const bool heading = v->controller == ControllerKind::kHeadingSurge;
  // Followers take d_hat from their observer and step at dt: no disturbance or rate keys.
  if (v->role == VehicleRole::kLeader) {
    v->disturbance =
        ReadEnum<DisturbanceSource>(r, "disturbance", v->disturbance,
                                    {{"exact", DisturbanceSource::kExact},
                                     {"target-velocity", DisturbanceSource::kTargetVelocity},
                                     {"zero", DisturbanceSource::kZero}});
    if (!r.Has("rate") && heading && v->control_rate == 0.0) v->control_rate = 5.0;
    v->control_rate = r.Double("rate", v->control_rate);
    if (!heading) v->inner_rate = r.Double("inner_rate", v->inner_rate);
  }
  if (heading) {
    v->heading.K = ReadGainMatrix(r, "K", v->heading.K);
    v->heading.n = r.Double("n", v->heading.n);
    v->heading.hold_enter = r.Double("hold_enter", v->heading.hold_enter);
    v->heading.hold_exit = r.Double("hold_exit", v->heading.hold_exit);
    v->heading.max_heading_rate = r.Double("max_heading_rate", v->heading.max_heading_rate);
    const YAML::Node pid = r.Get("pid");
    if (pid.IsDefined()) {
      MapReader p(pid, path + ".pid", where);
      HeadingPidGains<double>& g = v->pid;
      g.kp_psi = p.Double("kp_psi", g.kp_psi);
      g.ki_psi = p.Double("ki_psi", g.ki_psi);
      g.kd_psi = p.Double("kd_psi", g.kd_psi);
      g.kp_u = p.Double("kp_u", g.kp_u);
      g.ki_u = p.Double("ki_u", g.ki_u);
      g.integral_limit = p.Double("integral_limit", g.integral_limit);
      p.Finish();
    }
  } else {
    v->outer.K = ReadGainMatrix(r, "K", v->outer.K);
    v->outer.n = r.Double("n", v->outer.n);
    v->outer.delta = r.Double("delta", v->outer.delta);
    v->inner.k_u = r.Double("k_u", v->inner.k_u);
    v->inner.k_r = r.Double("k_r", v->inner.k_r);
  }
  r.Finish();
}

// The formation keys of a follower; the ones that belong to the other role stay unread, so
// Finish() reports them as unknown there.
void ReadFollower(MapReader& r, const std::string& path, VehicleConfig* v) {
  FollowerConfig& f = v->follower;
  const YAML::Node follows = r.Get("follows");
  if (!follows.IsDefined()) {
    Fail(*r.where(), path + ".follows", "(missing)",
         v->role == VehicleRole::kRanges
             ? "a ranges follower names [leader 1, leader 2]"
             : "a relative-position follower names the vehicle it follows");
  }
  if (follows.IsScalar()) {
    f.follows = {follows.Scalar()};
  } else if (follows.IsSequence()) {
    for (std::size_t i = 0; i < follows.size(); ++i) {
      if (!follows[i].IsScalar()) {
        Fail(*r.where(), path + ".follows[" + std::to_string(i) + "]", Describe(follows[i]),
             "must be a vehicle name");
      }
      f.follows.push_back(follows[i].Scalar());
    }
  } else {
    Fail(*r.where(), path + ".follows", Describe(follows),
         "must be a vehicle name or a list of names");
  }
  f.relay = r.String("relay", f.relay);
  const YAML::Node observer = r.Get("observer");
  if (observer.IsDefined()) {
    MapReader o(observer, path + ".observer", r.where());
    f.observer.damping = o.Double("damping", f.observer.damping);
    f.observer.w1 = o.Double("w1", f.observer.w1);
    f.observer.w2 = o.Double("w2", f.observer.w2);
    o.Finish();
  }
  if (v->role == VehicleRole::kRelativePosition) {
    f.strategy = ReadEnum<PathStrategy>(r, "strategy", f.strategy,
                                        {{"strategy-1", PathStrategy::kStrategy1},
                                         {"strategy-2", PathStrategy::kStrategy2},
                                         {"strategy-3", PathStrategy::kStrategy3}});
    const Vector2<double> offset = r.Pair("offset", Vector2<double>(f.dx, f.dy), "[dx, dy]");
    f.dx = offset(0);
    f.dy = offset(1);
    // off | recorded-path | thesis (Sec. 5.1.2); false and true, the older spelling, are off and
    // recorded-path.
    enum class Avoid { kOff, kRecordedPath, kThesis };
    const Avoid fallback = !f.avoid_discontinuities ? Avoid::kOff
                           : f.discontinuity_method == DiscontinuityMethod::kThesis
                               ? Avoid::kThesis
                               : Avoid::kRecordedPath;
    const Avoid avoid = ReadEnum<Avoid>(r, "avoid_discontinuities", fallback,
                                        {{"off", Avoid::kOff},
                                         {"recorded-path", Avoid::kRecordedPath},
                                         {"thesis", Avoid::kThesis},
                                         {"false", Avoid::kOff},
                                         {"true", Avoid::kRecordedPath}});
    f.avoid_discontinuities = avoid != Avoid::kOff;
    if (avoid != Avoid::kOff) {
      f.discontinuity_method = avoid == Avoid::kThesis ? DiscontinuityMethod::kThesis
                                                       : DiscontinuityMethod::kRecordedPath;
    }
  } else {
    f.target_M = r.Pair("target_M", f.target_M, "[x_M, y_M]");
    f.min_baseline = r.Double("min_baseline", f.min_baseline);
  }
}

// vehicles[i].perturbation: {kind, start, interval, values: [[x, y], ...]} (PerturbationSchedule).
PerturbationSchedule ReadPerturbation(const YAML::Node& node, const std::string& path,
                                      Locations* where) {
  PerturbationSchedule p;
  if (!node.IsDefined()) return p;
  MapReader r(node, path, where);
  p.kind = ReadEnum<PerturbationSchedule::Kind>(
      r, "kind", p.kind,
      {{"none", PerturbationSchedule::Kind::kNone},
       {"estimate-error", PerturbationSchedule::Kind::kEstimateError},
       {"current", PerturbationSchedule::Kind::kCurrent}});
  p.start = r.Double("start", p.start);
  p.interval = r.Double("interval", p.interval);
  const YAML::Node values = r.Get("values");
  if (values.IsDefined()) {
    RequireSequence(values, path + ".values", *where);
    for (std::size_t j = 0; j < values.size(); ++j) {
      const std::string at = path + ".values[" + std::to_string(j) + "]";
      const YAML::Node v = values[j];
      if (!v.IsSequence() || v.size() != 2)
        Fail(*where, at, Describe(v), "must be a list of two numbers [x, y] (m/s)");
      p.values.emplace_back(r.AsDouble(v[0], at + "[0]"), r.AsDouble(v[1], at + "[1]"));
    }
  }
  // A leader's manoeuvre: [[dV, dw], ...] (m/s, rad/s) on the same intervals.
  const YAML::Node manoeuvre = r.Get("manoeuvre");
  if (manoeuvre.IsDefined()) {
    RequireSequence(manoeuvre, path + ".manoeuvre", *where);
    for (std::size_t j = 0; j < manoeuvre.size(); ++j) {
      const std::string at = path + ".manoeuvre[" + std::to_string(j) + "]";
      const YAML::Node v = manoeuvre[j];
      if (!v.IsSequence() || v.size() != 2) {
        Fail(*where, at, Describe(v), "must be a list of two numbers [dV, dw] (m/s, rad/s)");
      }
      p.manoeuvre.emplace_back(r.AsDouble(v[0], at + "[0]"), r.AsDouble(v[1], at + "[1]"));
    }
  }
  r.Finish();
  return p;
}

// vehicles[i].sensors (SensorConfig; Ch. 6 realism). Angles in degrees.
void ReadSensors(const YAML::Node& node, const std::string& path, SensorConfig* c,
                 Locations* where) {
  if (!node.IsDefined()) return;
  MapReader r(node, path, where);
  auto deg = [&](const std::string& key, double fallback_rad) {
    return DegToRad(r.Double(key, fallback_rad * 180.0 / math::kPi));
  };
  c->gps_rate = r.Double("gps_rate", c->gps_rate);
  c->gps_sigma = r.Double("gps_sigma", c->gps_sigma);
  c->compass_sigma = deg("compass_sigma_deg", c->compass_sigma);
  c->compass_bias = deg("compass_bias_deg", c->compass_bias);
  c->compass_bias_step = deg("compass_bias_step_deg", c->compass_bias_step);
  c->compass_bias_time = r.Double("compass_bias_time", c->compass_bias_time);
  c->gyro_sigma = r.Double("gyro_sigma", c->gyro_sigma);
  c->surge = ReadEnum<SurgeSource>(
      r, "surge", c->surge, {{"rpm", SurgeSource::kRpm}, {"measured", SurgeSource::kMeasured}});
  c->surge_sigma = r.Double("surge_sigma", c->surge_sigma);
  c->rpm_scale = r.Double("rpm_scale", c->rpm_scale);
  c->dvl = r.Bool("dvl", c->dvl);
  c->dvl_sigma = r.Double("dvl_sigma", c->dvl_sigma);
  c->usbl_sigma = r.Double("usbl_sigma", c->usbl_sigma);
  c->usbl_sigma_per_m = r.Double("usbl_sigma_per_m", c->usbl_sigma_per_m);
  c->usbl_bearing_sigma = deg("usbl_bearing_sigma_deg", c->usbl_bearing_sigma);
  c->usbl_outlier_probability = r.Double("usbl_outlier_probability", c->usbl_outlier_probability);
  c->usbl_outlier_sigma = r.Double("usbl_outlier_sigma", c->usbl_outlier_sigma);
  c->range_sigma = r.Double("range_sigma", c->range_sigma);
  c->range_sigma_per_m = r.Double("range_sigma_per_m", c->range_sigma_per_m);
  c->range_outlier_probability =
      r.Double("range_outlier_probability", c->range_outlier_probability);
  c->range_outlier_sigma = r.Double("range_outlier_sigma", c->range_outlier_sigma);
  r.Finish();
}

// realism: (RealismConfig). Angles in degrees.
void ReadRealism(const YAML::Node& node, RealismConfig* c, Locations* where) {
  if (!node.IsDefined()) return;
  MapReader r(node, "realism", where);
  c->enabled = r.Bool("enabled", c->enabled);
  const double seed = r.Double("seed", static_cast<double>(c->seed));
  if (!(seed >= 0.0 && seed <= 9007199254740992.0 && seed == std::floor(seed))) {
    Fail(*where, "realism.seed", FormatValue(seed), "must be a whole number in [0, 2^53]");
  }
  c->seed = static_cast<std::uint64_t>(seed);
  c->control_rate = r.Double("control_rate", c->control_rate);
  c->broadcast = ReadEnum<BroadcastSource>(
      r, "broadcast", c->broadcast,
      {{"nominal", BroadcastSource::kNominal}, {"ekf", BroadcastSource::kEkf}});
  const YAML::Node acoustic = r.Get("acoustic");
  if (acoustic.IsDefined()) {
    MapReader a(acoustic, "realism.acoustic", where);
    AcousticConfig& k = c->acoustic;
    k.cycle = a.Double("cycle", k.cycle);
    k.sound_speed = a.Double("sound_speed", k.sound_speed);
    k.processing_delay = a.Double("processing_delay", k.processing_delay);
    k.loss_probability = a.Double("loss_probability", k.loss_probability);
    k.burst_start = a.Double("burst_start", k.burst_start);
    k.burst_duration = a.Double("burst_duration", k.burst_duration);
    k.q_position = a.Double("q_position", k.q_position);
    k.q_speed = a.Double("q_speed", k.q_speed);
    k.q_angle = DegToRad(a.Double("q_angle_deg", k.q_angle * 180.0 / math::kPi));
    k.q_rate = a.Double("q_rate", k.q_rate);
    k.q_range = a.Double("q_range", k.q_range);
    a.Finish();
  }
  const YAML::Node faults = r.Get("faults");
  if (faults.IsDefined()) {
    MapReader f(faults, "realism.faults", where);
    FaultConfig& k = c->faults;
    k.current_step_time = f.Double("current_step_time", k.current_step_time);
    k.current_step = f.Pair("current_step", k.current_step);
    k.leader_stop_time = f.Double("leader_stop_time", k.leader_stop_time);
    k.leader_stop_duration = f.Double("leader_stop_duration", k.leader_stop_duration);
    f.Finish();
  }
  const YAML::Node filters = r.Get("filters");
  if (filters.IsDefined()) {
    MapReader f(filters, "realism.filters", where);
    FilterTuning& k = c->filters;
    k.q_position = f.Double("q_position", k.q_position);
    k.q_current = f.Double("q_current", k.q_current);
    k.q_disturbance = f.Double("q_disturbance", k.q_disturbance);
    k.q_speed = f.Double("q_speed", k.q_speed);
    k.q_course = f.Double("q_course", k.q_course);
    k.q_rate = f.Double("q_rate", k.q_rate);
    k.gate = f.Bool("gate", k.gate);
    k.gate_probability = f.Double("gate_probability", k.gate_probability);
    k.relay_current = f.Bool("relay_current", k.relay_current);
    k.relay_current_sigma = f.Double("relay_current_sigma", k.relay_current_sigma);
    f.Finish();
  }
  r.Finish();
}

VehicleConfig ReadVehicle(const YAML::Node& node, const std::string& path, Locations* where) {
  MapReader r(node, path, where);
  VehicleConfig v;
  v.name = r.String("name", v.name);
  const YAML::Node init = r.Get("initial");
  if (init.IsDefined()) {
    MapReader i(init, path + ".initial", where);
    v.initial(0) = i.Double("x", 0.0);
    v.initial(1) = i.Double("y", 0.0);
    where->Record(path + ".initial.psi", MarkOf(init["psi_deg"]));
    v.initial(2) = DegToRad(i.Double("psi_deg", 0.0));
    v.initial(3) = i.Double("u", 0.0);
    v.initial(4) = i.Double("v", 0.0);
    v.initial(5) = i.Double("r", 0.0);
    i.Finish();
  }
  v.in_current = r.Bool("in_current", v.in_current);
  v.role = ReadEnum<VehicleRole>(r, "role", v.role,
                                 {{"leader", VehicleRole::kLeader},
                                  {"relative-position", VehicleRole::kRelativePosition},
                                  {"ranges", VehicleRole::kRanges}});
  if (v.role != VehicleRole::kLeader) ReadFollower(r, path, &v);
  v.model = ReadModel(r.Get("model"), path + ".model", where);
  const YAML::Node thrusters = r.Get("thrusters");
  if (thrusters.IsDefined()) {
    MapReader t(thrusters, path + ".thrusters", where);
    v.thrusters.enabled = t.Bool("enabled", v.thrusters.enabled);
    v.thrusters.arm = t.Double("arm", v.thrusters.arm);
    v.thrusters.max_forward = t.Double("max_forward", v.thrusters.max_forward);
    v.thrusters.max_reverse = t.Double("max_reverse", v.thrusters.max_reverse);
    t.Finish();
  }
  ReadController(r.Get("controller"), path + ".controller", &v, where);
  v.perturbation = ReadPerturbation(r.Get("perturbation"), path + ".perturbation", where);
  ReadSensors(r.Get("sensors"), path + ".sensors", &v.sensors, where);
  r.Finish();
  return v;
}

Scenario ReadScenario(const YAML::Node& root, Locations* where) {
  MapReader r(root, "", where);
  Scenario s;
  s.name = r.String("name", s.name);
  s.title = r.String("title", s.title);
  s.description = r.String("description", s.description);
  s.dt = r.Double("dt", s.dt);
  s.duration = r.Double("duration", s.duration);
  s.output_rate = r.Double("output_rate", s.output_rate);
  s.current_I = r.Pair("current", s.current_I);
  ReadRealism(r.Get("realism"), &s.realism, where);
  const YAML::Node mission = r.Get("mission");
  if (!mission.IsDefined()) Fail(*where, "mission", "(missing)", "a scenario needs a mission");
  s.mission = ReadMission(mission, where);
  const YAML::Node vehicles = r.Get("vehicles");
  if (!vehicles.IsDefined())
    Fail(*where, "vehicles", "(missing)", "a scenario needs a list of vehicles");
  RequireSequence(vehicles, "vehicles", *where);
  constexpr std::size_t kMaxVehicles = 10000;
  if (vehicles.size() > kMaxVehicles) {
    Fail(*where, "vehicles", std::to_string(vehicles.size()) + " vehicles",
         "at most " + std::to_string(kMaxVehicles) + " are allowed");
  }
  for (std::size_t i = 0; i < vehicles.size(); ++i) {
    const std::string path = "vehicles[" + std::to_string(i) + "]";
    where->Record(path, vehicles[i].Mark());
    s.vehicles.push_back(ReadVehicle(vehicles[i], path, where));
  }
  r.Finish();
  return s;
}

// Splits "vehicles[0].controller.n" into {"vehicles", "0", "controller", "n"}; numbers are
// sequence indices. Accepts "vehicles.0.controller.n" too.
std::vector<std::string> SplitPath(const std::string& path) {
  std::vector<std::string> parts;
  std::string current;
  for (char c : path) {
    if (c == '.' || c == '[' || c == ']') {
      if (!current.empty()) parts.push_back(current);
      current.clear();
    } else {
      current += c;
    }
  }
  if (!current.empty()) parts.push_back(current);
  return parts;
}

std::string CanonicalPath(const std::vector<std::string>& parts) {
  std::string out;
  for (const std::string& p : parts) {
    const bool index = !p.empty() && p.find_first_not_of("0123456789") == std::string::npos;
    out += index ? "[" + p + "]" : (out.empty() ? p : "." + p);
  }
  return out;
}

void ApplyOverride(YAML::Node root, const std::string& text, Locations* where) {
  const std::size_t eq = text.find('=');
  const std::vector<std::string> parts =
      eq == std::string::npos ? std::vector<std::string>{} : SplitPath(text.substr(0, eq));
  if (eq == std::string::npos || parts.empty()) {
    throw ScenarioFileError("--set " + text +
                            ": expected key=value, e.g. vehicles[0].controller.n=4");
  }
  const std::string canonical = CanonicalPath(parts);
  YAML::Node value;
  try {
    value = YAML::Load(text.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    throw ScenarioFileError("--set " + text + ": the value is not valid YAML: " + e.msg);
  }
  where->RecordOverride(canonical, text);
  YAML::Node node = root;
  std::string walked;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    const std::string& p = parts[i];
    walked = CanonicalPath(
        std::vector<std::string>(parts.begin(), parts.begin() + static_cast<long>(i) + 1));
    if (node.IsSequence()) {
      const bool index = p.find_first_not_of("0123456789") == std::string::npos;
      if (!index || p.size() > 9 || std::stoul(p) >= node.size()) {
        throw ScenarioFileError("--set " + text + ": " + walked + " does not exist (the list has " +
                                std::to_string(node.size()) + " entries)");
      }
      node.reset(node[std::stoul(p)]);
    } else {
      if (!node.IsMap() && !node.IsNull()) {
        const std::vector<std::string> parent(parts.begin(), parts.begin() + static_cast<long>(i));
        throw ScenarioFileError("--set " + text + ": " + CanonicalPath(parent) +
                                " is not a mapping");
      }
      if (!node[p].IsDefined()) {
        // A mapping made by this override: errors inside it (an unknown key) blame the override.
        node[p] = YAML::Node(YAML::NodeType::Map);
        where->RecordOverride(walked, text);
      }
      node.reset(node[p]);
    }
  }
  const std::string& last = parts.back();
  if (node.IsSequence()) {
    const bool index = last.find_first_not_of("0123456789") == std::string::npos;
    if (!index || last.size() > 9 || std::stoul(last) >= node.size()) {
      throw ScenarioFileError("--set " + text + ": " + canonical + " does not exist");
    }
    node[std::stoul(last)] = value;
  } else if (node.IsMap() || node.IsNull()) {
    node[last] = value;
  } else {
    throw ScenarioFileError("--set " + text + ": " + walked + " is not a mapping");
  }
}

// "vehicles[0].controller.n = -1: must be > 0" -> "vehicles[0].controller.n".
std::string FieldOf(const std::string& message) {
  const std::size_t eq = message.find(" = ");
  return eq == std::string::npos ? std::string() : message.substr(0, eq);
}

}  // namespace

Scenario ParseScenarioYaml(const std::string& text, const std::string& source,
                           const std::vector<std::string>& overrides, long max_steps) {
  Locations where(source);
  YAML::Node root;
  try {
    // One document: a second one ('---') would otherwise be ignored.
    const std::vector<YAML::Node> documents = YAML::LoadAll(text);
    if (documents.size() > 1) {
      throw ScenarioFileError(source + ": holds " + std::to_string(documents.size()) +
                              " YAML documents (separated by '---'); a scenario file holds one");
    }
    root = documents.empty() ? YAML::Node() : documents[0];
  } catch (const YAML::DeepRecursion& e) {
    // yaml-cpp's own message for this is "bad file".
    throw ScenarioFileError(source + ":" + std::to_string(e.mark.line + 1) +
                            ": not valid YAML: nested deeper than " +
                            std::to_string(e.depth() - 1) + " levels, the parser's limit");
  } catch (const YAML::Exception& e) {
    throw ScenarioFileError(source + ":" + std::to_string(e.mark.line + 1) +
                            ": not valid YAML: " + e.msg);
  }
  if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  for (const std::string& o : overrides) ApplyOverride(root, o, &where);
  Scenario scenario;
  try {
    scenario = ReadScenario(root, &where);
  } catch (const YAML::Exception& e) {
    throw ScenarioFileError(source + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  scenario.max_steps = max_steps;
  try {
    ValidateScenario(scenario);
  } catch (const ScenarioFileError&) {
    throw;
  } catch (const ParameterError& e) {
    throw ScenarioFileError(where.Where(FieldOf(e.what())) + ": " + e.what());
  }
  return scenario;
}

Scenario LoadScenarioFile(const std::string& path, const std::vector<std::string>& overrides,
                          long max_steps) {
  std::string text;
  try {
    text = ReadFileLimited(path, "scenario file");
  } catch (const FileError& e) {
    throw ScenarioFileError(e.what());
  }
  return ParseScenarioYaml(text, path, overrides, max_steps);
}

Scenario LoadScenario(const std::string& key_or_path, const std::vector<std::string>& overrides,
                      long max_steps) {
  if (IsBuiltinScenario(key_or_path)) {
    Scenario builtin = MakeBuiltinScenario(key_or_path);
    builtin.max_steps = max_steps;
    if (overrides.empty()) {
      ValidateScenario(builtin);  // a lowered max_steps applies to a built-in scenario too
      return builtin;
    }
    return ParseScenarioYaml(EmitScenarioYaml(builtin), "built-in " + key_or_path, overrides,
                             max_steps);
  }
  std::error_code ignored;
  if (!std::filesystem::exists(key_or_path, ignored)) {
    // Neither a built-in nor a file: say both, and list the built-ins (a typo of S3 reads "S9").
    std::string builtins;
    for (const BuiltinScenarioInfo& info : ListBuiltinScenarios()) {
      builtins += (builtins.empty() ? "" : ", ") + info.id +
                  (info.name == info.id ? "" : " (" + info.name + ")");
    }
    throw ScenarioFileError(
        key_or_path + ": not a built-in scenario and no such scenario file; the built-ins are " +
        builtins + " (`shoal scenarios` lists them with their titles)");
  }
  return LoadScenarioFile(key_or_path, overrides, max_steps);
}

namespace {

std::string Num(double v) { return FormatValue(v); }
// The shortest decimal number of degrees that DegToRad maps back to exactly `rad`: the
// nearest doubles to rad * 180 / pi are tried at increasing precision.
std::string Deg(double rad) {
  const double deg = rad * 180.0 / math::kPi;
  std::vector<double> candidates = {deg};
  double up = deg, down = deg;
  for (int k = 0; k < 8; ++k) {
    up = std::nextafter(up, INFINITY);
    down = std::nextafter(down, -INFINITY);
    candidates.push_back(up);
    candidates.push_back(down);
  }
  char buffer[40];
  for (int precision = 6; precision <= 17; ++precision) {
    for (double c : candidates) {
      std::snprintf(buffer, sizeof(buffer), "%.*g", precision, c);
      if (DegToRad(std::strtod(buffer, nullptr)) == rad) return buffer;
    }
  }
  return FormatValue(deg);  // an angle with no exact degree text: the nearest one
}
std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out + "\"";
}
std::string Pair(const Vector2<double>& v) { return "[" + Num(v(0)) + ", " + Num(v(1)) + "]"; }
std::string Matrix(const Matrix2<double>& K) {
  return "[[" + Num(K(0, 0)) + ", " + Num(K(0, 1)) + "], [" + Num(K(1, 0)) + ", " + Num(K(1, 1)) +
         "]]";
}

}  // namespace

std::string EmitScenarioYaml(const Scenario& s) {
  std::ostringstream o;
  o << "# shoal scenario file. Every field is written out; delete any to take its default.\n"
    << "# Frames: {I} is NED (x North, y East, metres); angles in degrees clockwise from North.\n"
    << "name: " << Quote(s.name) << "\n"
    << "title: " << Quote(s.title) << "\n"
    << "description: " << Quote(s.description) << "\n"
    << "dt: " << Num(s.dt) << "              # integration step (s), RK4\n"
    << "duration: " << Num(s.duration)
    << "          # simulated time (s); 0 = the mission's duration\n"
    << "output_rate: " << Num(s.output_rate) << "      # rows per second in timeseries.csv (Hz)\n"
    << "current: " << Pair(s.current_I) << "   # constant current Vc in {I}, [North, East] (m/s)\n"
    << "mission:\n"
    << "  start: " << Pair(s.mission.start_I) << "     # first point [North, East] (m)\n"
    << "  course_deg: " << Deg(s.mission.course) << "       # initial course (deg)\n"
    << "  speed: " << Num(s.mission.speed) << "          # target speed along the path (m/s)\n"
    << "  segments:              # {line: LENGTH_m} or {arc: {radius: R_m, angle_deg: A}}, A > 0 "
       "turns right\n";
  for (const SegmentSpec& seg : s.mission.segments) {
    if (seg.kind == SegmentSpec::Kind::kLine) {
      o << "    - line: " << Num(seg.length) << "\n";
    } else {
      o << "    - arc: {radius: " << Num(seg.radius) << ", angle_deg: " << Deg(seg.angle) << "}\n";
    }
  }
  if (s.realism.enabled) {
    const RealismConfig& r = s.realism;
    const AcousticConfig& a = r.acoustic;
    const FilterTuning& f = r.filters;
    o << "realism:                 # the implementation of Ch. 6 (docs/realism.md)\n"
      << "  enabled: true\n"
      << "  seed: " << r.seed << "   # every random draw derives from it\n"
      << "  control_rate: " << Num(r.control_rate) << "   # controllers and filters (Hz)\n"
      << "  broadcast: " << ToString(r.broadcast)
      << "   # nominal (as in the trials) or ekf (6.16)-(6.19)\n"
      << "  acoustic: {cycle: " << Num(a.cycle) << ", sound_speed: " << Num(a.sound_speed)
      << ", processing_delay: " << Num(a.processing_delay)
      << ", loss_probability: " << Num(a.loss_probability)
      << ", burst_start: " << Num(a.burst_start) << ", burst_duration: " << Num(a.burst_duration)
      << ",\n             q_position: " << Num(a.q_position) << ", q_speed: " << Num(a.q_speed)
      << ", q_angle_deg: " << Deg(a.q_angle) << ", q_rate: " << Num(a.q_rate)
      << ", q_range: " << Num(a.q_range) << "}\n"
      << "  filters: {q_position: " << Num(f.q_position) << ", q_current: " << Num(f.q_current)
      << ", q_disturbance: " << Num(f.q_disturbance) << ", q_speed: " << Num(f.q_speed)
      << ", q_course: " << Num(f.q_course) << ", q_rate: " << Num(f.q_rate)
      << ", gate: " << (f.gate ? "true" : "false")
      << ", gate_probability: " << Num(f.gate_probability)
      << ",\n            relay_current: " << (f.relay_current ? "true" : "false")
      << ", relay_current_sigma: " << Num(f.relay_current_sigma) << "}\n";
    const FaultConfig& k = r.faults;
    o << "  faults: {current_step_time: " << Num(k.current_step_time)
      << ", current_step: " << Pair(k.current_step)
      << ", leader_stop_time: " << Num(k.leader_stop_time)
      << ", leader_stop_duration: " << Num(k.leader_stop_duration)
      << "}   # fault injection (docs/realism.md)\n";
  }
  o << "vehicles:\n";
  for (const VehicleConfig& v : s.vehicles) {
    o << "  - name: " << Quote(v.name) << "\n"
      << "    role: " << ToString(v.role)
      << "   # leader (tracks the mission), relative-position (Sec. 5.1), ranges (Sec. 5.2)\n"
      << "    in_current: " << (v.in_current ? "true" : "false")
      << "   # does the current act on this vehicle\n";
    if (v.role != VehicleRole::kLeader) {
      const FollowerConfig& f = v.follower;
      o << "    follows: [";
      for (std::size_t i = 0; i < f.follows.size(); ++i)
        o << (i ? ", " : "") << Quote(f.follows[i]);
      o << "]   # "
        << (v.role == VehicleRole::kRanges
                ? "[leader 1, leader 2]: xM points from leader 2 to leader 1"
                : "the mission leader")
        << "\n"
        << "    relay: " << Quote(f.relay)
        << "   # the GCV: whose USBL fixes / psi_M and bits reach it (\"\" = own, or leader 1)\n"
        << "    observer: {damping: " << Num(f.observer.damping) << ", w1: " << Num(f.observer.w1)
        << ", w2: " << Num(f.observer.w2) << "}   # two pole pairs (rad/s), (5.20)/(5.43)\n";
      if (v.role == VehicleRole::kRelativePosition) {
        o << "    strategy: " << ToString(f.strategy)
          << "   # strategy-3 (5.11)/(5.14); strategy-1, strategy-2 for comparison\n"
          << "    offset: [" << Num(f.dx) << ", " << Num(f.dy)
          << "]   # [dx, dy]: dx behind along the leader's path, dy to its right (m)\n"
          << "    avoid_discontinuities: "
          << (!f.avoid_discontinuities                                 ? "off"
              : f.discontinuity_method == DiscontinuityMethod::kThesis ? "thesis"
                                                                       : "recorded-path")
          << "   # Sec. 5.1.2: off (jumps at segment changes, as flown), recorded-path (shoal's), "
             "thesis (threshold and cases)\n";
      } else {
        o << "    target_M: " << Pair(f.target_M)
          << "   # Mpd, the target in {M} (m); yM is to the right of xM\n"
          << "    min_baseline: " << Num(f.min_baseline)
          << "   # leaders closer than this are degenerate (m)\n";
      }
    }
    o << "    initial: {x: " << Num(v.initial(0)) << ", y: " << Num(v.initial(1))
      << ", psi_deg: " << Deg(v.initial(2)) << ", u: " << Num(v.initial(3))
      << ", v: " << Num(v.initial(4)) << ", r: " << Num(v.initial(5))
      << "}   # position (m), heading (deg), u v (m/s), r (rad/s)\n"
      << "    model:               # " << v.model.description() << "\n"
      << "      {";
    // The MEDUSA, the default, is written without its type (the bytes of every scenario before
    // the model interface, so the SHA-256 that certificates bind is unchanged).
    const char* separator = "";
    if (v.model.medusa() == nullptr) {
      o << "type: " << v.model.name();
      separator = ", ";
    }
    v.model.Visit([&](const auto& p) {
      p.ForEachField(p, [&](const char* name, const double& value) {
        o << separator << name << ": " << Num(value);
        separator = ", ";
      });
    });
    o << "}\n"
      << "    thrusters: {enabled: " << (v.thrusters.enabled ? "true" : "false")
      << ", arm: " << Num(v.thrusters.arm) << ", max_forward: " << Num(v.thrusters.max_forward)
      << ", max_reverse: " << Num(v.thrusters.max_reverse)
      << "}   # Sec. 3.5: tau_u = Fs + Fp, tau_r = arm (Fp - Fs) (the thesis writes Fs - Fp; "
         "thrusters.h says why); each force clipped to [-max_reverse, max_forward] N (limits "
         "inferred)\n"
      << "    controller:\n"
      << "      type: " << ToString(v.controller)
      << (v.role == VehicleRole::kLeader
              ? "   # outer-inner (4.11)+(4.22), full-information (4.8)+(4.22), heading-surge "
                "(6.2)-(6.5)+PID\n"
              : "   # outer-inner (4.11)+(4.22); heading-surge (6.2)-(6.5)+PID under realism\n");
    if (v.role == VehicleRole::kLeader) {
      o << "      disturbance: " << ToString(v.disturbance)
        << "   # d_hat: exact (pd_dot - Vc), target-velocity (pd_dot), zero\n"
        << "      rate: " << Num(v.control_rate)
        << "   # outer-loop rate (Hz), zero-order hold; 0 = continuous time\n";
      if (v.controller != ControllerKind::kHeadingSurge) {
        o << "      inner_rate: " << Num(v.inner_rate)
          << "   # inner-loop (4.22) rate (Hz); 0 = continuous\n";
      }
    }
    if (v.controller == ControllerKind::kHeadingSurge) {
      const HeadingSurgeGains<double>& h = v.heading;
      const HeadingPidGains<double>& p = v.pid;
      o << "      K: " << Matrix(h.K) << "   # symmetric positive definite (1/s)\n"
        << "      n: " << Num(h.n) << "   # saturation scale (m)\n"
        << "      hold_enter: " << Num(h.hold_enter) << "   # hold psi_d once |V_d| < this (m/s)\n"
        << "      hold_exit: " << Num(h.hold_exit) << "   # release it once |V_d| > this (m/s)\n"
        << "      max_heading_rate: " << Num(h.max_heading_rate)
        << "   # psi_d slew limit (rad/s)\n"
        << "      pid: {kp_psi: " << Num(p.kp_psi) << ", ki_psi: " << Num(p.ki_psi)
        << ", kd_psi: " << Num(p.kd_psi) << ", kp_u: " << Num(p.kp_u) << ", ki_u: " << Num(p.ki_u)
        << ", integral_limit: " << Num(p.integral_limit) << "}\n";
    } else {
      o << "      K: " << Matrix(v.outer.K) << "   # symmetric positive definite (1/s)\n"
        << "      n: " << Num(v.outer.n) << "   # saturation scale of tanh(e'/n) (m), > 0\n"
        << "      delta: " << Num(v.outer.delta) << "   # controlled-point offset (m), < 0\n"
        << "      k_u: " << Num(v.inner.k_u) << "   # inner-loop surge gain (4.22)\n"
        << "      k_r: " << Num(v.inner.k_r) << "   # inner-loop yaw-rate gain (4.22)\n";
    }
    if (s.realism.enabled) {
      const SensorConfig& c = v.sensors;
      o << "    sensors:   # Ch. 6 sensor models (docs/realism.md); angles in degrees\n"
        << "      {gps_rate: " << Num(c.gps_rate) << ", gps_sigma: " << Num(c.gps_sigma)
        << ", compass_sigma_deg: " << Deg(c.compass_sigma)
        << ", compass_bias_deg: " << Deg(c.compass_bias)
        << ", compass_bias_step_deg: " << Deg(c.compass_bias_step)
        << ", compass_bias_time: " << Num(c.compass_bias_time)
        << ",\n       gyro_sigma: " << Num(c.gyro_sigma) << ", surge: " << ToString(c.surge)
        << ", surge_sigma: " << Num(c.surge_sigma) << ", rpm_scale: " << Num(c.rpm_scale)
        << ", dvl: " << (c.dvl ? "true" : "false") << ", dvl_sigma: " << Num(c.dvl_sigma)
        << ",\n       usbl_sigma: " << Num(c.usbl_sigma)
        << ", usbl_sigma_per_m: " << Num(c.usbl_sigma_per_m)
        << ", usbl_bearing_sigma_deg: " << Deg(c.usbl_bearing_sigma)
        << ", usbl_outlier_probability: " << Num(c.usbl_outlier_probability)
        << ", usbl_outlier_sigma: " << Num(c.usbl_outlier_sigma)
        << ",\n       range_sigma: " << Num(c.range_sigma)
        << ", range_sigma_per_m: " << Num(c.range_sigma_per_m)
        << ", range_outlier_probability: " << Num(c.range_outlier_probability)
        << ", range_outlier_sigma: " << Num(c.range_outlier_sigma) << "}\n";
    }
    const PerturbationSchedule& pert = v.perturbation;
    if (pert.kind != PerturbationSchedule::Kind::kNone || !pert.manoeuvre.empty()) {
      o << "    perturbation:   # piecewise constant, held per step (docs/worst-case.md)\n"
        << "      kind: " << ToString(pert.kind)
        << "   # estimate-error (d_tilde = d - d_hat) or current (Vc + value)\n"
        << "      start: " << Num(pert.start) << "   # s, a multiple of dt\n"
        << "      interval: " << Num(pert.interval) << "   # s, a multiple of dt\n"
        << "      values:" << (pert.values.empty() ? " []" : "")
        << "   # [x, y] in {I} (m/s), one per interval\n";
      for (const Vector2<double>& value : pert.values) o << "        - " << Pair(value) << "\n";
      if (!pert.manoeuvre.empty()) {
        o << "      manoeuvre:   # the virtual target's [dV (m/s), dw (rad/s)], one per interval\n";
        for (const Vector2<double>& value : pert.manoeuvre)
          o << "        - " << Pair(value) << "\n";
      }
    }
  }
  return o.str();
}

}  // namespace shoal::io
