// Thesis scenarios S2 (Sec. 7.2, Fig. 7.2) and S3 (Sec. 7.3, Fig. 7.4), and the formation graph.
#include <catch2/catch.hpp>

#include "core/common/validate.h"
#include "core/io/scenario_yaml.h"
#include "core/sim/simulation.h"
#include "tests/common/sim_helpers.h"

namespace shoal {
namespace {

using Span = testing::SegmentSpan;
using testing::Spans;

// Max |column - value| over [t0, t1].
double MaxDeviation(const SimulationResult& r, const std::string& column, double value, double t0,
                    double t1) {
  const std::vector<double>& c = r.Column(column);
  double out = 0.0;
  for (std::size_t k = 0; k < r.time.size(); ++k) {
    if (r.time[k] >= t0 && r.time[k] <= t1) out = std::max(out, std::abs(c[k] - value));
  }
  return out;
}

double MaxOver(const SimulationResult& r, const std::string& column, double t0, double t1) {
  return MaxDeviation(r, column, 0.0, t0, t1);
}

const SimulationResult& S2() {
  static const SimulationResult r = Simulate(MakeBuiltinScenario("S2"));
  return r;
}

const SimulationResult& S3() {
  static const SimulationResult r = Simulate(MakeBuiltinScenario("S3"));
  return r;
}

TEST_CASE("S2: the followers' current estimates converge to (0.5, 0) m/s on the straights",
          "[sim][S2]") {
  const Scenario s = MakeBuiltinScenario("S2");
  for (const Span& span : Spans(s)) {
    if (span.segment % 2 != 0) continue;
    const double t0 = span.t_start + (span.segment == 0 ? 50.0 : 40.0), t1 = span.t_end;
    for (const char* f : {"follower1", "follower2"}) {
      const double north = MaxDeviation(S2(), std::string(f) + "/vc_hat_x", 0.5, t0, t1);
      const double east = MaxDeviation(S2(), std::string(f) + "/vc_hat_y", 0.0, t0, t1);
      INFO(f << " on segment " << span.segment << ": |Vc_hat - Vc| N " << north << ", E " << east);
      REQUIRE(north < 5e-3);
      REQUIRE(east < 5e-3);
    }
  }
}

TEST_CASE("S2: the followers head about 135, 225 and 135 deg on the three straights", "[sim][S2]") {
  const Scenario s = MakeBuiltinScenario("S2");
  const double expected[] = {135.0, 0.0, 225.0, 0.0, 135.0};
  for (const Span& span : Spans(s)) {
    if (span.segment % 2 != 0) continue;
    for (const char* f : {"follower1", "follower2"}) {
      const std::vector<double>& psi = S2().Column(std::string(f) + "/psi");
      double worst = 0.0;
      for (std::size_t k = 0; k < S2().time.size(); ++k) {
        const double t = S2().time[k];
        if (t < span.t_start + 40.0 || t > span.t_end) continue;
        const double deg =
            std::remainder(psi[k] * 180.0 / math::kPi - expected[span.segment], 360.0);
        worst = std::max(worst, std::abs(deg));
      }
      INFO(f << " on segment " << span.segment);
      REQUIRE(worst < 3.0);
    }
  }
}

TEST_CASE("S2: tracking errors go to |delta| on straights and stay bounded in turns", "[sim][S2]") {
  const Scenario s = MakeBuiltinScenario("S2");
  for (const Span& span : Spans(s)) {
    for (const char* f : {"follower1", "follower2"}) {
      const std::string col = std::string(f) + "/e";
      if (span.segment % 2 == 0) {
        const double dev = MaxDeviation(S2(), col, 0.02, span.t_end - 10.0, span.t_end);
        INFO(f << " straight " << span.segment << ": | |e| - |delta| | = " << dev);
        REQUIRE(dev < 0.02);
      } else {
        const double worst = MaxOver(S2(), col, span.t_start, span.t_end);
        INFO(f << " turn " << span.segment << ": max |e| = " << worst);
        REQUIRE(worst < 1.5);
      }
    }
  }
  for (const std::vector<double>& c : S2().columns) {
    long bad = 0;
    for (double v : c) bad += std::isfinite(v) ? 0 : 1;
    REQUIRE(bad == 0);
  }
}

TEST_CASE("S2: the followers' targets stay 10 m behind on the leader's path", "[sim][S2]") {
  // On the last straight, once settled, the target is 10 m behind the leader along x (the leg
  // runs East) and 2 m to its right or left.
  const SimulationResult& r = S2();
  const std::size_t k = r.time.size() - 50;
  const double lx = r.Column("leader/x")[k], ly = r.Column("leader/y")[k];
  REQUIRE(r.Column("follower1/pd_y")[k] == Approx(ly - 10.0).margin(0.1));
  REQUIRE(r.Column("follower1/pd_x")[k] == Approx(lx - 2.0).margin(0.1));
  REQUIRE(r.Column("follower2/pd_x")[k] == Approx(lx + 2.0).margin(0.1));
}

TEST_CASE("S3: lower-segment estimates converge and errors go near zero on straights",
          "[sim][S3]") {
  const Scenario s = MakeBuiltinScenario("S3");
  const SimulationResult& r = S3();
  for (const Span& span : Spans(s)) {
    for (const char* v : {"v4", "v5"}) {
      const std::string col = std::string(v) + "/e";
      if (span.segment % 2 == 0) {
        const double dev = MaxDeviation(r, col, 0.02, span.t_end - 10.0, span.t_end);
        INFO(v << " straight " << span.segment << ": | |e| - |delta| | = " << dev);
        REQUIRE(dev < 0.05);
        // On a straight, d = pd_dot - Vc is constant: the leg's velocity minus the current.
        const double east = span.segment == 2 ? -0.5 : 0.5;
        REQUIRE(MaxDeviation(r, std::string(v) + "/d_hat_x", -0.5, span.t_end - 10.0, span.t_end) <
                0.02);
        REQUIRE(MaxDeviation(r, std::string(v) + "/d_hat_y", east, span.t_end - 10.0, span.t_end) <
                0.02);
      } else {
        const double worst = MaxOver(r, col, span.t_start, span.t_end);
        INFO(v << " turn " << span.segment << ": max |e| = " << worst);
        REQUIRE(worst < 2.5);
      }
    }
    REQUIRE(MaxOver(r, "v4/loc_status", span.t_start, span.t_end) == 0.0);
  }
}

TEST_CASE("S3: a follower reads only what its links carry", "[sim][S3][formation]") {
  // v4 follows v2 and v3 (with v2 as relay); changing v5's start must leave v4 untouched,
  // bit for bit, while v5 itself changes.
  Scenario s = MakeBuiltinScenario("S3");
  s.duration = 40.0;
  const SimulationResult a = Simulate(s);
  s.vehicles[static_cast<std::size_t>(FindVehicle(s, "v5"))].initial(0) += 3.0;
  const SimulationResult b = Simulate(s);
  REQUIRE(a.Column("v4/x") == b.Column("v4/x"));
  REQUIRE(a.Column("v2/x") == b.Column("v2/x"));
  REQUIRE(a.Column("v5/x") != b.Column("v5/x"));
  REQUIRE_FALSE(a.information_flow.empty());
}

TEST_CASE("Formation graph: cycles, dangling and invalid leaders are rejected by name",
          "[sim][formation][errors]") {
  Scenario s = MakeBuiltinScenario("S3");
  const auto v = [&](const char* name) -> VehicleConfig& {
    return s.vehicles[static_cast<std::size_t>(FindVehicle(s, name))];
  };
  v("v4").follower.follows = {"v5", "v2"};
  v("v5").follower.follows = {"v4", "v3"};
  REQUIRE_THROWS_WITH(
      ValidateScenario(s),
      Catch::Contains("vehicles = a cycle v4 -> v5 -> v4: leader-follower graphs must be acyclic"));
  s = MakeBuiltinScenario("S3");
  v("v2").follower.follows = {"ghost"};
  REQUIRE_THROWS_WITH(ValidateScenario(s),
                      "vehicles[1].follows = \"ghost\": no vehicle has this name");
  s = MakeBuiltinScenario("S3");
  v("v3").follower.follows = {"v2"};
  REQUIRE_THROWS_WITH(
      ValidateScenario(s),
      Catch::Contains(
          "vehicles[2].follows = \"v2\": a relative-position follower follows a mission leader"));
  s = MakeBuiltinScenario("S3");
  v("v4").follower.follows = {"v2"};
  REQUIRE_THROWS_WITH(ValidateScenario(s),
                      "vehicles[3].follows = [v2]: a ranges follower follows exactly two vehicles: "
                      "[leader 1, leader 2]");
  s = MakeBuiltinScenario("S3");
  v("v4").follower.follows = {"v2", "v2"};
  REQUIRE_THROWS_WITH(ValidateScenario(s),
                      "vehicles[3].follows = [v2, v2]: the two leaders must differ");
  // A follower with the full-information law ran (4.11) silently: it is refused, for both roles.
  for (const char* name : {"v2", "v4"}) {
    s = MakeBuiltinScenario("S3");
    v(name).controller = ControllerKind::kFullInformation;
    REQUIRE_THROWS_WITH(ValidateScenario(s),
                        Catch::Contains("controller.type = full-information: followers use "
                                        "outer-inner (4.11) on their estimate"));
  }
  s = MakeBuiltinScenario("S3");
  v("v1").controller = ControllerKind::kFullInformation;  // a leader may (negative control)
  REQUIRE_NOTHROW(ValidateScenario(s));
  s = MakeBuiltinScenario("S2");
  v("follower1").follower.dx = 0.0;
  REQUIRE_THROWS_WITH(ValidateScenario(s), "vehicles[1].offset[0] = 0: must be finite and > 0");
  s = MakeBuiltinScenario("S2");
  v("follower1").follower.relay = "nobody";
  REQUIRE_THROWS_WITH(ValidateScenario(s),
                      "vehicles[1].relay = \"nobody\": no vehicle has this name");
  s = MakeBuiltinScenario("S2");
  v("follower1").follower.observer.w1 = -1.0;
  REQUIRE_THROWS_WITH(ValidateScenario(s), "vehicles[1].observer.w1 = -1: must be finite and > 0");
  s = MakeBuiltinScenario("S2");
  v("follower1").follower.follows = {"follower1"};
  REQUIRE_THROWS_WITH(ValidateScenario(s),
                      "vehicles[1].follows = \"follower1\": a vehicle cannot follow itself");
}

TEST_CASE("Formation: heterogeneous vehicles keep their own model parameters", "[sim][formation]") {
  Scenario s = MakeBuiltinScenario("S2");
  s.duration = 60.0;
  const SimulationResult same = Simulate(s);
  s.vehicles[2].model.medusa()->m = 25.0;  // a heavier follower2
  const SimulationResult heavier = Simulate(s);
  REQUIRE(same.Column("follower1/x") == heavier.Column("follower1/x"));
  REQUIRE(same.Column("follower2/x") != heavier.Column("follower2/x"));
}

}  // namespace
}  // namespace shoal

namespace shoal {
namespace {

TEST_CASE("Formation: a formation file takes the documented follower defaults",
          "[sim][formation][io]") {
  const Scenario s = io::LoadScenarioFile(std::string(SHOAL_SOURCE_DIR) +
                                          "/tests/data/scenarios/good_formation.yaml");
  REQUIRE(s.vehicles.size() == 4);
  REQUIRE(s.vehicles[0].role == VehicleRole::kLeader);
  REQUIRE_FALSE(s.vehicles[0].in_current);
  const FollowerConfig& a = s.vehicles[1].follower;
  REQUIRE(s.vehicles[1].role == VehicleRole::kRelativePosition);
  REQUIRE(a.follows == std::vector<std::string>{"lead"});
  REQUIRE(a.strategy == PathStrategy::kStrategy3);
  REQUIRE(a.dx == 10.0);
  REQUIRE(a.dy == 0.0);
  REQUIRE(a.avoid_discontinuities);
  REQUIRE(a.observer.damping == 0.7);
  REQUIRE(s.vehicles[2].follower.relay == "a");
  REQUIRE(s.vehicles[3].role == VehicleRole::kRanges);
  REQUIRE(s.vehicles[3].follower.follows == std::vector<std::string>{"a", "b"});
  REQUIRE(s.vehicles[3].follower.target_M == Vector2<double>(0.0, 2.0));
  REQUIRE(s.vehicles[3].follower.min_baseline == 0.5);
  // And it runs, with the follower columns.
  const SimulationResult r = Simulate(s);
  REQUIRE(r.FindColumn("a/vc_hat_x") >= 0);
  REQUIRE(r.FindColumn("c/loc_status") >= 0);
  REQUIRE(r.FindColumn("lead/vc_hat_x") < 0);
}

TEST_CASE("Formation: S2 and S3 scenario files in docs/ are the built-ins",
          "[sim][formation][io]") {
  for (const auto& [id, file] : {std::pair<const char*, const char*>{"S1", "S1-tt-lawnmower.yaml"},
                                 {"S2", "S2-upper-current.yaml"},
                                 {"S3", "S3-morph-5.yaml"}}) {
    const Scenario from_file =
        io::LoadScenarioFile(std::string(SHOAL_SOURCE_DIR) + "/docs/scenarios/" + file);
    INFO(id);
    REQUIRE(io::EmitScenarioYaml(from_file) == io::EmitScenarioYaml(MakeBuiltinScenario(id)));
  }
}

}  // namespace
}  // namespace shoal

namespace shoal {
namespace {

// Sec. 7.2: "the tracking error is smaller for the follower vehicles, running the current
// estimator, than for the leader" in the turns. It holds in RMS for every follower turn and in
// peak for the follower on the inside; the one on the outside peaks above the leader, along
// track, because (4.22) has no acceleration feed-forward and its target speeds up through the
// water (docs/formation-strategies.md, "S2's claim"); a stiffer surge loop removes it.
TEST_CASE(
    "Formation: S2's turn claim holds in RMS, and the outside follower's peak is the surge lag",
    "[sim][formation]") {
  // The leader's turns, from its segment column; a follower's target is dx / V = 20 s behind.
  const auto turn_stats = [](const SimulationResult& r, const std::string& v, double delay) {
    const auto& seg = r.Column("leader/segment");
    const auto& e = r.Column(v + "/e");
    std::vector<std::pair<double, double>> turns;  // (max, rms) per turn
    for (std::size_t k = 1; k < r.time.size(); ++k) {
      if (static_cast<int>(seg[k]) % 2 == 1 && static_cast<int>(seg[k - 1]) % 2 == 0) {
        std::size_t end = k;
        while (end < r.time.size() && seg[end] == seg[k]) ++end;
        const double a = r.time[k] + delay, b = r.time[end - 1] + delay;
        double worst = 0.0, sum = 0.0;
        long n = 0;
        for (std::size_t j = 0; j < r.time.size(); ++j) {
          if (r.time[j] < a || r.time[j] > b) continue;
          worst = std::max(worst, e[j]);
          sum += e[j] * e[j];
          ++n;
        }
        turns.emplace_back(worst, std::sqrt(sum / static_cast<double>(n)));
      }
    }
    return turns;
  };
  Scenario s = MakeBuiltinScenario("S2");
  const SimulationResult r = Simulate(s);
  const auto leader = turn_stats(r, "leader", 0.0);
  const auto f1 = turn_stats(r, "follower1", 20.0);
  const auto f2 = turn_stats(r, "follower2", 20.0);
  REQUIRE(leader.size() == 2);
  REQUIRE(f1.size() == 2);
  REQUIRE(f2.size() == 2);
  int outside_above = 0;
  for (std::size_t k = 0; k < 2; ++k) {
    INFO("turn " << k << ": leader max " << leader[k].first << " rms " << leader[k].second
                 << "; follower1 " << f1[k].first << " / " << f1[k].second << "; follower2 "
                 << f2[k].first << " / " << f2[k].second);
    REQUIRE(f1[k].second < leader[k].second);  // RMS: the claim holds for both followers
    REQUIRE(f2[k].second < leader[k].second);
    // One follower is inside the turn (below the leader in peak), the other outside (above).
    REQUIRE(std::min(f1[k].first, f2[k].first) < leader[k].first);
    if (std::max(f1[k].first, f2[k].first) > leader[k].first) ++outside_above;
  }
  REQUIRE(outside_above == 2);
  // The mechanism: a surge loop ten times stiffer brings the outside follower below the leader.
  for (const std::size_t i : {1, 2}) s.vehicles[i].inner.k_u = 100.0;
  const SimulationResult stiff = Simulate(s);
  const auto g1 = turn_stats(stiff, "follower1", 20.0), g2 = turn_stats(stiff, "follower2", 20.0);
  for (std::size_t k = 0; k < 2; ++k) REQUIRE(std::max(g1[k].first, g2[k].first) < leader[k].first);
}

}  // namespace
}  // namespace shoal
