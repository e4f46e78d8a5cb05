// Thesis scenario S1 (Sec. 7.1, Fig. 7.1): what the thesis reports must come out of the run.
#include <catch2/catch.hpp>

#include "core/sim/simulation.h"
#include "tests/common/sim_helpers.h"

namespace shoal {
namespace {

using testing::SegmentSpan;
using testing::Spans;

// Max of a column over [t0, t1].
double MaxOver(const SimulationResult& r, const std::string& column, double t0, double t1,
               bool absolute = true) {
  const std::vector<double>& c = r.Column(column);
  double out = -INFINITY;
  for (std::size_t k = 0; k < r.time.size(); ++k) {
    if (r.time[k] >= t0 && r.time[k] <= t1) out = std::max(out, absolute ? std::abs(c[k]) : c[k]);
  }
  return out;
}

const SimulationResult& S1Result() {
  static const SimulationResult result = [] {
    Scenario s = MakeBuiltinScenario("S1");
    s.output_rate = 100.0;  // every step
    return Simulate(s);
  }();
  return result;
}

// |e'| = |e - [delta, 0]| at the sample nearest to t.
double EPrimeAt(const SimulationResult& r, double delta, double t) {
  std::size_t k = 0;
  while (k + 1 < r.time.size() && r.time[k + 1] <= t) ++k;
  return std::hypot(r.Column("medusa/e_x")[k] - delta, r.Column("medusa/e_y")[k]);
}

TEST_CASE("S1: |e| converges to |delta| (e' to 0) on each straight after the initial transient",
          "[sim][S1]") {
  const Scenario s = MakeBuiltinScenario("S1");
  const double delta = s.vehicles[0].outer.delta;
  const SimulationResult& r = S1Result();
  for (const SegmentSpan& span : Spans(s)) {
    if (span.segment % 2 != 0) continue;
    // Near e' = 0 the loop is linear with rate lambda(K)/n = 0.1/s: a 10 s time constant.
    const double end = EPrimeAt(r, delta, span.t_end - 0.5);
    const double earlier = EPrimeAt(r, delta, span.t_end - 30.5);
    INFO("segment " << span.segment << ": |e'| " << earlier << " -> " << end);
    REQUIRE(end < 5e-3);
    REQUIRE(end < 0.1 * earlier);
    const double e_end = r.Column("medusa/e")[static_cast<std::size_t>((span.t_end - 0.5) / 0.01)];
    REQUIRE(std::abs(e_end - std::abs(delta)) < 5e-3);
  }
  // The initial error is what the thesis's Fig. 7.1b starts from: 10 m along -xB.
  REQUIRE(r.Column("medusa/e_x").front() == Approx(-10.0));
}

TEST_CASE("S1: |e| stays bounded in the turns, at a few tenths of a metre", "[sim][S1]") {
  const Scenario s = MakeBuiltinScenario("S1");
  const SimulationResult& r = S1Result();
  for (const SegmentSpan& span : Spans(s)) {
    if (span.segment % 2 != 1) continue;
    const double worst = MaxOver(r, "medusa/e", span.t_start, span.t_end);
    INFO("turn " << span.segment << ": max |e| = " << worst);
    // Unmeasured sway makes the error non-zero (the thesis's point) but bounded.
    REQUIRE(worst > 0.05);
    REQUIRE(worst < 0.4);
    // Sway is there in the turn and it is what the outer loop does not see.
    REQUIRE(MaxOver(r, "medusa/v", span.t_start + 10.0, span.t_end - 10.0) > 0.005);
  }
}

TEST_CASE("S1: inner-loop errors stay bounded", "[sim][S1]") {
  const Scenario s = MakeBuiltinScenario("S1");
  const SimulationResult& r = S1Result();
  const double end = Mission(s.mission).duration() - 1.0;  // then the target stops
  // After the start-up (the vehicle starts at rest), the surge and yaw-rate errors stay small.
  REQUIRE(MaxOver(r, "medusa/u_tilde", 20.0, end) < 0.05);
  REQUIRE(MaxOver(r, "medusa/r_tilde", 20.0, end) < 0.25);
  // On the straights, far from the joins, they vanish.
  for (const SegmentSpan& span : Spans(s)) {
    if (span.segment % 2 != 0) continue;
    const double t0 = span.t_start + (span.segment == 0 ? 60.0 : 30.0);
    REQUIRE(MaxOver(r, "medusa/u_tilde", t0, span.t_end) < 1e-3);
    REQUIRE(MaxOver(r, "medusa/r_tilde", t0, span.t_end) < 1e-3);
  }
  // Every sample is finite.
  long non_finite = 0;
  for (const std::vector<double>& c : r.columns) {
    for (double value : c) non_finite += std::isfinite(value) ? 0 : 1;
  }
  REQUIRE(non_finite == 0);
}

TEST_CASE("S1: the summary's segments match the mission and the time series", "[sim][S1]") {
  const SimulationResult& r = S1Result();
  REQUIRE(r.vehicles.size() == 1);
  const std::vector<SegmentSummary>& segs = r.vehicles[0].segments;
  REQUIRE(segs.size() == 5);
  const char* kinds[] = {"line", "arc", "line", "arc", "line"};
  for (std::size_t i = 0; i < segs.size(); ++i) {
    REQUIRE(segs[i].segment == static_cast<int>(i));
    REQUIRE(segs[i].kind == kinds[i]);
    REQUIRE(segs[i].max_e == Approx(MaxOver(r, "medusa/e", segs[i].t_start, segs[i].t_end)));
    REQUIRE(segs[i].rms_e <= segs[i].max_e);
  }
  REQUIRE(segs.back().final_e == Approx(r.Column("medusa/e").back()));
}

TEST_CASE("S1: with delta = -0.5 the full-information law (4.8) beats (4.11) in the turns",
          "[sim][S1]") {
  // (4.8) feeds the sway forward, so e' in the turns shrinks. With the thesis's
  // delta = -0.02 it does not work with a real inner loop: the sway term enters r_d with gain
  // 1/|delta| = 50 and the yaw-sway loop limit-cycles (docs/theory-to-code.md, "caveats").
  Scenario s = MakeBuiltinScenario("S1");
  s.vehicles[0].outer.delta = -0.5;
  const SimulationResult impl = Simulate(s);
  s.vehicles[0].controller = ControllerKind::kFullInformation;
  const SimulationResult full = Simulate(s);
  const double turn_impl = impl.vehicles[0].segments[1].max_e - 0.5;
  const double turn_full = full.vehicles[0].segments[1].max_e - 0.5;
  INFO("max |e| - |delta| in the first turn: (4.11) " << turn_impl << ", (4.8) " << turn_full);
  REQUIRE(turn_full < 0.25 * turn_impl);
  REQUIRE(turn_impl > 0.05);
}

TEST_CASE("S1: with the thesis's delta = -0.02, (4.8)'s sway feedforward destabilises the yaw loop",
          "[sim][S1]") {
  // Recorded behaviour, not a requirement of the thesis: if it changes, the caveat in the docs
  // must change with it.
  Scenario s = MakeBuiltinScenario("S1");
  s.vehicles[0].controller = ControllerKind::kFullInformation;
  const SimulationResult full = Simulate(s);
  REQUIRE(full.vehicles[0].segments[2].rms_e > 0.5);
  REQUIRE(S1Result().vehicles[0].segments[2].rms_e < 0.1);
}

TEST_CASE("S1: runs are bit-for-bit repeatable", "[sim][S1]") {
  Scenario s = MakeBuiltinScenario("S1");
  s.duration = 30.0;
  const SimulationResult a = Simulate(s);
  const SimulationResult b = Simulate(s);
  REQUIRE(a.columns == b.columns);
  REQUIRE(a.time == b.time);
}

}  // namespace
}  // namespace shoal

namespace shoal {
namespace {

TEST_CASE("Simulate: a diverging closed loop stops at the last finite step, flagged, with no NaN",
          "[sim][S1][errors]") {
  // delta = -1e-6 puts a 1e6 gain on r_d: far too stiff for RK4 at dt = 0.01, so it blows up.
  Scenario s = MakeBuiltinScenario("S1");
  s.duration = 20.0;
  s.vehicles[0].outer.delta = -1e-6;
  const SimulationResult r = Simulate(s);
  REQUIRE(r.diverged);
  REQUIRE(r.diverged_vehicle == "medusa");
  REQUIRE(r.diverged_time < 20.0);
  REQUIRE(r.duration == r.time.back());
  long bad = 0;
  for (const std::vector<double>& c : r.columns) {
    REQUIRE(c.size() == r.time.size());
    for (double v : c) bad += std::isfinite(v) ? 0 : 1;
  }
  REQUIRE(bad == 0);
  for (const SegmentSummary& seg : r.vehicles[0].segments) REQUIRE(std::isfinite(seg.rms_e));
  // The thesis's S1 does not diverge.
  REQUIRE_FALSE(S1Result().diverged);
}

}  // namespace
}  // namespace shoal

namespace shoal {
namespace {

// A law whose command is not finite (gains at the edge of double) is replaced by zero thrust in
// the VehicleLoop; the simulation must still call the run diverged, for a leader and for a
// follower, continuous or sampled, never finish it on zero thrust.
TEST_CASE("S1: a non-finite command stops the run as diverged", "[sim][loop]") {
  Matrix2<double> huge = Matrix2<double>::Identity() * 1e308;
  for (const double rate : {0.0, 10.0}) {
    Scenario s = MakeBuiltinScenario("S1");
    s.vehicles[0].outer.K = huge;
    s.vehicles[0].control_rate = rate;
    const SimulationResult r = Simulate(s);
    INFO("rate " << rate);
    REQUIRE(r.diverged);
    REQUIRE(r.diverged_vehicle == s.vehicles[0].name);
    REQUIRE(r.diverged_time < 1.0);
    for (const std::vector<double>& c : r.columns) {
      for (double x : c) REQUIRE(std::isfinite(x));
    }
  }
  Scenario s = MakeBuiltinScenario("S2");
  s.vehicles[1].outer.K = huge;
  const SimulationResult r = Simulate(s);
  REQUIRE(r.diverged);
  REQUIRE(r.diverged_vehicle == s.vehicles[1].name);
  // The thesis's gains: no divergence (negative control).
  REQUIRE_FALSE(Simulate(MakeBuiltinScenario("S1")).diverged);
}

}  // namespace
}  // namespace shoal
