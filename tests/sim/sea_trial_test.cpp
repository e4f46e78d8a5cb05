// The implementation of Ch. 6: S4-S6 under the TDMA network, the sensors and the Kalman
// filters (core/sim/sea_trial.h, docs/realism.md).
#include <catch2/catch.hpp>

#include <cmath>
#include <sstream>
#include <string>

#include "core/common/validate.h"
#include "core/io/outputs.h"
#include "core/io/scenario_yaml.h"
#include "core/sim/sea_trial.h"
#include "core/sim/simulation.h"
#include "core/sim/trial_vehicle.h"
#include "tests/common/allocation_counter.h"

namespace shoal {
namespace {

// Largest |e| of `vehicle` over the samples on straight segments with t in [from, to].
double MaxErrorOnStraights(const Scenario& s, const SimulationResult& r, const std::string& vehicle,
                           double from = 0.0, double to = 1e300) {
  const Mission mission(s.mission);
  const auto& e = r.Column(vehicle + "/e");
  const auto& segment = r.Column(vehicle + "/segment");
  double worst = 0.0;
  for (std::size_t k = 0; k < r.time.size(); ++k) {
    if (r.time[k] < from || r.time[k] > to) continue;
    const int j = static_cast<int>(segment[k]);
    if (mission.segments()[static_cast<std::size_t>(j)].kind != SegmentSpec::Kind::kLine) continue;
    worst = std::max(worst, e[k]);
  }
  return worst;
}

bool AllFinite(const SimulationResult& r) {
  for (const auto& c : r.columns) {
    for (double v : c) {
      if (!std::isfinite(v)) return false;
    }
  }
  return true;
}

// RMS of |Vc_hat - Vc| of a relative-position follower from t = from on.
double CurrentEstimateRms(const Scenario& s, const SimulationResult& r, const std::string& vehicle,
                          double from) {
  const auto& x = r.Column(vehicle + "/vc_hat_x");
  const auto& y = r.Column(vehicle + "/vc_hat_y");
  double sum = 0.0;
  long n = 0;
  for (std::size_t k = 0; k < r.time.size(); ++k) {
    if (r.time[k] < from) continue;
    sum += std::pow(x[k] - s.current_I(0), 2) + std::pow(y[k] - s.current_I(1), 2);
    ++n;
  }
  return std::sqrt(sum / static_cast<double>(n));
}

Scenario Stressed(Scenario s, double burst_start) {
  s.realism.acoustic.loss_probability = 0.2;
  s.realism.acoustic.burst_start = burst_start;
  s.realism.acoustic.burst_duration = 60.0;
  for (VehicleConfig& v : s.vehicles) v.sensors.usbl_outlier_probability = 0.05;
  return s;
}

// The largest |e| of `vehicle` with t in [from, to], and when.
std::pair<double, double> PeakError(const SimulationResult& r, const std::string& vehicle,
                                    double from, double to) {
  const auto& e = r.Column(vehicle + "/e");
  std::pair<double, double> peak{0.0, 0.0};
  for (std::size_t k = 0; k < r.time.size(); ++k) {
    if (r.time[k] >= from && r.time[k] <= to && e[k] > peak.first) peak = {e[k], r.time[k]};
  }
  return peak;
}

TEST_CASE(
    "SeaTrial: S4 as flown: within 1 m on the first straight, and the GCV deviates before the turn "
    "(Sec. 7.4)",
    "[sim][realism]") {
  // Sec. 7.4: "the strategy proposed in Section 5.1.2 to avoid discontinuities in the generated
  // path had not yet been implemented, a deviation is visible in the trajectory of the GCV, before
  // the turn".
  const Scenario s = MakeBuiltinScenario("S4");
  REQUIRE_FALSE(s.vehicles[1].follower.avoid_discontinuities);
  REQUIRE_FALSE(s.realism.filters.relay_current);
  const SimulationResult r = Simulate(s);
  REQUIRE_FALSE(r.diverged);
  REQUIRE(AllFinite(r));
  // The leader reaches the turn at 75 m / 0.3 m/s = 250 s; the GCV, 17 m behind, 57 s later.
  const double turn = 250.0;
  const double gcv_at_turn = turn + 17.0 / 0.3;
  for (const char* follower : {"GCV", "LSV"}) {
    INFO(follower);
    REQUIRE(PeakError(r, follower, 120.0, turn - 5.0).first < 1.0);
  }
  const auto [peak, when] = PeakError(r, "GCV", turn - 5.0, gcv_at_turn);
  INFO("GCV peak " << peak << " m at " << when << " s");
  REQUIRE(peak > 3.0);  // the jump of the generated target: a visible deviation ...
  REQUIRE(when <
          gcv_at_turn - 30.0);  // ... while the GCV is still on the straight, before the turn
  // The LSV, 2 m behind the leader, is only 2 m from the turn: its jump is small.
  REQUIRE(PeakError(r, "LSV", 120.0, 1e300).first < 1.0);
}

TEST_CASE("SeaTrial: S4-improved keeps the followers within 1 m on the straights",
          "[sim][realism]") {
  const Scenario s = MakeBuiltinScenario("S4-improved");
  REQUIRE(s.vehicles[1].follower.avoid_discontinuities);
  REQUIRE(s.realism.filters.relay_current);
  const SimulationResult r = Simulate(s);
  REQUIRE_FALSE(r.diverged);
  REQUIRE(AllFinite(r));
  for (const char* follower : {"GCV", "LSV"}) {
    INFO(follower);
    // After the start-up transient (the followers start 2-3 m off their targets).
    REQUIRE(MaxErrorOnStraights(s, r, follower, 120.0) < 1.0);
    const TrialSummary& k = r.vehicles[static_cast<std::size_t>(FindVehicle(s, follower))].trial;
    REQUIRE(k.present);
    REQUIRE(k.fused > 100);
    REQUIRE(k.invalid_commands == 0);
    REQUIRE(k.messages_delivered > 200);  // about one broadcast and one fix per 5 s cycle
  }
  // The leader navigates on GPS and dead reckoning. Its heading loop, fed by psi_d that jumps at
  // each 1 Hz GPS fix (sigma 0.5 m), asks for up to 8.4 N m; the thrusters give 6.5 N m, so it
  // saturates about a fifth of the time (docs/realism.md, "Thrusters"): within 0.7 m of its
  // mission (0.63 m), and within 0.5 m (0.34 m) with the thrusters' limits off.
  REQUIRE(MaxErrorOnStraights(s, r, "SSV") < 0.7);
  long saturated = 0;
  for (double x : r.Column("SSV/saturated")) saturated += x > 0.0 ? 1 : 0;
  REQUIRE(saturated > static_cast<long>(r.time.size() / 10));
  Scenario unlimited = s;
  for (VehicleConfig& v : unlimited.vehicles) v.thrusters.enabled = false;
  const SimulationResult u = Simulate(unlimited);
  REQUIRE(MaxErrorOnStraights(unlimited, u, "SSV") < 0.5);
  for (double x : u.Column("SSV/saturated")) REQUIRE(x == 0.0);
}

TEST_CASE("SeaTrial: the GCV's current estimate is better with its DVL than without (Sec. 7.4)",
          "[sim][realism]") {
  // As in the trials the filter's input pL_dot is an estimate of the leader's velocity: here
  // the leader broadcasts its EKF (6.16)-(6.19), in a 0.1 m/s current. Averaged over seeds.
  double with_dvl = 0.0;
  double without = 0.0;
  for (std::uint64_t seed : {1, 2, 3}) {
    Scenario s = MakeBuiltinScenario("S4");
    s.realism.seed = seed;
    s.realism.broadcast = BroadcastSource::kEkf;
    s.current_I = Vector2<double>(0.1, 0.0);
    with_dvl += CurrentEstimateRms(s, Simulate(s), "GCV", 100.0);
    s.vehicles[static_cast<std::size_t>(FindVehicle(s, "GCV"))].sensors.dvl = false;
    without += CurrentEstimateRms(s, Simulate(s), "GCV", 100.0);
  }
  INFO("RMS |Vc_hat - Vc| with DVL " << with_dvl / 3 << " m/s, without " << without / 3 << " m/s");
  REQUIRE(with_dvl < 0.9 * without);
}

// Issue 4's stress case on ten seeds: 20% loss, 5% USBL outliers, a 60 s dropout of all
// acoustic data from 150 s. Checks one follower: bounded under 2 m on the straights, and back
// within 1 m from two TDMA cycles after the dropout to the end of that straight. Returns the
// failures, one line each. It is the acceptance of the estimators and the network (issue 4), so
// it runs on the unsaturated plant: with the thrusters' limits the leader weaves more (its
// heading loop saturates, see "S4-improved keeps ..."), and the followers' recovery with it (the
// test "with the thrusters' limits the stress case ..." below).
std::string StressFailures(const char* follower, bool relay_current = true,
                           bool thrusters = false) {
  std::string failures;
  const double burst = 150.0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    Scenario s = Stressed(MakeBuiltinScenario("S4-improved"), burst);
    for (VehicleConfig& v : s.vehicles) v.thrusters.enabled = thrusters;
    s.realism.seed = seed;
    s.realism.filters.relay_current = relay_current;
    const SimulationResult r = Simulate(s);
    const double cycle = s.realism.acoustic.cycle;
    const double peak = MaxErrorOnStraights(s, r, follower, 120.0);
    const double after = MaxErrorOnStraights(s, r, follower, burst + 60.0 + 2.0 * cycle, 249.0);
    const TrialSummary& k = r.vehicles[static_cast<std::size_t>(FindVehicle(s, follower))].trial;
    if (r.diverged || !AllFinite(r) || k.invalid_commands != 0)
      failures += "seed " + std::to_string(seed) + ": NaN or divergence\n";
    if (peak >= 2.0)
      failures += "seed " + std::to_string(seed) + ": peak " + std::to_string(peak) + " m\n";
    if (after >= 1.0)
      failures +=
          "seed " + std::to_string(seed) + ": " + std::to_string(after) + " m two cycles after\n";
    if (k.messages_lost == 0)
      failures += "seed " + std::to_string(seed) + ": no message lost (the stress did not act)\n";
  }
  return failures;
}

TEST_CASE(
    "SeaTrial: under 20% loss, 5% USBL outliers and a 60 s dropout the GCV holds 2 m and recovers "
    "in two cycles",
    "[sim][realism]") {
  const std::string failures = StressFailures("GCV");
  INFO(failures);
  REQUIRE(failures.empty());
  // The gate saw the outliers.
  const Scenario s = Stressed(MakeBuiltinScenario("S4-improved"), 150.0);
  const SimulationResult r = Simulate(s);
  REQUIRE(r.vehicles[1].trial.outliers_injected > 0);
  REQUIRE(r.vehicles[1].trial.rejected_outlier > 0);
}

// The LSV's fixes are relayed by the GCV, so each needs three messages (about one cycle in two
// gives it one under 20% loss). What carries it through the dropout is the GCV's current
// estimate, relayed with the broadcast (FilterTuning::relay_current): its dead reckoning no
// longer drifts with a current it had to guess from sparse fixes (docs/realism.md).
TEST_CASE("SeaTrial: under the same stress the relayed LSV holds 2 m and recovers in two cycles",
          "[sim][realism]") {
  const std::string failures = StressFailures("LSV");
  INFO(failures);
  REQUIRE(failures.empty());
}

// The same stress on the thrusters' limits: bounded under 2 m on ten seeds (peak 1.23 m), but
// back within 1 m two cycles after the dropout on 8 of 10 (seeds 5 and 9: 1.01 and 1.13 m):
// the leader, saturating, weaves more.
TEST_CASE(
    "SeaTrial: with the thrusters' limits the stress case stays within 2 m, 8 of 10 seeds recover "
    "in two cycles",
    "[sim][realism]") {
  const std::string failures = StressFailures("LSV", true, /*thrusters=*/true);
  INFO(failures);
  // Every failure is a late recovery (no peak over 2 m, no NaN, no run where the stress did not
  // act), and at most two seeds have one.
  std::istringstream lines(failures);
  std::size_t late = 0;
  for (std::string line; std::getline(lines, line);) {
    REQUIRE(line.find("two cycles after") != std::string::npos);
    ++late;
  }
  REQUIRE(late <= 2);
  REQUIRE(StressFailures("GCV", true, /*thrusters=*/true).empty());
}

// The negative control of the test above: without the relayed current the LSV's dead reckoning
// drifts in the dropout with the current it estimated from its sparse fixes, and some seed
// misses the recovery (the known failure of the thesis's message set, docs/realism.md).
TEST_CASE("SeaTrial: without the relayed current the LSV misses the recovery under the same stress",
          "[sim][realism]") {
  const std::string failures = StressFailures("LSV", /*relay_current=*/false);
  INFO(failures);
  REQUIRE_FALSE(failures.empty());
}

TEST_CASE(
    "SeaTrial: with the thesis's messages the GCV's current estimate beats the LSV's, the relayed "
    "current improves the LSV's",
    "[sim][realism]") {
  // Sec. 7.4: the GCV has the DVL, the LSV only the relayed fixes. The setting of the DVL test
  // above (EKF broadcasts, 0.1 m/s current), averaged over three seeds.
  double gcv = 0.0;
  double lsv_thesis = 0.0;
  double lsv_relayed = 0.0;
  for (std::uint64_t seed : {1, 2, 3}) {
    Scenario s = MakeBuiltinScenario("S4-improved");
    REQUIRE(s.realism.filters.relay_current);  // S4-improved
    s.realism.seed = seed;
    s.realism.broadcast = BroadcastSource::kEkf;
    s.current_I = Vector2<double>(0.1, 0.0);
    const SimulationResult relayed = Simulate(s);
    lsv_relayed += CurrentEstimateRms(s, relayed, "LSV", 100.0);
    s.realism.filters.relay_current = false;  // the messages of Sec. 5.1.4 and 6.2
    const SimulationResult thesis = Simulate(s);
    gcv += CurrentEstimateRms(s, thesis, "GCV", 100.0);
    lsv_thesis += CurrentEstimateRms(s, thesis, "LSV", 100.0);
    // The relay's own estimate does not depend on what it forwards.
    REQUIRE(thesis.Column("GCV/vc_hat_x") == relayed.Column("GCV/vc_hat_x"));
  }
  INFO("RMS |Vc_hat - Vc|: GCV " << gcv / 3 << " m/s, LSV " << lsv_thesis / 3
                                 << " m/s (thesis messages), " << lsv_relayed / 3
                                 << " m/s (relayed current)");
  REQUIRE(gcv < 0.9 * lsv_thesis);
  REQUIRE(lsv_relayed < 0.75 * lsv_thesis);
}

TEST_CASE(
    "SeaTrial: the relayed current lets the LSV follow a current step that its gate would reject",
    "[sim][realism]") {
  // A 0.2 m/s step of the current at 130 s: the GCV's DVL sees it at once; the LSV learns it
  // from the relay's estimate (not gated: the step is real), or slowly from its sparse fixes.
  Scenario s = MakeBuiltinScenario("S4-improved");
  s.realism.faults.current_step_time = 130.0;
  s.realism.faults.current_step = Vector2<double>(0.2, 0.0);
  auto peak = [&s](bool relay_current) {
    s.realism.filters.relay_current = relay_current;
    const SimulationResult r = Simulate(s);
    REQUIRE(AllFinite(r));
    std::size_t k = 0;  // the first sample 60 s after the step
    while (k + 1 < r.time.size() && r.time[k] < 190.0) ++k;
    INFO("relay_current " << relay_current << ": LSV Vc_hat_x " << r.Column("LSV/vc_hat_x")[k]
                          << " m/s at 190 s");
    if (relay_current) REQUIRE(std::abs(r.Column("LSV/vc_hat_x")[k] - 0.2) < 0.03);
    return MaxErrorOnStraights(s, r, "LSV", 130.0, 249.0);
  };
  const double with_relay = peak(true);
  const double without = peak(false);
  INFO("LSV peak |e| after the step: " << with_relay << " m with the relayed current, " << without
                                       << " m without");
  REQUIRE(with_relay < 2.0);
  REQUIRE(with_relay < 0.6 * without);
}

// A known limitation (docs/realism.md, "What it assumes, and where it hurts"): the relayed
// current assumes the GCV's and the LSV's velocity offsets differ only by noise. A compass bias
// on the LSV alone breaks that, and the relayed current then pulls the LSV's estimate the wrong
// way (10 deg: mean peak about 1.4 m with it, 1.2 m without, on these five seeds). [!shouldfail]
// keeps the requirement visible: it starts to "fail" the day a bias state for the difference
// lands, and must then lose the tag.
TEST_CASE(
    "SeaTrial: an LSV-only compass bias does not make the relayed current worse than none (known "
    "to fail)",
    "[sim][realism][!shouldfail]") {
  double with_relay = 0.0;
  double without = 0.0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    Scenario s = MakeBuiltinScenario("S4-improved");
    s.realism.seed = seed;
    s.current_I = Vector2<double>(0.1, 0.0);
    SensorConfig& lsv = s.vehicles[static_cast<std::size_t>(FindVehicle(s, "LSV"))].sensors;
    lsv.compass_bias_step = 10.0 * math::kPi / 180.0;
    lsv.compass_bias_time = 100.0;
    with_relay += MaxErrorOnStraights(s, Simulate(s), "LSV", 120.0);
    s.realism.filters.relay_current = false;
    without += MaxErrorOnStraights(s, Simulate(s), "LSV", 120.0);
  }
  INFO("LSV mean peak |e|: " << with_relay / 5 << " m with the relayed current, " << without / 5
                             << " m without");
  REQUIRE(with_relay <= without);
}

TEST_CASE("SeaTrial: only a relative-position relay forwards a current, and the flow lists it",
          "[sim][realism]") {
  Scenario s = MakeBuiltinScenario("S4-improved");
  s.duration = 120.0;
  const SimulationResult relayed = Simulate(s);
  bool listed = false;
  for (const std::string& link : relayed.information_flow)
    listed = listed || link.find("relay_current") != std::string::npos;
  REQUIRE(listed);
  // The LSV relayed by the leader itself: the leader has no current estimate to forward, so the
  // run is the same with and without relay_current.
  s.vehicles[static_cast<std::size_t>(FindVehicle(s, "LSV"))].follower.relay = "SSV";
  const SimulationResult by_leader = Simulate(s);
  s.realism.filters.relay_current = false;
  const SimulationResult by_leader_off = Simulate(s);
  REQUIRE(by_leader.Column("LSV/vc_hat_x") == by_leader_off.Column("LSV/vc_hat_x"));
  REQUIRE(by_leader.Column("LSV/e") == by_leader_off.Column("LSV/e"));
  for (const std::string& link : by_leader.information_flow)
    REQUIRE(link.find("relay_current") == std::string::npos);
}

TEST_CASE("SeaTrial: the same seed gives a bit-for-bit identical CSV, another seed does not",
          "[sim][realism]") {
  Scenario s = Stressed(MakeBuiltinScenario("S4-morph"), 200.0);
  s.duration = 120.0;
  const std::string a = io::FormatTimeseriesCsv(Simulate(s));
  const std::string b = io::FormatTimeseriesCsv(Simulate(s));
  REQUIRE(a == b);
  s.realism.seed = 2;
  REQUIRE(io::FormatTimeseriesCsv(Simulate(s)) != a);
}

TEST_CASE(
    "SeaTrial: S5 without discontinuity avoidance peaks at the turn's entry and exit (Fig. 7.6)",
    "[sim][realism]") {
  Scenario s = MakeBuiltinScenario("S5");
  REQUIRE_FALSE(s.vehicles[1].follower.avoid_discontinuities);
  const SimulationResult off = Simulate(s);
  s.vehicles[1].follower.avoid_discontinuities = true;
  const SimulationResult on = Simulate(s);
  // The turn spans about 250 s to 460 s; the peaks sit near its entry and exit.
  auto peak = [&](const SimulationResult& r, double from, double to) {
    double worst = 0.0;
    for (std::size_t k = 0; k < r.time.size(); ++k) {
      if (r.time[k] >= from && r.time[k] <= to) worst = std::max(worst, r.Column("SeaCat/e")[k]);
    }
    return worst;
  };
  for (const auto& [from, to] : {std::pair<double, double>{230.0, 330.0}, {440.0, 540.0}}) {
    INFO("window " << from << "-" << to << " s: off " << peak(off, from, to) << " m, on "
                   << peak(on, from, to) << " m");
    REQUIRE(peak(off, from, to) > 3.0);
    REQUIRE(peak(off, from, to) > 4.0 * peak(on, from, to));
  }
  // Sec. 7.5: "the error peaks at about t = 250 s and 450 s", and elsewhere the position error is
  // under 1 m: after the start-up (100 s), |e| > 1 m only in the 30 s after each segment change.
  const auto& e = off.Column("SeaCat/e");
  for (std::size_t k = 0; k < off.time.size(); ++k) {
    const double t = off.time[k];
    const bool after_change = (t >= 250.0 && t < 280.0) || (t >= 459.6 && t < 489.6);
    if (t >= 100.0 && !after_change) REQUIRE(e[k] < 1.0);
  }
}

TEST_CASE("SeaTrial: S6 as flown deviates at every turn entry and exit (Sec. 7.6)",
          "[sim][realism]") {
  // "we can observe deviations when entering and exiting turns, as happened in the previous
  // missions".
  const Scenario s = MakeBuiltinScenario("S6");
  const SimulationResult r = Simulate(s);
  const auto& segment = r.Column("SSV/segment");
  int changes = 0;
  for (std::size_t k = 1; k < r.time.size(); ++k) {
    if (segment[k] == segment[k - 1] || r.time[k] < 100.0) continue;
    ++changes;
    for (const char* v : {"GCV", "LSV"}) {
      double worst = 0.0;
      for (std::size_t j = k; j < r.time.size() && r.time[j] < r.time[k] + 60.0; ++j)
        worst = std::max(worst, r.Column(std::string(v) + "/e")[j]);
      INFO(v << " after the change at " << r.time[k] << " s: " << worst << " m");
      REQUIRE(worst > 2.0);
    }
  }
  REQUIRE(changes >= 10);
}

TEST_CASE("SeaTrial: S6 and the five-vehicle variants run, the lower segment within a few metres",
          "[sim][realism]") {
  for (const char* key : {"S4-morph", "S5-morph", "S6", "S6-morph", "S4-morph-improved",
                          "S5-improved", "S6-improved", "S6-morph-improved"}) {
    INFO(key);
    const Scenario s = MakeBuiltinScenario(key);
    const SimulationResult r = Simulate(s);
    REQUIRE_FALSE(r.diverged);
    REQUIRE(AllFinite(r));
    for (const VehicleConfig& v : s.vehicles) {
      INFO(v.name);
      // S5's SeaCat runs without discontinuity avoidance: its peaks are the next test's subject.
      const double bound = v.role == VehicleRole::kRanges     ? 4.0
                           : v.follower.avoid_discontinuities ? 2.0
                                                              : 10.0;
      REQUIRE(MaxErrorOnStraights(s, r, v.name, 150.0) < bound);
    }
  }
}

TEST_CASE("SeaTrial: the scenario file round-trips the realism and the sensors",
          "[sim][realism][io]") {
  Scenario s = Stressed(MakeBuiltinScenario("S4"), 100.0);
  s.realism.seed = 77;
  s.realism.filters.q_current = 0.003;
  s.realism.filters.relay_current = false;
  s.realism.filters.relay_current_sigma = 0.02;
  s.vehicles[2].sensors.compass_bias_step = 0.05;
  s.vehicles[2].sensors.compass_bias_time = 40.0;
  s.duration = 60.0;
  const Scenario back = io::ParseScenarioYaml(io::EmitScenarioYaml(s), "roundtrip.yaml");
  REQUIRE(back.realism.enabled);
  REQUIRE(back.realism.seed == 77);
  REQUIRE(back.vehicles[1].sensors.dvl);
  REQUIRE_FALSE(back.realism.filters.relay_current);
  REQUIRE(back.realism.filters.relay_current_sigma == 0.02);
  REQUIRE(io::FormatTimeseriesCsv(Simulate(back)) == io::FormatTimeseriesCsv(Simulate(s)));
}

TEST_CASE("SeaTrial: bad realism settings name the field, the value and what is allowed",
          "[sim][realism][errors]") {
  auto expect = [](const Scenario& s, const std::string& needle) {
    INFO(needle);
    REQUIRE_THROWS_WITH(ValidateScenario(s), Catch::Contains(needle));
  };
  const Scenario base = MakeBuiltinScenario("S4");
  Scenario s = base;
  s.realism.control_rate = 3.0;  // 1/3 s is not a multiple of dt = 0.02 s
  expect(s, "realism.control_rate = 3");
  s = base;
  s.realism.acoustic.cycle = 0.1;
  s.realism.acoustic.processing_delay = 0.05;
  expect(s, "realism.acoustic.cycle = 0.1: must be at least one control period");
  s = base;
  s.realism.acoustic.loss_probability = 1.5;
  expect(s, "realism.acoustic.loss_probability = 1.5: must be in [0, 1]");
  s = base;
  s.realism.filters.gate_probability = 1.0;
  expect(s, "realism.filters.gate_probability = 1");
  s = base;
  s.realism.filters.relay_current_sigma = 0.0;
  expect(s, "realism.filters.relay_current_sigma = 0");
  s = base;
  s.vehicles[1].sensors.usbl_sigma = -0.1;
  expect(s, "vehicles[1].sensors.usbl_sigma = -0.1");
  s = base;
  s.vehicles[1].sensors.usbl_outlier_probability = std::nan("");
  expect(s, "vehicles[1].sensors.usbl_outlier_probability");
  s = base;
  s.vehicles[1].follower.strategy = PathStrategy::kStrategy2;
  REQUIRE_THROWS_WITH(Simulate(s), Catch::Contains("strategy-3"));
  // YAML: unknown keys and bad types are reported with the file's path.
  const std::string text = io::EmitScenarioYaml(base);
  const std::string bad = text + "\n";
  REQUIRE_THROWS_WITH(io::ParseScenarioYaml(text.substr(0, text.find("realism:")) +
                                                "realism: {enabled: true, sed: 3}\n" +
                                                text.substr(text.find("vehicles:")),
                                            "bad.yaml"),
                      Catch::Contains("realism.sed"));
  REQUIRE_THROWS_WITH(io::ParseScenarioYaml(text.substr(0, text.find("realism:")) +
                                                "realism: {enabled: true, seed: -4}\n" +
                                                text.substr(text.find("vehicles:")),
                                            "bad.yaml"),
                      Catch::Contains("realism.seed = -4"));
  (void)bad;
}

TEST_CASE(
    "TrialVehicle: bad measurements never reach a command as NaN, and the step allocates nothing",
    "[sim][realism][alloc]") {
  const Scenario s = MakeBuiltinScenario("S4-morph");
  const TrialMission mission(s.mission, s.realism.faults);
  for (const VehicleConfig& v : s.vehicles) {
    INFO(v.name);
    TrialVehicle loop(v, s.realism, mission);
    Inbox inbox;
    OwnSensors own;
    own.u = 0.3;
    own.psi = 0.1;
    // A normal start: a broadcast, a fix, a frame and ranges.
    AcousticMessage b;
    b.kind = AcousticMessage::Kind::kBroadcast;
    b.broadcast = Vector3<double>(0.3, -1.5, 0.0);
    AcousticMessage f;
    f.kind = AcousticMessage::Kind::kRelativeFix;
    f.rel_I = Vector2<double>(-5.0, -17.0);
    f.covariance = Matrix2<double>::Identity() * 0.04;
    AcousticMessage frame;
    frame.kind = AcousticMessage::Kind::kFrame;
    frame.baseline = 15.0;
    AcousticMessage ranges;
    ranges.kind = AcousticMessage::Kind::kRanges;
    ranges.range1 = 8.0;
    ranges.range2 = 8.5;
    for (const AcousticMessage& m : {b, f, frame, ranges}) inbox.Push(m);
    own.has_gps = true;
    own.gps = Vector2<double>(0.0, 0.0);
    TrialOutput out = loop.Step(0.0, own, inbox);
    REQUIRE(out.tau.allFinite());
    // Then garbage: NaN and infinite fixes, a fix from the future, one far in the past,
    // ranges that break the triangle inequality, a NaN compass, a 2 pi heading jump.
    inbox.Clear();
    AcousticMessage nan_fix = f;
    nan_fix.rel_I = Vector2<double>(std::nan(""), 1.0);
    AcousticMessage inf_fix = f;
    inf_fix.rel_I = Vector2<double>(INFINITY, 1.0);
    AcousticMessage future = f;
    future.t_valid = 1e6;
    AcousticMessage past = f;
    past.t_valid = -1e6;
    AcousticMessage nan_broadcast = b;
    nan_broadcast.broadcast(0) = std::nan("");
    AcousticMessage triangle = ranges;
    triangle.range1 = 100.0;
    triangle.range2 = 1.0;
    AcousticMessage nan_ranges = ranges;
    nan_ranges.range1 = std::nan("");
    // A relayed current that is NaN, one with an infinite covariance, one with a covariance that
    // is not positive definite.
    AcousticMessage nan_current = b;
    nan_current.has_current = true;
    nan_current.current = Vector2<double>(std::nan(""), 0.0);
    AcousticMessage inf_current_cov = nan_current;
    inf_current_cov.current = Vector2<double>(0.1, 0.0);
    inf_current_cov.current_covariance(0, 0) = INFINITY;
    AcousticMessage indefinite_current_cov = inf_current_cov;
    indefinite_current_cov.current_covariance << 1e-4, 0.0, 0.0, -1e-4;
    AcousticMessage good_current = inf_current_cov;  // and one that is fused, under the counter
    good_current.current_covariance = Matrix2<double>::Identity() * 1e-4;
    for (const AcousticMessage& m :
         {nan_fix, inf_fix, future, past, nan_broadcast, triangle, nan_ranges, nan_current,
          inf_current_cov, indefinite_current_cov, good_current}) {
      inbox.Push(m);
    }
    const FilterCounters relative_before = loop.counters().relative;
    own.psi = std::nan("");
    own.u = INFINITY;
    own.has_dvl = true;
    own.dvl_I = Vector2<double>(std::nan(""), 0.0);
    own.gps = Vector2<double>(std::nan(""), 0.0);
    long allocations = 0;
    bool finite = true;
    {
      testing::AllocationCounter counter;
      for (int k = 1; k <= 50; ++k) {
        out = loop.Step(0.2 * k, own, inbox);
        finite = finite && out.tau.allFinite() && std::isfinite(out.u_d) &&
                 std::isfinite(out.psi_d) && std::isfinite(out.r_d) && out.e.allFinite() &&
                 out.estimate.allFinite();
        own.psi = k % 2 ? 0.1 + 2.0 * math::kPi : std::nan("");
      }
      allocations = counter.count();
    }
    REQUIRE(finite);
    REQUIRE(loop.counters().sensor_faults > 0);
    if (v.role == VehicleRole::kRelativePosition) {
      // Every step: the NaN, infinite and future fixes and the three bad relayed currents are
      // counted as not finite (or from the future), the good relayed current is fused.
      const FilterCounters& after = loop.counters().relative;
      REQUIRE(after.not_finite - relative_before.not_finite >= 50 * 5);
      REQUIRE(after.fused - relative_before.fused >= 50);
    }
    if (testing::AllocationCountingAvailable()) REQUIRE(allocations == 0);
    // Good data again: the loop recovers (the filters were never poisoned by the NaNs).
    inbox.Clear();
    for (const AcousticMessage& m : {b, f, frame, ranges}) {
      AcousticMessage fresh = m;
      fresh.t_valid = 10.2;
      inbox.Push(fresh);
    }
    own.psi = 0.1;
    own.u = 0.3;
    own.has_dvl = false;
    own.gps = Vector2<double>(0.0, 0.0);
    out = loop.Step(10.2, own, inbox);
    REQUIRE(out.tau.allFinite());
    REQUIRE(out.mode == TrialMode::kTracking);
  }
}

}  // namespace
}  // namespace shoal

namespace shoal {
namespace {

TEST_CASE("SeaTrial: a leader that stops and restarts, and a sudden current change, are survived",
          "[sim][realism][faults]") {
  Scenario s = MakeBuiltinScenario("S4");
  s.realism.faults.leader_stop_time = 100.0;
  s.realism.faults.leader_stop_duration = 60.0;
  s.realism.faults.current_step_time = 400.0;
  s.realism.faults.current_step = Vector2<double>(0.1, 0.05);
  const SimulationResult r = Simulate(s);
  REQUIRE_FALSE(r.diverged);
  REQUIRE(AllFinite(r));
  // The leader halts: its speed falls to near zero during the stop.
  const auto& u = r.Column("SSV/u");
  const auto& x = r.Column("SSV/x");
  const auto& y = r.Column("SSV/y");
  std::size_t k0 = 0, k1 = 0;
  for (std::size_t k = 0; k < r.time.size(); ++k) {
    if (r.time[k] <= 130.0) k0 = k;
    if (r.time[k] <= 160.0) k1 = k;
  }
  REQUIRE(std::hypot(x[k1] - x[k0], y[k1] - y[k0]) <
          2.0);  // it moved under 2 m in 30 s of the stop
  REQUIRE(u[k1] < 0.1);
  // The mission is 60 s longer; after the restart the followers are back within 1 m.
  REQUIRE(MaxErrorOnStraights(s, r, "GCV", 220.0, 249.0 + 60.0) < 1.0);
  REQUIRE(MaxErrorOnStraights(s, r, "LSV", 220.0, 249.0 + 60.0) < 1.0);
  // After the current change the estimates converge towards the new current.
  const auto& vc_x = r.Column("GCV/vc_hat_x");
  REQUIRE(vc_x.back() == Approx(0.1).margin(0.03));
  // The fields round-trip through the scenario file.
  const Scenario back = io::ParseScenarioYaml(io::EmitScenarioYaml(s), "faults.yaml");
  REQUIRE(back.realism.faults.leader_stop_duration == 60.0);
  REQUIRE(back.realism.faults.current_step(1) == 0.05);
  Scenario bad = s;
  bad.realism.faults.leader_stop_duration = -1.0;
  REQUIRE_THROWS_WITH(ValidateScenario(bad),
                      Catch::Contains("realism.faults.leader_stop_duration = -1"));
}

}  // namespace
}  // namespace shoal

namespace shoal {
namespace {

// Mean of a column over t > 200 s, leaving out the 70 s after each of the leader's segment
// changes (S6 as flown has no discontinuity avoidance: those are the turn deviations).
double SteadyMean(const SimulationResult& r, const std::string& column, bool absolute) {
  const auto& segment = r.Column("SSV/segment");
  const auto& x = r.Column(column);
  double last_change = -1e9, sum = 0.0;
  long n = 0;
  for (std::size_t k = 1; k < r.time.size(); ++k) {
    if (segment[k] != segment[k - 1]) last_change = r.time[k];
    if (r.time[k] <= 200.0 || r.time[k] < last_change + 70.0) continue;
    sum += absolute ? std::abs(x[k]) : x[k];
    ++n;
  }
  return sum / static_cast<double>(n);
}

// Sec. 7.6: "the position error is again around 1 m along xB, but generally very close to zero
// along yB", which the thesis puts down to the filter's u from the thruster RPM. S6 as flown
// with the RPM map exact (the default: the thesis gives no calibration error) does not show it:
// the believed error is about 0.15 m on both axes. An RPM map that reads 30% fast
// (sensors.rpm_scale, u_rpm = 1.3 x the thrust's steady surge) gives the GCV a consistent error
// of about 0.9 m along xB, more than twice its |e_y| (docs/realism.md, "The trial findings").
TEST_CASE("SeaTrial: S6 with an RPM map 30% fast: the GCV's error lies along xB (Sec. 7.6)",
          "[sim][realism]") {
  Scenario s = MakeBuiltinScenario("S6");
  const SimulationResult exact = Simulate(s);
  for (const char* v : {"GCV", "LSV"})
    s.vehicles[static_cast<std::size_t>(FindVehicle(s, v))].sensors.rpm_scale = 1.3;
  const SimulationResult fast = Simulate(s);
  const double ex_exact = SteadyMean(exact, "GCV/e_hat_x", false),
               ey_exact = SteadyMean(exact, "GCV/e_hat_y", true);
  const double ex_fast = SteadyMean(fast, "GCV/e_hat_x", false),
               ey_fast = SteadyMean(fast, "GCV/e_hat_y", true);
  INFO("GCV believed error away from the turns: exact map e_x "
       << ex_exact << " |e_y| " << ey_exact << " m; 30% fast e_x " << ex_fast << " |e_y| "
       << ey_fast << " m");
  REQUIRE(std::abs(ex_exact) < 0.2);
  REQUIRE(ex_fast > 0.6);
  REQUIRE(ex_fast > 2.0 * ey_fast);
  // The true error follows the believed one: the vehicle really is ahead. Its filter takes the
  // RPM's excess (0.3 x 0.3 m/s) as a head current, the law (6.2) commands that much more speed,
  // and only K/n e_x = 0.09 m/s (K/n = 0.1 1/s) balances it: e_x ~ 0.9 m.
  REQUIRE(SteadyMean(fast, "GCV/e_x", false) > 0.6);
}

}  // namespace
}  // namespace shoal

namespace shoal {
namespace {

// Two findings of Ch. 7 that S4 and S6 as flown do not reproduce (docs/realism.md, "The trial
// findings"). [!shouldfail] keeps each visible: it starts to "fail" the day the finding comes out,
// and must then lose the tag.
TEST_CASE(
    "SeaTrial: S4 as flown: the GCV's current estimate is significantly better than the LSV's "
    "(Sec. 7.4, not reproduced)",
    "[sim][realism][!shouldfail]") {
  // "the GCV ... has a significantly better estimate of the current": shoal gives 0.0058 m/s
  // (GCV) against 0.0048 (LSV), RMS |Vc_hat - Vc| after 100 s, seed 1.
  const Scenario s = MakeBuiltinScenario("S4");
  const SimulationResult r = Simulate(s);
  const double gcv = CurrentEstimateRms(s, r, "GCV", 100.0),
               lsv = CurrentEstimateRms(s, r, "LSV", 100.0);
  INFO("GCV " << gcv << " m/s, LSV " << lsv << " m/s");
  REQUIRE(gcv < 0.8 * lsv);
}

TEST_CASE(
    "SeaTrial: S6 as flown: the believed error is about 1 m along xB and near zero along yB (Sec. "
    "7.6, not reproduced)",
    "[sim][realism][!shouldfail]") {
  // With the exact RPM map the GCV's believed error away from the turns is about 0.02 m along xB
  // and 0.15 m across; a map 30% fast gives 0.9 m along (the test above).
  const SimulationResult r = Simulate(MakeBuiltinScenario("S6"));
  const double ex = SteadyMean(r, "GCV/e_hat_x", true), ey = SteadyMean(r, "GCV/e_hat_y", true);
  INFO("GCV believed |e_x| " << ex << " m, |e_y| " << ey << " m");
  REQUIRE(ex > 0.5);
  REQUIRE(ex > 3.0 * ey);
}

}  // namespace
}  // namespace shoal
