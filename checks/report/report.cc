#include "checks/report/report.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <type_traits>

#include <nlohmann/json.hpp>

#include "core/common/validate.h"
#include "core/io/atomic_file.h"
#include "proofs/certificate.h"
#include "proofs/recheck.h"

namespace shoal::report {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// The label of the mission's folders: the built-in id, or a YAML file's stem.
std::string Label(const std::string& scenario) {
  const fs::path p(scenario);
  return p.has_extension() || scenario.find('/') != std::string::npos ? p.stem().string()
                                                                      : scenario;
}

struct Layout {
  std::string out, label;
  std::string Sim() const { return out + "/" + label; }
  std::string Tuned() const { return out + "/" + label + "-tuned"; }
  std::string Tune() const { return Sim() + "/tune"; }
  std::string TunedScenario() const { return Tune() + "/tuned-scenario.yaml"; }
  std::string Realism(const std::string& id) const { return out + "/" + Label(id); }
  std::string Logs() const { return out + "/logs"; }
};

std::string Join(const std::vector<std::string>& args) {
  std::string s = "shoal";
  for (const std::string& a : args)
    s += " " + (a.find(' ') == std::string::npos ? a : "'" + a + "'");
  return s;
}

// 4 significant digits, "n/a" for null or non-finite.
std::string Num(double x, int digits = 4) {
  if (!std::isfinite(x)) return "n/a";
  std::ostringstream s;
  s.precision(digits);
  s << x;
  return s.str();
}
std::string Num(const json& j, int digits = 4) {
  return j.is_number() ? Num(j.get<double>(), digits) : "n/a";
}

std::string RangeText(const tune::Range& r) { return FormatValue(r.lo) + "," + FormatValue(r.hi); }

std::string Percent(double fraction) { return Num(100.0 * fraction, 4) + " %"; }

class Table {
 public:
  explicit Table(std::vector<std::string> header) : header_(std::move(header)) {}
  void Row(std::vector<std::string> cells) { rows_.push_back(std::move(cells)); }
  std::string str() const {
    std::string s = Line(header_);
    s += "|";
    for (std::size_t i = 0; i < header_.size(); ++i) s += "---|";
    s += "\n";
    for (const auto& r : rows_) s += Line(r);
    return s + "\n";
  }

 private:
  static std::string Line(const std::vector<std::string>& cells) {
    std::string s = "|";
    for (const std::string& c : cells) s += " " + c + " |";
    return s + "\n";
  }
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
};

json ReadJson(const std::string& path, const std::string& stage) {
  if (!std::ifstream(path, std::ios::binary)) {
    throw StageError("shoal report: " + path + " is missing: the stage '" + stage +
                     "' did not write it");
  }
  const std::string text = io::ReadFileLimited(path, "stage file");
  try {
    return json::parse(text);
  } catch (const json::exception& e) {
    throw StageError("shoal report: " + path + " (stage '" + stage +
                     "') is not valid JSON: " + e.what());
  }
}

proofs::Certificate ReadCertificate(const std::string& path, const std::string& stage) {
  if (!std::ifstream(path, std::ios::binary)) {
    throw StageError("shoal report: " + path + " is missing: the stage '" + stage +
                     "' did not write it");
  }
  const std::string text = io::ReadFileLimited(path, "certificate");
  try {
    return proofs::ReadRecheckedCertificate(text, path);
  } catch (const std::exception& e) {
    throw StageError("shoal report: stage '" + stage + "': " + e.what());
  }
}

// A number inside a JSON object, by path; null when absent.
json At(const json& j, std::initializer_list<const char*> keys) {
  const json* p = &j;
  for (const char* k : keys) {
    if (!p->is_object() || !p->contains(k)) return nullptr;
    p = &(*p)[k];
  }
  return *p;
}

// The files of `folder` ending in `ext`, sorted by name.
std::vector<std::string> FilesIn(const std::string& folder, const std::string& ext) {
  std::vector<std::string> out;
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return out;
  for (const fs::directory_entry& e : fs::directory_iterator(folder, ec)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && name.size() > ext.size() &&
        name.compare(name.size() - ext.size(), ext.size(), ext) == 0 && name[0] != '.') {
      out.push_back(name);
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

// The path of `path` relative to the report's folder.
std::string Rel(const Layout& l, const std::string& path) {
  return fs::path(path).lexically_relative(l.out).generic_string();
}

// Every SVG of a folder as links; the `embed` ones also as images.
std::string Figures(const Layout& l, const std::string& folder,
                    const std::vector<std::string>& embed) {
  std::string s;
  const std::vector<std::string> svgs = FilesIn(folder, ".svg");
  for (const std::string& e : embed) {
    if (std::find(svgs.begin(), svgs.end(), e) != svgs.end())
      s += "![" + e + "](" + Rel(l, folder + "/" + e) + ")\n\n";
  }
  if (!svgs.empty()) {
    s += "Figures:";
    for (std::size_t i = 0; i < svgs.size(); ++i)
      s += std::string(i ? "," : "") + " [" + svgs[i] + "](" + Rel(l, folder + "/" + svgs[i]) + ")";
    s += ".\n\n";
  }
  return s;
}

// Tracking errors of one vehicle from summary.json: max and RMS over the segments after the
// first leg (the start-up transient), the final error.
struct Errors {
  double max_e{0.0}, rms_e{0.0}, max_after{0.0}, final_e{0.0};
};
Errors VehicleErrors(const json& v) {
  Errors e;
  e.max_e = v.value("max_e", NAN);
  e.final_e = v.value("final_e", NAN);
  double sum = 0.0, time = 0.0;
  const json& segments = v.contains("segments") ? v["segments"] : json::array();
  for (std::size_t i = 1; i < segments.size(); ++i) {
    const json& s = segments[i];
    const double dt = s.value("t_end", 0.0) - s.value("t_start", 0.0);
    sum += std::pow(s.value("rms_e", 0.0), 2) * dt;
    time += dt;
    e.max_after = std::max(e.max_after, s.value("max_e", 0.0));
  }
  e.rms_e = time > 0.0 ? std::sqrt(sum / time) : NAN;
  if (segments.size() <= 1) e.max_after = NAN;
  return e;
}

std::string SimulationTable(const json& summary, json* numbers) {
  Table t({"vehicle", "role", "controller", "max \\|e\\| (m)",
           "max \\|e\\| after the first leg (m)", "RMS \\|e\\| after the first leg (m)",
           "final \\|e\\| (m)", "(4.16) held", "monitor violations"});
  std::map<std::string, json> monitors;
  for (const json& m : At(summary, {"monitors", "vehicles"}).is_array()
                           ? summary["monitors"]["vehicles"]
                           : json::array()) {
    monitors[m.value("name", "")] = m;
  }
  for (const json& v : summary.value("vehicles", json::array())) {
    const std::string name = v.value("name", "?");
    const Errors e = VehicleErrors(v);
    const json& m = monitors.count(name) ? monitors[name] : json::object();
    const int violations = m.value("decrease_violations", 0) + m.value("model_violations", 0) +
                           m.value("observer_violations", 0) + m.value("certificate_violations", 0);
    t.Row({name, v.value("role", "?"), v.value("controller", "?"), Num(e.max_e), Num(e.max_after),
           Num(e.rms_e), Num(e.final_e),
           m.contains("input_restriction_4_16_fraction")
               ? Percent(m["input_restriction_4_16_fraction"])
               : "n/a",
           m.empty() ? "n/a" : std::to_string(violations)});
    if (numbers)
      (*numbers)[name] = {{"max_e", e.max_e},
                          {"max_e_after_first_leg", e.max_after},
                          {"rms_e_after_first_leg", e.rms_e}};
  }
  return t.str();
}

double FormationMaxAfter(const json& summary) {
  double out = 0.0;
  for (const json& v : summary.value("vehicles", json::array()))
    out = std::max(out, VehicleErrors(v).max_after);
  return out;
}

// The headline conclusion of a certificate: (4.17)'s bound on |e| for 4.2, (5.27)'s bound for
// the observer.
std::pair<std::string, double> Headline(const proofs::Certificate& c) {
  for (const char* key : {"ultimate_bound_e", "ultimate_bound"}) {
    const auto it = c.conclusions.find(key);
    if (it != c.conclusions.end()) return {key, it->second.hi};
  }
  return {"", NAN};
}

std::string CertificateInputs(const proofs::Certificate& c) {
  auto in = [&](const char* key) {
    const auto it = c.inputs.find(key);
    return it == c.inputs.end() ? std::string() : Num(it->second.hi);
  };
  if (c.proposition == proofs::Proposition::kProp42) {
    const std::string w = in("bound.w");
    if (!w.empty() && c.inputs.at("bound.w").hi >= 0.0)
      return "W = " + w + " m/s (max \\|w(t)\\| of (4.12), measured)";
    return "u~ " + in("bound.u_tilde") + ", v " + in("bound.v") + ", d~ " + in("bound.d_tilde");
  }
  if (c.proposition == proofs::Proposition::kObserver) {
    const auto pd = c.inputs.find("bound.pd_ddot");
    return "\\|v\\| " + in("bound.v") +
           (pd != c.inputs.end() && pd->second.hi > 0.0 ? ", \\|pd_ddot\\| " + in("bound.pd_ddot")
                                                        : "");
  }
  return "";
}

struct Certificates {
  std::string table;
  std::map<std::string, double> bound_4_2;  // vehicle -> (4.17) bound on |e|
  bool all_passed{true};
  int conditional{0};  // passed, resting on measured or assumed hypotheses
  int count{0};
};

// "passed, conditional" / "passed, proved" / "failed" / "inconclusive".
std::string VerdictAndStanding(const proofs::Certificate& c) {
  const std::string v = proofs::ToString(c.verdict());
  return c.standing() == proofs::Standing::kNone ? v : v + ", " + proofs::ToString(c.standing());
}

// "9 certificates, all passed (9 conditional: they rest on measured or assumed bounds)".
std::string CertificatesSummary(const Certificates& c) {
  std::string out = std::to_string(c.count) + " certificates, " +
                    (c.all_passed ? "all passed" : "**not all passed**");
  if (c.conditional > 0) {
    out +=
        " (" + std::to_string(c.conditional) +
        " conditional: they rest on measured or assumed bounds, listed in each file's `rests_on`)";
  }
  return out;
}

Certificates ReadCertificates(const Layout& l, const std::string& folder,
                              const std::string& stage) {
  Certificates out;
  Table t({"vehicle", "proposition", "verdict", "certified bound (m)", "input bounds", "file"});
  const std::vector<std::string> files = FilesIn(folder, ".json");
  if (files.empty())
    throw StageError("shoal report: no certificate in " + folder + ": the stage '" + stage +
                     "' wrote none");
  for (const std::string& f : files) {
    const proofs::Certificate c = ReadCertificate(folder + "/" + f, stage);
    const std::string vehicle = f.substr(0, f.rfind('-'));
    const auto [name, bound] = Headline(c);
    t.Row({vehicle, proofs::ToString(c.proposition), VerdictAndStanding(c),
           (name.empty() ? "" : name + " <= ") + Num(bound), CertificateInputs(c),
           "[" + f + "](" + Rel(l, folder + "/" + f) + ")"});
    if (c.proposition == proofs::Proposition::kProp42) out.bound_4_2[vehicle] = bound;
    out.all_passed = out.all_passed && c.verdict() == proofs::Verdict::kPassed;
    out.conditional += c.standing() == proofs::Standing::kConditional ? 1 : 0;
    ++out.count;
  }
  out.table = t.str();
  return out;
}

struct Comparison {
  Table table{{"", "thesis's gains", "tuned gains", "from"}};
  json numbers = json::object();
  void Row(const std::string& key, const std::string& what, const json& thesis, const json& tuned,
           const std::string& from, int digits = 4) {
    table.Row({what, Num(thesis, digits), Num(tuned, digits), from});
    numbers[key] = {{"thesis", thesis}, {"tuned", tuned}};
  }
};

std::string Verdicts(const json& candidates) {
  int passed = 0, failed = 0, inconclusive = 0;
  for (const json& c : candidates) {
    const std::string v = c.value("verdict", "");
    passed += v == "passed";
    failed += v == "failed";
    inconclusive += v == "inconclusive";
  }
  return std::to_string(passed) + " passed, " + std::to_string(failed) + " failed, " +
         std::to_string(inconclusive) + " inconclusive";
}

std::string Range(const json& pair) {
  if (!pair.is_array() || pair.size() != 2) return "n/a";
  return "[" + Num(pair[0], 6) + ", " + Num(pair[1], 6) + "]";
}

}  // namespace

ReportOptions ReportOptions::WithFull(ReportOptions o) {
  o.full = true;
  o.tune_k = {0.55, 0.65};
  o.tune_n = {4.9, 5.1};
  o.tune_delta = {-0.021, -0.019};
  o.tune_divisions = 2;
  o.tune_refinements = 3;
  o.worst_starts = 4;
  o.worst_iterations = 100;
  return o;
}

std::vector<Stage> PlanStages(const ReportOptions& o) {
  const Layout l{o.out, Label(o.scenario)};
  std::vector<Stage> s;
  // Each stage is a request of checks/commands and its call; the command line is the request's.
  auto add =
      [&](const std::string& name, const std::string& title, const auto& request,
          int (*call)(const std::remove_cvref_t<decltype(request)>&, const commands::CommandIo&)) {
        s.push_back({name, title, request.CommandLine(), l.Logs() + "/" + name + ".log",
                     [request, call](const commands::CommandIo& io) { return call(request, io); }});
      };
  auto simulate = [](const std::string& scenario, const std::string& out) {
    commands::SimulateRequest r;
    r.scenario = scenario;
    r.out = out;
    return r;
  };
  auto certify = [](const std::string& scenario, const std::string& out) {
    commands::CertifyCommandRequest r;
    r.scenario = scenario;
    r.out = out;
    r.certify.all = true;
    r.certify.threads = 0;  // the hardware's, as the tool's default
    return r;
  };
  // Ipopt on the leader, iteration-limited and counted (no time budget), no random search.
  auto worst_case = [&](const std::string& scenario, const std::string& out) {
    commands::WorstCaseCommandRequest r;
    r.scenario = scenario;
    r.out = out;
    r.search.compare_random = false;
    r.search.search.starts = o.worst_starts;
    r.search.search.max_iterations = o.worst_iterations;
    r.intervals = o.worst_intervals;
    r.search.config.bound = o.worst_bound;
    r.search.search.screening_samples = 8L * o.worst_starts;
    return r;
  };
  auto geometry = [](const std::string& scenario, const std::string& out) {
    commands::GeometryCommandRequest r;
    r.scenario = scenario;
    r.out = out;
    return r;
  };
  commands::TuneCommandRequest tune;
  tune.scenario = o.scenario;
  tune.out = l.Tune();
  tune.options.k = o.tune_k;
  tune.options.n = o.tune_n;
  tune.options.delta = o.tune_delta;
  tune.options.divisions = o.tune_divisions;
  tune.options.refinements = o.tune_refinements;
  tune.options.threads = std::min(o.threads, 256);  // tune's most (ValidateTuneOptions)

  add("simulate-" + l.label, "simulate " + o.scenario, simulate(o.scenario, l.Sim()),
      &commands::RunSimulate);
  if (o.realism_available) {
    add("simulate-" + Label(o.realism), "simulate " + o.realism,
        simulate(o.realism, l.Realism(o.realism)), &commands::RunSimulate);
  }
  add("certify-" + l.label, "certify every vehicle of " + o.scenario,
      certify(o.scenario, l.Sim() + "/certificates"), &commands::RunCertify);
  if (o.worst_case) {
    add("worst-case-" + l.label, "worst case of the leader of " + o.scenario,
        worst_case(o.scenario, l.Sim() + "/worst-case"), &commands::RunWorstCase);
  }
  add("geometry-" + l.label, "geometry of " + o.scenario,
      geometry(o.scenario, l.Sim() + "/geometry"), &commands::RunGeometry);
  add("tune-" + l.label, "tune the leader of " + o.scenario, tune, &commands::RunTune);
  const std::string tuned = l.TunedScenario();
  add("simulate-" + l.label + "-tuned", "simulate the tuned scenario", simulate(tuned, l.Tuned()),
      &commands::RunSimulate);
  add("certify-" + l.label + "-tuned", "certify the tuned scenario",
      certify(tuned, l.Tuned() + "/certificates"), &commands::RunCertify);
  if (o.worst_case) {
    add("worst-case-" + l.label + "-tuned", "worst case of the tuned leader",
        worst_case(tuned, l.Tuned() + "/worst-case"), &commands::RunWorstCase);
  }
  add("geometry-" + l.label + "-tuned", "geometry of the tuned scenario",
      geometry(tuned, l.Tuned() + "/geometry"), &commands::RunGeometry);
  return s;
}

int StageLogRunner::operator()(const Stage& stage) const {
  std::ofstream log(stage.log, std::ios::binary | std::ios::trunc);
  if (!log) throw StageError("shoal report: cannot write the log " + stage.log);
  const commands::CommandIo io{&log, &log, false, interrupt, around_search};
  const int code = commands::RunGuarded([&] { return stage.run(io); }, log);
  log.flush();
  if (!log) throw StageError("shoal report: cannot write the log " + stage.log);
  return code;
}

int RunStageToLog(const Stage& stage) { return StageLogRunner{}(stage); }

// "u~ <= 0.1 (measured), v <= 0.02 (measured), d~ <= 0 (exogenous), |w| <= 0.05 (measured)":
// tune.json's bounds, each with its source (checks/bounds/input_bounds.h).
std::string BoundsSummary(const json& bounds) {
  std::string out;
  for (const auto& [key, label] : {std::pair<const char*, const char*>{"u_tilde", "u~"},
                                   {"v", "v"},
                                   {"d_tilde", "d~"},
                                   {"w", "\\|w\\|"}}) {
    if (!bounds.contains(key) || bounds[key].is_null()) continue;
    const std::string name = std::string("bound.") + key;
    const json source = At(bounds, {"provenance", name.c_str(), "source"});
    out += (out.empty() ? "" : ", ") + std::string(label) + " <= " + Num(bounds[key]) +
           (source.is_string() ? " (" + source.get<std::string>() + ")" : "");
  }
  return out;
}

ReportText FormatReport(const ReportOptions& o) {
  const Layout l{o.out, Label(o.scenario)};
  const std::vector<Stage> stages = PlanStages(o);
  auto stage_of = [&](const std::string& prefix) {
    for (const Stage& s : stages) {
      if (s.name == prefix) return s.name;
    }
    return prefix;
  };
  const std::string sim_stage = stage_of("simulate-" + l.label),
                    tuned_stage = stage_of("simulate-" + l.label + "-tuned");
  const json summary = ReadJson(l.Sim() + "/summary.json", sim_stage);
  const json tuned_summary = ReadJson(l.Tuned() + "/summary.json", tuned_stage);
  const json tune = ReadJson(l.Tune() + "/tune.json", "tune-" + l.label);
  const json geometry = ReadJson(l.Sim() + "/geometry/geometry.json", "geometry-" + l.label);
  const json tuned_geometry =
      ReadJson(l.Tuned() + "/geometry/geometry.json", "geometry-" + l.label + "-tuned");
  json worst = nullptr, tuned_worst = nullptr;
  if (o.worst_case) {
    worst = ReadJson(l.Sim() + "/worst-case/worst.json", "worst-case-" + l.label);
    tuned_worst =
        ReadJson(l.Tuned() + "/worst-case/worst.json", "worst-case-" + l.label + "-tuned");
  }
  const Certificates certs = ReadCertificates(l, l.Sim() + "/certificates", "certify-" + l.label);
  const Certificates tuned_certs =
      ReadCertificates(l, l.Tuned() + "/certificates", "certify-" + l.label + "-tuned");
  if (!tune.contains("chosen") || !tune["chosen"].is_object()) {
    throw StageError("shoal report: " + l.Tune() +
                     "/tune.json has no chosen gains: the tune stage certified no box");
  }
  const json& chosen = tune["chosen"];
  const json& own = tune["scenario_gains"];
  const std::string vehicle = summary.value("vehicles", json::array()).empty()
                                  ? "?"
                                  : summary["vehicles"][0].value("name", "?");

  json numbers;
  json sim_numbers, tuned_sim_numbers;
  const std::string sim_table = SimulationTable(summary, &sim_numbers);
  const std::string tuned_sim_table = SimulationTable(tuned_summary, &tuned_sim_numbers);

  std::ostringstream md;
  md << "# shoal report: " << summary.value("title", o.scenario) << "\n\n";
  md << "The main job of shoal on the thesis's five-vehicle MORPH mission: simulate it, certify "
        "every vehicle's "
        "gains (Prop. 4.2 and the observers' (5.27)), search the worst estimate error for the "
        "leader (Ipopt), check "
        "the geometry (separation, certified separation, range-only geometry, acoustic reach) and "
        "tune the leader's "
        "outer-loop gains (K = diag(k, k), n, delta) within a box, every box accepted only by its "
        "certificate. The "
        "same checks then run on the tuned scenario, and the two sets of gains are compared side "
        "by side.\n\n";
  md << "Configuration: **" << (o.full ? "full" : "quick") << "** (`shoal report"
     << (o.full ? " --full" : "") << "`; `make demo" << (o.full ? " FULL=1" : "")
     << "`). Every number below is read from a JSON file beside this "
        "report; the command lines are listed at the end. A certificate is an upper bound under "
        "stated input bounds; "
        "a worst case found is a lower bound. Where an input bound is *measured* from a "
        "simulation, it is an "
        "observation of that run, not a proof (each certificate's `provenance` says which).\n\n";

  // The comparison.
  Comparison cmp;
  const json& box = chosen["box"];
  cmp.Row("k", "k in K = diag(k, k) (1/s)", own["k11"], chosen["k"], "tune.json", 6);
  cmp.Row("n", "n (m)", own["n"], chosen["n"], "tune.json", 6);
  cmp.Row("delta", "delta (m)", own["delta"], chosen["delta"], "tune.json", 6);
  cmp.Row("tune_bound_e",
          "certified \\|e\\| bound, input bounds measured with the thesis's gains (m)",
          own["bound_e"], box["bound_e"], "tune.json (the tuned bound holds for the whole box)");
  cmp.Row("certify_bound_e", "certified \\|e\\| bound, input bounds measured on its own run (m)",
          certs.bound_4_2.count(vehicle) ? json(certs.bound_4_2.at(vehicle)) : json(nullptr),
          tuned_certs.bound_4_2.count(vehicle) ? json(tuned_certs.bound_4_2.at(vehicle))
                                               : json(nullptr),
          "certificates/" + vehicle + "-4.2.json");
  if (o.worst_case) {
    cmp.Row("worst_peak_e_prime",
            "worst peak \\|e'\\| found, \\|d~\\| <= " + Num(o.worst_bound) + " m/s (m)",
            At(worst, {"objective", "value"}), At(tuned_worst, {"objective", "value"}),
            "worst-case/worst.json");
    cmp.Row("worst_certified", "certified bound for the worst trajectory's inputs (m)",
            At(worst, {"sandwich", "certified_bound"}),
            At(tuned_worst, {"sandwich", "certified_bound"}), "worst-case/worst.json");
    cmp.Row("worst_ratio", "worst found / certified", At(worst, {"sandwich", "ratio"}),
            At(tuned_worst, {"sandwich", "ratio"}), "worst-case/worst.json");
  }
  cmp.Row("min_separation", "minimum separation between footprints (m)",
          At(geometry, {"separation", "minimum", "distance"}),
          At(tuned_geometry, {"separation", "minimum", "distance"}), "geometry/geometry.json");
  cmp.Row("certified_separation_margin", "certified separation margin (m)",
          At(geometry, {"certified_separation", "proof", "certified_margin"}),
          At(tuned_geometry, {"certified_separation", "proof", "certified_margin"}),
          "geometry/geometry.json");
  cmp.Row("rms_e", "simulated RMS \\|e\\| of " + vehicle + " after 60 s (m)", own["rms_e"],
          chosen["rms_e"], "tune.json");
  cmp.Row("max_e", "simulated max \\|e\\| of " + vehicle + " after 60 s (m)", own["max_e"],
          chosen["max_e"], "tune.json");
  cmp.Row("max_r_d", "peak \\|r_d\\| of " + vehicle + " after 60 s (rad/s)", own["max_r_d"],
          chosen["max_r_d"], "tune.json");
  cmp.Row("formation_max_e", "max \\|e\\| over the formation after the first leg (m)",
          FormationMaxAfter(summary), FormationMaxAfter(tuned_summary), "summary.json");

  md << "## The thesis's gains against the tuned gains (" << vehicle << ", the leader)\n\n"
     << cmp.table.str();
  const double before = own.value("bound_e", NAN), after = box.value("bound_e", NAN);
  md << "Under the same input bounds (" << BoundsSummary(tune["bounds"])
     << ") the certified ultimate bound on |e| (4.17) goes from " << Num(before)
     << " m with the thesis's gains to " << Num(after)
     << " m for every gain in the tuned box (k in " << Range(box["k"]) << ", n in "
     << Range(box["n"]) << ", delta in " << Range(box["delta"]) << "). The tuned run "
     << (chosen.value("bounds_hold_in_simulation", false) ? "stays within" : "**exceeds**")
     << " the assumed inner-loop error and sway bounds (measured "
     << Num(chosen["measured_u_tilde"]) << " and " << Num(chosen["measured_v"])
     << "). Only the leader's outer loop is tuned: the followers keep the thesis's gains, "
        "and their numbers change only through the leader's motion.\n\n";

  md << "## 1. Simulation: " << o.scenario << "\n\n`" << Join({"simulate", o.scenario})
     << "`: " << summary.value("duration", 0.0) << " s at dt = " << summary.value("dt", 0.0)
     << " s.\n\n"
     << sim_table;
  md << Figures(l, l.Sim(), {"formation.svg", "monitors-V.svg"});

  md << "## 2. Simulation with the Ch. 6 realism: " << o.realism << "\n\n";
  if (o.realism_available) {
    const std::string folder = l.Realism(o.realism);
    const json s4 = ReadJson(folder + "/summary.json", "simulate-" + Label(o.realism));
    json s4_numbers;
    md << s4.value("title", o.realism) << ".\n\n"
       << SimulationTable(s4, &s4_numbers) << Figures(l, folder, {"formation.svg"});
    numbers["realism"] = {{"scenario", o.realism}, {"vehicles", s4_numbers}};
  } else {
    md << "Skipped: " << o.realism
       << " (the sea-trial scenario with the Ch. 6 realism) is not a built-in scenario of "
          "this build of shoal (`shoal scenarios` does not list it).\n\n";
    numbers["realism"] = {{"scenario", o.realism}, {"skipped", true}};
  }

  md << "## 3. Certificates\n\n`" << Join({"certify", o.scenario, "--all"})
     << "`: " << CertificatesSummary(certs) << ". Each rechecks with `shoal recheck <file>`.\n\n"
     << certs.table;
  md << "The tuned scenario: " << CertificatesSummary(tuned_certs) << ".\n\n" << tuned_certs.table;

  md << "## 4. Worst case\n\n";
  if (o.worst_case) {
    Table t({"", "thesis's gains", "tuned gains"});
    auto row = [&](const std::string& what, const json& a, const json& b) {
      t.Row({what, Num(a), Num(b)});
    };
    row("nominal peak \\|e'\\| (zero signal, m)", At(worst, {"objective", "nominal"}),
        At(tuned_worst, {"objective", "nominal"}));
    row("worst peak \\|e'\\| found (m)", At(worst, {"objective", "value"}),
        At(tuned_worst, {"objective", "value"}));
    row("replayed through simulate (m)", At(worst, {"replay", "objective"}),
        At(tuned_worst, {"replay", "objective"}));
    row("certified bound, same inputs (m)", At(worst, {"sandwich", "certified_bound"}),
        At(tuned_worst, {"sandwich", "certified_bound"}));
    row("ratio worst / certified", At(worst, {"sandwich", "ratio"}),
        At(tuned_worst, {"sandwich", "ratio"}));
    auto flag = [](const json& w) {
      return At(w, {"sandwich", "counterexample"}) == json(true) ? "**yes**" : "no";
    };
    t.Row({"counterexample to the certificate", flag(worst), flag(tuned_worst)});
    md << "`shoal worst-case`: Ipopt with exact adjoint gradients searches the error of the d "
          "estimate, "
          "piecewise constant over "
       << o.worst_intervals << " intervals of the window (" << Num(At(worst, {"signal", "start"}))
       << " s + " << Num(At(worst, {"signal", "horizon"})) << " s), |d~| <= " << Num(o.worst_bound)
       << " m/s, that makes the leader's "
       << "|e'| worst; " << o.worst_starts << " starts of at most " << o.worst_iterations
       << " iterations (iteration-limited so that it is repeatable; the random-search comparison "
          "of `shoal worst-case` "
          "is left out).\n\n"
       << t.str();
    md << "Thesis's gains: " << Figures(l, l.Sim() + "/worst-case", {"worst-response.svg"});
    md << "Tuned gains: " << Figures(l, l.Tuned() + "/worst-case", {});
  } else {
    md << "Skipped (`--no-worst-case`).\n\n";
  }

  md << "## 5. Geometry\n\n";
  {
    Table t({"pair", "closest approach, thesis's gains (m)", "at t (s)", "tuned gains (m)"});
    std::map<std::string, json> tuned_pairs;
    for (const json& p : At(tuned_geometry, {"separation", "pairs"}).is_array()
                             ? tuned_geometry["separation"]["pairs"]
                             : json::array()) {
      tuned_pairs[p.value("a", "") + "-" + p.value("b", "")] = p;
    }
    for (const json& p : At(geometry, {"separation", "pairs"}).is_array()
                             ? geometry["separation"]["pairs"]
                             : json::array()) {
      const std::string key = p.value("a", "") + "-" + p.value("b", "");
      t.Row({key, Num(p["distance"]), Num(p["t"]),
             tuned_pairs.count(key) ? Num(tuned_pairs[key]["distance"]) : "n/a"});
    }
    md << "`" << Join({"geometry", o.scenario})
       << "`: closest approaches between the footprints in continuous time.\n\n"
       << t.str();
    Table c({"", "thesis's gains", "tuned gains"});
    auto cs = [](const json& g, const char* key) { return At(g, {"certified_separation", key}); };
    c.Row({"certified separation",
           cs(geometry, "verdict").is_string() ? cs(geometry, "verdict").get<std::string>() : "n/a",
           cs(tuned_geometry, "verdict").is_string()
               ? cs(tuned_geometry, "verdict").get<std::string>()
               : "n/a"});
    c.Row({"certified margin (m)",
           Num(At(geometry, {"certified_separation", "proof", "certified_margin"})),
           Num(At(tuned_geometry, {"certified_separation", "proof", "certified_margin"}))});
    for (const json& b : At(geometry, {"certified_separation", "balls"}).is_array()
                             ? geometry["certified_separation"]["balls"]
                             : json::array()) {
      std::string tuned_radius = "n/a";
      for (const json& tb : At(tuned_geometry, {"certified_separation", "balls"}).is_array()
                                ? tuned_geometry["certified_separation"]["balls"]
                                : json::array()) {
        if (tb.value("vehicle", "") == b.value("vehicle", "")) tuned_radius = Num(tb["radius"]);
      }
      c.Row({"ball + footprint of " + b.value("vehicle", "?") + " (m)", Num(b["radius"]),
             tuned_radius});
    }
    c.Row({"acoustic reach of the GCV",
           At(geometry, {"acoustic_reach", "verdict"}).is_string()
               ? geometry["acoustic_reach"]["verdict"].get<std::string>()
               : "n/a",
           At(tuned_geometry, {"acoustic_reach", "verdict"}).is_string()
               ? tuned_geometry["acoustic_reach"]["verdict"].get<std::string>()
               : "n/a"});
    for (const json& f : At(geometry, {"range_only", "followers"}).is_array()
                             ? geometry["range_only"]["followers"]
                             : json::array()) {
      c.Row({"range-only " + f.value("follower", "?") + ": min angle to tangency (deg), max GDOP",
             Num(f["min_tangency_angle_deg"]) + ", " + Num(f["max_gdop"]), ""});
    }
    md << "Certified separation: each vehicle's Prop. 4.2 ball (for its measured input bounds) "
          "grown by its footprint, "
          "proven apart with exact predicates from t = "
       << Num(At(geometry, {"certified_separation", "from"})) << " s on.\n\n"
       << c.str();
    md << Figures(l, l.Sim() + "/geometry", {"geometry.svg"});
    md << "Tuned gains: " << Figures(l, l.Tuned() + "/geometry", {});
  }

  md << "## 6. Tune\n\n";
  {
    const json& candidates = tune.value("candidates", json::array());
    Table t({"", ""});
    t.Row({"tuned vehicle", vehicle});
    t.Row({"search box", "k [" + RangeText(o.tune_k) + "], n [" + RangeText(o.tune_n) +
                             "], delta [" + RangeText(o.tune_delta) + "]"});
    t.Row({"coarse grid, refinement rounds",
           std::to_string(o.tune_divisions) + "^3 boxes, " + std::to_string(o.tune_refinements)});
    t.Row({"candidate boxes certified",
           std::to_string(candidates.size()) + " (" + Verdicts(candidates) + ")"});
    t.Row({"input bounds (where from)",
           BoundsSummary(tune["bounds"]) + ", theta " + Num(tune["bounds"]["theta"])});
    t.Row({"chosen box",
           "k " + Range(box["k"]) + ", n " + Range(box["n"]) + ", delta " + Range(box["delta"])});
    t.Row({"its certified \\|e\\| bound (m)", Num(box["bound_e"])});
    t.Row({"bounds hold in the tuned simulation",
           chosen.value("bounds_hold_in_simulation", false) ? "yes" : "**no**"});
    md << "`shoal tune`: a coarse grid of boxes, then refinement of the best certified box "
          "(docs/tune.md). Files: "
       << "[tune.json](" << Rel(l, l.Tune() + "/tune.json") << "), [certificate.json]("
       << Rel(l, l.Tune() + "/certificate.json")
       << ") (the box's certificate; `shoal recheck` accepts it), [tuned-scenario.yaml]("
       << Rel(l, l.TunedScenario()) << ").\n\n"
       << t.str();
    Table c({"round", "k", "n", "delta", "verdict", "certified \\|e\\| bound (m)"});
    for (const json& x : candidates) {
      c.Row({std::to_string(x.value("round", 0)), Range(x["k"]), Range(x["n"]), Range(x["delta"]),
             x.value("verdict", "?"), Num(x["bound_e"])});
    }
    md << "Every candidate box, in evaluation order:\n\n" << c.str();
  }

  md << "## 7. The tuned scenario in simulation\n\n`"
     << Join({"simulate", Rel(l, l.TunedScenario())}) << "`\n\n"
     << tuned_sim_table << Figures(l, l.Tuned(), {"formation.svg"});

  md << "## Reproduce\n\n";
  // Without --threads: the results do not depend on it, and the report stays the same bytes on
  // any machine.
  for (const Stage& s : stages) {
    std::vector<std::string> args;
    for (std::size_t i = 0; i < s.args.size(); ++i) {
      if (s.args[i] == "--threads") {
        ++i;
      } else {
        args.push_back(s.args[i]);
      }
    }
    md << "    " << Join(args) << "\n";
  }
  md << "\n(`shoal tune` also ran with `--threads`; its results do not depend on it.) Each stage's "
        "output is in "
     << Rel(l, l.Logs()) << "/<stage>.log; see docs/report.md.\n";

  numbers["scenario"] = o.scenario;
  numbers["configuration"] = o.full ? "full" : "quick";
  numbers["vehicle"] = vehicle;
  numbers["comparison"] = cmp.numbers;
  numbers["simulation"] = sim_numbers;
  numbers["tuned_simulation"] = tuned_sim_numbers;
  numbers["certificates_passed"] = {{"thesis", certs.all_passed},
                                    {"tuned", tuned_certs.all_passed}};
  return {md.str(), numbers.dump(2) + "\n"};
}

std::vector<std::string> RunReport(const ReportOptions& o, const StageRunner& run,
                                   const std::function<void(const Stage&, int, int)>& before) {
  const std::string report = o.out + "/report.md";
  std::error_code ec;
  fs::remove(report, ec);
  fs::remove(o.out + "/report.json", ec);
  fs::create_directories(Layout{o.out, Label(o.scenario)}.Logs(), ec);
  const std::vector<Stage> stages = PlanStages(o);
  for (std::size_t i = 0; i < stages.size(); ++i) {
    const Stage& s = stages[i];
    if (before) before(s, static_cast<int>(i), static_cast<int>(stages.size()));
    const int code = run(s);
    if (code == kInterruptedExitCode) {
      throw StageError("shoal report: interrupted during stage '" + s.name + "' (`" + Join(s.args) +
                           "`): its partial output is in its folder and " + s.log +
                           "; the report was not written",
                       kInterruptedExitCode);
    }
    if (code != 0) {
      std::ifstream in(s.log);
      std::vector<std::string> lines;
      for (std::string line; std::getline(in, line);) lines.push_back(line);
      std::string tail;
      for (std::size_t k = lines.size() > 8 ? lines.size() - 8 : 0; k < lines.size(); ++k)
        tail += "\n    " + lines[k];
      throw StageError("shoal report: stage '" + s.name + "' failed with exit code " +
                       std::to_string(code) + ": `" + Join(s.args) +
                       "`; the report was not written. Last lines of " + s.log + ":" + tail);
    }
  }
  const ReportText text = FormatReport(o);
  io::WriteFileAtomically(o.out + "/report.json", text.json);
  io::WriteFileAtomically(report, text.markdown);
  return {report, o.out + "/report.json"};
}

}  // namespace shoal::report
