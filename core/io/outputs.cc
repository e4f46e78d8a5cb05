#include "core/io/outputs.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string_view>
#include <unordered_map>

#include <nlohmann/json.hpp>

#include "core/common/validate.h"
#include "core/io/atomic_file.h"
#include "core/io/scenario_yaml.h"
#include "core/io/svg_plot.h"
#include "core/io/json_number.h"

namespace shoal::io {

namespace {

constexpr double kRadToDeg = 180.0 / math::kPi;

// JSON has no NaN: a non-finite number is written as null (and never silently as 0).

// A vehicle's series by its name with one hash lookup (SimulationResult::Series by name scans
// the vehicles, which for the figures of 1000 vehicles is quadratic).
class ColumnIndex {
 public:
  explicit ColumnIndex(const SimulationResult& r) : r_(r) {
    index_.reserve(r.vehicles.size());
    for (std::size_t i = 0; i < r.vehicles.size(); ++i)
      index_.emplace(r.vehicles[i].name, i);  // the first wins, as FindVehicle
  }
  // @throws std::out_of_range naming the vehicle and signal (SimulationResult::Series).
  const std::vector<double>& operator()(const std::string& vehicle, Signal s) const {
    const auto it = index_.find(vehicle);
    return it == index_.end() ? r_.Series(vehicle, s) : r_.Series(it->second, s);
  }
  const SimulationResult& result() const { return r_; }

 private:
  const SimulationResult& r_;
  std::unordered_map<std::string_view, std::size_t> index_;
};

// A series drawing `x` and `y` where they are (columns of the result, which outlive the
// rendering): no copy. Temporaries are refused at compile time.
Series ViewSeries(const std::string& label, const std::vector<double>& x,
                  const std::vector<double>& y) {
  Series s;
  s.label = label;
  s.x_view = &x;
  s.y_view = &y;
  return s;
}
Series ViewSeries(const std::string&, const std::vector<double>&&,
                  const std::vector<double>&) = delete;
Series ViewSeries(const std::string&, const std::vector<double>&,
                  const std::vector<double>&&) = delete;

Series MakeSeries(const std::string& label, const std::vector<double>& x,
                  const std::vector<double>& y, double scale = 1.0) {
  Series s;
  s.label = label;
  s.x = x;
  s.y = y;
  if (scale != 1.0) {
    for (double& value : s.y) value *= scale;
  }
  return s;
}

// The vehicles as outlines (bow, shoulders, stern: the thesis's figures draw the hulls) at four
// evenly spaced instants, in black, sized to the paths' extent (about 1/40 of it, at least the
// MEDUSA's 1.6 m); one legend entry names the instants. x = North, y = East (NED, as the panels).
void AppendOutlines(Panel* panel, const ColumnIndex& columns,
                    const std::vector<std::string>& names) {
  const SimulationResult& r = columns.result();
  if (r.time.size() < 2 || names.empty()) return;
  double lo_n = INFINITY, hi_n = -INFINITY, lo_e = INFINITY, hi_e = -INFINITY;
  for (const std::string& n : names) {
    for (double x : columns(n, Signal::kX)) {
      if (std::isfinite(x)) lo_n = std::min(lo_n, x), hi_n = std::max(hi_n, x);
    }
    for (double y : columns(n, Signal::kY)) {
      if (std::isfinite(y)) lo_e = std::min(lo_e, y), hi_e = std::max(hi_e, y);
    }
  }
  const double length = std::max(1.6, std::max(hi_n - lo_n, hi_e - lo_e) / 40.0);
  const double width = length * 0.5 / 1.6;
  constexpr int kInstants = 4;
  std::string label = "vehicles at t =";
  for (int i = 1; i <= kInstants; ++i) {
    const std::size_t k = (r.time.size() - 1) * static_cast<std::size_t>(i) / (kInstants + 1);
    label += (i > 1 ? ", " : " ") + FormatValue(std::round(r.time[k]));
  }
  label += " s";
  // Bow, starboard shoulder, starboard stern, port stern, port shoulder, bow: {B} in (m).
  constexpr double kHull[6][2] = {{0.5, 0.0},   {0.2, 0.5},  {-0.5, 0.5},
                                  {-0.5, -0.5}, {0.2, -0.5}, {0.5, 0.0}};
  for (int i = 1; i <= kInstants; ++i) {
    const std::size_t k = (r.time.size() - 1) * static_cast<std::size_t>(i) / (kInstants + 1);
    for (const std::string& n : names) {
      const double north = columns(n, Signal::kX)[k], east = columns(n, Signal::kY)[k],
                   psi = columns(n, Signal::kPsi)[k];
      if (!std::isfinite(north) || !std::isfinite(east) || !std::isfinite(psi)) continue;
      Series hull;
      hull.color = "#000000";
      hull.label = panel->series.empty() || panel->series.back().color != "#000000" ? label : "";
      for (const auto& [bx, by] : kHull) {
        const double xb = bx * length, yb = by * 2.0 * width;
        hull.x.push_back(north + xb * std::cos(psi) - yb * std::sin(psi));
        hull.y.push_back(east + xb * std::sin(psi) + yb * std::cos(psi));
      }
      panel->series.push_back(std::move(hull));
    }
  }
}

// The panels of Fig. 7.1 for one vehicle: trajectory, tracking error, speeds, yaw rate.
std::vector<Panel> TrackingPanels(const ColumnIndex& columns, const std::string& name) {
  const auto col = [&](Signal signal) -> const std::vector<double>& {
    return columns(name, signal);
  };
  const std::vector<double>& t = columns.result().time;
  Panel trajectory{"(a) Trajectories: " + name, "Northing (m)", "Easting (m)", {}, true, true};
  Series desired = ViewSeries("Desired trajectory", col(Signal::kPdX), col(Signal::kPdY));
  desired.dashed = true;
  trajectory.series = {desired, ViewSeries("Trajectory", col(Signal::kX), col(Signal::kY))};
  Series start = MakeSeries("Start", {col(Signal::kX).front()}, {col(Signal::kY).front()});
  start.markers = true;
  trajectory.series.push_back(start);
  AppendOutlines(&trajectory, columns, {name});

  // The tracking error after the initial transient (from the first row with |e| < 0.5 m): at
  // the scale of a 10 m start the centimetres of the steady state would not show. The
  // transient is in (a).
  const std::vector<double>& e_norm = col(Signal::kE);
  std::size_t from = 0;
  while (from < e_norm.size() && !(e_norm[from] < 0.5)) ++from;
  if (from == e_norm.size()) from = 0;
  const auto tail = [&](const std::vector<double>& v) {
    return std::vector<double>(v.begin() + static_cast<std::ptrdiff_t>(from), v.end());
  };
  const std::string after =
      from > 0 ? ", from t = " + FormatValue(std::round(t[from])) + " s (after the transient)" : "";
  Panel error{
      "(b) Tracking error in {B}" + after, "Time (s)", "Tracking error (m)", {}, false, false};
  error.series = {MakeSeries("e_x", tail(t), tail(col(Signal::kEX))),
                  MakeSeries("e_y", tail(t), tail(col(Signal::kEY))),
                  MakeSeries("|e|", tail(t), tail(e_norm))};
  Panel speeds{"(c) Surge and sway speeds", "Time (s)", "Speed (m/s)", {}, false, false};
  Series u_d = ViewSeries("u_d", t, col(Signal::kUD));
  u_d.dashed = true;
  speeds.series = {ViewSeries("u", t, col(Signal::kU)), u_d, ViewSeries("v", t, col(Signal::kV))};
  Panel yaw{"(d) Yaw rate", "Time (s)", "Yaw rate (deg/s)", {}, false, false};
  Series r_d = MakeSeries("r_d", t, col(Signal::kRD), kRadToDeg);
  r_d.dashed = true;
  yaw.series = {MakeSeries("r", t, col(Signal::kR), kRadToDeg), r_d};
  return {trajectory, error, speeds, yaw};
}

// Figs. 7.2 and 7.4: the whole formation: trajectories, |e| per vehicle, the followers'
// estimates (Vc_hat or d_hat, North and East) and headings.
std::vector<Panel> FormationPanels(const ColumnIndex& columns) {
  const SimulationResult& r = columns.result();
  const std::vector<double>& t = r.time;
  Panel trajectories{"(a) Trajectories", "Northing (m)", "Easting (m)", {}, true, true};
  Panel errors{"(b) Tracking error |e|", "Time (s)", "|e| (m)", {}, false, false};
  Panel estimates{"(c) Estimates: Vc_hat (relative position), d_hat (ranges)",
                  "Time (s)",
                  "Estimate (m/s)",
                  {},
                  false,
                  false};
  Panel headings{"(d) Headings", "Time (s)", "Heading (deg)", {}, false, false};
  for (const VehicleSummary& v : r.vehicles) {
    const std::string& n = v.name;
    trajectories.series.push_back(ViewSeries(n, columns(n, Signal::kX), columns(n, Signal::kY)));
    errors.series.push_back(ViewSeries(n, t, columns(n, Signal::kE)));
    Series heading;
    heading.label = n;
    heading.x_view = &t;
    heading.y = UnwrappedDegrees(columns(n, Signal::kPsi));
    headings.series.push_back(std::move(heading));
    const bool relative = v.role == "relative-position";
    const char* estimate = relative ? "vc_hat" : v.role == "ranges" ? "d_hat" : nullptr;
    if (estimate != nullptr) {
      estimates.series.push_back(ViewSeries(
          n + " " + estimate + " N", t, columns(n, relative ? Signal::kVcHatX : Signal::kDHatX)));
      Series east = ViewSeries(n + " " + estimate + " E", t,
                               columns(n, relative ? Signal::kVcHatY : Signal::kDHatY));
      east.dashed = true;
      estimates.series.push_back(east);
    }
  }
  // The desired paths last, dashed, in grey: the leader's mission and each follower's target.
  for (const VehicleSummary& v : r.vehicles) {
    Series target = ViewSeries(v.name + " target", columns(v.name, Signal::kPdX),
                               columns(v.name, Signal::kPdY));
    target.dashed = true;
    target.color = "#999999";
    target.label = v.role == "leader" ? "desired paths" : "";
    trajectories.series.push_back(target);
  }
  std::vector<std::string> names;
  for (const VehicleSummary& v : r.vehicles) names.push_back(v.name);
  AppendOutlines(&trajectories, columns, names);
  return {trajectories, errors, estimates, headings};
}

// Figs. 7.5 and 7.8 under the Ch. 6 realism: true against estimated positions, the tracking
// errors along xB and yB (true and as the vehicle believes them), and the estimates.
std::vector<Panel> TrialPanels(const ColumnIndex& columns) {
  const SimulationResult& r = columns.result();
  const std::vector<double>& t = r.time;
  Panel trajectories{
      "(a) Trajectories: true and estimated", "Northing (m)", "Easting (m)", {}, true, true};
  Panel errors{"(b) Tracking errors along xB and yB (true; dashed: believed)",
               "Time (s)",
               "Error (m)",
               {},
               false,
               false};
  Panel estimates{"(c) Estimates: Vc_hat (relative position), d_hat (ranges)",
                  "Time (s)",
                  "Estimate (m/s)",
                  {},
                  false,
                  false};
  Panel fixes{"(d) Fixes fused (solid) and rejected by the gate (dashed)",
              "Time (s)",
              "Fixes (count)",
              {},
              false,
              false};
  for (const VehicleSummary& v : r.vehicles) {
    const std::string& n = v.name;
    trajectories.series.push_back(ViewSeries(n, columns(n, Signal::kX), columns(n, Signal::kY)));
    if (v.role == "leader") continue;
    Series estimated =
        ViewSeries(n + " (estimated)", columns(n, Signal::kPHatX), columns(n, Signal::kPHatY));
    estimated.dashed = true;
    trajectories.series.push_back(estimated);
    errors.series.push_back(ViewSeries(n + " along xB", t, columns(n, Signal::kEX)));
    errors.series.push_back(ViewSeries(n + " along yB", t, columns(n, Signal::kEY)));
    Series believed = ViewSeries(n + " believed along xB", t, columns(n, Signal::kEHatX));
    believed.dashed = true;
    errors.series.push_back(believed);
    const bool relative = v.role == "relative-position";
    estimates.series.push_back(
        ViewSeries(n + " N", t, columns(n, relative ? Signal::kVcHatX : Signal::kDHatX)));
    Series east = ViewSeries(n + " E", t, columns(n, relative ? Signal::kVcHatY : Signal::kDHatY));
    east.dashed = true;
    estimates.series.push_back(east);
    fixes.series.push_back(ViewSeries(n + " fused", t, columns(n, Signal::kFused)));
    Series rejected = ViewSeries(n + " rejected", t, columns(n, Signal::kRejected));
    rejected.dashed = true;
    fixes.series.push_back(rejected);
  }
  std::vector<std::string> names;
  for (const VehicleSummary& v : r.vehicles) names.push_back(v.name);
  AppendOutlines(&trajectories, columns, names);
  return {trajectories, errors, estimates, fixes};
}

}  // namespace

std::vector<double> UnwrappedDegrees(const std::vector<double>& psi) {
  std::vector<double> out(psi.size());
  double previous = NAN;  // the last finite psi, and its unwrapped degrees
  double previous_out = NAN;
  for (std::size_t k = 0; k < psi.size(); ++k) {
    if (!std::isfinite(psi[k])) {
      out[k] = NAN;
      continue;
    }
    out[k] = std::isnan(previous)
                 ? std::fmod(std::fmod(psi[k] * kRadToDeg, 360.0) + 360.0, 360.0)
                 : previous_out + std::remainder(psi[k] - previous, 2.0 * math::kPi) * kRadToDeg;
    previous = psi[k];
    previous_out = out[k];
  }
  return out;
}

namespace {

std::string CsvHeader(const SimulationResult& r) {
  std::string out = "t";
  for (const std::string& name : r.column_names) {
    out += ',';
    out += name;
  }
  out += '\n';
  return out;
}

void AppendCsvRow(std::string& out, const SimulationResult& r, std::size_t k) {
  AppendValue(out, r.time[k]);
  for (const std::vector<double>& c : r.columns) {
    out += ',';
    AppendValue(out, c[k]);
  }
  out += '\n';
}

}  // namespace

std::string FormatTimeseriesCsv(const SimulationResult& r) {
  std::string out = CsvHeader(r);
  // About 12 bytes a number: one allocation for most runs.
  out.reserve(out.size() + r.time.size() * (r.columns.size() + 1) * 12);
  for (std::size_t k = 0; k < r.time.size(); ++k) AppendCsvRow(out, r, k);
  return out;
}

void WriteTimeseriesCsv(const SimulationResult& r, const std::string& path) {
  constexpr std::size_t kChunk = std::size_t{1} << 20;
  AtomicFileWriter file(path);
  std::string buffer = CsvHeader(r);
  buffer.reserve(kChunk +
                 (r.columns.size() + 1) * 24);  // a chunk and one more row, without reallocation
  for (std::size_t k = 0; k < r.time.size(); ++k) {
    AppendCsvRow(buffer, r, k);
    if (buffer.size() >= kChunk) {
      file.Append(buffer);
      buffer.clear();
    }
  }
  file.Append(buffer);
  file.Commit();
}

FigureSet DefaultFigureSet(std::size_t vehicles) {
  return vehicles <= kPerVehicleFiguresUpTo ? FigureSet::kAll : FigureSet::kFormation;
}

std::string_view ToString(FigureSet figures) {
  switch (figures) {
    case FigureSet::kNone:
      return "none";
    case FigureSet::kFormation:
      return "formation";
    case FigureSet::kAll:
      return "all";
  }
  return "all";
}

FigureSet ParseFigureSet(const std::string& value, const std::string& option) {
  for (const FigureSet f : {FigureSet::kNone, FigureSet::kFormation, FigureSet::kAll}) {
    if (value == ToString(f)) return f;
  }
  ThrowParameterError(option, value, "must be one of none, formation, all");
}

std::string FormatSummaryJson(const Scenario& scenario, const SimulationResult& r,
                              const std::map<std::string, std::string>& sections) {
  nlohmann::json j;
  j["scenario"] = scenario.name;
  j["title"] = scenario.title;
  j["dt"] = r.dt;
  j["duration"] = r.duration;
  j["vehicles"] = nlohmann::json::array();
  j["information_flow"] = r.information_flow;
  if (scenario.realism.enabled) {
    j["realism"] = {{"seed", scenario.realism.seed},
                    {"control_rate", scenario.realism.control_rate},
                    {"tdma_cycle", scenario.realism.acoustic.cycle},
                    {"loss_probability", scenario.realism.acoustic.loss_probability}};
  }
  if (r.diverged) j["diverged"] = {{"vehicle", r.diverged_vehicle}, {"t", r.diverged_time}};
  for (const VehicleSummary& v : r.vehicles) {
    nlohmann::json jv;
    jv["name"] = v.name;
    jv["role"] = v.role;
    jv["controller"] = v.controller;
    jv["outer_loop"] = v.outer_loop;
    jv["inner_loop"] = v.inner_loop;
    jv["segments"] = nlohmann::json::array();
    double max_e = 0.0;
    for (const SegmentSummary& s : v.segments) {
      max_e = std::max(max_e, s.max_e);
      jv["segments"].push_back({{"segment", s.segment},
                                {"kind", s.kind},
                                {"t_start", io::JsonNumber(s.t_start)},
                                {"t_end", io::JsonNumber(s.t_end)},
                                {"max_e", io::JsonNumber(s.max_e)},
                                {"rms_e", io::JsonNumber(s.rms_e)},
                                {"final_e", io::JsonNumber(s.final_e)},
                                {"max_u_tilde", io::JsonNumber(s.max_u_tilde)},
                                {"max_r_tilde", io::JsonNumber(s.max_r_tilde)}});
      if (s.has_estimate) {
        jv["segments"].back()["max_estimate_error"] = io::JsonNumber(s.max_estimate_error);
        jv["segments"].back()["final_estimate_error"] = io::JsonNumber(s.final_estimate_error);
      }
    }
    if (v.trial.present) {
      const TrialSummary& k = v.trial;
      jv["trial"] = {{"fused", k.fused},
                     {"rejected_outlier", k.rejected_outlier},
                     {"too_old", k.too_old},
                     {"from_future", k.from_future},
                     {"not_finite", k.not_finite},
                     {"localisation_skipped", k.localisation_skipped},
                     {"invalid_commands", k.invalid_commands},
                     {"reinitialisations", k.reinitialisations},
                     {"sensor_faults", k.sensor_faults},
                     {"waiting_ticks", k.waiting_ticks},
                     {"messages_delivered", k.messages_delivered},
                     {"messages_lost", k.messages_lost},
                     {"outliers_injected", k.outliers_injected}};
    }
    jv["max_e"] = io::JsonNumber(max_e);
    jv["final_e"] =
        v.segments.empty() ? nlohmann::json() : io::JsonNumber(v.segments.back().final_e);
    j["vehicles"].push_back(jv);
  }
  for (const auto& [key, text] : sections) j[key] = nlohmann::json::parse(text);
  return j.dump(2) + "\n";
}

std::vector<std::string> WriteSimulationOutputs(
    const Scenario& scenario, const SimulationResult& r, const std::string& dir,
    const std::map<std::string, std::string>& sections) {
  OutputOptions options;
  options.sections = sections;
  return WriteSimulationOutputs(scenario, r, dir, options);
}

std::vector<std::string> WriteSimulationOutputs(const Scenario& scenario, const SimulationResult& r,
                                                const std::string& dir,
                                                const OutputOptions& output) {
  const FigureSet drawn = output.figures.value_or(DefaultFigureSet(r.vehicles.size()));
  const std::filesystem::path base(dir);
  std::vector<std::string> written;
  auto write = [&](const std::string& file, const std::string& content) {
    const std::string path = (base / file).string();
    WriteFileAtomically(path, content);
    written.push_back(path);
  };
  if (output.timeseries) {
    const std::string csv = (base / "timeseries.csv").string();
    WriteTimeseriesCsv(r, csv);
    written.push_back(csv);
  }
  write("summary.json", FormatSummaryJson(scenario, r, output.sections));
  write("scenario.yaml", EmitScenarioYaml(scenario));
  if (drawn == FigureSet::kNone) return written;
  const ColumnIndex columns(r);
  // One vehicle is the whole run: its figures are the formation-level ones.
  const bool per_vehicle = drawn == FigureSet::kAll || r.vehicles.size() == 1;
  for (const VehicleSummary& v : r.vehicles) {
    if (!per_vehicle) break;
    const std::vector<Panel> panels = TrackingPanels(columns, v.name);
    const std::string prefix = r.vehicles.size() == 1 ? "" : v.name + "_";
    static const char* kPanelFiles[] = {"trajectory.svg", "tracking_error.svg", "speeds.svg",
                                        "yaw_rate.svg"};
    for (std::size_t i = 0; i < panels.size(); ++i) {
      const std::string path = (base / (prefix + kPanelFiles[i])).string();
      WriteSvgFigure(path, {panels[i]});
      written.push_back(path);
    }
    FigureOptions options;
    options.columns = 2;
    options.title = scenario.title.empty() ? scenario.name : scenario.title;
    const std::string path = (base / (prefix + "tracking.svg")).string();
    WriteSvgFigure(path, panels, options);
    written.push_back(path);
  }
  if (scenario.realism.enabled) {
    FigureOptions options;
    options.columns = 2;
    options.panel_width = 620;
    options.panel_height = 380;
    options.title =
        (scenario.title.empty() ? scenario.name : scenario.title) + ": filters and estimates";
    const std::string path = (base / "trial.svg").string();
    WriteSvgFigure(path, TrialPanels(columns), options);
    written.push_back(path);
  }
  if (r.vehicles.size() > 1) {
    FigureOptions options;
    options.columns = 2;
    options.panel_width = 620;
    options.panel_height = 380;
    options.title = scenario.title.empty() ? scenario.name : scenario.title;
    const std::string path = (base / "formation.svg").string();
    WriteSvgFigure(path, FormationPanels(columns), options);
    written.push_back(path);
  }
  return written;
}

}  // namespace shoal::io
