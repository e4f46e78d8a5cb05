// `shoal._shoal`, the compiled part of `import shoal` (pybind11): the commands (simulate,
// certify, recheck, worst_case, geometry, tune, montecarlo) returning what their files hold,
// and the laws, the strategy-3 target, the observers and the relative-position KF as small
// callables. Arrays come back as numpy arrays. Long work runs with the GIL released on a worker
// thread while the calling thread watches for Ctrl-C (RunInterruptible).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "checks/certify/certify.h"
#include "checks/geometry/analysis.h"
#include "checks/montecarlo/montecarlo.h"
#include "checks/parallel/thread_pool.h"
#include "checks/tune/scenario_tune.h"
#include "checks/worst_case/report.h"
#include "core/common/validate.h"
#include "core/common/version.h"
#include "core/control/inner_loop.h"
#include "core/control/outer_loop.h"
#include "core/estimation/kalman.h"
#include "core/estimation/observer.h"
#include "core/guidance/formation_path.h"
#include "core/io/scenario_yaml.h"
#include "core/model/vehicle_model.h"
#include "core/sim/simulation.h"
#include "proofs/certificate.h"
#include "proofs/prop42.h"
#include "proofs/recheck.h"

namespace py = pybind11;

namespace {

// A seed as the commands take it: in [0, 2^53], the range of a scenario file's realism.seed.
void RequireSeed(std::uint64_t seed) {
  if (seed > (1ULL << 53))
    shoal::ThrowParameterError("seed", std::to_string(seed), "must be an integer in [0, 2^53]");
}

using shoal::Vector2;
using shoal::Vector3;

// Ctrl-C in Python: the interpreter's SIGINT handler only sets a flag, which PyErr_CheckSignals
// turns into KeyboardInterrupt on the main thread. So the work runs on a worker thread while
// this thread, the GIL released, waits for it and every 50 ms takes the GIL to check. On Ctrl-C
// it sets `stop` (work that can end early, the tune and worst-case searches and the Monte Carlo,
// ends at its next candidate, iteration or run) and waits for the worker; the caller then
// raises. The work's exceptions are rethrown here, with the GIL held.
template <typename F>
auto RunInterruptible(F work, std::atomic<bool>* stop, bool* interrupted) -> decltype(work()) {
  using Result = decltype(work());
  std::optional<Result> result;
  std::exception_ptr error;
  std::mutex mutex;
  std::condition_variable finished;
  bool done = false;
  *interrupted = false;
  std::thread worker([&] {
    try {
      result.emplace(work());
    } catch (...) {
      error = std::current_exception();
    }
    const std::lock_guard<std::mutex> lock(mutex);
    done = true;
    finished.notify_one();
  });
  for (;;) {
    {
      const py::gil_scoped_release released;
      std::unique_lock<std::mutex> lock(mutex);
      if (finished.wait_for(lock, std::chrono::milliseconds(50), [&] { return done; })) break;
    }
    if (!*interrupted && PyErr_CheckSignals() != 0) {
      PyErr_Clear();  // raised again by the caller once the work has stopped
      *interrupted = true;
      stop->store(true);
    }
  }
  worker.join();
  if (error) std::rethrow_exception(error);
  return std::move(*result);
}

// Thrown by a progress callback to end work that has no stop flag of its own (the Monte Carlo:
// a failed run ends it, after the runs in flight).
struct StopRequested : std::exception {
  [[nodiscard]] const char* what() const noexcept override { return "interrupted"; }
};

[[noreturn]] void RaiseKeyboardInterrupt() {
  PyErr_SetString(PyExc_KeyboardInterrupt,
                  "interrupted (Ctrl-C): the work stopped early and its result is discarded");
  throw py::error_already_set();
}

// NaN for None: the C++ requests mark "not given" with NaN.
double OrNaN(const std::optional<double>& x) { return x ? *x : NAN; }

std::optional<shoal::tune::Range> OrRange(const std::optional<std::pair<double, double>>& x) {
  if (!x) return std::nullopt;
  return shoal::tune::Range{x->first, x->second};
}

py::array_t<double> ToArray(const std::vector<double>& v) {
  py::array_t<double> out(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), out.mutable_data());
  return out;
}

// A scenario from Python: a built-in id or name or a YAML file path (a str without a newline), a
// YAML document (a str with one), or a dict of the scenario's fields (as JSON, which YAML reads).
shoal::Scenario LoadFromPython(const py::object& scenario,
                               const std::vector<std::string>& overrides) {
  if (py::isinstance<py::dict>(scenario)) {
    std::string text;
    try {
      text = py::module_::import("json")
                 .attr("dumps")(scenario, py::arg("allow_nan") = false)
                 .cast<std::string>();
    } catch (const py::error_already_set& error) {
      throw shoal::ParameterError(
          std::string("scenario: the dict cannot be read as a scenario file (") + error.what() +
          "): NaN and infinity are not allowed values");
    }
    return shoal::io::ParseScenarioYaml(text, "<dict>", overrides);
  }
  if (!py::isinstance<py::str>(scenario)) {
    throw shoal::ParameterError(
        "scenario: must be a built-in id or name, a YAML file, YAML text or a dict");
  }
  const std::string text = scenario.cast<std::string>();
  if (text.find('\n') != std::string::npos)
    return shoal::io::ParseScenarioYaml(text, "<yaml>", overrides);
  return shoal::io::LoadScenario(text, overrides);
}

py::dict Simulate(const py::object& key, const std::vector<std::string>& overrides) {
  const shoal::Scenario scenario = LoadFromPython(key, overrides);
  std::atomic<bool> stop{false};
  bool interrupted = false;
  // Other Python threads run meanwhile. A run cannot stop early: Ctrl-C raises after it.
  const shoal::SimulationResult r =
      RunInterruptible([&] { return shoal::Simulate(scenario); }, &stop, &interrupted);
  if (interrupted) RaiseKeyboardInterrupt();
  py::dict columns;
  for (std::size_t i = 0; i < r.column_names.size(); ++i)
    columns[py::str(r.column_names[i])] = ToArray(r.columns[i]);
  py::list vehicles;
  for (const shoal::VehicleSummary& v : r.vehicles) {
    py::list segments;
    for (const shoal::SegmentSummary& s : v.segments) {
      py::dict d;
      d["segment"] = s.segment;
      d["kind"] = s.kind;
      d["t_start"] = s.t_start;
      d["t_end"] = s.t_end;
      d["max_e"] = s.max_e;
      d["rms_e"] = s.rms_e;
      d["final_e"] = s.final_e;
      segments.append(d);
    }
    py::dict vd;
    vd["name"] = v.name;
    const shoal::VehicleConfig& config =
        scenario.vehicles[static_cast<std::size_t>(shoal::FindVehicle(scenario, v.name))];
    vd["role"] = std::string(shoal::ToString(config.role));
    vd["follows"] = config.follower.follows;  // the topology (shoal.plot draws it)
    vd["segments"] = segments;
    vehicles.append(vd);
  }
  py::dict out;
  out["scenario"] = scenario.name;
  out["t"] = ToArray(r.time);
  out["columns"] = columns;
  out["vehicles"] = vehicles;
  out["diverged"] = r.diverged;
  return out;
}

py::dict Describe(const shoal::proofs::Certificate& c) {
  py::dict conclusions;
  for (const auto& [name, b] : c.conclusions)
    conclusions[py::str(name)] = py::make_tuple(b.lo, b.hi);
  py::list obligations;
  for (const shoal::proofs::Obligation& o : c.obligations) {
    py::dict d;
    d["name"] = o.name;
    d["verdict"] = shoal::proofs::ToString(o.verdict);
    d["margin"] = py::make_tuple(o.margin.lo, o.margin.hi);
    d["detail"] = o.detail;
    obligations.append(d);
  }
  py::dict out;
  out["proposition"] = shoal::proofs::ToString(c.proposition);
  out["verdict"] = shoal::proofs::ToString(c.verdict());
  out["standing"] = shoal::proofs::ToString(c.standing());
  out["described"] = shoal::proofs::DescribeVerdict(c);
  out["conclusions"] = conclusions;
  out["obligations"] = obligations;
  out["scope"] = c.scope;
  out["json"] = shoal::proofs::FormatCertificateJson(c);
  return out;
}

// Prop. 4.2 for a point gain set. Every input bound is marked "assumed" (given by the caller), so
// a passed certificate says "conditional".
py::dict CertifyProp42(double k11, double k12, double k22, double n, double delta, double theta,
                       double u_tilde, double v, double d_tilde, int max_boxes,
                       const std::string& method) {
  shoal::proofs::Prop42Inputs in;
  in.k11 = {k11, k11};
  in.k12 = {k12, k12};
  in.k22 = {k22, k22};
  in.n = {n, n};
  in.delta = {delta, delta};
  in.theta = {theta, theta};
  in.u_tilde = u_tilde;
  in.v = v;
  in.d_tilde = d_tilde;
  in.max_boxes = max_boxes;
  if (method != "bnb" && method != "analytic")
    throw shoal::ParameterError("method = " + method + ": must be bnb or analytic");
  if (method == "analytic") in.method = shoal::proofs::Prop42Method::kAnalytic;
  shoal::proofs::Certificate c = shoal::proofs::CertifyProp42(in);
  for (const char* key : {"bound.u_tilde", "bound.v", "bound.d_tilde"}) {
    c.provenance[key] = {shoal::proofs::Source::kAssumed, "given to shoal.certify_prop42"};
  }
  return Describe(c);
}

// JSON text (what the CLI writes) as Python objects.
py::object FromJson(const std::string& text) {
  return py::module_::import("json").attr("loads")(text);
}

// `shoal worst-case` as a call: the Ipopt search of the estimate-error signal of one vehicle over
// a window, its replay and the sandwich against the Prop. 4.2 certificate; returns worst.json's
// content. The work is counted (no time limit), so the result repeats.
py::object WorstCase(const py::object& scenario, const std::vector<std::string>& overrides,
                     const std::string& vehicle, double bound, double start, double horizon,
                     int intervals, int starts, int max_iterations, long screen_samples,
                     int vertex_steps, std::uint64_t seed, bool random, long random_samples,
                     int threads, const std::string& certificate) {
  const shoal::Scenario s = LoadFromPython(scenario, overrides);
  shoal::checks::WorstCaseRequest request;
  request.config.certificate = shoal::checks::ParseCertificateInputs(certificate, "certificate");
  request.config.vehicle = vehicle;
  request.config.bound = bound;
  request.config.start = start;
  request.config.horizon = horizon;
  request.config.intervals = intervals;
  request.search.budget_s = 0.0;
  request.search.starts = starts;
  request.search.max_iterations = max_iterations;
  request.search.screening_samples = screen_samples;
  request.search.vertex_steps = vertex_steps;
  RequireSeed(seed);
  request.search.seed = seed;
  request.compare_random = random;
  if (random_samples < 0) {
    throw shoal::ParameterError("random_samples = " + std::to_string(random_samples) +
                                ": must be >= 1 (0: as many simulations as the Ipopt search ran)");
  }
  request.random_samples = random_samples;
  if (threads < 0)
    throw shoal::ParameterError("threads = " + std::to_string(threads) +
                                ": must be >= 1 (0: the hardware's)");
  request.search.threads = threads;
  shoal::checks::ValidateWorstCaseConfig(s, request.config);
  std::atomic<bool> stop{false};
  request.search.stop = &stop;
  bool interrupted = false;
  const std::string json = RunInterruptible(
      // RunWorstCase runs one Ipopt search at a time (Ipopt 3.11 with sequential MUMPS is not
      // thread-safe); other Python threads wait for it.
      [&] { return shoal::checks::FormatWorstCaseJson(shoal::checks::RunWorstCase(s, request)); },
      &stop, &interrupted);
  if (interrupted) RaiseKeyboardInterrupt();
  return FromJson(json);
}

// `shoal geometry` as a call: separation, formation design, certified separation, ranges and
// acoustic reach of a run; returns geometry.json's content.
py::object Geometry(const py::object& scenario, const std::vector<std::string>& overrides,
                    double min_separation, bool certify) {
  const shoal::Scenario s = LoadFromPython(scenario, overrides);
  if (!(min_separation >= 0.0 && std::isfinite(min_separation))) {
    throw shoal::ParameterError("min_separation = " + shoal::FormatValue(min_separation) +
                                ": must be finite and >= 0 (m; 0: no safety radius)");
  }
  shoal::geometry::GeometryOptions options;
  if (min_separation > 0.0) options.min_separation = min_separation;
  options.certify.enabled = certify;
  shoal::geometry::ValidateGeometryOptions(options, s);
  std::atomic<bool> stop{false};
  bool interrupted = false;
  const std::string json = RunInterruptible(
      [&] {
        return shoal::geometry::FormatGeometryJson(
            shoal::geometry::AnalyseGeometry(s, shoal::Simulate(s), options));
      },
      &stop, &interrupted);
  if (interrupted) RaiseKeyboardInterrupt();
  return FromJson(json);
}

std::pair<bool, std::vector<std::string>> Recheck(const std::string& json) {
  const shoal::proofs::Certificate stored = shoal::proofs::ParseCertificateJson(json, "<python>");
  const shoal::proofs::RecheckResult r = shoal::proofs::RecheckCertificate(stored, "<python>");
  return {r.ok, r.mismatches};
}

// shoal.Interrupted (a KeyboardInterrupt): raised by tune on Ctrl-C with the partial result.
py::handle g_interrupted;

// `shoal certify` as a call (checks/certify/certify.h): the certificate file's content, or with
// all=True a dict of them keyed as the CLI names the files (<vehicle>-<prop>). What the command
// prints beside a certificate comes as a UserWarning.
py::object Certify(const py::object& scenario, const std::string& prop, const std::string& vehicle,
                   bool all, const std::vector<std::string>& overrides, double theta, double from,
                   double bound_factor, const std::optional<double>& u_tilde,
                   const std::optional<double>& v, const std::optional<double>& d_tilde,
                   const std::optional<double>& d_hat, const std::optional<double>& d_hat_lateral,
                   const std::optional<double>& d_hat_dot, const std::optional<double>& level,
                   const std::optional<double>& level_outer, const std::optional<double>& pd_ddot,
                   long max_boxes, const std::string& method) {
  const shoal::Scenario s = LoadFromPython(scenario, overrides);
  shoal::checks::CertifyRequest request;
  request.prop = shoal::proofs::ParseProposition(prop, "--prop");
  request.vehicle = vehicle;
  request.all = all;
  request.theta = theta;
  request.from = from;
  request.bound_factor = bound_factor;
  request.u_tilde = OrNaN(u_tilde);
  request.v = OrNaN(v);
  request.d_tilde = OrNaN(d_tilde);
  request.d_hat = OrNaN(d_hat);
  request.d_hat_lateral = OrNaN(d_hat_lateral);
  request.d_hat_dot = OrNaN(d_hat_dot);
  request.level = OrNaN(level);
  request.level_outer = OrNaN(level_outer);
  request.pd_ddot = OrNaN(pd_ddot);
  request.max_boxes = max_boxes;
  request.method = method;
  shoal::checks::ValidateCertifyRequest(s, request);
  std::atomic<bool> stop{false};
  bool interrupted = false;
  // A certificate's search cannot stop early: Ctrl-C raises after it.
  const std::vector<shoal::checks::CertifiedVehicle> certified = RunInterruptible(
      [&] { return shoal::checks::CertifyScenario(s, request); }, &stop, &interrupted);
  if (interrupted) RaiseKeyboardInterrupt();
  py::dict files;
  for (const shoal::checks::CertifiedVehicle& c : certified) {
    for (const std::string& note : c.notes) {
      if (PyErr_WarnEx(PyExc_UserWarning, note.c_str(), 1) != 0) throw py::error_already_set();
    }
    files[py::str(c.vehicle + "-" + shoal::proofs::ToString(c.prop))] =
        FromJson(shoal::proofs::FormatCertificateJson(c.certificate));
  }
  if (all) return files;
  return files.begin()->second.cast<py::object>();
}

// `shoal tune` as a call (checks/tune/scenario_tune.h): tune.json's content, the chosen box's
// certificate (certificate.json) and the tuned scenario (tuned-scenario.yaml's text), or None
// for each when nothing was chosen; the messages the command prints; its exit code. Ctrl-C
// stops the search at a candidate boundary and raises shoal.Interrupted with this dict (a
// partial report) as its `partial`.
py::dict Tune(const py::object& scenario, const std::vector<std::string>& overrides,
              const std::string& vehicle, const std::optional<std::pair<double, double>>& k,
              const std::optional<std::pair<double, double>>& n,
              const std::optional<std::pair<double, double>>& delta, int divisions, int refinements,
              int threads, int max_boxes, double theta, double from,
              const std::optional<double>& u_tilde, const std::optional<double>& v,
              const std::optional<double>& d_tilde, double bound_factor,
              const std::string& objective, const std::vector<double>& weights, double max_r_d,
              double max_u_d, const std::optional<double>& safety_radius,
              const std::optional<double>& acoustic_range,
              const std::optional<std::pair<double, double>>& k_u,
              const std::optional<std::pair<double, double>>& k_r,
              const std::optional<std::pair<double, double>>& damping,
              const std::optional<std::pair<double, double>>& w1,
              const std::optional<std::pair<double, double>>& w2, int inner_divisions,
              int observer_divisions, double max_tau_u, double max_tau_r, int worst_case_iterations,
              double worst_case_bound, const std::string& method, const std::optional<double>& rate,
              long rate_max_boxes, int rate_tries) {
  const shoal::Scenario s = LoadFromPython(scenario, overrides);
  shoal::tune::ScenarioTuneOptions o;
  o.vehicle = vehicle;
  o.k = OrRange(k);
  o.n = OrRange(n);
  o.delta = OrRange(delta);
  o.divisions = divisions;
  o.refinements = refinements;
  if (threads < 0)
    throw shoal::ParameterError("threads = " + std::to_string(threads) +
                                ": must be >= 1 (0: the hardware's)");
  o.threads = std::min(shoal::parallel::ThreadCount(threads), 256);
  o.max_boxes = max_boxes;
  o.theta = theta;
  o.from = from;
  o.u_tilde = OrNaN(u_tilde);
  o.v = OrNaN(v);
  o.d_tilde = OrNaN(d_tilde);
  o.bound_factor = bound_factor;
  o.objective = objective;
  o.weights = weights;
  o.max_r_d = max_r_d;
  o.max_u_d = max_u_d;
  o.safety_radius = OrNaN(safety_radius);
  o.acoustic_range = OrNaN(acoustic_range);
  o.k_u = OrRange(k_u);
  o.k_r = OrRange(k_r);
  o.damping = OrRange(damping);
  o.w1 = OrRange(w1);
  o.w2 = OrRange(w2);
  o.inner_divisions = inner_divisions;
  o.observer_divisions = observer_divisions;
  o.max_tau_u = max_tau_u;
  o.max_tau_r = max_tau_r;
  o.worst_case_iterations = worst_case_iterations;
  o.worst_case_bound = worst_case_bound;
  o.method = method;
  if (rate && !std::isfinite(*rate))
    throw shoal::ParameterError("--rate = " + shoal::FormatValue(*rate) +
                                ": must be finite and > 0 (Hz)");
  o.rate = OrNaN(rate);
  o.rate_max_boxes = rate_max_boxes;
  o.rate_tries = rate_tries;
  std::atomic<bool> stop{false};
  bool interrupted = false;
  const shoal::tune::ScenarioTuneResult r = RunInterruptible(
      [&] { return shoal::tune::TuneScenario(s, o, {}, &stop); }, &stop, &interrupted);
  py::dict out;
  out["tune"] = FromJson(r.json);
  out["certificate"] =
      r.certificate ? FromJson(shoal::proofs::FormatCertificateJson(*r.certificate)) : py::none();
  out["tuned_scenario"] = r.tuned_scenario
                              ? py::object(py::str(shoal::io::EmitScenarioYaml(*r.tuned_scenario)))
                              : py::none();
  out["sampled_certificate"] =
      r.sampled_certificate ? FromJson(shoal::proofs::FormatCertificateJson(*r.sampled_certificate))
                            : py::none();
  out["messages"] = r.messages;
  out["code"] = r.code;
  out["interrupted"] = r.interrupted;
  if (interrupted) {
    py::object error =
        g_interrupted(std::string("tune: interrupted after ") + std::to_string(r.candidates) +
                      " candidates: the partial report is this exception's `partial`");
    error.attr("partial") = out;
    PyErr_SetObject(g_interrupted.ptr(), error.ptr());
    throw py::error_already_set();
  }
  return out;
}

// `shoal montecarlo` as a call: montecarlo.json's content. Ctrl-C ends it after the runs in
// flight (KeyboardInterrupt).
py::object MonteCarlo(const py::object& scenario, const std::vector<std::string>& overrides,
                      int runs, std::uint64_t seed, double transient, double confidence,
                      int threads, const std::optional<double>& loss,
                      const std::optional<double>& outliers) {
  const shoal::Scenario s = LoadFromPython(scenario, overrides);
  shoal::montecarlo::MonteCarloOptions options;
  options.runs = runs;
  RequireSeed(seed);
  options.base_seed = seed;
  options.transient = transient;
  options.confidence = confidence;
  options.threads = threads;
  options.loss = loss;
  options.outliers = outliers;
  shoal::montecarlo::ValidateOptions(options);
  std::atomic<bool> stop{false};
  bool interrupted = false;
  try {
    const std::string json = RunInterruptible(
        [&] {
          return shoal::montecarlo::FormatJson(
              shoal::montecarlo::RunMonteCarlo(s, options, [&stop](int, int) {
                if (stop.load()) throw StopRequested();
              }));
        },
        &stop, &interrupted);
    if (interrupted) RaiseKeyboardInterrupt();
    return FromJson(json);
  } catch (const StopRequested&) {
    RaiseKeyboardInterrupt();
  }
}

// Eigen vectors from Python pairs.
Vector2<double> V2(const std::pair<double, double>& p) { return {p.first, p.second}; }

py::tuple T2(const Vector2<double>& v) { return py::make_tuple(v(0), v(1)); }

py::dict Counters(const shoal::FilterCounters& c) {
  py::dict out;
  out["fused"] = c.fused;
  out["rejected_outlier"] = c.rejected_outlier;
  out["too_old"] = c.too_old;
  out["from_future"] = c.from_future;
  out["not_finite"] = c.not_finite;
  out["not_applicable"] = c.not_applicable;
  out["predict_skipped"] = c.predict_skipped;
  return out;
}

shoal::ObserverKind ParseObserverKind(const std::string& kind) {
  if (kind == "upper") return shoal::ObserverKind::kUpperCurrent;
  if (kind == "lower") return shoal::ObserverKind::kLowerDisturbance;
  throw shoal::ParameterError("kind = " + kind + ": must be upper (5.20) or lower (5.43)");
}

// A vehicle model from Python: a registered name, or a dict as a scenario file's model map
// (core/io/scenario_yaml.cc's ReadModel): `type` picks the model, its own keys override its
// defaults; another key, a value that is not a number (bool and str included) and a map that
// would mix the default's coefficients into another model (MixesDefaultModel) are refused,
// naming the field.
shoal::VehicleModel<double> ModelFromPython(const py::object& model) {
  if (py::isinstance<py::str>(model))
    return shoal::MakeVehicleModel(model.cast<std::string>(), "model");
  if (!py::isinstance<py::dict>(model)) {
    shoal::ThrowParameterError(
        "model", std::string(py::str(model)),
        "must be a model name (" + shoal::VehicleModelNames() + ") or a dict of its coefficients");
  }
  const py::dict fields = model.cast<py::dict>();
  const std::string type =
      fields.contains("type") ? py::str(fields["type"]).cast<std::string>() : "medusa";
  shoal::VehicleModel<double> out = shoal::MakeVehicleModel(type, "model.type");
  std::string allowed = "type";
  out.Visit([&](auto& p) {
    p.ForEachField(p, [&](const char* name, double&) { allowed += std::string(", ") + name; });
  });
  const auto number = [](const std::string& field, const py::handle& value) {
    if (!py::isinstance<py::bool_>(value) && !py::isinstance<py::str>(value) &&
        !py::isinstance<py::bytes>(value)) {
      try {
        return py::float_(py::reinterpret_borrow<py::object>(value)).cast<double>();
      } catch (const py::error_already_set&) {}
    }
    shoal::ThrowParameterError(field, std::string(py::str(value)), "must be a number");
  };
  for (const auto& item : fields) {
    const std::string key = py::str(item.first).cast<std::string>();
    if (key == "type") continue;
    bool known = false;
    out.Visit([&](auto& p) {
      p.ForEachField(p, [&](const char* name, double& value) {
        if (key != name) return;
        known = true;
        value = number("model." + key, item.second);
      });
    });
    if (!known) {
      shoal::ThrowParameterError("model." + key, std::string(py::str(item.second)),
                                 "unknown key; allowed here: " + allowed);
    }
  }
  if (shoal::MixesDefaultModel(out, [&fields](std::string_view key) {
        return fields.contains(py::str(std::string(key)));
      })) {
    shoal::ThrowParameterError(
        "model.type", std::string(out.name()),
        "the dict holds the MEDUSA's coefficients and none of " + std::string(out.name()) +
            "'s own, so they would mix the two models: give only the coefficients that differ "
            "from " +
            std::string(out.name()) + "'s (shoal.vehicle_models())");
  }
  shoal::ValidateModel(out);  // names the field: "model.m = -1: must be finite and > 0"
  return out;
}

}  // namespace

PYBIND11_MODULE(_shoal, m) {
  m.doc() =
      "shoal: leader-follower formation control of marine vehicles (Abreu, IST 2014), with proofs "
      "and checks";
  m.attr("__version__") = shoal::Version();

  py::register_exception<shoal::ParameterError>(m, "ParameterError", PyExc_ValueError);
  // A KeyboardInterrupt with the partial result of the interrupted work as `partial`.
  g_interrupted = PyErr_NewExceptionWithDoc(
      "shoal.Interrupted", "Ctrl-C stopped the work early; `partial` holds what it had finished.",
      PyExc_KeyboardInterrupt, nullptr);
  m.attr("Interrupted") = py::handle(g_interrupted);

  m.def("simulate", &Simulate, py::arg("scenario") = "S1",
        py::arg("overrides") = std::vector<std::string>{},
        "Simulates a built-in scenario (S1..S6), a YAML file, YAML text (a str with a newline) or "
        "a dict "
        "of the scenario's fields, with overrides in the --set syntax "
        "('vehicles[0].controller.n=3'). Returns a dict: t and every column as numpy arrays, the "
        "per-segment summary per vehicle, and whether the run diverged.");
  m.def("certify_prop42", &CertifyProp42, py::arg("k11") = 0.5, py::arg("k12") = 0.0,
        py::arg("k22") = 0.5, py::arg("n") = 5.0, py::arg("delta") = -0.02, py::arg("theta") = 0.5,
        py::arg("u_tilde") = 0.0, py::arg("v") = 0.0, py::arg("d_tilde") = 0.0,
        py::arg("max_boxes") = 400000, py::arg("method") = "bnb",
        "Prop. 4.2 (ISS of the outer loop (4.11)) for K = [[k11, k12], [k12, k22]], n, delta, with "
        "the "
        "bounds on u~, v and d~ (assumed). Returns the verdict, the standing, the conclusions, the "
        "obligations and the certificate's JSON.");
  m.def("worst_case", &WorstCase, py::arg("scenario") = "S1",
        py::arg("overrides") = std::vector<std::string>{}, py::arg("vehicle") = "",
        py::arg("bound") = 0.02, py::arg("start") = 60.0, py::arg("horizon") = 60.0,
        py::arg("intervals") = 40, py::arg("starts") = 4, py::arg("max_iterations") = 200,
        py::arg("screen_samples") = 256, py::arg("vertex_steps") = 2, py::arg("seed") = 1,
        py::arg("random") = true, py::arg("random_samples") = 0, py::arg("threads") = 0,
        py::arg("certificate") = "measured",
        "The worst error of a vehicle's d estimate (|d_tilde| <= bound per interval) over [start, "
        "start + horizon], "
        "searched with Ipopt as `shoal worst-case` does (work counted, so it repeats); returns "
        "worst.json's content "
        "(objective, signal, replay, sandwich against the Prop. 4.2 certificate). random_samples: "
        "the random "
        "search's signals (0: as many simulations as Ipopt ran); threads (0: the hardware's) do "
        "not change the "
        "result. certificate: the sandwich's, measured or nominal (Prop. 4.2 on measured bounds) "
        "or closed-loop (a leader's whole loop for the bound, nothing measured; tens of seconds "
        "more, and Ctrl-C waits for it).");
  m.def("geometry", &Geometry, py::arg("scenario") = "S3",
        py::arg("overrides") = std::vector<std::string>{}, py::arg("min_separation") = 0.0,
        py::arg("certify") = true,
        "The geometry of a run as `shoal geometry` computes it (closest approaches between "
        "footprints, formation "
        "design, certified separation, range-only conditioning, acoustic reach); returns "
        "geometry.json's content. "
        "min_separation > 0 sets the safety radius.");
  m.def("certify", &Certify, py::arg("scenario") = "S1", py::arg("prop") = "4.2",
        py::arg("vehicle") = "", py::arg("all") = false,
        py::arg("overrides") = std::vector<std::string>{}, py::arg("theta") = 0.5,
        py::arg("from_") = 60.0, py::arg("bound_factor") = shoal::checks::kDefaultBoundFactor,
        py::arg("u_tilde") = py::none(), py::arg("v") = py::none(), py::arg("d_tilde") = py::none(),
        py::arg("d_hat") = py::none(), py::arg("d_hat_lateral") = py::none(),
        py::arg("d_hat_dot") = py::none(), py::arg("level") = py::none(),
        py::arg("level_outer") = py::none(), py::arg("pd_ddot") = py::none(),
        py::arg("max_boxes") = 0, py::arg("method") = "bnb",
        "`shoal certify` as a call: Prop. 4.2 (outer-loop ISS), 4.6 (closed loop) or 5.27 (a "
        "follower's observer) "
        "for a vehicle of the scenario, with the input bounds of the one policy (measured from a "
        "run where not "
        "given: the certificate is then conditional). Returns the certificate file's content (a "
        "dict); with "
        "all=True a dict of them keyed '<vehicle>-<prop>'. The options are the CLI's (from_ is "
        "--from).");
  m.def("tune", &Tune, py::arg("scenario") = "S1",
        py::arg("overrides") = std::vector<std::string>{}, py::arg("vehicle") = "",
        py::arg("k") = py::none(), py::arg("n") = py::none(), py::arg("delta") = py::none(),
        py::arg("divisions") = 3, py::arg("refinements") = 3, py::arg("threads") = 0,
        py::arg("max_boxes") = 20000, py::arg("theta") = 0.5, py::arg("from_") = 60.0,
        py::arg("u_tilde") = py::none(), py::arg("v") = py::none(), py::arg("d_tilde") = py::none(),
        py::arg("bound_factor") = shoal::checks::kDefaultBoundFactor,
        py::arg("objective") = "bound", py::arg("weights") = std::vector<double>{},
        py::arg("max_r_d") = INFINITY, py::arg("max_u_d") = INFINITY,
        py::arg("safety_radius") = py::none(), py::arg("acoustic_range") = py::none(),
        py::arg("k_u") = py::none(), py::arg("k_r") = py::none(), py::arg("damping") = py::none(),
        py::arg("w1") = py::none(), py::arg("w2") = py::none(), py::arg("inner_divisions") = 3,
        py::arg("observer_divisions") = 3, py::arg("max_tau_u") = INFINITY,
        py::arg("max_tau_r") = INFINITY, py::arg("worst_case_iterations") = 0,
        py::arg("worst_case_bound") = 0.02, py::arg("method") = "analytic",
        py::arg("rate") = py::none(), py::arg("rate_max_boxes") = 400000, py::arg("rate_tries") = 3,
        "`shoal tune` as a call: certified outer-loop gains (Prop. 4.2 over boxes) around the "
        "scenario's own, "
        "ranges as (lo, hi) tuples; rate (Hz) also requires the sampled-data certificate of the "
        "chosen gains (--rate). Returns {'tune': tune.json's content, 'certificate': "
        "certificate.json's or "
        "None, 'tuned_scenario': the tuned YAML text or None, 'sampled_certificate': "
        "sampled-certificate.json's or None, 'messages': what the CLI prints, "
        "'code': its exit "
        "code, 'interrupted'}. Ctrl-C raises shoal.Interrupted with that dict (partial) as "
        ".partial.");
  m.def("montecarlo", &MonteCarlo, py::arg("scenario") = "S4",
        py::arg("overrides") = std::vector<std::string>{}, py::arg("runs") = 50,
        py::arg("seed") = 1, py::arg("transient") = 120.0, py::arg("confidence") = 0.95,
        py::arg("threads") = 1, py::arg("loss") = py::none(), py::arg("outliers") = py::none(),
        "`shoal montecarlo` as a call: seeded runs of a scenario with the Ch. 6 realism; returns "
        "montecarlo.json's "
        "content (the seeds, every run's metrics, the statistics). The same bytes for any thread "
        "count.");
  m.def("recheck", &Recheck, py::arg("json"),
        "Rechecks a certificate's JSON text: (ok, mismatches), every obligation recomputed from "
        "the stored inputs.");

  py::class_<shoal::OuterLoopController<double>>(m, "OuterLoop", "The outer-loop law (4.11).")
      .def(py::init([](double k11, double k12, double k22, double n, double delta) {
             shoal::OuterLoopGains<double> g;
             g.K << k11, k12, k12, k22;
             g.n = n;
             g.delta = delta;
             return shoal::OuterLoopController<double>(g);
           }),
           py::arg("k11") = 0.5, py::arg("k12") = 0.0, py::arg("k22") = 0.5, py::arg("n") = 5.0,
           py::arg("delta") = -0.02)
      .def(
          "control",
          [](const shoal::OuterLoopController<double>& c, std::pair<double, double> p, double psi,
             std::pair<double, double> pd, std::pair<double, double> d_hat) {
            const shoal::OuterLoopCommand<double> cmd = c.CalcControl(
                Vector2<double>(p.first, p.second), psi, Vector2<double>(pd.first, pd.second),
                Vector2<double>(d_hat.first, d_hat.second));
            return py::make_tuple(cmd.u_d, cmd.r_d);
          },
          py::arg("p"), py::arg("psi"), py::arg("pd"), py::arg("d_hat"),
          "(u_d, r_d) of (4.11) for the position p and heading psi (NED, rad), the target pd and "
          "d_hat = pd_dot - Vc.");

  py::class_<shoal::InnerLoopController<double>>(
      m, "InnerLoop",
      "The inner-loop law (4.22) on a registered vehicle model (default the MEDUSA, Table 3.2).")
      .def(py::init([](double k_u, double k_r, const py::object& model) {
             return shoal::InnerLoopController<double>(ModelFromPython(model),
                                                       shoal::InnerLoopGains<double>{k_u, k_r});
           }),
           py::arg("k_u") = 10.0, py::arg("k_r") = 10.0, py::arg("model") = "medusa",
           "model: a registered model's name (shoal.vehicle_models()) with its published "
           "coefficients, or a dict as a scenario file's model map: {'type': 'cybership2', "
           "'m': 23.8, ...}, the type's defaults for the keys not given.")
      .def_property_readonly(
          "model",
          [](const shoal::InnerLoopController<double>& c) { return std::string(c.model().name()); },
          "The model's registered name.")
      .def(
          "control",
          [](const shoal::InnerLoopController<double>& c, std::tuple<double, double, double> nu,
             double u_d, double r_d) {
            const Vector2<double> tau = c.CalcControl(
                Vector3<double>(std::get<0>(nu), std::get<1>(nu), std::get<2>(nu)), u_d, r_d);
            return py::make_tuple(tau(0), tau(1));
          },
          py::arg("nu"), py::arg("u_d"), py::arg("r_d"),
          "(tau_u, tau_r) of (4.22) for nu = (u, v, r) and the references.");

  m.def(
      "vehicle_models",
      []() {
        py::dict out;
        std::string names = shoal::VehicleModelNames();  // "medusa, cybership2"
        for (std::size_t at = 0; at <= names.size();) {
          const std::size_t end = std::min(names.find(", ", at), names.size());
          shoal::VehicleModel<double> model =
              shoal::MakeVehicleModel(names.substr(at, end - at), "model");
          py::dict entry;
          py::dict coefficients;
          entry["description"] = std::string(model.description());
          model.Visit([&](auto& p) {
            p.ForEachField(p, [&](const char* name, double& value) { coefficients[name] = value; });
          });
          entry["coefficients"] = coefficients;
          out[py::str(std::string(model.name()))] = entry;
          at = end + 2;
        }
        return out;
      },
      "The registered vehicle models: {name: {'description': ..., 'coefficients': {key: value}}}, "
      "the keys and defaults of a scenario file's model map and of InnerLoop(model=...).");

  m.def(
      "strategy3_target",
      [](double V_L, double chi_L, double w_L, std::pair<double, double> usbl_B, double psi,
         double dx, double dy) {
        const shoal::Strategy3Options options;
        shoal::ValidateStrategy3(dx, dy, options);
        const shoal::FormationTarget<double> t = shoal::CalcStrategy3Target(
            shoal::LeaderBroadcast<double>{V_L, chi_L, w_L}, V2(usbl_B), psi, dx, dy, options);
        py::dict out;
        out["offset_I"] = T2(t.offset_I);
        out["e"] = T2(t.e);
        out["pd_dot_I"] = T2(t.pd_dot_I);
        out["chi_target"] = t.chi_target;
        return out;
      },
      py::arg("V_L"), py::arg("chi_L"), py::arg("w_L"), py::arg("usbl_B"), py::arg("psi"),
      py::arg("dx"), py::arg("dy"),
      "The strategy-3 target (5.4)-(5.14) of a follower at (dx, dy) behind the leader's arc, from "
      "the leader's "
      "broadcast (speed V_L, course chi_L, course rate w_L) and the USBL's usbl_B = R(psi)^T (pL - "
      "p): a dict of "
      "offset_I = pd - pL, the error e (5.11) in {B}, pd_dot_I (5.14) and the target's course.");

  py::class_<shoal::DiscreteObserver>(
      m, "Observer",
      "The observer (5.20) (kind 'upper': e = p - pL and Vc) or (5.43) ('lower': "
      "e = p - pd and d), poles placed at two damped pairs (damping, w1, w2) and "
      "discretised exactly at `step` s (zero-order hold).")
      .def(py::init([](const std::string& kind, double damping, double w1, double w2, double step) {
             const shoal::ObserverKind k = ParseObserverKind(kind);
             return shoal::DiscreteObserver(
                 shoal::PlaceObserverPoles(k, shoal::MakeDampedPoles(damping, w1, w2)), step);
           }),
           py::arg("kind") = "upper", py::arg("damping") = 0.7, py::arg("w1") = 0.7,
           py::arg("w2") = 1.4, py::arg("step") = 0.1)
      .def(
          "reset", [](shoal::DiscreteObserver& o, const Eigen::Vector4d& x0) { o.Reset(x0); },
          py::arg("x_hat0"), "Sets x_hat = [e_hat, w_hat] (4 numbers).")
      .def(
          "step",
          [](shoal::DiscreteObserver& o, std::pair<double, double> z, std::pair<double, double> y) {
            o.Step(V2(z), V2(y));
          },
          py::arg("z"), py::arg("y"),
          "One step: z = R(psi)[u, 0] - pL_dot (upper) or R(psi)[u, 0] (lower), y the measured e, "
          "in {I}. A "
          "non-finite z or y skips the correction (counted in skipped_updates).")
      .def_property_readonly(
          "state", [](const shoal::DiscreteObserver& o) { return Eigen::Vector4d(o.state()); })
      .def_property_readonly(
          "estimate", [](const shoal::DiscreteObserver& o) { return T2(o.estimate()); },
          "w_hat: Vc_hat (upper) or d_hat (lower), in {I} (m/s).")
      .def_property_readonly("skipped_updates", &shoal::DiscreteObserver::skipped_updates)
      .def_property_readonly(
          "Ko", [](const shoal::DiscreteObserver& o) { return shoal::ObserverGain(o.Ko()); });

  py::class_<shoal::RelativeKf>(
      m, "RelativeKf",
      "The follower's KF of relative position and current (6.22)-(6.26): x = [e, c] in "
      "{I}; sign +1 (upper segment, c = Vc) or -1 (lower, c = d). Delayed fixes are "
      "fused at their time of validity.")
      .def(py::init([](int sign, double q_e, double q_c, bool gate, double gate_probability) {
             shoal::RelativeKfConfig c;
             c.sign = sign;
             c.q_e = q_e;
             c.q_c = q_c;
             c.gate.enabled = gate;
             c.gate.probability = gate_probability;
             return shoal::RelativeKf(c);
           }),
           py::arg("sign") = 1, py::arg("q_e") = 1e-2, py::arg("q_c") = 1e-5,
           py::arg("gate") = true, py::arg("gate_probability") = 0.9973)
      .def("reset", &shoal::RelativeKf::Reset, py::arg("t0"), py::arg("x0"), py::arg("P0"))
      .def(
          "predict",
          [](shoal::RelativeKf& f, double t, std::pair<double, double> z, double dt) {
            return f.Predict(t, V2(z), dt);
          },
          py::arg("t"), py::arg("z"), py::arg("dt"),
          "Prediction (6.24) from t to t + dt with z held; False if refused.")
      .def(
          "update_position",
          [](shoal::RelativeKf& f, double t_valid, std::pair<double, double> y,
             const Eigen::Matrix2d& R) {
            return std::string(shoal::ToString(f.UpdatePosition(t_valid, V2(y), R)));
          },
          py::arg("t_valid"), py::arg("y"), py::arg("R"),
          "A position fix of e valid at t_valid; returns 'fused', 'rejected_outlier', 'too_old', "
          "...")
      .def(
          "update_velocity",
          [](shoal::RelativeKf& f, std::pair<double, double> y, const Eigen::Matrix2d& R,
             bool gated) {
            return std::string(shoal::ToString(f.UpdateVelocity(V2(y), R, gated)));
          },
          py::arg("y"), py::arg("R"), py::arg("gated") = true,
          "The DVL's measurement of Vc (6.26), fused now.")
      .def_property_readonly("e", [](const shoal::RelativeKf& f) { return T2(f.e()); })
      .def_property_readonly("c", [](const shoal::RelativeKf& f) { return T2(f.c()); })
      .def_property_readonly("state",
                             [](const shoal::RelativeKf& f) { return Eigen::Vector4d(f.state()); })
      .def_property_readonly(
          "covariance", [](const shoal::RelativeKf& f) { return Eigen::Matrix4d(f.covariance()); })
      .def_property_readonly("time", &shoal::RelativeKf::time)
      .def_property_readonly("counters",
                             [](const shoal::RelativeKf& f) { return Counters(f.counters()); });

  py::class_<shoal::LeaderEkf>(
      m, "LeaderEkf",
      "The EKF on the leader (6.16)-(6.19): x = [V_L, chi_L, w_L, x, y] from GPS fixes "
      "(what the leader broadcasts).")
      .def(py::init(
               [](double q_V, double q_chi, double q_w, double q_xy, double gps_sigma, bool gate) {
                 shoal::LeaderEkfConfig c;
                 c.q_V = q_V;
                 c.q_chi = q_chi;
                 c.q_w = q_w;
                 c.q_xy = q_xy;
                 c.gps_sigma = gps_sigma;
                 c.gate.enabled = gate;
                 return shoal::LeaderEkf(c);
               }),
           py::arg("q_V") = 1e-4, py::arg("q_chi") = 1e-6, py::arg("q_w") = 1e-6,
           py::arg("q_xy") = 1e-2, py::arg("gps_sigma") = 0.5, py::arg("gate") = true)
      .def("reset", &shoal::LeaderEkf::Reset, py::arg("x0"), py::arg("P0"))
      .def("predict", &shoal::LeaderEkf::Predict, py::arg("dt"),
           "Forward-Euler prediction (6.19); False if refused.")
      .def(
          "update_gps",
          [](shoal::LeaderEkf& f, std::pair<double, double> xy) {
            return std::string(shoal::ToString(f.UpdateGps(V2(xy))));
          },
          py::arg("xy"),
          "A GPS fix (6.17) of (North, East) in m; returns 'fused', 'rejected_outlier', ...")
      .def_property_readonly("state",
                             [](const shoal::LeaderEkf& f) { return shoal::Vector5d(f.state()); })
      .def_property_readonly(
          "covariance", [](const shoal::LeaderEkf& f) { return shoal::Matrix5d(f.covariance()); })
      .def_property_readonly("counters",
                             [](const shoal::LeaderEkf& f) { return Counters(f.counters()); });

  py::class_<shoal::PathParameterKf>(
      m, "PathParameterKf",
      "The follower's KF of the leader's broadcast (6.20)-(6.21): x = [V_L, chi_L, "
      "w_L]; delayed broadcasts are fused at their time of validity.")
      .def(py::init([](double q_V, double q_chi, double q_w, double sigma_V, double sigma_chi,
                       double sigma_w, bool gate) {
             shoal::PathParameterKfConfig c;
             c.q_V = q_V;
             c.q_chi = q_chi;
             c.q_w = q_w;
             c.sigma_V = sigma_V;
             c.sigma_chi = sigma_chi;
             c.sigma_w = sigma_w;
             c.gate.enabled = gate;
             return shoal::PathParameterKf(c);
           }),
           py::arg("q_V") = 1e-5, py::arg("q_chi") = 1e-5, py::arg("q_w") = 1e-6,
           py::arg("sigma_V") = 0.02, py::arg("sigma_chi") = 0.01, py::arg("sigma_w") = 0.001,
           py::arg("gate") = true)
      .def("reset", &shoal::PathParameterKf::Reset, py::arg("x0"), py::arg("P0"),
           py::arg("t0") = 0.0)
      .def("predict", &shoal::PathParameterKf::Predict, py::arg("dt"))
      .def(
          "update_broadcast",
          [](shoal::PathParameterKf& f, double age, const Eigen::Vector3d& z) {
            return std::string(shoal::ToString(f.UpdateBroadcast(age, z)));
          },
          py::arg("age"), py::arg("z"),
          "A broadcast z = (V_L, chi_L, w_L) valid `age` s ago, fused at its time of validity.")
      .def_property_readonly(
          "state", [](const shoal::PathParameterKf& f) { return Eigen::Vector3d(f.state()); })
      .def_property_readonly("time", &shoal::PathParameterKf::time)
      .def_property_readonly(
          "counters", [](const shoal::PathParameterKf& f) { return Counters(f.counters()); });
}
