#include "checks/worst_case/report.h"

#include <cmath>
#include <filesystem>
#include <mutex>
#include <optional>

#include <nlohmann/json.hpp>

#include "checks/parallel/thread_pool.h"
#include "core/io/atomic_file.h"
#include "core/io/scenario_yaml.h"
#include "core/io/svg_plot.h"
#include "core/sim/simulation.h"
#include "core/io/json_number.h"
#include "proofs/certificate.h"

namespace shoal::checks {

namespace {

// The reported objective from a search value: the margin is searched as the peak of its negative.
double Reported(const WorstCaseConfig& c, double search_value) {
  return c.objective == WorstCaseObjective::kLyapunovMargin ? -search_value : search_value;
}

nlohmann::json SearchJson(const SearchResult& s, const WorstCaseConfig& c) {
  nlohmann::json j;
  j["method"] = s.method;
  j["objective"] = io::JsonNumber(Reported(c, s.objective));
  j["evaluations"] = s.evaluations;
  j["gradients"] = s.gradients;
  j["peak_time"] = c.start + s.peak_time;
  if (!s.starts.empty()) {
    j["starts"] = nlohmann::json::array();
    for (const StartResult& r : s.starts) {
      j["starts"].push_back({{"status", r.status},
                             {"iterations", r.iterations},
                             {"initial", io::JsonNumber(Reported(c, r.initial))},
                             {"vertex_steps", r.vertex_steps},
                             {"objective", io::JsonNumber(Reported(c, r.objective))}});
    }
  }
  if (s.screened > 0) {
    j["screening"] = {{"samples", s.screened},
                      {"best", io::JsonNumber(Reported(c, s.screened_best))}};
  }
  return j;
}

// The wall and CPU times of a search: timing.json, apart from worst.json so that worst.json is
// the same bytes run to run.
nlohmann::json SearchTiming(const SearchResult& s) {
  nlohmann::json j = {{"seconds", s.seconds}};
  if (!s.starts.empty()) {
    j["starts_seconds"] = nlohmann::json::array();
    for (const StartResult& r : s.starts) j["starts_seconds"].push_back(r.seconds);
  }
  if (s.screened > 0) j["screening_cpu_seconds"] = s.screening_seconds;
  if (s.evaluated_beside >= 0) j["evaluated_beside_ipopt"] = s.evaluated_beside;
  return j;
}

}  // namespace

WorstCaseReport RunWorstCase(const Scenario& scenario, const WorstCaseRequest& request) {
  // One search at a time in the process: Debian's Ipopt 3.11 with sequential MUMPS is not
  // thread-safe (the Python module's threads, tune's worst-case constraint).
  static std::mutex ipopt;
  const std::lock_guard<std::mutex> one(ipopt);
  const std::unique_ptr<WindowProblem> made = MakeWindowProblem(scenario, request.config);
  made->set_threads(parallel::ThreadCount(request.search.threads));
  const WindowProblem& problem = *made;
  WorstCaseReport report;
  report.vehicle = problem.vehicle().name;
  report.manoeuvre_vehicle =
      scenario.vehicles[static_cast<std::size_t>(problem.manoeuvre_index())].name;
  report.scenario = scenario.name;
  report.request = request;
  report.num_parameters = problem.num_parameters();
  report.vehicle_index = problem.vehicle_index();
  // The closed-loop sandwich's certificate is planned first: the planner refuses a loop it cannot
  // cover (no stable equilibrium, no positive definite V) before minutes of search.
  std::optional<proofs::ClosedLoopInputs> closed_loop;
  if (request.sandwich && request.config.certificate == CertificateInputs::kClosedLoop) {
    closed_loop = ClosedLoopSandwichInputs(problem, request.closed_loop_plan);
    closed_loop->threads = parallel::ThreadCount(request.search.threads);
  }
  SearchOptions search = request.search;
  search.form = problem.form();
  // The random search gets as many simulations as Ipopt ran (below), a count known only after
  // it, but its signals are drawn in order from their own stream: on two threads or more it
  // runs beside Ipopt at the lowest priority, on the core time Ipopt's sequential parts leave
  // idle, and is then cut or completed to the count (the same result as after Ipopt). Under a
  // time budget it gets Ipopt's wall time instead (at most random_samples), after it.
  const bool by_count = !(search.budget_s > 0.0);
  std::optional<RandomSearchBeside> beside;
  if (request.compare_random && by_count && parallel::ThreadCount(search.threads) >= 2)
    beside.emplace(problem, search.form, search.seed + 1, search.stop);
  report.ipopt = SearchWithIpopt(problem, search);
  report.nominal_objective = problem.ReportedObjective(
      EvaluateObjective(problem, search.form, Eigen::VectorXd::Zero(problem.num_parameters())));
  if (request.compare_random) {
    // As much work as the Ipopt search did: its time, or without a time budget (repeatable) as
    // many simulations as it ran: its objective evaluations, and per gradient ceil(P / 16)
    // forward passes (AutoDiff with 16 directions per pass, docs/worst-case.md).
    const long passes_per_gradient = (report.num_parameters + 15) / 16;
    const long samples = request.random_samples > 0 ? request.random_samples
                         : search.budget_s > 0.0
                             ? 0
                             : std::max(1L, static_cast<long>(report.ipopt.evaluations) +
                                                passes_per_gradient * report.ipopt.gradients);
    report.random = beside ? beside->Finish(samples, search.threads)
                           : RandomSearch(problem, search.form,
                                          search.budget_s > 0.0 ? report.ipopt.seconds : 0.0,
                                          search.seed + 1, samples, search.stop, search.threads);
    report.random_objective = problem.ReportedObjective(report.random.objective);
  }
  report.objective = problem.ReportedObjective(report.ipopt.objective);
  report.worst = problem.Trajectory(report.ipopt.worst);
  report.worst_signal = problem.SignalValues(report.ipopt.worst);
  if (request.config.manoeuvre.enabled())
    report.worst_manoeuvre = problem.ManoeuvreValues(report.ipopt.worst);
  report.replay = problem.ReplayScenario(report.ipopt.worst);
  report.replay_objective = problem.ObjectiveFromSimulation(Simulate(report.replay));
  if (closed_loop) {
    report.sandwich = CalcClosedLoopSandwich(problem, report.worst, report.objective, *closed_loop);
  } else if (request.sandwich) {
    report.sandwich = CalcSandwich(problem, report.worst, report.objective);
  }
  return report;
}

std::string FormatWorstCaseJson(const WorstCaseReport& r) {
  const WorstCaseConfig& c = r.request.config;
  nlohmann::json j;
  j["scenario"] = r.scenario;
  j["kind"] = "lower bound: the worst case found by a search (a proof gives the upper bound)";
  j["vehicle"] = r.vehicle;
  j["signal"] = {{"kind", std::string(ToString(c.signal))},
                 {"start", c.start},
                 {"horizon", c.horizon},
                 {"intervals", c.intervals},
                 {"interval", c.horizon / c.intervals},
                 {"bound", c.bound},
                 {"bound_kind", std::string(ToString(c.bound_kind))},
                 {"initial_box", c.initial_box}};
  if (c.manoeuvre.enabled()) {
    j["manoeuvre"] = {
        {"of", r.manoeuvre_vehicle},
        {"speed_bound", c.manoeuvre.speed},
        {"rate_bound", c.manoeuvre.rate},
        {"values",
         "[dV (m/s), dw (rad/s)] per interval: the virtual target's speed and course rate "
         "minus the mission's"}};
  }
  j["objective"] = {{"name", std::string(ToString(c.objective))},
                    {"value", io::JsonNumber(r.objective)},
                    {"nominal", io::JsonNumber(r.nominal_objective)},
                    {"unit", c.objective == WorstCaseObjective::kLyapunovMargin ? "m^2/s" : "m"}};
  j["parameters"] = r.num_parameters;
  j["ipopt"] = SearchJson(r.ipopt, c);
  if (r.request.compare_random) {
    j["random"] = SearchJson(r.random, c);
    const bool worse = c.objective == WorstCaseObjective::kLyapunovMargin
                           ? r.objective <= r.random_objective
                           : r.objective >= r.random_objective;
    j["ipopt_at_least_as_bad_as_random"] = worse;
  }
  nlohmann::json values = nlohmann::json::array();
  for (const Vector2<double>& v : r.worst_signal) values.push_back({v(0), v(1)});
  j["worst_signal"] = values;
  if (!r.worst_manoeuvre.empty()) {
    nlohmann::json m = nlohmann::json::array();
    for (const Vector2<double>& v : r.worst_manoeuvre) m.push_back({v(0), v(1)});
    j["worst_manoeuvre"] = m;
  }
  const Vector6<double> x0 = r.worst.x.front();
  j["worst_initial_state"] = {x0(0), x0(1), x0(2), x0(3), x0(4), x0(5)};
  j["replay"] = {{"scenario_file", "worst-scenario.yaml"},
                 {"command", "shoal simulate worst-scenario.yaml"},
                 {"objective", io::JsonNumber(r.replay_objective)},
                 {"difference", io::JsonNumber(std::abs(r.replay_objective - r.objective))}};
  if (r.request.sandwich) {
    const SandwichResult& s = r.sandwich;
    j["sandwich"] = {{"available", s.available},
                     {"reason", s.reason},
                     {"worst_found", io::JsonNumber(s.worst)},
                     {"certified_bound", io::JsonNumber(s.certified)},
                     {"ratio", io::JsonNumber(s.available ? s.ratio : NAN)},
                     {"counterexample", s.counterexample}};
    if (s.closed_loop) {
      // The whole loop's certificate: exogenous inputs only; the file beside worst.json.
      const SandwichResult::ClosedLoop& cl = *s.closed_loop;
      j["sandwich"]["certificate"] = {
          {"proposition", proofs::ToString(proofs::Proposition::kClosedLoop)},
          {"verdict", s.certificate_verdict},
          {"standing", cl.standing},
          {"file", cl.certificate_json.empty() ? nlohmann::json(nullptr)
                                               : nlohmann::json(kClosedLoopCertificateFile)},
          {"inputs", s.inputs},
          {"current", cl.current},
          {"d_tilde", cl.d_tilde},
          {"bound_e_prime", s.ultimate_bound},
          {"e_prime_at_start", s.e_prime_start},
          {"start_segment", cl.start_segment},
          {"start_level_ratio", cl.start_level},
          {"max_level_ratio", io::JsonNumber(s.available ? cl.max_level : NAN)},
          {"screen_only", cl.screen_only}};
    } else {
      j["sandwich"]["certificate"] = {
          {"proposition", proofs::ToString(proofs::Proposition::kProp42)},
          {"verdict", s.certificate_verdict},
          {"theta", s.theta},
          {"u_tilde", s.u_tilde_bound},
          {"v", s.v_bound},
          {"d_tilde", s.d_tilde_bound},
          {"w", io::JsonNumber(s.w_bound >= 0.0 ? s.w_bound : NAN)},
          {"inputs", s.inputs},
          {"observer_error", s.observer_error},
          {"ultimate_bound_e_prime", s.ultimate_bound},
          {"e_prime_at_start", s.e_prime_start}};
    }
  }
  nlohmann::json traj;
  for (std::size_t k = 0; k < r.worst.t.size(); k += 10) {
    traj["t"].push_back(r.worst.t[k]);
    traj["e_prime"].push_back(r.worst.e_prime_norm[k]);
    traj["lyapunov_margin"].push_back(io::JsonNumber(r.worst.lyapunov_margin[k]));
    traj["w"].push_back(r.worst.w[k].norm());
  }
  j["trajectory_every_10_steps"] = traj;
  return j.dump(2);
}

std::string FormatWorstCaseTimingJson(const WorstCaseReport& r) {
  nlohmann::json j;
  j["note"] =
      "wall and CPU times of the run that wrote worst.json (they differ run to run; worst.json "
      "does not)";
  j["budget_s"] = r.request.search.budget_s;
  j["ipopt"] = SearchTiming(r.ipopt);
  if (r.request.compare_random) j["random"] = SearchTiming(r.random);
  if (r.request.sandwich) j["sandwich_certificate_seconds"] = r.sandwich.certificate_seconds;
  return j.dump(2);
}

std::vector<std::string> WriteWorstCaseOutputs(const WorstCaseReport& r, const std::string& dir) {
  std::filesystem::create_directories(dir);
  std::vector<std::string> files;
  auto write = [&](const std::string& name, const std::string& text) {
    io::WriteFileAtomically(dir + "/" + name, text);
    files.push_back(dir + "/" + name);
  };
  write("worst.json", FormatWorstCaseJson(r) + "\n");
  write("timing.json", FormatWorstCaseTimingJson(r) + "\n");
  write("worst-scenario.yaml", io::EmitScenarioYaml(r.replay));
  if (r.sandwich.closed_loop && !r.sandwich.closed_loop->certificate_json.empty())
    write(kClosedLoopCertificateFile, r.sandwich.closed_loop->certificate_json + "\n");
  const WindowTrajectory& w = r.worst;
  io::Series dx{"x (North)", w.t, {}, "", false, false};
  io::Series dy{"y (East)", w.t, {}, "", false, false};
  io::Series dn{"|value|", w.t, {}, "#000000", true, false};
  for (const Vector2<double>& value : w.disturbance) {
    dx.y.push_back(value(0));
    dy.y.push_back(value(1));
    dn.y.push_back(value.norm());
  }
  io::Panel pd;
  pd.title = std::string("worst ") + std::string(ToString(r.request.config.signal)) + " signal";
  pd.x_label = "Time (s)";
  pd.y_label = "Signal (m/s)";
  pd.series = {dx, dy, dn};
  std::vector<io::Panel> panels;
  if (r.request.config.signal != PerturbationSchedule::Kind::kNone) panels.push_back(pd);
  if (!r.worst_manoeuvre.empty()) {
    io::Series dv{"dV (m/s)", w.t, {}, "", false, false};
    io::Series dw{"dw (rad/s)", w.t, {}, "", false, false};
    for (const Vector2<double>& value : w.manoeuvre) {
      dv.y.push_back(value(0));
      dw.y.push_back(value(1));
    }
    io::Panel pm;
    pm.title = "worst leader manoeuvre (speed and course-rate deviations)";
    pm.x_label = "Time (s)";
    pm.y_label = "Deviation (m/s, rad/s)";
    pm.series = {dv, dw};
    panels.push_back(pm);
  }
  io::FigureOptions disturbance_options;
  disturbance_options.columns = 1;
  io::WriteSvgFigure(dir + "/worst-disturbance.svg", panels, disturbance_options);
  files.push_back(dir + "/worst-disturbance.svg");
  io::Panel pe;
  pe.title = "|e'| (4.6) under the worst signal";
  pe.x_label = "Time (s)";
  pe.y_label = "|e'| (m)";
  pe.series = {io::Series{"|e'|", w.t, w.e_prime_norm, "", false, false}};
  if (r.sandwich.available) {
    pe.series.push_back(io::Series{
        r.sandwich.closed_loop ? "certified bound (closed loop)" : "certified bound (Prop. 4.2)",
        {w.t.front(), w.t.back()},
        {r.sandwich.certified, r.sandwich.certified},
        "#d55e00",
        true,
        false});
  }
  io::Panel pw;
  pw.title = "|w| (4.12) and the Lyapunov margin";
  pw.x_label = "Time (s)";
  pw.y_label = "|w| (m/s), margin";
  io::Series wn{"|w| (m/s)", w.t, {}, "", false, false};
  for (const Vector2<double>& value : w.w) wn.y.push_back(value.norm());
  pw.series = {wn};
  if (!w.lyapunov_margin.empty() && std::isfinite(w.lyapunov_margin.front())) {
    pw.series.push_back(io::Series{"margin (m^2/s)", w.t, w.lyapunov_margin, "", false, false});
  }
  io::FigureOptions options;
  options.columns = 1;
  io::WriteSvgFigure(dir + "/worst-response.svg", {pe, pw}, options);
  files.push_back(dir + "/worst-response.svg");
  return files;
}

}  // namespace shoal::checks
