// `shoal tune` as a library call (checks/tune/scenario_tune.h).
#include "checks/tune/scenario_tune.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "checks/closed_loop/plan.h"
#include "checks/geometry/analysis.h"
#include "checks/parallel/mpi_shard.h"
#include "checks/worst_case/report.h"
#include "core/common/version.h"
#include "core/io/scenario_yaml.h"
#include "core/sim/simulation.h"
#include "proofs/closed_loop.h"
#include "proofs/observer_cert.h"
#include "proofs/prop42.h"
#include "proofs/sha256.h"

namespace shoal::tune {

namespace {

// Simulated performance of a vehicle in the measuring window: RMS and peak |e|, peak |r_d| and
// |u_d|.

Performance MeasureRun(const SimulationResult& r, const std::string& vehicle, double from) {
  const auto& e = r.Series(vehicle, Signal::kE);
  const auto& r_d = r.Series(vehicle, Signal::kRD);
  const auto& u_d = r.Series(vehicle, Signal::kUD);
  Performance out;
  double sum = 0.0;
  int count = 0;
  for (std::size_t k = 0; k < r.time.size(); ++k) {
    if (!checks::MeasuringWindow{.from = from}.Contains(r.time[k], r.duration)) continue;
    sum += e[k] * e[k];
    ++count;
    out.max_e = std::max(out.max_e, std::abs(e[k]));
    out.max_r_d = std::max(out.max_r_d, std::abs(r_d[k]));
    out.max_u_d = std::max(out.max_u_d, std::abs(u_d[k]));
  }
  out.rms_e = count > 0 ? std::sqrt(sum / count) : 0.0;
  return out;
}

// The largest |signal| of a vehicle in the measuring window.
double PeakAfter(const SimulationResult& r, const std::string& vehicle, Signal signal,
                 double from) {
  const auto& x = r.Series(vehicle, signal);
  double out = 0.0;
  for (std::size_t k = 0; k < r.time.size(); ++k) {
    if (checks::MeasuringWindow{.from = from}.Contains(r.time[k], r.duration))
      out = std::max(out, std::abs(x[k]));
  }
  return out;
}

// A grid stage of tune.json: the axes, every point, the chosen one.
nlohmann::json GridJson(const std::vector<GridAxis>& axes, const GridResult& grid) {
  nlohmann::json j;
  for (const GridAxis& a : axes)
    j["axes"].push_back({{"name", a.name}, {"range", {a.range.lo, a.range.hi}}});
  j["points"] = nlohmann::json::array();
  for (const GridPoint& p : grid.points) {
    nlohmann::json measured = nlohmann::json::object();
    for (const auto& [name, value] : p.measured)
      measured[name] = std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
    j["points"].push_back(
        {{"values", p.values},
         {"feasible", p.feasible},
         {"score", p.feasible ? nlohmann::json(p.score) : nlohmann::json(nullptr)},
         {"reason", p.reason},
         {"measured", measured}});
  }
  j["chosen"] =
      grid.found ? nlohmann::json(grid.points[grid.best].values) : nlohmann::json(nullptr);
  return j;
}

// Runs one grid stage: evaluates every point (an exception makes the point infeasible, with its
// message), prints the choice, and returns the grid.
GridResult RunStage(const std::string& title, const std::vector<GridAxis>& axes, int divisions,
                    int threads, const std::function<void(const std::string&)>& say,
                    const std::function<GridPoint(const std::vector<double>&)>& evaluate) {
  GridResult grid = SearchGrid(axes, divisions, threads, [&](const std::vector<double>& x) {
    try {
      return evaluate(x);
    } catch (const std::exception& e) {
      GridPoint p;
      p.reason = e.what();
      return p;
    }
  });
  std::ostringstream line;
  line << title << ": " << grid.points.size() << " points";
  if (grid.found) {
    line << ", chosen";
    for (std::size_t a = 0; a < axes.size(); ++a)
      line << " " << axes[a].name << " = " << grid.points[grid.best].values[a];
    line << " (score " << grid.points[grid.best].score << ")";
  } else {
    line << ", none feasible";
  }
  say(line.str());
  return grid;
}

// The gains of a box's centre: the tuned scenario's.
void SetCentreGains(const Candidate& b, VehicleConfig* v) {
  const double k = 0.5 * (b.k.lo + b.k.hi);
  v->outer.K << k, 0.0, 0.0, k;
  v->outer.n = 0.5 * (b.n.lo + b.n.hi);
  v->outer.delta = 0.5 * (b.delta.lo + b.delta.hi);
}

nlohmann::json ToJson(const Candidate& c) {
  return {{"k", {c.k.lo, c.k.hi}},
          {"n", {c.n.lo, c.n.hi}},
          {"delta", {c.delta.lo, c.delta.hi}},
          {"verdict", proofs::ToString(c.verdict)},
          {"bound_e", c.verdict == proofs::Verdict::kPassed ? nlohmann::json(c.bound_e)
                                                            : nlohmann::json(nullptr)},
          {"round", c.round},
          {"simulated",
           c.evaluated ? nlohmann::json{{"rms_e", c.performance.rms_e},
                                        {"max_e", c.performance.max_e},
                                        {"max_r_d", c.performance.max_r_d},
                                        {"max_u_d", c.performance.max_u_d},
                                        {"separation_margin",
                                         std::isfinite(c.performance.separation_margin)
                                             ? nlohmann::json(c.performance.separation_margin)
                                             : nlohmann::json(nullptr)},
                                        {"acoustic_violations", c.performance.acoustic_violations}}
                       : nlohmann::json(nullptr)},
          {"within_limits", c.within_limits},
          {"score", c.verdict == proofs::Verdict::kPassed ? nlohmann::json(c.score)
                                                          : nlohmann::json(nullptr)}};
}

Objective ParseObjective(const std::string& text) {
  for (Objective o :
       {Objective::kCertifiedBound, Objective::kTracking, Objective::kEffort, Objective::kMix}) {
    if (text == ToString(o)) return o;
  }
  ThrowParameterError("--objective", text, "must be bound, tracking, effort or mix");
}

}  // namespace

ScenarioTuneResult TuneScenario(const Scenario& given, const ScenarioTuneOptions& o,
                                const TuneProgress& progress, const std::atomic<bool>* stop,
                                const std::function<void(const std::string&)>& say) {
  ScenarioTuneResult out;
  const auto Say = [&](const std::string& line) {
    out.messages.push_back(line);
    if (say) say(line);
  };
  RequireNonNegative("--from", o.from);
  // Options that only a mode reads are refused outside it, rather than silently ignored.
  if (!o.weights.empty() && o.objective != "mix") {
    ThrowParameterError("--weights",
                        FormatValue(o.weights[0]) + "," + FormatValue(o.weights[1]) + "," +
                            FormatValue(o.weights[2]),
                        "only with --objective mix (the objective is " + o.objective + ")");
  }
  if (!o.k_u && !o.k_r) {
    for (const auto& [option, value] : {std::pair<const char*, double>{"--max-tau-u", o.max_tau_u},
                                        {"--max-tau-r", o.max_tau_r}}) {
      if (value != INFINITY) {
        ThrowParameterError(option, FormatValue(value),
                            "limits the inner-loop stage: give --k-u or --k-r with it");
      }
    }
  }
  // The one input-bound policy (checks/bounds/input_bounds.h): given bounds, else exogenous or
  // measured with the scenario's gains (and the stages' choices), assumed for every candidate
  // and checked for the chosen one.
  checks::InputBoundOptions policy;
  policy.window.from = o.from;
  policy.factor = o.bound_factor;
  policy.u_tilde.value = o.u_tilde;
  policy.v.value = o.v;
  policy.d_tilde.value = o.d_tilde;
  checks::ValidateInputBoundOptions(policy);
  // The stages score by what their grid points measure: given bounds play no part there.
  checks::InputBoundOptions scoring = policy;
  scoring.factor = 1.0;
  scoring.u_tilde.value = scoring.v.value = scoring.d_tilde.value = NAN;
  Scenario scenario = given;
  // The scenario as given: the tuned certificate binds it (shoal recheck --scenario).
  const std::string given_name = scenario.name;
  const std::string given_sha256 = proofs::Sha256Hex(io::EmitScenarioYaml(scenario));
  const int index = o.vehicle.empty() ? 0 : FindVehicle(scenario, o.vehicle);
  if (index < 0) ThrowParameterError("--vehicle", o.vehicle, "no vehicle has this name");
  VehicleConfig& vehicle = scenario.vehicles[static_cast<std::size_t>(index)];
  if (vehicle.controller == ControllerKind::kHeadingSurge) {
    ThrowParameterError("--vehicle", vehicle.name,
                        "uses the heading-surge law; tune certifies (4.11)");
  }
  const bool observer_stage = o.damping || o.w1 || o.w2;
  if (observer_stage && vehicle.role != VehicleRole::kRelativePosition) {
    ThrowParameterError("--observer-damping", vehicle.name,
                        "the observer stage needs a relative-position follower (its upper-segment "
                        "observer (5.20))");
  }
  TuneSpec spec;
  // The default box is built around the scenario's own gains (k0/2..2k0, n0/2..2n0,
  // 2delta0..delta0/2), and the +-0.5 % box around them is the first candidate, so the search
  // finds a box whenever their neighbourhood certifies within the limits (and says why not).
  const OuterLoopGains<double>& own_gains = vehicle.outer;
  const bool diagonal = own_gains.K(0, 1) == 0.0 && own_gains.K(1, 0) == 0.0 &&
                        own_gains.K(0, 0) == own_gains.K(1, 1);
  const double k0 = own_gains.K(0, 0), n0 = own_gains.n, delta0 = own_gains.delta;
  spec.k = o.k ? *o.k : diagonal ? Range{0.5 * k0, 2.0 * k0} : Range{0.2, 1.0};
  spec.n = o.n ? *o.n : Range{0.5 * n0, 2.0 * n0};
  spec.delta = o.delta ? *o.delta : Range{2.0 * delta0, 0.5 * delta0};
  spec.has_seed = diagonal;
  spec.seed_k = k0;
  spec.seed_n = n0;
  spec.seed_delta = delta0;
  spec.divisions = o.divisions;
  spec.refinements = o.refinements;
  spec.threads = o.threads;
  spec.theta = o.theta;
  spec.max_boxes = o.max_boxes;
  // The scenario's own gains: the reference of the simulated objectives.
  const SimulationResult base_run = Simulate(scenario);
  const Performance before = MeasureRun(base_run, vehicle.name, o.from);
  std::map<std::string, proofs::Provenance> bounds_provenance;
  // The stages before the certified search (SearchGrid), on the scenario's outer gains:
  // the inner-loop gains, chosen by the inner-loop error they leave (the u_tilde the certificate
  // assumes) within the torque limits; then a follower's observer poles, chosen by its estimate
  // error (the d_tilde) among those whose observer certificate (5.27) passes.
  nlohmann::json stages = nlohmann::json::object();
  const std::string name = vehicle.name;
  // A stage with no feasible point ends the command: tune.json holds the stages, nothing is chosen.
  auto no_feasible_point = [&](const std::string& message) {
    const nlohmann::json report = {{"stages", stages}, {"chosen", nullptr}};
    if (parallel::IsRoot()) out.json = report.dump(2) + "\n";
    Say("tune: " + message);
    out.code = 1;
    return out;
  };
  if (o.k_u || o.k_r) {
    std::vector<GridAxis> axes;
    if (o.k_u) axes.push_back({"k_u", *o.k_u});
    if (o.k_r) axes.push_back({"k_r", *o.k_r});
    for (const auto& [option, value] : {std::pair<const char*, double>{"--max-tau-u", o.max_tau_u},
                                        {"--max-tau-r", o.max_tau_r}}) {
      if (!(value > 0.0)) ThrowParameterError(option, FormatValue(value), "must be > 0");
    }
    const GridResult grid = RunStage(
        "inner-loop stage", axes, o.inner_divisions, o.threads, Say,
        [&](const std::vector<double>& x) {
          Scenario s = scenario;
          InnerLoopGains<double>& g = s.vehicles[static_cast<std::size_t>(index)].inner;
          for (std::size_t a = 0; a < axes.size(); ++a)
            (axes[a].name == "k_u" ? g.k_u : g.k_r) = x[a];
          const SimulationResult run = Simulate(s);
          const Performance p = MeasureRun(run, name, o.from);
          // The policy's measured u~ and v (checks/bounds/input_bounds.h), unscaled: the score.
          const checks::InputBounds b =
              checks::MeasureInputBounds(s, run, static_cast<std::size_t>(index), scoring);
          GridPoint point;
          const double tau_u = PeakAfter(run, name, Signal::kTauU, o.from);
          const double tau_r = PeakAfter(run, name, Signal::kTauR, o.from);
          point.measured = {{"u_tilde", b.u_tilde.value},
                            {"v", b.v.value},
                            {"rms_e", p.rms_e},
                            {"max_tau_u", tau_u},
                            {"max_tau_r", tau_r}};
          point.feasible =
              std::isfinite(b.u_tilde.value) && tau_u <= o.max_tau_u && tau_r <= o.max_tau_r;
          point.reason = point.feasible ? "" : "the simulated |tau_u| or |tau_r| exceeds its limit";
          point.score = b.u_tilde.value;
          return point;
        });
    stages["inner"] = GridJson(axes, grid);
    if (!grid.found)
      return no_feasible_point("no inner-loop gains of the grid are within the torque limits");
    for (std::size_t a = 0; a < axes.size(); ++a) {
      (axes[a].name == "k_u" ? vehicle.inner.k_u : vehicle.inner.k_r) =
          grid.points[grid.best].values[a];
    }
  }
  if (observer_stage) {
    std::vector<GridAxis> axes;
    const ObserverConfig& poles = vehicle.follower.observer;
    axes.push_back({"damping", o.damping.value_or(Range{poles.damping, poles.damping})});
    axes.push_back({"w1", o.w1.value_or(Range{poles.w1, poles.w1})});
    axes.push_back({"w2", o.w2.value_or(Range{poles.w2, poles.w2})});
    const GridResult grid = RunStage(
        "observer stage", axes, o.observer_divisions, o.threads, Say,
        [&](const std::vector<double>& x) {
          GridPoint point;
          const proofs::Certificate cert = proofs::CertifyObserver(
              proofs::MakeObserverCertInputs(ObserverKind::kUpperCurrent, x[0], x[1], x[2]));
          point.measured["observer_certificate_passed"] =
              cert.verdict() == proofs::Verdict::kPassed ? 1.0 : 0.0;
          if (cert.verdict() != proofs::Verdict::kPassed) {
            point.reason = "the observer certificate (5.24)-(5.27) does not pass";
            return point;
          }
          Scenario s = scenario;
          s.vehicles[static_cast<std::size_t>(index)].follower.observer = {x[0], x[1], x[2]};
          const SimulationResult run = Simulate(s);
          // The policy's measured d~ (checks/bounds/input_bounds.h), unscaled: the score.
          const double d_tilde =
              checks::MeasureInputBounds(s, run, static_cast<std::size_t>(index), scoring)
                  .d_tilde.value;
          const Performance p = MeasureRun(run, name, o.from);
          point.measured["d_tilde"] = d_tilde;
          point.measured["rms_e"] = p.rms_e;
          point.feasible = std::isfinite(d_tilde);
          point.score = d_tilde;
          return point;
        });
    stages["observer"] = GridJson(axes, grid);
    if (!grid.found)
      return no_feasible_point("no observer poles of the grid pass the observer certificate");
    const std::vector<double>& x = grid.points[grid.best].values;
    vehicle.follower.observer = {x[0], x[1], x[2]};
  }
  const bool staged = !stages.empty();
  const SimulationResult working_run = staged ? Simulate(scenario) : base_run;
  policy.run = "a simulation of " + scenario.name + " with its own gains" +
               (staged ? " and the stages' choices" : "") +
               " (assumed for every candidate, checked for the chosen one)";
  // Every candidate's delta: (4.12) weighs the yaw-rate error by delta. (A malformed range is
  // left to ValidateTuneSpec, which names it.)
  if (spec.delta.lo <= spec.delta.hi && spec.delta.hi < 0.0 && std::isfinite(spec.delta.lo)) {
    policy.delta_lo = spec.delta.lo;
    policy.delta_hi = spec.delta.hi;
  }
  const checks::InputBounds bounds =
      checks::MeasureInputBounds(scenario, working_run, static_cast<std::size_t>(index), policy);
  {
    proofs::Prop42Inputs applied;
    bounds.ApplyTo(&applied, &bounds_provenance);
    spec.u_tilde = applied.u_tilde;
    spec.v = applied.v;
    spec.d_tilde = applied.d_tilde;
    spec.w = applied.w;
  }
  spec.objective = ParseObjective(o.objective);
  if (o.method != "analytic" && o.method != "bnb")
    ThrowParameterError("--method", o.method, "must be analytic or bnb");
  spec.method =
      o.method == "bnb" ? proofs::Prop42Method::kBranchAndBound : proofs::Prop42Method::kAnalytic;
  if (!o.weights.empty()) spec.weights = {o.weights[0], o.weights[1], o.weights[2]};
  spec.max_r_d = o.max_r_d;
  spec.max_u_d = o.max_u_d;
  spec.safety_radius = o.safety_radius;
  spec.acoustic_reach = !std::isnan(o.acoustic_range);
  // The geometry constraints run shoal geometry's checks on each candidate's simulation: the
  // certified separation over [--from, end] (balls from the run's measured bounds) and the
  // acoustic reach.
  if (o.worst_case_iterations < 0) {
    ThrowParameterError("--worst-case-iterations", std::to_string(o.worst_case_iterations),
                        "must be >= 0 (0: off)");
  }
  const bool worst_case = o.worst_case_iterations > 0;
  if (worst_case) RequirePositive("--worst-case-bound", o.worst_case_bound);
  // The worst-case constraint's search (docs/worst-case.md): the error of the d estimate within
  // --worst-case-bound over the window `shoal worst-case` takes by default for this vehicle.
  const auto worst_case_config = [&](const Scenario& s) {
    checks::WorstCaseConfig c;
    const VehicleConfig& v = s.vehicles[static_cast<std::size_t>(index)];
    const bool follower = v.role == VehicleRole::kRelativePosition;
    c.vehicle = v.name;
    c.signal = PerturbationSchedule::Kind::kEstimateError;
    c.bound = o.worst_case_bound;
    c.start = follower ? 70.0 : 60.0;
    c.horizon = follower ? 30.0 : 60.0;
    c.intervals = follower ? 10 : 40;
    c.theta = o.theta;
    return c;
  };
  if (worst_case) checks::ValidateWorstCaseConfig(scenario, worst_case_config(scenario));
  if (!std::isnan(o.safety_radius) && !(o.safety_radius >= 0.0 && std::isfinite(o.safety_radius))) {
    ThrowParameterError("--safety-radius", FormatValue(o.safety_radius), "must be finite and >= 0");
  }
  if (!std::isnan(o.acoustic_range) &&
      !(o.acoustic_range > 0.0 && std::isfinite(o.acoustic_range))) {
    ThrowParameterError("--acoustic-range", FormatValue(o.acoustic_range),
                        "must be finite and > 0");
  }
  geometry::GeometryOptions geometry;
  const bool with_geometry = !std::isnan(spec.safety_radius) || spec.acoustic_reach;
  if (with_geometry) {
    if (!std::isnan(spec.safety_radius)) geometry.min_separation = spec.safety_radius;
    if (spec.acoustic_reach) geometry.acoustic_range = o.acoustic_range;
    geometry.certify.from = o.from;
    geometry::ValidateGeometryOptions(geometry, scenario);
  }
  // The scenario's own gains under the same bounds: the comparison, and the references of the
  // simulated objectives.
  proofs::Prop42Inputs own = proofs::Prop42InputsFromGains(vehicle.outer, spec.theta);
  own.u_tilde = spec.u_tilde;
  own.v = spec.v;
  own.d_tilde = spec.d_tilde;
  own.w = spec.w;
  own.max_boxes = spec.max_boxes;
  proofs::Certificate own_cert = proofs::CertifyProp42(own);
  own_cert.provenance = bounds_provenance;  // its standing: proved or conditional
  const std::optional<proofs::Prop42Conclusions> own_bound = proofs::Prop42ConclusionsOf(own_cert);
  spec.reference = before;
  if (own_bound) spec.reference_bound_e = own_bound->ultimate_bound_e.hi;
  // A box's centre simulated with the scenario (Simulate is pure: safe on the search's threads).
  spec.evaluate = [scenario, index, from = o.from, with_geometry, geometry](double k, double n,
                                                                            double delta) {
    Scenario s = scenario;
    OuterLoopGains<double>& g = s.vehicles[static_cast<std::size_t>(index)].outer;
    g.K << k, 0.0, 0.0, k;
    g.n = n;
    g.delta = delta;
    const SimulationResult run = Simulate(s);
    Performance p = MeasureRun(run, s.vehicles[static_cast<std::size_t>(index)].name, from);
    if (with_geometry) {
      const geometry::GeometryReport report = geometry::AnalyseGeometry(s, run, geometry);
      if (report.certified && report.certified->verdict == "passed")
        p.separation_margin = report.certified->proof.margin;
      p.acoustic_violations = report.acoustic.violations;
    }
    return p;
  };
  // --rate (issue 16, part 5): the chosen box's centre gains must also pass the sampled-data
  // certificate at the rate (proofs/sampled.md). The scenario's own gains are planned first, so a
  // vehicle the certificate does not cover is refused before the search.
  struct SampledTrial {
    Candidate box;
    std::optional<proofs::Certificate> certificate;
    std::string refused;  // the planner's reason when no certificate could be planned
  };
  std::vector<SampledTrial> sampled_trials;
  checks::ClosedLoopPlanOptions sampled_plan;
  const bool with_rate = !std::isnan(o.rate);
  if (with_rate) {
    if (!(o.rate > 0.0 && std::isfinite(o.rate)))
      ThrowParameterError("--rate", FormatValue(o.rate), "must be finite and > 0 (Hz)");
    if (o.rate_max_boxes < 1 || o.rate_max_boxes > 1000000000L) {
      ThrowParameterError("--rate-max-boxes", std::to_string(o.rate_max_boxes),
                          "must be in [1, 1e9]");
    }
    if (o.rate_tries < 1 || o.rate_tries > 100)
      ThrowParameterError("--rate-tries", std::to_string(o.rate_tries), "must be in [1, 100]");
    sampled_plan.period = 1.0 / o.rate;
    sampled_plan.max_boxes = o.rate_max_boxes;
    // Only what does not depend on the gains: a vehicle whose own gains have no stable loop is
    // one tuning may mend.
    try {
      checks::ValidateClosedLoopVehicle(scenario, static_cast<std::size_t>(index), sampled_plan);
    } catch (const ParameterError& e) {
      ThrowParameterError("--rate", FormatValue(o.rate),
                          "needs a vehicle the sampled certificate covers (proofs/sampled.md): " +
                              std::string(e.what()));
    }
    // The certificate is for (4.11) sampled at --rate; a scenario that samples it at another rate
    // would be tuned for a rate it does not run at.
    const double own_rate = vehicle.control_rate;
    if (own_rate > 0.0 && own_rate != o.rate) {
      ThrowParameterError("--rate", FormatValue(o.rate),
                          "must be the vehicle's own controller.rate (" + FormatValue(own_rate) +
                              " Hz) when it has one: the scenario runs (4.11) at that rate");
    }
    spec.accept_tries = o.rate_tries;
    spec.accept = [&scenario, index, &sampled_plan, &sampled_trials,
                   threads = spec.threads](const Candidate& box) {
      Scenario s = scenario;
      SetCentreGains(box, &s.vehicles[static_cast<std::size_t>(index)]);
      SampledTrial trial{box, std::nullopt, ""};
      // The planner refuses gains whose loop has no stable equilibrium or no positive definite V
      // (ParameterError, an answer about this box); anything else is the command's error.
      std::optional<proofs::ClosedLoopInputs> in;
      try {
        in = checks::PlanClosedLoop(s, static_cast<std::size_t>(index), sampled_plan);
      } catch (const ParameterError& e) {
        trial.refused = e.what();
      }
      if (in) {
        in->threads = threads;
        trial.certificate = proofs::CertifyClosedLoop(*in);
      }
      const bool passed =
          trial.certificate && trial.certificate->verdict() == proofs::Verdict::kPassed;
      sampled_trials.push_back(std::move(trial));
      return passed;
    };
  }
  ValidateTuneSpec(spec);

  // Under MPI (mpirun -np N) every rank runs the same search on its share of the candidates
  // (checks/parallel/mpi_shard.h); rank 0 alone prints and writes.
  const bool root = parallel::IsRoot();
  if (root && parallel::Size() > 1) {
    Say("tune: " + std::to_string(parallel::Size()) + " MPI ranks x " +
        std::to_string(spec.threads) + " thread(s)");
  }
  const TuneResult result = Tune(
      spec,
      [root, &progress](int done, int total, int round, double elapsed, double remaining) {
        if (root && progress) progress(done, total, round, elapsed, remaining);
      },
      stop);
  out.searched = true;
  // Ctrl-C during the search: the best box so far is chosen and checked as usual (a partial
  // search). Ctrl-C after it, during the checks of the chosen box: the report is partial and
  // nothing is chosen.
  const auto stopped = [stop] { return stop != nullptr && stop->load(); };
  const bool during_search = result.interrupted;
  bool after_search = !during_search && stopped();
  bool cross_check_failed = false;
  out.candidates = result.candidates.size();
  out.seconds = result.seconds;
  if (!root) return out;

  nlohmann::json report;
  report["bounds"] = {{"u_tilde", spec.u_tilde},
                      {"v", spec.v},
                      {"d_tilde", spec.d_tilde},
                      {"w", spec.w >= 0.0 ? nlohmann::json(spec.w) : nlohmann::json(nullptr)},
                      {"theta", spec.theta}};
  for (const auto& [key, p] : bounds_provenance) {
    report["bounds"]["provenance"][key] = {{"source", proofs::ToString(p.source)},
                                           {"detail", p.detail}};
  }
  report["objective"] = {
      {"name", std::string(ToString(spec.objective))},
      {"weights", {spec.weights.bound, spec.weights.tracking, spec.weights.effort}},
      {"reference_bound_e", spec.reference_bound_e}};
  auto finite_or_null = [](double x) {
    return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
  };
  report["limits"] = {{"max_r_d", finite_or_null(spec.max_r_d)},
                      {"max_u_d", finite_or_null(spec.max_u_d)},
                      {"safety_radius", finite_or_null(spec.safety_radius)},
                      {"acoustic_range", finite_or_null(o.acoustic_range)}};
  if (!stages.empty()) report["stages"] = stages;
  report["method"] = o.method;
  if (with_rate) {
    // Each box asked about, its sampled certificate's verdict and the first obligation it did not
    // pass (or why none could be planned).
    nlohmann::json tries = nlohmann::json::array();
    for (const SampledTrial& t : sampled_trials) {
      nlohmann::json entry = {{"box", ToJson(t.box)}};
      if (t.certificate) {
        entry["verdict"] = proofs::ToString(t.certificate->verdict());
        entry["standing"] = proofs::ToString(t.certificate->standing());
        entry["unmet"] = nlohmann::json::array();
        for (const proofs::Obligation& ob : t.certificate->obligations) {
          if (ob.verdict != proofs::Verdict::kPassed) {
            entry["unmet"].push_back({{"obligation", ob.name},
                                      {"verdict", proofs::ToString(ob.verdict)},
                                      {"margin_lo", ob.margin.lo},
                                      {"detail", ob.detail}});
          }
        }
      } else {
        entry["verdict"] = "not planned";
        entry["reason"] = t.refused;
      }
      tries.push_back(entry);
    }
    report["rate"] = {
        {"rate_hz", o.rate},          {"period_s", 1.0 / o.rate}, {"max_boxes", o.rate_max_boxes},
        {"most_tries", o.rate_tries}, {"tries", tries},           {"accepted", result.found}};
  }
  if (result.cross_checked) {
    const proofs::Certificate& x = result.cross_check;
    std::string detail;
    for (const proofs::Obligation& ob : x.obligations) {
      if (ob.name == "lyapunov_decrease_bnb") detail = ob.detail;
    }
    report["cross_check"] = {
        {"method", "bnb"},
        {"on", result.cross_check_at_centre ? "the box's centre (the box exceeded the budget)"
                                            : "the box"},
        {"verdict", proofs::ToString(x.verdict())},
        {"detail", detail}};
  }
  report["candidates"] = nlohmann::json::array();
  for (const Candidate& c : result.candidates) report["candidates"].push_back(ToJson(c));
  // No wall times in the files: they are identical for any thread and rank count (the time is
  // printed below).
  report["scenario_gains"] = {{"k11", vehicle.outer.K(0, 0)},
                              {"k22", vehicle.outer.K(1, 1)},
                              {"n", vehicle.outer.n},
                              {"delta", vehicle.outer.delta},
                              {"verdict", proofs::ToString(own_cert.verdict())},
                              {"standing", proofs::ToString(own_cert.standing())},
                              {"bound_e", own_bound ? nlohmann::json(own_bound->ultimate_bound_e.hi)
                                                    : nlohmann::json(nullptr)},
                              {"rms_e", before.rms_e},
                              {"max_e", before.max_e},
                              {"max_r_d", before.max_r_d},
                              {"max_u_d", before.max_u_d}};
  // What the command prints after the search, line by line into the messages at the end.
  std::ostringstream said;
  for (const SampledTrial& t : sampled_trials) {
    said << "rate " << o.rate << " Hz: box k in [" << t.box.k.lo << ", " << t.box.k.hi
         << "], n in [" << t.box.n.lo << ", " << t.box.n.hi << "], delta in [" << t.box.delta.lo
         << ", " << t.box.delta.hi << "]: ";
    if (!t.certificate) {
      said << "no sampled certificate could be planned: " << t.refused << "\n";
      continue;
    }
    // The first failed obligation, else the first inconclusive one, and how many did not pass.
    said << "sampled certificate " << proofs::ToString(t.certificate->verdict());
    const proofs::Obligation* first = nullptr;
    int unmet = 0;
    for (const proofs::Obligation& ob : t.certificate->obligations) {
      if (ob.verdict == proofs::Verdict::kPassed) continue;
      ++unmet;
      if (first == nullptr ||
          (ob.verdict == proofs::Verdict::kFailed && first->verdict != proofs::Verdict::kFailed)) {
        first = &ob;
      }
    }
    if (first != nullptr) {
      said << " (" << first->name << ": " << proofs::ToString(first->verdict)
           << (first->detail.empty() ? "" : ", " + first->detail) << "; " << unmet
           << " obligation(s) not passed)";
    }
    said << "\n";
  }
  said << "scenario gains: Prop. 4.2 " << proofs::DescribeVerdict(own_cert);
  if (own_bound) said << ", |e| <= " << own_bound->ultimate_bound_e.hi << " m";
  said << "; simulated RMS |e| " << before.rms_e << " m\n";
  int code = 0;
  if (result.seed_tried) {
    // The neighbourhood of the scenario's own gains: what it certified, or why not.
    const Candidate& s = result.seed;
    nlohmann::json unmet = nlohmann::json::array();
    for (const proofs::Obligation& ob : result.seed_certificate.obligations) {
      if (ob.verdict == proofs::Verdict::kPassed) continue;
      unmet.push_back({{"obligation", ob.name},
                       {"verdict", proofs::ToString(ob.verdict)},
                       {"margin_lo", ob.margin.lo},
                       {"detail", ob.detail}});
    }
    report["seed"] = {{"box", ToJson(s)}, {"unmet", unmet}, {"best_is_seed", result.best_is_seed}};
    if (result.best_is_seed && result.accept_trials.size() <= 1) {
      said << "tune: no certified box of the search beats the scenario's own gains: the choice is "
              "the +-"
           << 100.0 * spec.seed_fraction << " % box around them (or a refinement of it)\n";
    } else if (s.verdict == proofs::Verdict::kPassed && !result.found && !result.refused) {
      said << "tune: the +-" << 100.0 * spec.seed_fraction
           << " % box around the scenario's own gains certifies, "
           << "but its simulation misses the limits or the geometry constraints (see its entry in "
              "tune.json)\n";
    } else if (s.verdict != proofs::Verdict::kPassed) {
      said << "tune: the +-" << 100.0 * spec.seed_fraction
           << " % box around the scenario's own gains is " << proofs::ToString(s.verdict) << ":\n";
      for (const nlohmann::json& u : unmet) {
        said << "  " << u["obligation"].get<std::string>() << ": "
             << u["verdict"].get<std::string>() << ", margin >= " << u["margin_lo"].get<double>()
             << (u["detail"].get<std::string>().empty()
                     ? ""
                     : " (" + u["detail"].get<std::string>() + ")")
             << "\n";
      }
    }
  }
  if (!result.found && result.refused && !result.interrupted) {
    said << "tune: no certified box's centre gains passed the sampled certificate at " << o.rate
         << " Hz (" << sampled_trials.size() << " tried, in score order; tune.json's \"rate\" says "
         << "why each did not): "
         << (std::all_of(sampled_trials.begin(), sampled_trials.end(),
                         [](const SampledTrial& t) { return !t.certificate; })
                 ? "no box's gains could be planned (no stable equilibrium or no positive "
                   "definite V); widen --k, --n, --delta"
                 : "try a higher --rate, more --rate-tries or a larger --rate-max-boxes")
         << "\n";
    report["chosen"] = nullptr;
    code = 1;
  } else if (!result.found && result.refused) {
    said << "tune: interrupted before a certified box passed the sampled certificate at " << o.rate
         << " Hz: nothing is chosen\n";
    report["chosen"] = nullptr;
  } else if (!result.found) {
    said << "tune: no box of the search space is certified for these input bounds"
         << (std::isfinite(spec.max_r_d) || std::isfinite(spec.max_u_d) || with_geometry
                 ? " within the actuator limits and geometry constraints"
                 : "")
         << "\n";
    said << "tune: to find one, lower the input bounds (--u-tilde, --v, --d-tilde, or a smaller "
            "--bound-factor), "
            "or widen --k, --n, --delta towards gains whose certificate passes (shoal certify "
            "--set ...)\n";
    report["chosen"] = nullptr;
    code = 1;
  } else if (after_search) {
    said << "tune: interrupted after the search: the chosen box's checks did not run, nothing is "
            "chosen\n";
    report["chosen"] = nullptr;
  } else {
    const Candidate& b = result.best;
    SetCentreGains(b, &vehicle);
    const SimulationResult tuned_run = Simulate(scenario);
    const Performance after = MeasureRun(tuned_run, vehicle.name, o.from);
    // The bounds the certificate assumed (measured, given or by construction), against the
    // unscaled maxima along the tuned run: each must hold.
    checks::InputBoundOptions unscaled;
    unscaled.window = policy.window;
    unscaled.factor = 1.0;
    const checks::InputBounds tuned =
        checks::MeasureInputBounds(scenario, tuned_run, static_cast<std::size_t>(index), unscaled);
    const auto holds = [](const checks::InputBound& measured, const checks::InputBound& assumed) {
      return measured.value <= assumed.value;
    };
    const bool consistent = holds(tuned.u_tilde, bounds.u_tilde) && holds(tuned.v, bounds.v) &&
                            holds(tuned.d_tilde, bounds.d_tilde) &&
                            (!bounds.UsesW() || holds(tuned.w, bounds.w));
    report["chosen"] = {{"box", ToJson(b)},
                        {"k", vehicle.outer.K(0, 0)},
                        {"n", vehicle.outer.n},
                        {"delta", vehicle.outer.delta},
                        {"rms_e", after.rms_e},
                        {"max_e", after.max_e},
                        {"max_r_d", after.max_r_d},
                        {"max_u_d", after.max_u_d},
                        {"score", b.score},
                        {"measured_u_tilde", tuned.u_tilde.value},
                        {"measured_v", tuned.v.value},
                        {"measured_d_tilde", tuned.d_tilde.value},
                        {"measured_w", tuned.w.value},
                        {"bounds_hold_in_simulation", consistent}};
    said << "tuned: k = " << vehicle.outer.K(0, 0) << ", n = " << vehicle.outer.n
         << ", delta = " << vehicle.outer.delta << " (certified for the box k in [" << b.k.lo
         << ", " << b.k.hi << "], n in [" << b.n.lo << ", " << b.n.hi << "], delta in ["
         << b.delta.lo << ", " << b.delta.hi << "]"
         << (own_cert.standing() == proofs::Standing::kConditional
                 ? ", conditional on its input bounds"
                 : "")
         << "): |e| <= " << b.bound_e << " m; simulated RMS |e| " << after.rms_e
         << " m, peak |r_d| " << after.max_r_d << " rad/s\n";
    if (result.cross_checked) {
      const proofs::Verdict x = result.cross_check.verdict();
      if (x == proofs::Verdict::kPassed && !result.cross_check_at_centre) {
        said << "tune: the branch and bound on the core's code confirms the chosen box (the "
                "candidates were "
                "certified analytically); certificate.json carries its cover\n";
      } else if (x == proofs::Verdict::kPassed) {
        said << "tune: the branch and bound on the core's code confirms the chosen box's centre "
                "(the whole box "
                "exceeded its budget; certificate.json is the analytic certificate of the box)\n";
      } else {
        said << "tune: the branch-and-bound cross-check of the chosen box is "
             << proofs::ToString(x) << " (the analytic certificate is written"
             << (x == proofs::Verdict::kFailed ? "; the code and the algebra "
                                                 "of (4.11) disagree"
                                               : "")
             << ")\n";
        if (x == proofs::Verdict::kFailed) {
          said << "tune: certificate.json, tuned-scenario.yaml"
               << (with_rate ? " and sampled-certificate.json" : "") << " are not written\n";
          cross_check_failed = true;
          code = 1;
        }
      }
    }
    if (!consistent) {
      said << "tune: with the tuned gains a simulated input (u~ " << tuned.u_tilde.value << ", v "
           << tuned.v.value << ", d~ " << tuned.d_tilde.value << ", |w| " << tuned.w.value
           << ") exceeds the assumed bounds: the certificate's assumption does not hold in "
              "simulation\n";
      code = 1;
    }
    if (worst_case) {
      // The worst-case constraint, on the chosen gains: Ipopt's worst signal must stay under the
      // tuned certificate's bound, |e'(t)| <= max(|e'(T0)|, ultimate_bound_e_prime), which holds
      // only while the assumed input bounds do: a worst case past them (a larger estimate error
      // than --d-tilde) fails the constraint, exit 1. Beside it, the sandwich: the certificate
      // for the bounds measured along the worst trajectory; above 1 a certificate's claim would
      // be broken (a counterexample).
      // Repeatable, so tune.json stays the same bytes on any machine and thread count: the
      // iteration cap and a fixed screening decide, not a time budget.
      checks::WorstCaseRequest request;
      request.config = worst_case_config(scenario);
      request.search.budget_s = 1e6;
      request.search.max_iterations = o.worst_case_iterations;
      request.search.starts = 2;
      request.search.screening_samples = 16;
      request.compare_random = false;
      request.search.stop = stop;
      const checks::WorstCaseReport w = checks::RunWorstCase(scenario, request);
      const checks::SandwichResult& sw = w.sandwich;
      const double tuned_bound =
          proofs::Prop42ConclusionsOf(result.certificate).value().ultimate_bound_e_prime.hi;
      const double start_e = w.worst.e_prime_norm.empty() ? 0.0 : w.worst.e_prime_norm.front();
      const bool under = w.objective <= std::max(start_e, tuned_bound);
      report["worst_case"] = {
          {"signal", "estimate-error"},
          {"iterations_per_start", o.worst_case_iterations},
          {"tuned_bound_e_prime", tuned_bound},
          {"stays_under_tuned_bound", under},
          {"bound", o.worst_case_bound},
          {"window", {request.config.start, request.config.start + request.config.horizon}},
          {"worst_e_prime", w.objective},
          {"nominal_e_prime", w.nominal_objective},
          {"sandwich_available", sw.available},
          {"certified", sw.available ? nlohmann::json(sw.certified) : nlohmann::json(nullptr)},
          {"ratio", sw.available ? nlohmann::json(sw.ratio) : nlohmann::json(nullptr)},
          {"counterexample", sw.counterexample},
          {"reason", sw.reason}};
      said << "worst case (d-estimate error <= " << o.worst_case_bound
           << " m/s): |e'| = " << w.objective << (under ? " within" : " ABOVE")
           << " the tuned certificate's " << std::max(start_e, tuned_bound) << " m";
      if (sw.available) {
        said << "; sandwich: certified " << sw.certified << " m for its measured bounds (ratio "
             << sw.ratio << ")";
      } else {
        said << "; no certificate for the bounds measured along it: " << sw.reason;
      }
      said << "\n";
      if (!under) {
        said << "tune: the worst case leaves the tuned certificate's bound (its assumed input "
                "bounds do not cover "
                "a d-estimate error of "
             << o.worst_case_bound << " m/s)\n";
        code = 1;
      }
      if (sw.counterexample) {
        said << "tune: COUNTEREXAMPLE: the worst case breaks the certificate for its own measured "
                "bounds\n";
        code = 1;
      }
    }
    proofs::Certificate cert = result.certificate;
    for (const auto& [key, p] : bounds_provenance) cert.provenance[key] = p;
    cert.evidence = {
        {"scenario", given_name},
        {"scenario_sha256", given_sha256},
        {"vehicle", vehicle.name},
        {"measuring_window", policy.window.Describe()},
        {"bound_factor", FormatValue(policy.factor)},
        {"tuned",
         "a box of outer-loop gains chosen by shoal tune; the bounds were measured with the "
         "scenario's own gains"}};
    cert.tool_version = ToolVersion();
    cert.library_versions = proofs::IntervalLibraryVersion();
    out.certificate = cert;
    scenario.name += "-tuned";
    out.tuned_scenario = scenario;
    if (with_rate && !sampled_trials.empty() && sampled_trials.back().certificate) {
      // The accepted box's sampled certificate, bound to the tuned scenario.
      proofs::Certificate sampled = *sampled_trials.back().certificate;
      sampled.evidence = {
          {"scenario", scenario.name},
          {"scenario_sha256", proofs::Sha256Hex(io::EmitScenarioYaml(scenario))},
          {"vehicle", vehicle.name},
          {"rate_hz", FormatValue(o.rate)},
          {"tuned",
           "the sampled-data certificate of the tuned gains, (4.11) sampled and "
           "held at --rate " +
               FormatValue(o.rate) + " Hz or faster (inputs.period), by shoal tune"}};
      sampled.tool_version = ToolVersion();
      sampled.library_versions = proofs::IntervalLibraryVersion();
      out.sampled_certificate = sampled;
      if (!cross_check_failed) {
        said << "tune: the tuned gains' sampled certificate at " << o.rate << " Hz passed ("
             << proofs::ToString(sampled.standing()) << ")\n";
      }
    }
  }
  // Also during the worst-case constraint, whose search then ends early: its result is partial.
  if (!during_search && stopped()) after_search = true;
  if (after_search || cross_check_failed) {
    out.certificate.reset();
    out.tuned_scenario.reset();
    out.sampled_certificate.reset();
    if (after_search) report["chosen"] = nullptr;
  }
  const bool interrupted = during_search || after_search;
  out.found = result.found && !after_search && !cross_check_failed;
  out.interrupted = interrupted;
  report["interrupted"] = interrupted;
  if (during_search) {
    report["status"] =
        with_rate ? "interrupted (Ctrl-C): a partial search; every candidate listed was certified "
                    "completely, and nothing is chosen (--rate: no box's sampled certificate "
                    "passed before the interruption)"
                  : "interrupted (Ctrl-C): a partial search; every candidate listed was certified "
                    "completely, and the chosen box (if any) is the best of them";
  } else if (after_search) {
    report["status"] =
        "interrupted (Ctrl-C) after the search, during the checks of the chosen box: nothing is "
        "chosen";
  }
  out.json = report.dump(2) + "\n";
  if (interrupted) {
    said << "tune: interrupted after " << result.candidates.size()
         << " candidates: tune.json is a partial report (\"interrupted\": true)\n";
    code = 130;  // 128 + SIGINT, as a shell reports a process ended by Ctrl-C
  }
  out.code = code;
  std::string line;
  for (std::istringstream lines(said.str()); std::getline(lines, line);) Say(line);
  return out;
}

}  // namespace shoal::tune
