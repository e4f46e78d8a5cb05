// geometry.json and the SVG figures of `shoal geometry`.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include <nlohmann/json.hpp>

#include "checks/geometry/analysis.h"
#include "core/io/atomic_file.h"
#include "core/io/svg_plot.h"
#include "core/io/json_number.h"

namespace shoal::geometry {

namespace {

using Json = nlohmann::ordered_json;
constexpr double kDeg = 180.0 / 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A number, or null when it is not finite (JSON has no infinity or NaN).
Json Point(const Vector2<double>& p) {
  return Json::array({io::JsonNumber<Json>(p(0)), io::JsonNumber<Json>(p(1))});
}
const std::string& Name(const GeometryReport& r, int i) {
  return r.names[static_cast<std::size_t>(i)];
}

Json SeparationJson(const GeometryReport& r) {
  const SeparationReport& s = r.separation;
  Json out;
  out["model"] =
      "footprints are oriented rectangles; between samples positions move linearly and headings "
      "turn "
      "linearly; distances are lower bounds (midpoint headings minus a rotation allowance), exact "
      "for "
      "constant headings";
  out["search_radius"] = r.separation_options.search_radius;
  out["min_separation"] = r.separation_options.min_separation
                              ? Json(*r.separation_options.min_separation)
                              : Json(nullptr);
  out["verdict"] = !r.separation_options.min_separation
                       ? "not checked"
                       : (s.violations.empty() ? "passed" : "failed");
  if (s.minimum >= 0) {
    const ClosestApproach& m = s.pairs[static_cast<std::size_t>(s.minimum)];
    out["minimum"] = {
        {"a", Name(r, m.i)}, {"b", Name(r, m.j)}, {"distance", m.distance}, {"t", m.t}};
  } else {
    out["minimum"] = nullptr;
  }
  Json pairs = Json::array();
  for (const ClosestApproach& c : s.pairs) {
    pairs.push_back({{"a", Name(r, c.i)},
                     {"b", Name(r, c.j)},
                     {"distance", c.distance},
                     {"t", c.t},
                     {"contact", c.contact},
                     {"centre_distance", (c.p_i - c.p_j).norm()},
                     {"p_a", Point(c.p_i)},
                     {"p_b", Point(c.p_j)}});
  }
  out["pairs"] = pairs;
  out["pairs_beyond_search_radius"] = s.pairs_beyond;
  Json violations = Json::array();
  for (const SeparationViolation& v : s.violations) {
    violations.push_back({{"a", Name(r, v.i)},
                          {"b", Name(r, v.j)},
                          {"t_start", v.t_start},
                          {"t_end", v.t_end},
                          {"t_min", v.t_min},
                          {"min_distance", v.min_distance}});
  }
  out["violations"] = violations;
  return out;
}

Json DesignJson(const GeometryReport& r) {
  const FormationDesignReport& d = r.design;
  Json out;
  out["model"] =
      "steady state: the leader on a path of constant curvature kappa, |kappa| <= "
      "1/min_turn_radius, for "
      "longer than every dx; closed form for leader/strategy-3 pairs, confirmed by constructing "
      "the targets "
      "with (5.7)/(5.35) and CGAL's exact kernel";
  out["min_turn_radius"] = io::JsonNumber<Json>(d.min_turn_radius);
  out["samples"] = d.samples;
  Json pairs = Json::array();
  for (const DesignPair& p : d.pairs) {
    pairs.push_back({{"a", Name(r, p.i)},
                     {"b", Name(r, p.j)},
                     {"min_distance", p.min_distance},
                     {"kappa_at_min", p.kappa_at_min},
                     {"turn_radius_at_min",
                      io::JsonNumber<Json>(p.kappa_at_min == 0.0 ? kNaN : 1.0 / p.kappa_at_min)},
                     {"analytic_min", io::JsonNumber<Json>(p.analytic_min)},
                     {"analytic_kappa", io::JsonNumber<Json>(p.analytic_kappa)},
                     {"max_discrepancy", io::JsonNumber<Json>(p.max_discrepancy)}});
  }
  out["pairs"] = pairs;
  out["skipped"] = d.skipped;
  return out;
}

Json CertifiedJson(const GeometryReport& r) {
  if (!r.certified) return Json(nullptr);
  const CertifiedSeparation& c = *r.certified;
  Json out;
  out["verdict"] = c.verdict;
  out["standing"] = c.standing.empty() ? Json(nullptr) : Json(c.standing);
  out["rests_on"] = c.rests_on;
  out["detail"] = c.detail;
  out["from"] = c.from;
  Json balls = Json::array();
  for (const VehicleBall& b : c.balls) {
    Json provenance;
    for (const auto& [k, v] : b.provenance)
      provenance[k] = {{"source", proofs::ToString(v.source)}, {"detail", v.detail}};
    Json bounds = {{"u_tilde", b.bounds.u_tilde}, {"v", b.bounds.v}, {"d_tilde", b.bounds.d_tilde}};
    if (b.bounds.w >= 0.0) bounds["w"] = b.bounds.w;
    balls.push_back({{"vehicle", b.name},
                     {"bounds", bounds},
                     {"provenance", provenance},
                     {"prop42_verdict", b.prop42_verdict},
                     {"prop42_detail", b.prop42_detail},
                     {"ultimate_bound_e", io::JsonNumber<Json>(b.ultimate_bound_e)},
                     {"footprint_circumradius", b.circumradius},
                     {"chord_allowance", b.chord_allowance},
                     {"radius", io::JsonNumber<Json>(b.radius)},
                     {"measured_max_e_after_from", b.max_e_after_from},
                     {"t_measured_max_e", b.t_max_e}});
  }
  out["balls"] = balls;
  if (c.proof_ran) {
    const BallSeparationResult& p = c.proof;
    out["proof"] = {
        {"passed", p.passed},
        {"certified_margin", p.margin},
        {"horizon", p.horizon},
        {"margin_pair",
         p.margin_i >= 0 ? Json::array({Name(r, p.margin_i), Name(r, p.margin_j)}) : Json(nullptr)},
        {"margin_t", p.margin_t},
        {"intervals", p.intervals},
        {"exact_predicates", p.predicates}};
    if (!p.passed) {
      out["proof"]["first_failure"] = {{"a", Name(r, p.fail_i)},
                                       {"b", Name(r, p.fail_j)},
                                       {"t_start", p.fail_t_start},
                                       {"t_end", p.fail_t_end},
                                       {"margin", p.fail_margin}};
    }
  } else {
    out["proof"] = nullptr;
  }
  out["assumptions"] = c.assumptions;
  return out;
}

// The conditioning along the mission at about 1 Hz (every sample is in the SVG).
Json ConditioningSeries(const GeometryReport& r, const RangeFollowerGeometry& g) {
  Json t = Json::array(), angle = Json::array(), gdop = Json::array();
  double next = r.tracks.t.front();
  for (std::size_t k = 0; k < r.tracks.t.size(); ++k) {
    if (r.tracks.t[k] < next && k + 1 < r.tracks.t.size()) continue;
    next = r.tracks.t[k] + 1.0;
    t.push_back(r.tracks.t[k]);
    angle.push_back(g.angle[k] * kDeg);
    gdop.push_back(io::JsonNumber<Json>(g.gdop[k]));
  }
  return {{"t", t}, {"angle_deg", angle}, {"gdop", gdop}};
}

Json RangesJson(const GeometryReport& r) {
  Json out = Json::array();
  for (const RangeFollowerReport& f : r.ranges) {
    const RangeFollowerGeometry& g = f.geometry;
    Json weak = Json::array();
    for (const WeakStretch& w : g.weak) {
      weak.push_back({{"t_start", w.t_start},
                      {"t_end", w.t_end},
                      {"min_angle_deg", w.min_angle * kDeg},
                      {"t_min", w.t_min}});
    }
    out.push_back({{"follower", Name(r, f.follower)},
                   {"leader1", Name(r, f.leader1)},
                   {"leader2", Name(r, f.leader2)},
                   {"min_tangency_angle_deg", g.min_angle * kDeg},
                   {"t_min_tangency_angle", g.t_min_angle},
                   {"max_gdop", io::JsonNumber<Json>(g.max_gdop)},
                   {"side_disagreements_double_vs_exact", g.side_disagreements},
                   {"side_changes",
                    [&] {
                      long changes = 0;
                      for (std::size_t k = 1; k < g.side.size(); ++k)
                        changes += g.side[k] != g.side[k - 1];
                      return changes;
                    }()},
                   {"weak_stretches", weak},
                   {"along_mission", ConditioningSeries(r, g)}});
  }
  return out;
}

Json AcousticJson(const GeometryReport& r) {
  const AcousticReport& a = r.acoustic;
  Json out;
  out["gcv"] = a.gcv >= 0 ? Json(Name(r, a.gcv)) : Json(nullptr);
  out["range"] = a.range;
  out["verdict"] = a.gcv < 0 ? "not checked" : (a.violations == 0 ? "passed" : "failed");
  Json served = Json::array();
  for (std::size_t s = 0; s < a.served.size(); ++s) {
    Json violations = Json::array();
    for (const ReachViolation& v : a.reach[s].violations) {
      violations.push_back({{"t_start", v.t_start},
                            {"t_end", v.t_end},
                            {"max_distance", v.max_distance},
                            {"t_max", v.t_max}});
    }
    served.push_back({{"vehicle", Name(r, a.served[s])},
                      {"max_distance", a.reach[s].max_distance},
                      {"t_max", a.reach[s].t_max},
                      {"violations", violations}});
  }
  out["served"] = served;
  return out;
}

io::Panel MakePanel(const std::string& title, const std::string& x_label,
                    const std::string& y_label) {
  io::Panel panel;
  panel.title = title;
  panel.x_label = x_label;
  panel.y_label = y_label;
  return panel;
}

// A horizontal dashed red line at y over the run (a threshold).
io::Series Threshold(const GeometryReport& r, double y, const std::string& label) {
  io::Series line;
  line.label = label;
  line.dashed = true;
  line.color = "#d62728";
  line.x = {r.tracks.t.front(), r.tracks.t.back()};
  line.y = {y, y};
  return line;
}

// Paths with the closest approaches (and violations) and the weak-localisation stretches.
io::Panel MapPanel(const GeometryReport& r) {
  io::Panel map =
      MakePanel("Paths, closest approaches and weak localisation", "North (m)", "East (m)");
  map.equal_aspect = true;
  map.swap_xy = true;
  const std::size_t labelled = 8;
  for (std::size_t i = 0; i < r.tracks.vehicles.size(); ++i) {
    io::Series s;
    s.label = i < labelled ? r.names[i] : "";
    for (const VehiclePose& p : r.tracks.vehicles[i].poses) {
      s.x.push_back(p.p(0));
      s.y.push_back(p.p(1));
    }
    map.series.push_back(std::move(s));
  }
  io::Series weak;
  weak.label = "weak localisation";
  weak.color = "#d62728";
  for (const RangeFollowerReport& f : r.ranges) {
    const std::vector<VehiclePose>& poses =
        r.tracks.vehicles[static_cast<std::size_t>(f.follower)].poses;
    for (const WeakStretch& w : f.geometry.weak) {
      for (std::size_t k = 0; k < r.tracks.t.size(); ++k) {
        if (r.tracks.t[k] >= w.t_start && r.tracks.t[k] <= w.t_end) {
          weak.x.push_back(poses[k].p(0));
          weak.y.push_back(poses[k].p(1));
        }
      }
      weak.x.push_back(kNaN);
      weak.y.push_back(kNaN);
    }
  }
  if (!weak.x.empty()) map.series.push_back(std::move(weak));
  // The closest approach of each pair (the 12 closest when there are more).
  std::vector<const ClosestApproach*> closest;
  for (const ClosestApproach& c : r.separation.pairs) closest.push_back(&c);
  std::sort(closest.begin(), closest.end(),
            [](auto* a, auto* b) { return a->distance < b->distance; });
  if (closest.size() > 12) closest.resize(12);
  io::Series marks;
  marks.label = "closest approach per pair";
  marks.markers = true;
  marks.color = "#000000";
  for (const ClosestApproach* c : closest) {
    for (const Vector2<double>& p : {c->p_i, c->p_j}) {
      marks.x.push_back(p(0));
      marks.y.push_back(p(1));
    }
  }
  if (!marks.x.empty()) map.series.push_back(std::move(marks));
  return map;
}

io::Panel SeparationPanel(const GeometryReport& r) {
  io::Panel panel = MakePanel("Footprint separation, closest pairs", "Time (s)", "Distance (m)");
  const SeparationReport& s = r.separation;
  std::vector<std::size_t> order(s.series.size());
  for (std::size_t p = 0; p < order.size(); ++p) order[p] = p;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return s.pairs[a].distance < s.pairs[b].distance;
  });
  if (order.size() > 6) order.resize(6);  // the six closest pairs
  for (std::size_t p : order) {
    io::Series line;
    line.label = Name(r, s.pairs[p].i) + "-" + Name(r, s.pairs[p].j);
    for (std::size_t k = 0; k < s.series[p].size(); ++k) {
      const double t1 = k + 1 < r.tracks.t.size() ? r.tracks.t[k + 1] : r.tracks.t[k];
      line.x.push_back(0.5 * (r.tracks.t[k] + t1));
      line.y.push_back(s.series[p][k]);
    }
    panel.series.push_back(std::move(line));
  }
  if (r.separation_options.min_separation) {
    panel.series.push_back(Threshold(r, *r.separation_options.min_separation, "safety radius"));
  }
  return panel;
}

io::Panel ConditioningPanel(const GeometryReport& r) {
  io::Panel panel =
      MakePanel("Range-circle intersection angle (0, 180 deg: tangent)", "Time (s)", "Angle (deg)");
  for (const RangeFollowerReport& f : r.ranges) {
    io::Series s;
    s.label = Name(r, f.follower);
    s.x = r.tracks.t;
    for (double a : f.geometry.angle) s.y.push_back(a * kDeg);
    panel.series.push_back(std::move(s));
  }
  panel.series.push_back(Threshold(r, r.weak_angle * kDeg, "weak below / above"));
  panel.series.push_back(Threshold(r, 180.0 - r.weak_angle * kDeg, ""));
  return panel;
}

}  // namespace

std::string FormatGeometryJson(const GeometryReport& r) {
  Json out;
  out["scenario"] = r.scenario;
  out["title"] = r.title;
  out["vehicles"] = Json::array();
  for (std::size_t i = 0; i < r.names.size(); ++i) {
    const Footprint& f = r.tracks.vehicles[i].footprint;
    out["vehicles"].push_back(
        {{"name", r.names[i]}, {"footprint", {{"length", f.length}, {"width", f.width}}}});
  }
  out["samples"] = r.tracks.t.size();
  out["diverged"] = r.diverged;
  out["separation"] = SeparationJson(r);
  out["formation_design"] = DesignJson(r);
  out["certified_separation"] = CertifiedJson(r);
  out["range_only"] = {{"weak_angle_deg", r.weak_angle * kDeg}, {"followers", RangesJson(r)}};
  out["acoustic_reach"] = AcousticJson(r);
  out["exit_code"] = r.ExitCode();
  return out.dump(2) + "\n";
}

std::vector<std::string> WriteGeometryOutputs(const GeometryReport& report,
                                              const std::string& dir) {
  std::filesystem::create_directories(dir);
  const std::filesystem::path base(dir);
  std::vector<std::string> files;
  auto write = [&](const std::string& name, const std::string& text) {
    const std::string path = (base / name).string();
    io::WriteFileAtomically(path, text);
    files.push_back(path);
  };
  write("geometry.json", FormatGeometryJson(report));
  const io::Panel map = MapPanel(report);
  const io::Panel separation = SeparationPanel(report);
  std::vector<io::Panel> all = {map, separation};
  io::FigureOptions options;
  options.columns = 1;
  options.panel_height = 360;
  auto svg = [&](const std::string& name, const std::vector<io::Panel>& panels,
                 const std::string& title) {
    io::FigureOptions o = options;
    o.title = title;
    const std::string path = (base / name).string();
    io::WriteSvgFigure(path, panels, o);
    files.push_back(path);
  };
  svg("closest_approaches.svg", all, report.title);
  if (!report.ranges.empty()) {
    const io::Panel conditioning = ConditioningPanel(report);
    svg("conditioning.svg", {map, conditioning}, report.title);
    all.push_back(conditioning);
  }
  svg("geometry.svg", all, report.title);
  return files;
}

}  // namespace shoal::geometry
