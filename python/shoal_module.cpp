// `import shoal`: the simulation, the Prop. 4.2 certificate and its recheck, and the laws
// (4.11) and (4.22), for Python (pybind11). Arrays come back as numpy arrays; certificates as
// dicts with their JSON text, which `shoal recheck` and shoal.recheck read.
#include <cmath>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "checks/geometry/analysis.h"
#include "checks/worst_case/report.h"
#include "core/common/version.h"
#include "core/control/inner_loop.h"
#include "core/control/outer_loop.h"
#include "core/io/scenario_yaml.h"
#include "core/sim/simulation.h"
#include "proofs/certificate.h"
#include "proofs/prop42.h"
#include "proofs/recheck.h"

namespace py = pybind11;

namespace {

using shoal::Vector2;
using shoal::Vector3;

py::array_t<double> ToArray(const std::vector<double>& v) {
  py::array_t<double> out(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), out.mutable_data());
  return out;
}

// A scenario from Python: a built-in id or name or a YAML file path (a str without a newline), a
// YAML document (a str with one), or a dict of the scenario's fields (as JSON, which YAML reads).
shoal::Scenario LoadFromPython(const py::object& scenario, const std::vector<std::string>& overrides) {
  if (py::isinstance<py::dict>(scenario)) {
    std::string text;
    try {
      text = py::module_::import("json").attr("dumps")(scenario, py::arg("allow_nan") = false).cast<std::string>();
    } catch (const py::error_already_set& error) {
      throw shoal::ParameterError(std::string("scenario: the dict cannot be read as a scenario file (") + error.what() +
                                  "): NaN and infinity are not allowed values");
    }
    return shoal::io::ParseScenarioYaml(text, "<dict>", overrides);
  }
  if (!py::isinstance<py::str>(scenario)) {
    throw shoal::ParameterError("scenario: must be a built-in id or name, a YAML file, YAML text or a dict");
  }
  const std::string text = scenario.cast<std::string>();
  if (text.find('\n') != std::string::npos) return shoal::io::ParseScenarioYaml(text, "<yaml>", overrides);
  return shoal::io::LoadScenario(text, overrides);
}

py::dict Simulate(const py::object& key, const std::vector<std::string>& overrides) {
  const shoal::Scenario scenario = LoadFromPython(key, overrides);
  shoal::SimulationResult r;
  {
    const py::gil_scoped_release released;  // other Python threads run meanwhile
    r = shoal::Simulate(scenario);
  }
  py::dict columns;
  for (std::size_t i = 0; i < r.column_names.size(); ++i) columns[py::str(r.column_names[i])] = ToArray(r.columns[i]);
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
  for (const auto& [name, b] : c.conclusions) conclusions[py::str(name)] = py::make_tuple(b.lo, b.hi);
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
  out["proposition"] = c.proposition;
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
py::dict CertifyProp42(double k11, double k12, double k22, double n, double delta, double theta, double u_tilde, double v,
                       double d_tilde, int max_boxes) {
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
  shoal::proofs::Certificate c = shoal::proofs::CertifyProp42(in);
  for (const char* key : {"bound.u_tilde", "bound.v", "bound.d_tilde"}) {
    c.provenance[key] = {shoal::proofs::Source::kAssumed, "given to shoal.certify_prop42"};
  }
  return Describe(c);
}

// JSON text (what the CLI writes) as Python objects.
py::object FromJson(const std::string& text) { return py::module_::import("json").attr("loads")(text); }

// `shoal worst-case` as a call: the Ipopt search of the estimate-error signal of one vehicle over
// a window, its replay and the sandwich against the Prop. 4.2 certificate; returns worst.json's
// content. The work is counted (no time limit), so the result repeats.
py::object WorstCase(const py::object& scenario, const std::vector<std::string>& overrides, const std::string& vehicle,
                     double bound, double start, double horizon, int intervals, int starts, int max_iterations,
                     long screen_samples, int vertex_steps, std::uint64_t seed, bool random) {
  const shoal::Scenario s = LoadFromPython(scenario, overrides);
  shoal::checks::WorstCaseRequest request;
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
  request.search.seed = seed;
  request.compare_random = random;
  shoal::checks::ValidateWorstCaseConfig(s, request.config);
  std::string json;
  {
    const py::gil_scoped_release released;
    // One search at a time: Debian's Ipopt 3.11 with sequential MUMPS is not thread-safe.
    static std::mutex ipopt;
    const std::lock_guard<std::mutex> one(ipopt);
    json = shoal::checks::FormatWorstCaseJson(shoal::checks::RunWorstCase(s, request));
  }
  return FromJson(json);
}

// `shoal geometry` as a call: separation, formation design, certified separation, ranges and
// acoustic reach of a run; returns geometry.json's content.
py::object Geometry(const py::object& scenario, const std::vector<std::string>& overrides, double min_separation,
                    bool certify) {
  const shoal::Scenario s = LoadFromPython(scenario, overrides);
  if (!(min_separation >= 0.0 && std::isfinite(min_separation))) {
    throw shoal::ParameterError("min_separation = " + shoal::FormatValue(min_separation) +
                                ": must be finite and >= 0 (m; 0: no safety radius)");
  }
  shoal::geometry::GeometryOptions options;
  if (min_separation > 0.0) options.min_separation = min_separation;
  options.certify.enabled = certify;
  shoal::geometry::ValidateGeometryOptions(options, s);
  std::string json;
  {
    const py::gil_scoped_release released;
    const shoal::SimulationResult r = shoal::Simulate(s);
    json = shoal::geometry::FormatGeometryJson(shoal::geometry::AnalyseGeometry(s, r, options));
  }
  return FromJson(json);
}

std::pair<bool, std::vector<std::string>> Recheck(const std::string& json) {
  const shoal::proofs::Certificate stored = shoal::proofs::ParseCertificateJson(json, "<python>");
  const shoal::proofs::RecheckResult r = shoal::proofs::RecheckCertificate(stored, "<python>");
  return {r.ok, r.mismatches};
}

}  // namespace

PYBIND11_MODULE(shoal, m) {
  m.doc() = "shoal: leader-follower formation control of marine vehicles (Abreu, IST 2014), with proofs and checks";
  m.attr("__version__") = shoal::Version();

  py::register_exception<shoal::ParameterError>(m, "ParameterError", PyExc_ValueError);

  m.def("simulate", &Simulate, py::arg("scenario") = "S1", py::arg("overrides") = std::vector<std::string>{},
        "Simulates a built-in scenario (S1..S6), a YAML file, YAML text (a str with a newline) or a dict "
        "of the scenario's fields, with overrides in the --set syntax "
        "('vehicles[0].controller.n=3'). Returns a dict: t and every column as numpy arrays, the "
        "per-segment summary per vehicle, and whether the run diverged.");
  m.def("certify_prop42", &CertifyProp42, py::arg("k11") = 0.5, py::arg("k12") = 0.0, py::arg("k22") = 0.5, py::arg("n") = 5.0,
        py::arg("delta") = -0.02, py::arg("theta") = 0.5, py::arg("u_tilde") = 0.0, py::arg("v") = 0.0, py::arg("d_tilde") = 0.0,
        py::arg("max_boxes") = 400000,
        "Prop. 4.2 (ISS of the outer loop (4.11)) for K = [[k11, k12], [k12, k22]], n, delta, with the "
        "bounds on u~, v and d~ (assumed). Returns the verdict, the standing, the conclusions, the "
        "obligations and the certificate's JSON.");
  m.def("worst_case", &WorstCase, py::arg("scenario") = "S1", py::arg("overrides") = std::vector<std::string>{},
        py::arg("vehicle") = "", py::arg("bound") = 0.02, py::arg("start") = 60.0, py::arg("horizon") = 60.0,
        py::arg("intervals") = 40, py::arg("starts") = 4, py::arg("max_iterations") = 200, py::arg("screen_samples") = 256,
        py::arg("vertex_steps") = 2, py::arg("seed") = 1, py::arg("random") = true,
        "The worst error of a vehicle's d estimate (|d_tilde| <= bound per interval) over [start, start + horizon], "
        "searched with Ipopt as `shoal worst-case` does (work counted, so it repeats); returns worst.json's content "
        "(objective, signal, replay, sandwich against the Prop. 4.2 certificate).");
  m.def("geometry", &Geometry, py::arg("scenario") = "S3", py::arg("overrides") = std::vector<std::string>{},
        py::arg("min_separation") = 0.0, py::arg("certify") = true,
        "The geometry of a run as `shoal geometry` computes it (closest approaches between footprints, formation "
        "design, certified separation, range-only conditioning, acoustic reach); returns geometry.json's content. "
        "min_separation > 0 sets the safety radius.");
  m.def("recheck", &Recheck, py::arg("json"),
        "Rechecks a certificate's JSON text: (ok, mismatches), every obligation recomputed from the stored inputs.");

  py::class_<shoal::OuterLoopController<double>>(m, "OuterLoop", "The outer-loop law (4.11).")
      .def(py::init([](double k11, double k12, double k22, double n, double delta) {
             shoal::OuterLoopGains<double> g;
             g.K << k11, k12, k12, k22;
             g.n = n;
             g.delta = delta;
             return shoal::OuterLoopController<double>(g);
           }),
           py::arg("k11") = 0.5, py::arg("k12") = 0.0, py::arg("k22") = 0.5, py::arg("n") = 5.0, py::arg("delta") = -0.02)
      .def(
          "control",
          [](const shoal::OuterLoopController<double>& c, std::pair<double, double> p, double psi, std::pair<double, double> pd,
             std::pair<double, double> d_hat) {
            const shoal::OuterLoopCommand<double> cmd = c.CalcControl(Vector2<double>(p.first, p.second), psi,
                                                                      Vector2<double>(pd.first, pd.second),
                                                                      Vector2<double>(d_hat.first, d_hat.second));
            return py::make_tuple(cmd.u_d, cmd.r_d);
          },
          py::arg("p"), py::arg("psi"), py::arg("pd"), py::arg("d_hat"),
          "(u_d, r_d) of (4.11) for the position p and heading psi (NED, rad), the target pd and d_hat = pd_dot - Vc.");

  py::class_<shoal::InnerLoopController<double>>(m, "InnerLoop", "The inner-loop law (4.22) on the MEDUSA model (Table 3.2).")
      .def(py::init([](double k_u, double k_r) {
             return shoal::InnerLoopController<double>(shoal::MedusaParameters<double>{}, shoal::InnerLoopGains<double>{k_u, k_r});
           }),
           py::arg("k_u") = 10.0, py::arg("k_r") = 10.0)
      .def(
          "control",
          [](const shoal::InnerLoopController<double>& c, std::tuple<double, double, double> nu, double u_d, double r_d) {
            const Vector2<double> tau =
                c.CalcControl(Vector3<double>(std::get<0>(nu), std::get<1>(nu), std::get<2>(nu)), u_d, r_d);
            return py::make_tuple(tau(0), tau(1));
          },
          py::arg("nu"), py::arg("u_d"), py::arg("r_d"), "(tau_u, tau_r) of (4.22) for nu = (u, v, r) and the references.");
}
