// `shoal geometry`: separation, formation design, certified separation, range-only geometry and
// acoustic reach of a simulated scenario (checks/geometry/analysis.h, docs/geometry.md).
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <string>
#include <vector>

#include "checks/cli/commands.h"
#include "checks/geometry/analysis.h"
#include "core/common/validate.h"
#include "core/io/output_folder.h"
#include "core/io/scenario_yaml.h"
#include "core/sim/simulation.h"

namespace shoal::cli {

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// A number of a list option's value, or a ParameterError naming the option, the value and the form.
double ParseNumber(const std::string& text, const std::string& option, const std::string& value,
                   const std::string& form) {
  char* end = nullptr;
  errno = 0;
  const double x = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE) {
    ThrowParameterError(option, value, "expected " + form);
  }
  return x;
}

// "LxW" (metres) -> footprint, validated.
geometry::Footprint ParseFootprint(const std::string& text, const std::string& option) {
  const std::size_t x = text.find('x');
  if (x == std::string::npos)
    ThrowParameterError(option, text, "expected LENGTHxWIDTH in metres, e.g. 1.0x0.45");
  geometry::Footprint f;
  f.length = ParseNumber(text.substr(0, x), option, text, "LENGTHxWIDTH in metres, e.g. 1.0x0.45");
  f.width = ParseNumber(text.substr(x + 1), option, text, "LENGTHxWIDTH in metres, e.g. 1.0x0.45");
  geometry::ValidateFootprint(f, option);
  return f;
}

// "NAME=REST" -> (NAME, REST).
std::pair<std::string, std::string> SplitAssignment(const std::string& text,
                                                    const std::string& option,
                                                    const std::string& form) {
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0) ThrowParameterError(option, text, "expected " + form);
  return {text.substr(0, eq), text.substr(eq + 1)};
}

void PrintReport(const geometry::GeometryReport& r) {
  auto name = [&](int i) { return r.names[static_cast<std::size_t>(i)]; };
  std::cout << std::fixed << std::setprecision(3);
  const geometry::SeparationReport& s = r.separation;
  std::cout << "separation (footprints, continuous time):\n";
  for (const geometry::ClosestApproach& c : s.pairs) {
    std::cout << "  " << std::left << std::setw(12) << (name(c.i) + "-" + name(c.j)) << std::right
              << std::setw(9) << c.distance << " m at t = " << std::setw(8) << c.t << " s"
              << (c.contact ? "  CONTACT" : "") << "\n";
  }
  if (s.pairs_beyond > 0) {
    std::cout << "  " << s.pairs_beyond << " pair(s) never within "
              << r.separation_options.search_radius << " m\n";
  }
  if (r.separation_options.min_separation) {
    std::cout << "  safety radius " << *r.separation_options.min_separation
              << " m: " << (s.violations.empty() ? "kept" : "VIOLATED") << "\n";
    for (const geometry::SeparationViolation& v : s.violations) {
      std::cout << "    " << name(v.i) << "-" << name(v.j) << " from t = " << v.t_start << " to "
                << v.t_end << " s, min " << v.min_distance << " m at t = " << v.t_min << " s\n";
    }
  }
  std::cout << "formation design (targets, turn radius >= " << r.design.min_turn_radius << " m):\n";
  for (const geometry::DesignPair& p : r.design.pairs) {
    std::cout << "  " << std::left << std::setw(12) << (name(p.i) + "-" + name(p.j)) << std::right
              << std::setw(9) << p.min_distance << " m at kappa = " << std::setprecision(4)
              << p.kappa_at_min << " 1/m" << std::setprecision(3);
    if (!std::isnan(p.analytic_min)) std::cout << "  (closed form " << p.analytic_min << " m)";
    std::cout << "\n";
  }
  for (const std::string& skipped : r.design.skipped) std::cout << "  skipped " << skipped << "\n";
  if (r.certified) {
    const geometry::CertifiedSeparation& c = *r.certified;
    std::cout << "certified separation from t = " << c.from << " s:\n";
    for (const geometry::VehicleBall& b : c.balls) {
      std::cout << "  " << std::left << std::setw(8) << b.name << std::right << " bounds u~ "
                << b.bounds.u_tilde << " v " << b.bounds.v << " d~ " << b.bounds.d_tilde;
      if (b.bounds.w >= 0.0) std::cout << " |w| " << b.bounds.w;
      std::cout << "  Prop. 4.2 " << b.prop42_verdict << "  |e| <= " << b.ultimate_bound_e
                << " m, ball + footprint " << b.radius << " m\n";
    }
    std::cout << "  verdict: " << c.verdict << (c.standing == "conditional" ? ", conditional" : "")
              << ": " << c.detail << "\n";
    if (!c.rests_on.empty()) {
      std::cout
          << "  conditional: it rests on " << c.rests_on.size()
          << " measured or assumed input bounds (geometry.json certified_separation.rests_on)\n";
    }
  }
  for (const geometry::RangeFollowerReport& f : r.ranges) {
    const geometry::RangeFollowerGeometry& g = f.geometry;
    std::cout << "range-only " << name(f.follower) << " (leaders " << name(f.leader1) << ", "
              << name(f.leader2) << "): min angle to tangency " << g.min_angle / kDeg
              << " deg at t = " << g.t_min_angle << " s, max GDOP " << g.max_gdop << ", "
              << g.weak.size() << " weak stretch(es)\n";
    for (const geometry::WeakStretch& w : g.weak) {
      std::cout << "  warning: nearly tangent range circles from t = " << w.t_start << " to "
                << w.t_end << " s (min " << w.min_angle / kDeg << " deg)\n";
    }
  }
  if (r.acoustic.gcv >= 0) {
    std::cout << "acoustic reach of " << name(r.acoustic.gcv) << " (" << r.acoustic.range
              << " m):\n";
    for (std::size_t i = 0; i < r.acoustic.served.size(); ++i) {
      const geometry::ReachResult& reach = r.acoustic.reach[i];
      std::cout << "  " << std::left << std::setw(8) << name(r.acoustic.served[i]) << std::right
                << " max " << reach.max_distance << " m at t = " << reach.t_max << " s"
                << (reach.violations.empty() ? "" : "  OUT OF RANGE") << "\n";
      for (const geometry::ReachViolation& v : reach.violations) {
        std::cout << "    out of range from t = " << v.t_start << " to " << v.t_end << " s (max "
                  << v.max_distance << " m)\n";
      }
    }
  }
  std::cout.unsetf(std::ios::fixed);
}

}  // namespace

Action AddGeometryCommand(CLI::App& app) {
  struct Options {
    std::string scenario, out, footprint{"1.0x0.45"}, gcv;
    std::vector<std::string> overrides, vehicle_footprints, vehicle_bounds;
    double min_separation = NAN, search_radius = 50.0, min_turn_radius = NAN, weak_angle_deg = 15.0;
    double acoustic_range = 50.0;
    bool no_certify = false;
    double theta = 0.9, inner_factor = 1.05, from = 60.0, bound_factor = 1.2;
    double u_tilde = NAN, v = NAN, d_tilde = NAN;
    int max_boxes = 400000;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "geometry",
      "Separation, formation design, certified separation, range-only geometry and acoustic reach");
  cmd->add_option("scenario", o->scenario, "Built-in scenario or YAML file")->required();
  cmd->add_option("--out", o->out, "Output folder (default: out/<scenario name>)");
  cmd->add_option("--set", o->overrides, "Override a scenario field (repeatable)");
  cmd->add_option("--min-separation", o->min_separation,
                  "Safety radius between footprints (m): exit 1 if any pair comes closer");
  cmd->add_option("--footprint", o->footprint,
                  "Every vehicle's footprint LENGTHxWIDTH (m; MEDUSA 1.0x0.45)");
  cmd->add_option("--vehicle-footprint", o->vehicle_footprints,
                  "NAME=LENGTHxWIDTH for one vehicle (repeatable)");
  cmd->add_option("--search-radius", o->search_radius,
                  "Pairs are examined while within this distance (m)");
  cmd->add_option(
      "--min-turn-radius", o->min_turn_radius,
      "Design check: the leader's tightest turn (m; default: the mission's tightest arc)");
  cmd->add_option("--weak-angle", o->weak_angle_deg,
                  "Warn where the range circles meet at less than this angle from tangency (deg)");
  cmd->add_option("--acoustic-range", o->acoustic_range, "The GCV's acoustic range (m)");
  cmd->add_option("--gcv", o->gcv, "The GCV (default: the vehicle most often named as relay)");
  cmd->add_flag("--no-certify", o->no_certify, "Skip the certified separation");
  cmd->add_option("--theta", o->theta, "theta of Prop. 4.2, in (0, 1)");
  cmd->add_option("--inner-factor", o->inner_factor,
                  "Prop. 4.2 branch and bound from inner_factor * rho (> 1)");
  cmd->add_option("--max-boxes", o->max_boxes, "Prop. 4.2 branch-and-bound budget");
  cmd->add_option("--certify-from", o->from,
                  "The certified separation covers [this time, end] (s)");
  cmd->add_option("--bound-factor", o->bound_factor,
                  "Measured input bounds are multiplied by this (>= 1)");
  cmd->add_option("--u-tilde", o->u_tilde,
                  "Bound on |[u - u_d, r - r_d]| for every vehicle (default: measured)");
  cmd->add_option("--v", o->v, "Bound on |v| (m/s) for every vehicle (default: measured)");
  cmd->add_option(
      "--d-tilde", o->d_tilde,
      "Bound on |d - d_hat| (m/s) for every vehicle (default: by construction or measured)");
  cmd->add_option("--vehicle-bounds", o->vehicle_bounds,
                  "NAME=U_TILDE,V,D_TILDE for one vehicle (repeatable)");
  return [o, cmd] {
    const Scenario scenario = io::LoadScenario(o->scenario, o->overrides);
    geometry::GeometryOptions options;
    options.footprint = ParseFootprint(o->footprint, "--footprint");
    for (const std::string& text : o->vehicle_footprints) {
      const auto [name, size] = SplitAssignment(text, "--vehicle-footprint", "NAME=LENGTHxWIDTH");
      options.footprints[name] = ParseFootprint(size, "--vehicle-footprint " + name);
    }
    if (cmd->count("--min-separation") > 0) options.min_separation = o->min_separation;
    options.search_radius = o->search_radius;
    options.min_turn_radius = o->min_turn_radius;
    RequireFinite("--weak-angle", o->weak_angle_deg);
    options.weak_angle = o->weak_angle_deg * kDeg;
    options.acoustic_range = o->acoustic_range;
    options.gcv = o->gcv;
    geometry::CertifyOptions& c = options.certify;
    c.enabled = !o->no_certify;
    c.theta = o->theta;
    c.inner_factor = o->inner_factor;
    c.max_boxes = o->max_boxes;
    c.from = o->from;
    c.bound_factor = o->bound_factor;
    c.all = {o->u_tilde, o->v, o->d_tilde};
    for (const std::string& text : o->vehicle_bounds) {
      const std::string form = "NAME=U_TILDE,V,D_TILDE";
      const auto [name, list] = SplitAssignment(text, "--vehicle-bounds", form);
      const std::size_t a = list.find(','), b = list.find(',', a == std::string::npos ? a : a + 1);
      if (a == std::string::npos || b == std::string::npos)
        ThrowParameterError("--vehicle-bounds", text, "expected " + form);
      c.per_vehicle[name] = {
          ParseNumber(list.substr(0, a), "--vehicle-bounds", text, form),
          ParseNumber(list.substr(a + 1, b - a - 1), "--vehicle-bounds", text, form),
          ParseNumber(list.substr(b + 1), "--vehicle-bounds", text, form)};
    }
    geometry::ValidateGeometryOptions(options, scenario);
    const std::string out = o->out.empty() ? "out/" + scenario.name : o->out;
    io::OutputFolder folder(
        out, "geometry");  // locked and staged before the run; replaced as a whole below
    const SimulationResult result = Simulate(scenario);
    const geometry::GeometryReport report = geometry::AnalyseGeometry(scenario, result, options);
    const std::vector<std::string> files = geometry::WriteGeometryOutputs(report, folder.staging());
    folder.Commit();
    std::cout << scenario.name << ": geometry of " << scenario.vehicles.size()
              << " vehicle(s) over " << result.time.size() << " samples\n";
    PrintReport(report);
    std::cout << "wrote " << files.size() << " files to " << out << "/\n";
    if (result.diverged) {
      std::cerr << "shoal: the closed loop diverged at t = " << result.diverged_time << " s\n";
    }
    return report.ExitCode();
  };
}

}  // namespace shoal::cli
