#include "checks/geometry/analysis.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "core/common/validate.h"
#include "core/io/scenario_yaml.h"

namespace shoal::geometry {
namespace {

// S3 (with overrides), simulated once per set of overrides.
struct Run {
  Scenario scenario;
  SimulationResult result;
};
Run SimulateS3(const std::vector<std::string>& overrides = {}) {
  Run run{io::LoadScenario("S3", overrides), {}};
  run.result = Simulate(run.scenario);
  return run;
}

TEST_CASE("Geometry: S3 with its offsets passes the certified separation, with a positive margin",
          "[geometry][certified]") {
  const Run run = SimulateS3();
  const GeometryReport r = AnalyseGeometry(run.scenario, run.result, {});
  REQUIRE(r.certified);
  const CertifiedSeparation& c = *r.certified;
  INFO(c.detail);
  REQUIRE(c.verdict == "passed");
  REQUIRE(c.proof_ran);
  REQUIRE(c.proof.passed);
  REQUIRE(c.proof.margin > 0.0);
  REQUIRE(c.proof.margin < c.proof.horizon);
  REQUIRE(c.balls.size() == 5);
  for (const VehicleBall& b : c.balls) {
    REQUIRE(b.prop42_verdict == "passed");
    // Each ball is the Prop. 4.2 bound (at least |delta|) grown by the MEDUSA footprint.
    REQUIRE(b.ultimate_bound_e >= 0.02);
    REQUIRE(b.circumradius == Approx(0.5 * std::hypot(1.0, 0.45)));
    REQUIRE(b.radius >= b.ultimate_bound_e + b.circumradius);
    REQUIRE(b.max_e_after_from <= b.ultimate_bound_e);
    // Measured bounds are labelled as observations; the leader's d_tilde is 0 by construction.
    REQUIRE(b.provenance.at("bound.u_tilde").source == proofs::Source::kMeasured);
    REQUIRE(b.provenance.at("bound.u_tilde").detail.find("an observation, not a proof") !=
            std::string::npos);
  }
  // Every ball rests on measured bounds: the separation is proved only conditionally.
  REQUIRE(c.standing == "conditional");
  REQUIRE_FALSE(c.rests_on.empty());
  REQUIRE(c.balls[0].bounds.d_tilde == 0.0);
  // The certified margin is a lower bound on the actual target separation minus the balls.
  REQUIRE(c.proof.margin <= 4.0 - c.balls[3].radius - c.balls[4].radius);
  REQUIRE(r.ExitCode() == 0);
  // The rest of the report: 10 pairs, the closest v4-v5 (targets 4 m apart, hulls about 3 m).
  REQUIRE(r.separation.pairs.size() == 10);
  const ClosestApproach& m = r.separation.pairs[static_cast<std::size_t>(r.separation.minimum)];
  REQUIRE(r.names[static_cast<std::size_t>(m.i)] == "v4");
  REQUIRE(r.names[static_cast<std::size_t>(m.j)] == "v5");
  REQUIRE(m.distance > 2.5);
  REQUIRE(m.distance < 3.6);
  REQUIRE(r.ranges.size() == 2);
  for (const RangeFollowerReport& f : r.ranges) {
    REQUIRE(f.geometry.weak.empty());
    REQUIRE(f.geometry.side_disagreements == 0);
  }
  REQUIRE(r.names[static_cast<std::size_t>(r.acoustic.gcv)] == "v2");
  REQUIRE(r.acoustic.served.size() == 4);
  REQUIRE(r.acoustic.violations == 0);
}

TEST_CASE(
    "Geometry: S3 with the range-only targets shrunk below the balls fails the certified "
    "separation",
    "[geometry][certified]") {
  // v4 and v5 1 m either side of the baseline: 2 m apart, less than their two balls (about 1.75 m
  // each).
  const Run run = SimulateS3({"vehicles[3].target_M=[0, -1]", "vehicles[4].target_M=[0, 1]"});
  const GeometryReport r = AnalyseGeometry(run.scenario, run.result, {});
  const CertifiedSeparation& c = *r.certified;
  INFO(c.detail);
  REQUIRE(c.verdict == "failed");
  REQUIRE(c.proof_ran);
  REQUIRE_FALSE(c.proof.passed);
  REQUIRE(r.names[static_cast<std::size_t>(c.proof.fail_i)] == "v4");
  REQUIRE(r.names[static_cast<std::size_t>(c.proof.fail_j)] == "v5");
  REQUIRE(c.proof.fail_t_start == Approx(60.0));  // the first interval of the proof
  REQUIRE(c.proof.fail_margin < 0.0);
  REQUIRE(c.detail.find("may meet between t = 60") != std::string::npos);
  REQUIRE(r.ExitCode() == 1);
  // The followers themselves never touched: it is the proof that fails, not the run.
  REQUIRE(r.separation.pairs[static_cast<std::size_t>(r.separation.minimum)].distance > 0.5);
}

TEST_CASE("Geometry: input bounds the run does not respect fail the certified separation",
          "[geometry][certified]") {
  // Zero bounds give balls of radius |delta| = 2 cm, which the vehicles leave in the turns: the
  // check against the run catches the false assumption before any proof is claimed.
  const Run run = SimulateS3();
  GeometryOptions o;
  o.certify.all = {0.0, 0.0, 0.0};
  const GeometryReport r = AnalyseGeometry(run.scenario, run.result, o);
  REQUIRE(r.certified->verdict == "failed");
  REQUIRE(r.certified->detail.find("is outside its certified ball in this run") !=
          std::string::npos);
  REQUIRE_FALSE(r.certified->proof_ran);
  REQUIRE(r.certified->balls[0].provenance.at("bound.v") ==
          proofs::Provenance{proofs::Source::kAssumed, "given with --v"});
  // Bounds outside (4.16) leave no ball at all.
  o.certify.all = {0.5, 0.0, 0.0};
  const GeometryReport big = AnalyseGeometry(run.scenario, run.result, o);
  REQUIRE(big.certified->verdict == "failed");
  REQUIRE(big.certified->balls[0].prop42_verdict == "failed");
}

TEST_CASE("Geometry: a safety radius and an acoustic range that S3 breaks make the report fail",
          "[geometry]") {
  const Run run = SimulateS3();
  GeometryOptions o;
  o.certify.enabled = false;
  o.min_separation = 3.5;  // v4-v5 come within about 3 m
  o.acoustic_range = 9.0;  // v1 and v3 are about 10 m from the GCV v2
  const GeometryReport r = AnalyseGeometry(run.scenario, run.result, o);
  REQUIRE(r.separation_violated());
  REQUIRE_FALSE(r.certified);
  bool v4v5 = false;
  for (const SeparationViolation& v : r.separation.violations) {
    v4v5 = v4v5 || (r.names[static_cast<std::size_t>(v.i)] == "v4" &&
                    r.names[static_cast<std::size_t>(v.j)] == "v5");
  }
  REQUIRE(v4v5);
  REQUIRE(r.acoustic.violations > 0);
  REQUIRE(r.ExitCode() == 1);
  const std::string json = FormatGeometryJson(r);
  REQUIRE(json.find("\"exit_code\": 1") != std::string::npos);
  REQUIRE(json.find("\"certified_separation\": null") != std::string::npos);
}

TEST_CASE("Geometry: bad options are rejected by name", "[geometry]") {
  const Scenario s = MakeBuiltinScenario("S3");
  GeometryOptions o;
  o.footprint.length = -1.0;
  REQUIRE_THROWS_WITH(ValidateGeometryOptions(o, s),
                      "--footprint.length = -1: must be finite and >= 0");
  o = {};
  o.min_separation = std::numeric_limits<double>::infinity();
  REQUIRE_THROWS_WITH(ValidateGeometryOptions(o, s),
                      "--min-separation = inf: must be finite and >= 0");
  o = {};
  o.footprints["v9"] = {};
  REQUIRE_THROWS_WITH(ValidateGeometryOptions(o, s),
                      "--vehicle-footprint = v9: no vehicle has this name");
  o = {};
  o.certify.theta = 1.0;
  REQUIRE_THROWS_WITH(ValidateGeometryOptions(o, s), "--theta = 1: must lie inside (0, 1)");
  o = {};
  o.acoustic_range = 0.0;
  REQUIRE_THROWS_AS(ValidateGeometryOptions(o, s), ParameterError);
  o = {};
  o.certify.bound_factor = 0.5;
  REQUIRE_THROWS_WITH(ValidateGeometryOptions(o, s),
                      "--bound-factor = 0.5: must be finite and >= 1");
}

}  // namespace
}  // namespace shoal::geometry
