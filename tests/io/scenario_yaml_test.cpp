#include "core/io/scenario_yaml.h"

#include <rapidcheck/catch.h>

#include <catch2/catch.hpp>

#include "tests/common/files.h"
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/common/validate.h"
#include "core/sim/scenario.h"

namespace shoal::io {
namespace {

namespace fs = std::filesystem;

const std::string kCorpus = std::string(SHOAL_SOURCE_DIR) + "/tests/data/scenarios/";

// Angles are written in degrees, so they come back within rounding of the conversion.
constexpr double kAngleTolerance = 1e-12;

using testing::ReadText;

// The message of the ScenarioFileError thrown by `load`, or "" if it accepted the scenario.
template <typename Load>
std::string ErrorOf(Load&& load) {
  try {
    load();
  } catch (const ScenarioFileError& e) {
    return e.what();
  }
  return "";
}

std::string ParseError(const std::string& text, const std::vector<std::string>& overrides = {}) {
  return ErrorOf([&] { ParseScenarioYaml(text, "inline.yaml", overrides); });
}

std::string LoadErrorOf(const std::string& key, const std::vector<std::string>& overrides) {
  return ErrorOf([&] { LoadScenario(key, overrides); });
}

// The keys listed after "allowed here: " (the rest of the message).
std::set<std::string> AllowedKeys(const std::string& message) {
  const std::string tag = "allowed here: ";
  const std::size_t at = message.find(tag);
  REQUIRE(at != std::string::npos);
  std::set<std::string> keys;
  std::istringstream list(message.substr(at + tag.size()));
  std::string key;
  while (std::getline(list, key, ',')) keys.insert(key.substr(key.find_first_not_of(' ')));
  return keys;
}

// Every key of `expected` is allowed (others may be added as the schema grows) and the key the
// message complains about is not.
void CheckAllowed(const std::string& message, const std::string& where,
                  const std::vector<std::string>& expected) {
  const std::set<std::string> allowed = AllowedKeys(message);
  for (const std::string& key : expected) {
    INFO("allowed key " << key);
    REQUIRE(allowed.count(key) == 1);
  }
  const std::string path = message.substr(where.size(), message.find(" = ") - where.size());
  const std::string unknown = path.substr(path.find_last_of('.') + 1);
  INFO("unknown key " << unknown);
  REQUIRE(allowed.count(unknown) == 0);
}

std::vector<std::string> SplitList(const std::string& text) {
  std::vector<std::string> items;
  std::istringstream list(text);
  std::string item;
  while (std::getline(list, item, ',')) items.push_back(item.substr(item.find_first_not_of(' ')));
  return items;
}

// A bad corpus file says what it expects in its comments: "# expect: <fragment>" (all must
// appear in the message), "# expect-allowed: a, b" (keys the message must list as allowed),
// and "# <- error" at the end of the line the message must name, or "# expect-no-line" when
// there is no line to name.
struct Expectation {
  std::vector<std::string> fragments;
  std::vector<std::string> allowed;
  int line{0};
  bool no_line{false};
};

Expectation ReadExpectation(const std::string& text) {
  Expectation e;
  std::istringstream lines(text);
  std::string line;
  for (int number = 1; std::getline(lines, line); ++number) {
    const std::string tag = "# expect: ";
    const std::string allowed_tag = "# expect-allowed: ";
    if (line.rfind(tag, 0) == 0) e.fragments.push_back(line.substr(tag.size()));
    if (line.rfind(allowed_tag, 0) == 0) e.allowed = SplitList(line.substr(allowed_tag.size()));
    if (line == "# expect-no-line") e.no_line = true;
    if (line.find("# <- error") != std::string::npos) {
      REQUIRE(e.line == 0);  // one marked line per file
      e.line = number;
    }
  }
  return e;
}

void CheckRejected(const std::string& file) {
  const std::string path = kCorpus + file;
  INFO("scenario file " << path);
  REQUIRE(fs::exists(path));
  const Expectation expected = ReadExpectation(ReadText(path));
  REQUIRE_FALSE(expected.fragments.empty());
  REQUIRE((expected.line > 0) != expected.no_line);
  const std::string message = ErrorOf([&] { LoadScenarioFile(path); });
  INFO("message: " << message);
  REQUIRE_FALSE(message.empty());
  const std::string where =
      expected.no_line ? path + ": " : path + ":" + std::to_string(expected.line) + ": ";
  REQUIRE(message.rfind(where, 0) == 0);
  for (const std::string& fragment : expected.fragments) {
    REQUIRE_THAT(message, Catch::Contains(fragment));
  }
  if (!expected.allowed.empty()) CheckAllowed(message, where, expected.allowed);
}

void CheckAllRejected(const std::vector<std::string>& files) {
  for (const std::string& file : files) {
    DYNAMIC_SECTION(file) { CheckRejected(file); }
  }
}

// 1-based number of the first line of `text` that contains `needle`.
int LineOf(const std::string& text, const std::string& needle) {
  std::istringstream lines(text);
  std::string line;
  for (int number = 1; std::getline(lines, line); ++number) {
    if (line.find(needle) != std::string::npos) return number;
  }
  FAIL("no line contains " << needle);
  return 0;
}

// The first field where two scenarios differ ("" if none), with both values.
class Difference {
 public:
  void Text(const std::string& field, const std::string& a, const std::string& b) {
    if (found_.empty() && a != b) found_ = field + ": \"" + a + "\" vs \"" + b + "\"";
  }
  void Number(const std::string& field, double a, double b, double tolerance = 0.0) {
    const bool same = tolerance == 0.0 ? a == b : std::abs(a - b) <= tolerance;
    if (found_.empty() && !same) found_ = field + ": " + FormatValue(a) + " vs " + FormatValue(b);
  }
  void Matrix(const std::string& field, const Matrix2<double>& a, const Matrix2<double>& b) {
    for (int i = 0; i < 4; ++i) Number(field + "(" + std::to_string(i) + ")", a(i), b(i));
  }
  const std::string& found() const { return found_; }

 private:
  std::string found_;
};

std::string Compare(const Scenario& a, const Scenario& b) {
  Difference d;
  d.Text("name", a.name, b.name);
  d.Text("title", a.title, b.title);
  d.Text("description", a.description, b.description);
  d.Number("dt", a.dt, b.dt);
  d.Number("duration", a.duration, b.duration);
  d.Number("output_rate", a.output_rate, b.output_rate);
  d.Number("current[0]", a.current_I(0), b.current_I(0));
  d.Number("current[1]", a.current_I(1), b.current_I(1));
  d.Number("mission.start[0]", a.mission.start_I(0), b.mission.start_I(0));
  d.Number("mission.start[1]", a.mission.start_I(1), b.mission.start_I(1));
  d.Number("mission.course", a.mission.course, b.mission.course, kAngleTolerance);
  d.Number("mission.speed", a.mission.speed, b.mission.speed);
  d.Number("mission.segments.size", static_cast<double>(a.mission.segments.size()),
           static_cast<double>(b.mission.segments.size()));
  for (std::size_t i = 0; i < std::min(a.mission.segments.size(), b.mission.segments.size()); ++i) {
    const SegmentSpec& sa = a.mission.segments[i];
    const SegmentSpec& sb = b.mission.segments[i];
    const std::string p = "mission.segments[" + std::to_string(i) + "]";
    d.Number(p + ".kind", static_cast<int>(sa.kind), static_cast<int>(sb.kind));
    d.Number(p + ".length", sa.length, sb.length);
    d.Number(p + ".radius", sa.radius, sb.radius);
    d.Number(p + ".angle", sa.angle, sb.angle, kAngleTolerance);
  }
  d.Number("vehicles.size", static_cast<double>(a.vehicles.size()),
           static_cast<double>(b.vehicles.size()));
  for (std::size_t i = 0; i < std::min(a.vehicles.size(), b.vehicles.size()); ++i) {
    const VehicleConfig& va = a.vehicles[i];
    const VehicleConfig& vb = b.vehicles[i];
    const std::string p = "vehicles[" + std::to_string(i) + "]";
    d.Text(p + ".name", va.name, vb.name);
    for (int k = 0; k < 6; ++k) {
      d.Number(p + ".initial(" + std::to_string(k) + ")", va.initial(k), vb.initial(k),
               k == 2 ? kAngleTolerance : 0.0);
    }
    d.Text(p + ".model.type", std::string(va.model.name()), std::string(vb.model.name()));
    std::vector<std::pair<std::string, double>> fa, fb;
    auto fields = [](const VehicleModel<double>& m,
                     std::vector<std::pair<std::string, double>>* out) {
      m.Visit([out](const auto& q) {
        q.ForEachField(q, [out](const char* name, const double& x) { out->emplace_back(name, x); });
      });
    };
    fields(va.model, &fa);
    fields(vb.model, &fb);
    if (fa.size() == fb.size()) {
      for (std::size_t k = 0; k < fa.size(); ++k)
        d.Number(p + ".model." + fa[k].first, fa[k].second, fb[k].second);
    }
    d.Text(p + ".controller.type", std::string(ToString(va.controller)),
           std::string(ToString(vb.controller)));
    d.Text(p + ".controller.disturbance", std::string(ToString(va.disturbance)),
           std::string(ToString(vb.disturbance)));
    d.Number(p + ".controller.rate", va.control_rate, vb.control_rate);
    d.Number(p + ".controller.inner_rate", va.inner_rate, vb.inner_rate);
    d.Matrix(p + ".outer.K", va.outer.K, vb.outer.K);
    d.Number(p + ".outer.n", va.outer.n, vb.outer.n);
    d.Number(p + ".outer.delta", va.outer.delta, vb.outer.delta);
    d.Number(p + ".inner.k_u", va.inner.k_u, vb.inner.k_u);
    d.Number(p + ".inner.k_r", va.inner.k_r, vb.inner.k_r);
    d.Matrix(p + ".heading.K", va.heading.K, vb.heading.K);
    d.Number(p + ".heading.n", va.heading.n, vb.heading.n);
    d.Number(p + ".heading.hold_enter", va.heading.hold_enter, vb.heading.hold_enter);
    d.Number(p + ".heading.hold_exit", va.heading.hold_exit, vb.heading.hold_exit);
    d.Number(p + ".heading.max_heading_rate", va.heading.max_heading_rate,
             vb.heading.max_heading_rate);
    d.Number(p + ".pid.kp_psi", va.pid.kp_psi, vb.pid.kp_psi);
    d.Number(p + ".pid.ki_psi", va.pid.ki_psi, vb.pid.ki_psi);
    d.Number(p + ".pid.kd_psi", va.pid.kd_psi, vb.pid.kd_psi);
    d.Number(p + ".pid.kp_u", va.pid.kp_u, vb.pid.kp_u);
    d.Number(p + ".pid.ki_u", va.pid.ki_u, vb.pid.ki_u);
    d.Number(p + ".pid.integral_limit", va.pid.integral_limit, vb.pid.integral_limit);
  }
  return d.found();
}

Scenario RoundTrip(const Scenario& s) {
  return ParseScenarioYaml(EmitScenarioYaml(s), "emitted.yaml");
}

// S1 with a heading-surge vehicle whose every gain differs from its default, a current, and
// strings that need quoting.
Scenario MakeHeadingSurgeVariant() {
  Scenario s = MakeBuiltinScenario("S1");
  s.name = "hs-variant";
  s.title = "a \"quoted\" title: with # and \\ in it";
  s.description = "two lines\nof text, the second with 'single' quotes";
  s.current_I = Vector2<double>(0.1, -0.2);
  s.dt = 0.02;
  s.output_rate = 5.0;
  VehicleConfig& v = s.vehicles[0];
  v.controller = ControllerKind::kHeadingSurge;
  v.disturbance = DisturbanceSource::kTargetVelocity;
  v.control_rate = 10.0;
  v.heading.K << 0.7, 0.1, 0.1, 0.3;
  v.heading.n = 3.5;
  v.heading.hold_enter = 0.015;
  v.heading.hold_exit = 0.045;
  v.heading.max_heading_rate = 0.35;
  v.pid = {7.5, 0.25, 5.5, 18.0, 1.5, 2.5};
  v.initial << 1.25, -3.5, -2.0, 0.1, -0.05, 0.01;
  v.model.medusa()->m = 19.5;
  v.model.medusa()->N_rr = -5.0;
  return s;
}

// A small valid scenario; tests add one controller key at line 10.
const std::string kSmall =
    "name: small\n"
    "mission:\n"
    "  speed: 0.5\n"
    "  segments:\n"
    "    - line: 40\n"
    "vehicles:\n"
    "  - name: alpha\n"
    "    controller:\n"
    "      type: outer-inner\n";

// --- Errors: every message is "<file>:<line>: <key path> = <value>: <what is allowed>". ---

TEST_CASE("ScenarioYaml: an unknown key names file, line, key path, value and the allowed keys",
          "[io][scenario]") {
  CheckAllRejected({"bad_unknown_top_level_key.yaml", "bad_unknown_mission_key.yaml",
                    "bad_unknown_segment_key.yaml", "bad_unknown_arc_key.yaml",
                    "bad_segment_line_and_arc.yaml", "bad_unknown_vehicle_key.yaml",
                    "bad_unknown_model_key.yaml", "bad_unknown_controller_key.yaml",
                    "bad_unknown_heading_surge_key.yaml", "bad_unknown_controller_type.yaml",
                    "bad_duplicate_key.yaml"});
}

TEST_CASE("ScenarioYaml: a value of the wrong type names what was expected", "[io][scenario]") {
  CheckAllRejected({"bad_string_for_number.yaml", "bad_number_with_unit.yaml",
                    "bad_map_for_number.yaml", "bad_current_three_numbers.yaml",
                    "bad_K_three_by_two.yaml", "bad_vehicles_not_a_list.yaml"});
}

TEST_CASE("ScenarioYaml: out-of-range outer-loop gains are rejected at their line",
          "[io][scenario]") {
  CheckAllRejected({"bad_delta_zero.yaml", "bad_n_zero.yaml", "bad_n_negative.yaml",
                    "bad_K_indefinite.yaml", "bad_K_nonsymmetric.yaml", "bad_K_nan.yaml"});
}

TEST_CASE("ScenarioYaml: delta = 0 is rejected because it makes Gamma singular", "[io][scenario]") {
  const std::string message = ParseError(kSmall + "      delta: 0\n");
  REQUIRE_THAT(message, Catch::StartsWith("inline.yaml:10: vehicles[0].controller.delta = 0: "));
  REQUIRE_THAT(message, Catch::Contains("Gamma") && Catch::Contains("singular"));
  // A negative controlled-point offset is fine; a positive one is not, for another reason.
  REQUIRE(ParseError(kSmall + "      delta: -0.5\n").empty());
  const std::string positive = ParseError(kSmall + "      delta: 0.5\n");
  REQUIRE_THAT(positive,
               Catch::StartsWith(
                   "inline.yaml:10: vehicles[0].controller.delta = 0.5: must be finite and < 0"));
  REQUIRE_THAT(positive, !Catch::Contains("singular"));
}

TEST_CASE("ScenarioYaml: an out-of-range mission, time step or rate is rejected at its line",
          "[io][scenario]") {
  CheckAllRejected({"bad_turn_radius_negative.yaml", "bad_arc_angle_zero.yaml",
                    "bad_segments_empty.yaml", "bad_speed_zero.yaml", "bad_dt_zero.yaml",
                    "bad_heading_surge_rate_zero.yaml", "bad_rate_not_multiple_of_dt.yaml"});
}

TEST_CASE("ScenarioYaml: a controller rate is accepted exactly when its period is a multiple of dt",
          "[io][scenario]") {
  // dt = 0.01 s: 100, 50, 20 and 12.5 Hz are 1, 2, 5 and 8 steps; 3 Hz and 200 Hz are not whole.
  for (const char* rate : {"100", "50", "20", "12.5"}) {
    INFO("rate " << rate);
    REQUIRE(ParseError(kSmall + "      rate: " + rate + "\n").empty());
  }
  for (const char* rate : {"3", "200", "-10"}) {
    INFO("rate " << rate);
    REQUIRE_THAT(ParseError(kSmall + "      rate: " + rate + "\n"),
                 Catch::StartsWith(std::string("inline.yaml:10: vehicles[0].controller.rate = ") +
                                   rate + ": "));
  }
}

TEST_CASE("ScenarioYaml: vehicles must exist, have unique names and a physical model",
          "[io][scenario]") {
  CheckAllRejected({"bad_duplicate_vehicle_names.yaml", "bad_no_vehicles.yaml", "bad_mass_m_u.yaml",
                    "bad_drag_positive.yaml"});
}

TEST_CASE("ScenarioYaml: more than 10000 vehicles are refused before they are read",
          "[io][scenario]") {
  std::string text = "mission: {segments: [{line: 10}]}\nvehicles:\n";
  for (int i = 0; i <= 10000; ++i) text += "  - {name: v" + std::to_string(i) + ", bad_key: 1}\n";
  REQUIRE(ParseError(text) ==
          "inline.yaml:2: vehicles = 10001 vehicles: at most 10000 are allowed");
}

TEST_CASE("ScenarioYaml: YAML .nan and .inf are read as numbers and rejected as non-finite",
          "[io][scenario]") {
  CheckAllRejected({"bad_nan_speed.yaml", "bad_inf_initial.yaml", "bad_minus_inf_duration.yaml",
                    "bad_K_nan.yaml"});
  for (const char* spelling : {".nan", ".NaN", ".inf", "-.inf", "+.inf", ".Inf"}) {
    INFO("n: " << spelling);
    const std::string message = ParseError(kSmall + "      n: " + spelling + "\n");
    REQUIRE_THAT(message, Catch::StartsWith("inline.yaml:10: vehicles[0].controller.n = "));
    REQUIRE_THAT(message, Catch::Contains("must be finite and > 0"));
    REQUIRE_THAT(message, !Catch::Contains("must be a number"));
  }
}

TEST_CASE("ScenarioYaml: malformed YAML names the file and the line where it breaks",
          "[io][scenario]") {
  CheckAllRejected({"bad_truncated.yaml", "bad_indentation.yaml"});
  // Cutting the corpus's good heading-surge file inside its last flow mapping.
  const std::string text = ReadText(kCorpus + "good_heading_surge.yaml");
  const std::string cut = text.substr(0, text.find("kp_u: 15"));
  const std::string message = ParseError(cut);
  REQUIRE_THAT(message,
               Catch::StartsWith("inline.yaml:" + std::to_string(LineOf(text, "kp_u: 15")) +
                                 ": not valid YAML"));
}

TEST_CASE("ScenarioYaml: an empty document names the file and the missing mission",
          "[io][scenario]") {
  CheckRejected("bad_empty_document.yaml");
  for (const char* text : {"", "\n\n", "# nothing\n", "---\n"}) {
    INFO("text \"" << text << "\"");
    REQUIRE(ParseError(text) == "inline.yaml: mission = (missing): a scenario needs a mission");
  }
  REQUIRE(ParseError("[1, 2]\n") ==
          "inline.yaml: (document) = [1, 2]: must be a mapping of keys to values");
}

TEST_CASE("ScenarioYaml: a scenario file that cannot be read names the path", "[io][scenario]") {
  const std::string path = kCorpus + "no_such_file.yaml";
  REQUIRE_THROWS_WITH(LoadScenarioFile(path), Catch::StartsWith(path + ": cannot read"));
}

TEST_CASE("ScenarioYaml: every bad file of the corpus is rejected as its comments say",
          "[io][scenario]") {
  int bad = 0;
  for (const fs::directory_entry& entry : fs::directory_iterator(kCorpus)) {
    const std::string file = entry.path().filename().string();
    if (file.rfind("bad_", 0) != 0) continue;
    ++bad;
    DYNAMIC_SECTION(file) { CheckRejected(file); }
  }
  REQUIRE(bad >= 40);
}

TEST_CASE("ScenarioYaml: reported lines move with the text", "[io][scenario]") {
  rc::prop("k comment lines before the error move it k lines down", [] {
    const int k = *rc::gen::inRange(0, 60);
    std::string padding;
    for (int i = 0; i < k; ++i) padding += i % 3 == 0 ? "\n" : "# filler\n";
    const std::string message = ParseError(padding + kSmall + "      n: -1\n");
    RC_ASSERT(
        message.rfind("inline.yaml:" + std::to_string(10 + k) + ": vehicles[0].controller.n = -1: ",
                      0) == 0);
  });
}

TEST_CASE("ScenarioYaml: the good files of the corpus parse, taking defaults for what is absent",
          "[io][scenario]") {
  const Scenario minimal = LoadScenarioFile(kCorpus + "good_minimal.yaml");
  const Scenario defaults;
  REQUIRE(minimal.name == defaults.name);
  REQUIRE(minimal.dt == defaults.dt);
  REQUIRE(minimal.mission.course == 0.0);
  REQUIRE(minimal.mission.speed == MissionSpec().speed);
  REQUIRE(minimal.mission.segments.size() == 1);
  REQUIRE(minimal.mission.segments[0].length == 10.0);
  REQUIRE(minimal.vehicles.size() == 1);
  REQUIRE(minimal.vehicles[0].name == "solo");
  REQUIRE(minimal.vehicles[0].initial(0) == 1.0);
  REQUIRE(minimal.vehicles[0].initial(2) == 0.0);
  REQUIRE(minimal.vehicles[0].controller == ControllerKind::kOuterInner);
  REQUIRE(minimal.vehicles[0].outer.K == OuterLoopGains<double>().K);

  const Scenario hs = LoadScenarioFile(kCorpus + "good_heading_surge.yaml");
  REQUIRE(hs.name == "hs-corpus");
  REQUIRE(hs.dt == 0.02);
  REQUIRE(hs.duration == 12.5);
  REQUIRE(hs.output_rate == 5.0);
  REQUIRE(hs.current_I == Vector2<double>(0.1, -0.05));
  REQUIRE(hs.mission.course == Approx(-math::kPi / 4.0).margin(1e-15));
  REQUIRE(hs.mission.segments[0].kind == SegmentSpec::Kind::kArc);
  REQUIRE(hs.mission.segments[0].angle == Approx(-math::kPi / 2.0).margin(1e-15));
  REQUIRE(hs.vehicles.size() == 2);
  const VehicleConfig& h = hs.vehicles[0];
  REQUIRE(h.controller == ControllerKind::kHeadingSurge);
  REQUIRE(h.disturbance == DisturbanceSource::kTargetVelocity);
  REQUIRE(h.control_rate == 5.0);  // the heading-surge default
  REQUIRE(h.heading.K(0, 0) == 0.4);
  REQUIRE(h.heading.K(1, 1) == 0.6);
  REQUIRE(h.heading.K(0, 1) == 0.0);
  REQUIRE(h.heading.hold_exit == 0.03);
  REQUIRE(h.pid.integral_limit == 3.0);
  const VehicleConfig& f = hs.vehicles[1];
  REQUIRE(f.controller == ControllerKind::kFullInformation);
  REQUIRE(f.disturbance == DisturbanceSource::kZero);
  REQUIRE(f.outer.K == Matrix2<double>::Identity() * 0.7);
  REQUIRE(f.outer.delta == -0.05);
  REQUIRE(f.inner.k_r == 8.0);
  REQUIRE(f.model.medusa()->m == 20.0);
  REQUIRE(f.model.medusa()->X_u == -0.3);
  REQUIRE(f.model.medusa()->Iz == MedusaParameters<double>().Iz);
  REQUIRE(f.initial(2) == Approx(math::kPi / 4.0).margin(1e-15));
}

// --- Overrides (--set key=value). ---

TEST_CASE("ScenarioYaml: --set overrides change the value they name", "[io][scenario][override]") {
  REQUIRE(ParseScenarioYaml(kSmall, "inline.yaml").vehicles[0].outer.n == 5.0);
  REQUIRE(ParseScenarioYaml(kSmall, "inline.yaml", {"vehicles[0].controller.n=4"})
              .vehicles[0]
              .outer.n == 4.0);
  REQUIRE(
      ParseScenarioYaml(kSmall, "inline.yaml", {"vehicles.0.controller.n=4"}).vehicles[0].outer.n ==
      4.0);
  REQUIRE(ParseScenarioYaml(kSmall, "inline.yaml", {"mission.speed=0.3"}).mission.speed == 0.3);
  REQUIRE(ParseScenarioYaml(kSmall, "inline.yaml", {"current=[0.5, 0]"}).current_I ==
          Vector2<double>(0.5, 0.0));
  // The last of two overrides of one key wins; a key absent from the file is added.
  const Scenario s =
      ParseScenarioYaml(kSmall, "inline.yaml",
                        {"mission.speed=0.3", "mission.speed=0.4", "vehicles[0].controller.k_u=3"});
  REQUIRE(s.mission.speed == 0.4);
  REQUIRE(s.vehicles[0].inner.k_u == 3.0);
  REQUIRE(s.vehicles[0].outer.n == 5.0);
}

TEST_CASE("ScenarioYaml: --set overrides apply to built-in scenarios", "[io][scenario][override]") {
  REQUIRE(LoadScenario("S1").vehicles[0].outer.n == 5.0);
  REQUIRE(LoadScenario("S1", {"vehicles[0].controller.n=4"}).vehicles[0].outer.n == 4.0);
  REQUIRE(LoadScenario("tt-lawnmower", {"vehicles.0.controller.n=4"}).vehicles[0].outer.n == 4.0);
  REQUIRE(LoadScenario("S1", {"mission.speed=0.3"}).mission.speed == 0.3);
  const Scenario s =
      LoadScenario("S1", {"current=[0.5, 0]", "duration=20", "mission.segments[1].arc.radius=5"});
  REQUIRE(s.current_I == Vector2<double>(0.5, 0.0));
  REQUIRE(s.duration == 20.0);
  REQUIRE(s.mission.segments[1].radius == 5.0);
  REQUIRE(s.mission.segments[3].radius == 10.0);
  // Everything not overridden is the built-in's.
  Scenario expected = MakeBuiltinScenario("S1");
  expected.current_I << 0.5, 0.0;
  expected.duration = 20.0;
  expected.mission.segments[1].radius = 5.0;
  REQUIRE(Compare(s, expected).empty());
  REQUIRE_FALSE(Compare(s, MakeBuiltinScenario("S1")).empty());
}

TEST_CASE("ScenarioYaml: a bad --set is named in the error, not a line of the file",
          "[io][scenario][override]") {
  SECTION("an unknown key, also under a mapping the override creates") {
    const std::string top = ParseError(kSmall, {"newkey=1"});
    REQUIRE_THAT(top,
                 Catch::StartsWith("--set newkey=1: newkey = \"1\": unknown key; allowed here: "));
    CheckAllowed(top, "--set newkey=1: ", {"current", "dt", "mission", "vehicles"});
    const std::string message = LoadErrorOf("S1", {"vehicles[0].controler.n=4"});
    REQUIRE_THAT(message, Catch::StartsWith(
                              "--set vehicles[0].controler.n=4: vehicles[0].controler = {n: 4}: "
                              "unknown key; allowed here: "));
    CheckAllowed(message,
                 "--set vehicles[0].controler.n=4: ", {"controller", "initial", "model", "name"});
  }
  SECTION("an out-of-range or mistyped value") {
    REQUIRE(
        ParseError(kSmall, {"vehicles[0].controller.n=0"}) ==
        "--set vehicles[0].controller.n=0: vehicles[0].controller.n = 0: must be finite and > 0");
    REQUIRE(ParseError(kSmall, {"mission.speed=fast"}) ==
            "--set mission.speed=fast: mission.speed = \"fast\": must be a number");
    REQUIRE_THAT(ParseError(kSmall, {"mission.speed=[1"}),
                 Catch::StartsWith("--set mission.speed=[1: the value is not valid YAML"));
  }
  SECTION("an index out of range") {
    REQUIRE(
        ParseError(kSmall, {"vehicles[3].controller.n=4"}) ==
        "--set vehicles[3].controller.n=4: vehicles[3] does not exist (the list has 1 entries)");
    REQUIRE_THAT(
        LoadErrorOf("S1", {"mission.segments[5].line=3"}),
        Catch::StartsWith("--set mission.segments[5].line=3: mission.segments[5] does not exist"));
    REQUIRE_THAT(LoadErrorOf("S1", {"current[2]=1"}),
                 Catch::StartsWith("--set current[2]=1: current[2] does not exist"));
    // Without a current in the file the override makes a mapping, which is not a current.
    REQUIRE(ParseError(kSmall, {"current[2]=1"}) ==
            "--set current[2]=1: current = {2: 1}: must be a list of two numbers [North, East]");
    REQUIRE_THAT(ParseError(kSmall, {"vehicles[99999999999999999999].name=b"}),
                 Catch::StartsWith("--set vehicles[99999999999999999999].name=b: ") &&
                     Catch::Contains("does not exist"));
  }
  SECTION("a path through a value that is not a mapping") {
    REQUIRE(ParseError(kSmall, {"name.x=1"}) == "--set name.x=1: name is not a mapping");
    REQUIRE(ParseError(kSmall, {"name.x.y=1"}) == "--set name.x.y=1: name is not a mapping");
    REQUIRE(ParseError(kSmall, {"mission.speed.x.y=1"}) ==
            "--set mission.speed.x.y=1: mission.speed is not a mapping");
  }
  SECTION("a missing '=' or key") {
    for (const char* text : {"duration", "=3", ""}) {
      INFO("--set \"" << text << "\"");
      REQUIRE(ParseError(kSmall, {text}) ==
              std::string("--set ") + text +
                  ": expected key=value, e.g. vehicles[0].controller.n=4");
    }
  }
  SECTION("an error in the file still names the file's line when overrides are given") {
    REQUIRE_THAT(ParseError(kSmall + "      delta: 0\n",
                            {"vehicles[0].controller.n=4", "mission.speed=0.3"}),
                 Catch::StartsWith("inline.yaml:10: vehicles[0].controller.delta = 0: "));
  }
}

// --- Round trip: EmitScenarioYaml then ParseScenarioYaml gives the scenario back. ---

TEST_CASE("ScenarioYaml: the emitted S1 parses back to S1 field by field",
          "[io][scenario][roundtrip]") {
  const Scenario s1 = MakeBuiltinScenario("S1");
  const Scenario back = RoundTrip(s1);
  REQUIRE(Compare(back, s1).empty());
  // The comparison can fail: one changed field is found.
  Scenario changed = s1;
  changed.vehicles[0].model.medusa()->N_rdot =
      std::nextafter(changed.vehicles[0].model.medusa()->N_rdot, 0.0);
  REQUIRE_THAT(Compare(back, changed), Catch::StartsWith("vehicles[0].model.N_rdot: "));
  // Emitting again gives the same text.
  REQUIRE(EmitScenarioYaml(back) == EmitScenarioYaml(s1));
}

TEST_CASE("ScenarioYaml: an emitted heading-surge scenario parses back field by field",
          "[io][scenario][roundtrip]") {
  const Scenario hs = MakeHeadingSurgeVariant();
  REQUIRE_NOTHROW(ValidateScenario(hs));
  const Scenario back = RoundTrip(hs);
  REQUIRE(Compare(back, hs).empty());
  REQUIRE(back.title == "a \"quoted\" title: with # and \\ in it");
  REQUIRE(back.description == "two lines\nof text, the second with 'single' quotes");
  REQUIRE(back.vehicles[0].heading.K(0, 1) == 0.1);
  REQUIRE(Compare(RoundTrip(LoadScenarioFile(kCorpus + "good_heading_surge.yaml")),
                  LoadScenarioFile(kCorpus + "good_heading_surge.yaml"))
              .empty());
}

// A double in [lo, hi] using all 52 bits of the mantissa, so most need 17 digits.
double InRange(double lo, double hi) {
  const std::int64_t bits = *rc::gen::inRange<std::int64_t>(0, std::int64_t{1} << 52);
  return lo + (hi - lo) * (static_cast<double>(bits) / static_cast<double>(std::int64_t{1} << 52));
}

Matrix2<double> SymmetricPositiveDefinite() {
  const double a = InRange(0.01, 10.0);
  const double c = InRange(0.01, 10.0);
  const double b = InRange(-0.95, 0.95) * std::sqrt(a * c);
  Matrix2<double> K;
  K << a, b, b, c;
  return K;
}

Scenario RandomScenario() {
  Scenario s;
  s.name = "random";
  const std::string chars = "ab Z09:#'\"\\\n-{}[],&*!|>%@`";
  for (std::string* text : {&s.title, &s.description}) {
    const int size = *rc::gen::inRange(0, 30);
    for (int i = 0; i < size; ++i) *text += chars[*rc::gen::inRange<std::size_t>(0, chars.size())];
  }
  s.dt = *rc::gen::element(0.005, 0.01, 0.02, 0.05);
  s.duration = *rc::gen::element(0.0, 1.0) * InRange(0.0, 1000.0);
  s.output_rate = 1.0 / (s.dt * *rc::gen::inRange(1, 50));
  s.current_I << InRange(-2.0, 2.0), InRange(-2.0, 2.0);
  s.mission.start_I << InRange(-1e4, 1e4), InRange(-1e4, 1e4);
  s.mission.course = InRange(-math::kPi, math::kPi);
  s.mission.speed = InRange(0.01, 3.0);
  s.mission.segments.clear();
  const int segments = *rc::gen::inRange(1, 7);
  for (int i = 0; i < segments; ++i) {
    if (*rc::gen::arbitrary<bool>()) {
      s.mission.segments.push_back(SegmentSpec::Line(InRange(0.1, 500.0)));
    } else {
      const double angle =
          InRange(0.01, 2.0 * math::kPi) * (*rc::gen::arbitrary<bool>() ? 1.0 : -1.0);
      s.mission.segments.push_back(SegmentSpec::Arc(InRange(0.5, 100.0), angle));
    }
  }
  const int vehicles = *rc::gen::inRange(1, 4);
  for (int i = 0; i < vehicles; ++i) {
    VehicleConfig v;
    v.name = "v" + std::to_string(i);
    v.initial << InRange(-100.0, 100.0), InRange(-100.0, 100.0), InRange(-math::kPi, math::kPi),
        InRange(-1.0, 1.0), InRange(-1.0, 1.0), InRange(-1.0, 1.0);
    if (*rc::gen::arbitrary<bool>()) {
      MedusaParameters<double> m;
      m.m = InRange(1.0, 100.0);
      m.Iz = InRange(0.1, 10.0);
      m.X_udot = InRange(-50.0, 0.0);
      m.Y_vdot = InRange(-50.0, 0.0);
      m.N_rdot = InRange(-20.0, 0.0);
      for (double* drag : {&m.X_u, &m.Y_v, &m.N_r, &m.X_uu, &m.Y_vv, &m.N_rr})
        *drag = InRange(-60.0, 0.0);
      v.model = m;
    } else {
      // The second model (core/model/cybership2_model.h): M stays positive definite for these
      // masses and inertias at the default x_g.
      CyberShip2Parameters<double> c;
      c.m = InRange(10.0, 100.0);
      c.Iz = InRange(0.5, 10.0);
      c.Y_r = InRange(-10.0, 10.0);
      for (double* drag : {&c.X_u, &c.X_uu, &c.X_uuu, &c.Y_vv, &c.N_rr})
        *drag = InRange(-60.0, 0.0);
      v.model = c;
    }
    v.controller = *rc::gen::element(ControllerKind::kOuterInner, ControllerKind::kFullInformation,
                                     ControllerKind::kHeadingSurge);
    v.disturbance = *rc::gen::element(DisturbanceSource::kExact, DisturbanceSource::kTargetVelocity,
                                      DisturbanceSource::kZero);
    const bool discrete =
        v.controller == ControllerKind::kHeadingSurge || *rc::gen::arbitrary<bool>();
    const int outer_steps = *rc::gen::inRange(1, 20);
    v.control_rate = discrete ? 1.0 / (s.dt * outer_steps) : 0.0;
    // A sampled inner loop at a whole multiple of the outer rate (outer_steps / divisor steps).
    if (discrete && v.controller != ControllerKind::kHeadingSurge && *rc::gen::arbitrary<bool>()) {
      int divisor = *rc::gen::inRange(1, outer_steps + 1);
      while (outer_steps % divisor != 0) --divisor;
      const int inner_steps = outer_steps / divisor;
      v.inner_rate = 1.0 / (s.dt * inner_steps);
    }
    if (v.controller == ControllerKind::kHeadingSurge) {
      v.heading.K = SymmetricPositiveDefinite();
      v.heading.n = InRange(0.1, 20.0);
      v.heading.hold_enter = InRange(0.001, 0.1);
      v.heading.hold_exit = v.heading.hold_enter + InRange(0.001, 0.1);
      v.heading.max_heading_rate = InRange(0.01, 2.0);
      v.pid = {InRange(0.1, 50.0), InRange(0.0, 5.0), InRange(0.0, 20.0),
               InRange(0.1, 50.0), InRange(0.0, 5.0), InRange(0.1, 10.0)};
    } else {
      v.outer.K = SymmetricPositiveDefinite();
      v.outer.n = InRange(0.1, 20.0);
      v.outer.delta = -InRange(0.001, 1.0);
      v.inner.k_u = InRange(0.1, 100.0);
      v.inner.k_r = InRange(0.1, 100.0);
    }
    s.vehicles.push_back(v);
  }
  return s;
}

TEST_CASE("ScenarioYaml: random valid scenarios survive EmitScenarioYaml and ParseScenarioYaml",
          "[io][scenario][roundtrip]") {
  rc::prop("Parse(Emit(s)) == s, angles within 1e-12", [] {
    const Scenario s = RandomScenario();
    ValidateScenario(s);  // the generator makes valid scenarios only
    const std::string difference = Compare(RoundTrip(s), s);
    RC_ASSERT(difference == "");
  });
}

// Not every double of radians is (deg / 180) pi for some double deg (near 2 pi a step of deg
// is about 1.1 steps of rad), so arbitrary radians come back within kAngleTolerance only; but
// an angle read from a file must come back exactly, or a replayed scenario.yaml would differ.
TEST_CASE("ScenarioYaml: angles read from a file are emitted so that they read back exactly",
          "[io][scenario][roundtrip]") {
  rc::prop("course, arc angle and heading survive Emit and Parse bit for bit", [] {
    const std::string course = FormatValue(InRange(-720.0, 720.0));
    const std::string angle = FormatValue(InRange(0.01, 720.0));
    const std::string psi = FormatValue(InRange(-720.0, 720.0));
    const Scenario s = ParseScenarioYaml(
        // A line first: an arc of 0.01 deg alone would be shorter than one step (refused).
        "mission:\n  course_deg: " + course +
            "\n  segments:\n    - line: 10\n    - arc: {radius: 5, angle_deg: " + angle +
            "}\nvehicles:\n  - name: a\n    initial: {psi_deg: " + psi + "}\n",
        "generated.yaml");
    const Scenario back = RoundTrip(s);
    RC_ASSERT(back.mission.course == s.mission.course);
    RC_ASSERT(back.mission.segments[1].angle == s.mission.segments[1].angle);
    RC_ASSERT(back.vehicles[0].initial(2) == s.vehicles[0].initial(2));
  });
}

}  // namespace
}  // namespace shoal::io
