#include "checks/geometry/analysis.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/common/validate.h"
#include "proofs/prop42.h"

namespace shoal::geometry {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<Vector2<double>> Positions(const SimulationResult& r, const std::string& name, Signal x,
                                       Signal y) {
  const std::vector<double>& cx = r.Series(name, x);
  const std::vector<double>& cy = r.Series(name, y);
  std::vector<Vector2<double>> out(cx.size());
  for (std::size_t k = 0; k < cx.size(); ++k) out[k] = Vector2<double>(cx[k], cy[k]);
  return out;
}

// The default GCV: the vehicle most often named as a relay (ties: the first such vehicle).
int DefaultGcv(const Scenario& s) {
  std::vector<int> count(s.vehicles.size(), 0);
  for (const VehicleConfig& v : s.vehicles) {
    const int r = v.follower.relay.empty() ? -1 : FindVehicle(s, v.follower.relay);
    if (r >= 0) ++count[static_cast<std::size_t>(r)];
  }
  int best = -1;
  for (std::size_t i = 0; i < count.size(); ++i) {
    if (count[i] > 0 && (best < 0 || count[i] > count[static_cast<std::size_t>(best)]))
      best = static_cast<int>(i);
  }
  return best;
}

std::string Key(const proofs::Prop42Inputs& in) {
  std::ostringstream key;
  key.precision(17);
  for (double x : {in.k11.lo, in.k12.lo, in.k22.lo, in.n.lo, in.delta.lo, in.theta.lo, in.u_tilde,
                   in.v, in.d_tilde, in.w, in.inner_factor, static_cast<double>(in.max_boxes)}) {
    key << x << ",";
  }
  return key.str();
}

CertifiedSeparation CertifySeparation(const Scenario& s, const SimulationResult& r,
                                      const Tracks& tracks, const GeometryOptions& options) {
  const CertifyOptions& c = options.certify;
  CertifiedSeparation out;
  out.from = c.from;
  out.assumptions = {
      std::string("the model (3.11)-(3.13) with a constant current and the outer loop (4.11) ") +
          "(assumptions of Prop. 4.2)",
      std::string("each vehicle's input bounds hold on [from, end]; where the provenance says "
                  "measured or ") +
          "assumed, that is an observation of this run or an assumption, not a proof (standing: "
          "conditional)",
      std::string("each vehicle is inside its ball at t = from, so it stays inside (the ball is "
                  "forward invariant: ") +
          "V decreases outside it); checked against this run",
      std::string("between samples the targets move along straight chords; the deviation of the "
                  "sampled target ") +
          "path from its chords is bounded by chord_allowance = max |c[k+1] - 2 c[k] + c[k-1]| / "
          "8, measured",
      "footprints lie within their circumradius of the vehicle's centre"};
  const std::size_t n = s.vehicles.size();
  std::size_t k_from = 0;
  while (k_from < r.time.size() && r.time[k_from] < c.from) ++k_from;
  if (k_from + 1 >= r.time.size()) {
    out.verdict = "inconclusive";
    out.detail = "the run ends before --certify-from = " + FormatValue(c.from) + " s";
    return out;
  }
  std::map<std::string, proofs::Certificate> cache;
  bool all_passed = true, any_failed = false;
  std::vector<BallTrack> balls(n);
  for (std::size_t i = 0; i < n; ++i) {
    const VehicleConfig& v = s.vehicles[i];
    VehicleBall ball;
    ball.name = v.name;
    ball.circumradius = Circumradius(tracks.vehicles[i].footprint);
    // The one input-bound policy (checks/bounds/input_bounds.h), with the bounds given per
    // vehicle (--vehicle-bounds) or for all (--u-tilde, --v, --d-tilde).
    checks::InputBoundOptions policy;
    policy.window.from = c.from;
    policy.factor = c.bound_factor;
    policy.run = "this run of " + s.name;
    policy.window_option = "--certify-from";
    const auto own = c.per_vehicle.find(v.name);
    auto given = [&](double InputBounds::*field, checks::GivenBound* g) {
      if (own != c.per_vehicle.end() && !std::isnan(own->second.*field)) {
        *g = {own->second.*field, "--vehicle-bounds " + v.name};
      } else if (!std::isnan(c.all.*field)) {
        g->value = c.all.*field;
      }
    };
    given(&InputBounds::u_tilde, &policy.u_tilde);
    given(&InputBounds::v, &policy.v);
    given(&InputBounds::d_tilde, &policy.d_tilde);
    proofs::Prop42Inputs in = proofs::Prop42InputsFromGains(v.outer, c.theta);
    try {
      checks::MeasureInputBounds(s, r, i, policy).ApplyTo(&in, &ball.provenance);
    } catch (const ParameterError& e) {
      // No bounds (the Ch. 6 realism, or a window with no row): no ball, and no proof.
      out.verdict = "inconclusive";
      out.detail = v.name + ": no input bounds: " + e.what();
      return out;
    }
    ball.bounds = {in.u_tilde, in.v, in.d_tilde, in.w};
    // Measured |e| on [from, end] against the ball, and the chord allowance of the target path.
    const std::vector<double>& e = r.Series(v.name, Signal::kE);
    const std::vector<Vector2<double>> pd = Positions(r, v.name, Signal::kPdX, Signal::kPdY);
    for (std::size_t k = k_from; k < r.time.size(); ++k) {
      if (e[k] > ball.max_e_after_from) ball.max_e_after_from = e[k], ball.t_max_e = r.time[k];
      if (k > k_from && k + 1 < r.time.size()) {
        ball.chord_allowance =
            std::max(ball.chord_allowance, (pd[k + 1] - 2.0 * pd[k] + pd[k - 1]).norm() / 8.0);
      }
    }
    balls[i].name = v.name;
    balls[i].centres.assign(pd.begin(), pd.end());
    if (v.controller == ControllerKind::kHeadingSurge) {
      ball.prop42_verdict = "not applicable";
      ball.prop42_detail =
          "the heading-surge law (6.2)-(6.5) is not the outer loop (4.11) of Prop. 4.2";
      all_passed = false;
      out.balls.push_back(ball);
      continue;
    }
    in.inner_factor = c.inner_factor;
    in.max_boxes = c.max_boxes;
    const std::string key = Key(in);
    auto it = cache.find(key);
    if (it == cache.end()) it = cache.emplace(key, proofs::CertifyProp42(in)).first;
    const proofs::Certificate& cert = it->second;
    ball.prop42_verdict = proofs::ToString(cert.verdict());
    for (const proofs::Obligation& o : cert.obligations) {
      if (o.verdict != proofs::Verdict::kPassed) {
        ball.prop42_detail += (ball.prop42_detail.empty() ? "" : "; ") + o.name + " " +
                              proofs::ToString(o.verdict) +
                              (o.detail.empty() ? "" : " (" + o.detail + ")");
      }
    }
    if (const auto concluded = proofs::Prop42ConclusionsOf(cert)) {
      ball.ultimate_bound_e = concluded->ultimate_bound_e.hi;
      ball.radius = ball.ultimate_bound_e + ball.circumradius + ball.chord_allowance;
      balls[i].radius = ball.radius;
    } else {
      all_passed = false;
      any_failed = any_failed || cert.verdict() == proofs::Verdict::kFailed;
    }
    out.balls.push_back(ball);
  }
  if (!all_passed) {
    out.verdict = any_failed ? "failed" : "inconclusive";
    for (const VehicleBall& b : out.balls) {
      if (b.prop42_verdict != "passed")
        out.detail += b.name + ": Prop. 4.2 " + b.prop42_verdict + "; ";
    }
    out.detail += "no certified ball for every vehicle, so no separation proof";
    return out;
  }
  for (const VehicleBall& b : out.balls) {
    if (b.max_e_after_from > b.ultimate_bound_e) {
      out.verdict = "failed";
      out.detail = b.name + " is outside its certified ball in this run: |e| = " +
                   FormatValue(b.max_e_after_from) + " m > " + FormatValue(b.ultimate_bound_e) +
                   " m at t = " + FormatValue(b.t_max_e) +
                   " s, so the assumed input bounds (or the start inside the ball) do not hold";
      return out;
    }
  }
  out.proof = CheckBallSeparation(r.time, balls, k_from, options.search_radius);
  out.proof_ran = true;
  if (out.proof.passed) {
    out.verdict = "passed";
    // Proved only if no ball rests on a measured or assumed bound.
    for (const VehicleBall& b : out.balls) {
      for (const auto& [name, p] : b.provenance) {
        if (p.source == proofs::Source::kMeasured || p.source == proofs::Source::kAssumed) {
          out.rests_on.push_back(b.name + " " + name + " (" + proofs::ToString(p.source) + ")");
        }
      }
    }
    // The chord allowance between samples is measured too.
    out.rests_on.emplace_back("chord_allowance (measured)");
    out.standing = "conditional";
    out.detail = "the balls grown by the footprints never meet on [" + FormatValue(r.time[k_from]) +
                 ", " + FormatValue(r.time.back()) +
                 "] s: certified margin >= " + FormatValue(out.proof.margin) + " m";
  } else {
    out.verdict = "failed";
    out.detail = "the balls of " + s.vehicles[static_cast<std::size_t>(out.proof.fail_i)].name +
                 " and " + s.vehicles[static_cast<std::size_t>(out.proof.fail_j)].name +
                 " may meet between t = " + FormatValue(out.proof.fail_t_start) + " and " +
                 FormatValue(out.proof.fail_t_end) +
                 " s (margin >= " + FormatValue(out.proof.fail_margin) + " m)";
  }
  return out;
}

}  // namespace

void ValidateGeometryOptions(const GeometryOptions& o, const Scenario& scenario) {
  ValidateFootprint(o.footprint, "--footprint");
  for (const auto& [name, f] : o.footprints) {
    if (FindVehicle(scenario, name) < 0)
      ThrowParameterError("--vehicle-footprint", name, "no vehicle has this name");
    ValidateFootprint(f, "--vehicle-footprint " + name);
  }
  if (o.min_separation) RequireNonNegative("--min-separation", *o.min_separation);
  RequireNonNegative("--search-radius", o.search_radius);
  if (!std::isnan(o.min_turn_radius) && !(o.min_turn_radius > 0.0)) {
    ThrowParameterError("--min-turn-radius", FormatValue(o.min_turn_radius),
                        "must be > 0 (inf: straight paths only)");
  }
  if (!(o.weak_angle > 0.0 && o.weak_angle <= 1.5707963267948966)) {
    ThrowParameterError("--weak-angle",
                        FormatValue(o.weak_angle * 180.0 / 3.14159265358979323846) + " deg",
                        "must lie in (0, 90] deg");
  }
  RequirePositive("--acoustic-range", o.acoustic_range);
  if (!o.gcv.empty() && FindVehicle(scenario, o.gcv) < 0)
    ThrowParameterError("--gcv", o.gcv, "no vehicle has this name");
  const CertifyOptions& c = o.certify;
  if (!(c.theta > 0.0 && c.theta < 1.0))
    ThrowParameterError("--theta", FormatValue(c.theta), "must lie inside (0, 1)");
  RequireNonNegative("--certify-from", c.from);
  if (!(c.bound_factor >= 1.0) || !std::isfinite(c.bound_factor)) {
    ThrowParameterError("--bound-factor", FormatValue(c.bound_factor), "must be finite and >= 1");
  }
  if (!(c.inner_factor > 1.0) || !std::isfinite(c.inner_factor)) {
    ThrowParameterError("--inner-factor", FormatValue(c.inner_factor), "must be finite and > 1");
  }
  if (c.max_boxes < 1)
    ThrowParameterError("--max-boxes", std::to_string(c.max_boxes), "must be >= 1");
  auto check = [](const InputBounds& b, const std::string& where) {
    for (const auto& [name, value] :
         {std::pair{"u_tilde", b.u_tilde}, {"v", b.v}, {"d_tilde", b.d_tilde}}) {
      if (!std::isnan(value)) RequireNonNegative(where + " " + name, value);
    }
  };
  check(c.all, "bound");
  for (const auto& [name, b] : c.per_vehicle) {
    if (FindVehicle(scenario, name) < 0)
      ThrowParameterError("--vehicle-bounds", name, "no vehicle has this name");
    check(b, "--vehicle-bounds " + name);
  }
}

int GeometryReport::ExitCode() const {
  const bool certified_failed = certified && certified->verdict == "failed";
  return (separation_violated() || certified_failed || acoustic.violations > 0 || diverged) ? 1 : 0;
}

Tracks MakeTracks(const Scenario& scenario, const SimulationResult& result,
                  const GeometryOptions& options) {
  Tracks tracks;
  tracks.t = result.time;
  for (const VehicleConfig& v : scenario.vehicles) {
    Track track;
    track.name = v.name;
    const auto f = options.footprints.find(v.name);
    track.footprint = f == options.footprints.end() ? options.footprint : f->second;
    const std::vector<Vector2<double>> p = Positions(result, v.name, Signal::kX, Signal::kY);
    const std::vector<double>& psi = result.Series(v.name, Signal::kPsi);
    track.poses.resize(p.size());
    for (std::size_t k = 0; k < p.size(); ++k) track.poses[k] = {p[k], psi[k]};
    tracks.vehicles.push_back(std::move(track));
  }
  return tracks;
}

GeometryReport AnalyseGeometry(const Scenario& scenario, const SimulationResult& result,
                               const GeometryOptions& options) {
  ValidateScenario(scenario);
  ValidateGeometryOptions(options, scenario);
  GeometryReport report;
  report.scenario = scenario.name;
  report.title = scenario.title.empty() ? scenario.name : scenario.title;
  report.diverged = result.diverged;
  for (const VehicleConfig& v : scenario.vehicles) report.names.push_back(v.name);
  report.tracks = MakeTracks(scenario, result, options);

  report.separation_options.search_radius = options.search_radius;
  report.separation_options.min_separation = options.min_separation;
  report.separation_options.keep_series = scenario.vehicles.size() <= 16;
  report.separation = CalcMissionSeparation(report.tracks, report.separation_options);

  const double radius = std::isnan(options.min_turn_radius) ? MissionMinTurnRadius(scenario)
                                                            : options.min_turn_radius;
  report.design = CheckFormationDesign(scenario, radius);

  report.weak_angle = options.weak_angle;
  for (std::size_t i = 0; i < scenario.vehicles.size(); ++i) {
    const VehicleConfig& v = scenario.vehicles[i];
    if (v.role != VehicleRole::kRanges) continue;
    RangeFollowerReport rf;
    rf.follower = static_cast<int>(i);
    rf.leader1 = FindVehicle(scenario, v.follower.follows[0]);
    rf.leader2 = FindVehicle(scenario, v.follower.follows[1]);
    const std::vector<Vector2<double>> p1 =
        Positions(result, v.follower.follows[0], Signal::kX, Signal::kY);
    const std::vector<Vector2<double>> p2 =
        Positions(result, v.follower.follows[1], Signal::kX, Signal::kY);
    const std::vector<Vector2<double>> p = Positions(result, v.name, Signal::kX, Signal::kY);
    rf.geometry = AnalyseRangeFollower(result.time, p1, p2, p, options.weak_angle);
    report.ranges.push_back(std::move(rf));
  }

  AcousticReport& acoustic = report.acoustic;
  acoustic.range = options.acoustic_range;
  acoustic.gcv = options.gcv.empty() ? DefaultGcv(scenario) : FindVehicle(scenario, options.gcv);
  if (acoustic.gcv >= 0) {
    const VehicleConfig& g = scenario.vehicles[static_cast<std::size_t>(acoustic.gcv)];
    const std::vector<Vector2<double>> pg = Positions(result, g.name, Signal::kX, Signal::kY);
    for (std::size_t i = 0; i < scenario.vehicles.size(); ++i) {
      const VehicleConfig& v = scenario.vehicles[i];
      if (static_cast<int>(i) == acoustic.gcv) continue;
      // Served: it relays for the vehicle, follows it (USBL fix, broadcasts), or is followed by it.
      const bool relays = !v.follower.relay.empty() && v.follower.relay == g.name;
      const bool follows = std::find(g.follower.follows.begin(), g.follower.follows.end(),
                                     v.name) != g.follower.follows.end();
      const bool followed = std::find(v.follower.follows.begin(), v.follower.follows.end(),
                                      g.name) != v.follower.follows.end();
      if (!(relays || (g.role != VehicleRole::kLeader && follows) ||
            (v.role != VehicleRole::kLeader && followed)))
        continue;
      acoustic.served.push_back(static_cast<int>(i));
      acoustic.reach.push_back(CheckAcousticReach(result.time, pg,
                                                  Positions(result, v.name, Signal::kX, Signal::kY),
                                                  options.acoustic_range));
      acoustic.violations += static_cast<long>(acoustic.reach.back().violations.size());
    }
  }
  if (options.certify.enabled)
    report.certified = CertifySeparation(scenario, result, report.tracks, options);
  return report;
}

}  // namespace shoal::geometry
