// `shoal geometry` as a call (checks/commands/commands.h).
#include <cmath>
#include <iomanip>
#include <ostream>
#include <string>
#include <vector>

#include "checks/commands/command_line.h"
#include "checks/commands/commands.h"
#include "checks/geometry/analysis.h"
#include "core/io/output_folder.h"
#include "core/io/scenario_yaml.h"
#include "core/sim/simulation.h"

namespace shoal::commands {

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// The weak angle in degrees, as --weak-angle takes it: the shortest decimal whose product with
// kDeg (the tool's conversion) is the request's radians, when one is near the quotient.
std::string Degrees(double radians) {
  double d = radians / kDeg;
  for (int step = 0; step < 8 && d * kDeg != radians; ++step)
    d = std::nextafter(d, d * kDeg < radians ? INFINITY : -INFINITY);
  return FormatValue(d);
}

std::string Footprint(const geometry::Footprint& f) {
  return FormatValue(f.length) + "x" + FormatValue(f.width);
}

void PrintReport(const geometry::GeometryReport& r, std::ostream& out) {
  auto name = [&](int i) { return r.names[static_cast<std::size_t>(i)]; };
  out << std::fixed << std::setprecision(3);
  const geometry::SeparationReport& s = r.separation;
  out << "separation (footprints, continuous time):\n";
  for (const geometry::ClosestApproach& c : s.pairs) {
    out << "  " << std::left << std::setw(12) << (name(c.i) + "-" + name(c.j)) << std::right
        << std::setw(9) << c.distance << " m at t = " << std::setw(8) << c.t << " s"
        << (c.contact ? "  CONTACT" : "") << "\n";
  }
  if (s.pairs_beyond > 0) {
    out << "  " << s.pairs_beyond << " pair(s) never within " << r.separation_options.search_radius
        << " m\n";
  }
  if (r.separation_options.min_separation) {
    out << "  safety radius " << *r.separation_options.min_separation
        << " m: " << (s.violations.empty() ? "kept" : "VIOLATED") << "\n";
    for (const geometry::SeparationViolation& v : s.violations) {
      out << "    " << name(v.i) << "-" << name(v.j) << " from t = " << v.t_start << " to "
          << v.t_end << " s, min " << v.min_distance << " m at t = " << v.t_min << " s\n";
    }
  }
  out << "formation design (targets, turn radius >= " << r.design.min_turn_radius << " m):\n";
  for (const geometry::DesignPair& p : r.design.pairs) {
    out << "  " << std::left << std::setw(12) << (name(p.i) + "-" + name(p.j)) << std::right
        << std::setw(9) << p.min_distance << " m at kappa = " << std::setprecision(4)
        << p.kappa_at_min << " 1/m" << std::setprecision(3);
    if (!std::isnan(p.analytic_min)) out << "  (closed form " << p.analytic_min << " m)";
    out << "\n";
  }
  for (const std::string& skipped : r.design.skipped) out << "  skipped " << skipped << "\n";
  if (r.certified) {
    const geometry::CertifiedSeparation& c = *r.certified;
    out << "certified separation from t = " << c.from << " s:\n";
    for (const geometry::VehicleBall& b : c.balls) {
      out << "  " << std::left << std::setw(8) << b.name << std::right << " bounds u~ "
          << b.bounds.u_tilde << " v " << b.bounds.v << " d~ " << b.bounds.d_tilde;
      if (b.bounds.w >= 0.0) out << " |w| " << b.bounds.w;
      out << "  Prop. 4.2 " << b.prop42_verdict << "  |e| <= " << b.ultimate_bound_e
          << " m, ball + footprint " << b.radius << " m\n";
    }
    out << "  verdict: " << c.verdict << (c.standing == "conditional" ? ", conditional" : "")
        << ": " << c.detail << "\n";
    if (!c.rests_on.empty()) {
      out << "  conditional: it rests on " << c.rests_on.size()
          << " measured or assumed input bounds (geometry.json certified_separation.rests_on)\n";
    }
  }
  for (const geometry::RangeFollowerReport& f : r.ranges) {
    const geometry::RangeFollowerGeometry& g = f.geometry;
    out << "range-only " << name(f.follower) << " (leaders " << name(f.leader1) << ", "
        << name(f.leader2) << "): min angle to tangency " << g.min_angle / kDeg
        << " deg at t = " << g.t_min_angle << " s, max GDOP " << g.max_gdop << ", " << g.weak.size()
        << " weak stretch(es)\n";
    for (const geometry::WeakStretch& w : g.weak) {
      out << "  warning: nearly tangent range circles from t = " << w.t_start << " to " << w.t_end
          << " s (min " << w.min_angle / kDeg << " deg)\n";
    }
  }
  if (r.acoustic.gcv >= 0) {
    out << "acoustic reach of " << name(r.acoustic.gcv) << " (" << r.acoustic.range << " m):\n";
    for (std::size_t i = 0; i < r.acoustic.served.size(); ++i) {
      const geometry::ReachResult& reach = r.acoustic.reach[i];
      out << "  " << std::left << std::setw(8) << name(r.acoustic.served[i]) << std::right
          << " max " << reach.max_distance << " m at t = " << reach.t_max << " s"
          << (reach.violations.empty() ? "" : "  OUT OF RANGE") << "\n";
      for (const geometry::ReachViolation& v : reach.violations) {
        out << "    out of range from t = " << v.t_start << " to " << v.t_end << " s (max "
            << v.max_distance << " m)\n";
      }
    }
  }
  out.unsetf(std::ios::fixed);
}

}  // namespace

std::vector<std::string> GeometryCommandRequest::CommandLine() const {
  CommandLineBuilder line("geometry", *this);
  const geometry::GeometryOptions d;
  const geometry::GeometryOptions& g = options;
  if (g.min_separation) line.Always("--min-separation", FormatValue(*g.min_separation));
  const std::string footprint = Footprint(g.footprint);
  if (footprint != Footprint(d.footprint)) line.Always("--footprint", footprint);
  for (const auto& [name, f] : g.footprints)
    line.Always("--vehicle-footprint", name + "=" + Footprint(f));
  line.Number("--search-radius", g.search_radius, d.search_radius);
  line.Number("--min-turn-radius", g.min_turn_radius, d.min_turn_radius);
  if (g.weak_angle != d.weak_angle) line.Always("--weak-angle", Degrees(g.weak_angle));
  line.Number("--acoustic-range", g.acoustic_range, d.acoustic_range);
  line.Text("--gcv", g.gcv);
  const geometry::CertifyOptions& c = g.certify;
  line.Flag("--no-certify", !c.enabled);
  line.Number("--theta", c.theta, d.certify.theta);
  line.Number("--inner-factor", c.inner_factor, d.certify.inner_factor);
  line.Integer("--max-boxes", c.max_boxes, d.certify.max_boxes);
  line.Number("--certify-from", c.from, d.certify.from);
  line.Number("--bound-factor", c.bound_factor, d.certify.bound_factor);
  line.Number("--u-tilde", c.all.u_tilde, d.certify.all.u_tilde);
  line.Number("--v", c.all.v, d.certify.all.v);
  line.Number("--d-tilde", c.all.d_tilde, d.certify.all.d_tilde);
  for (const auto& [name, b] : c.per_vehicle) {
    // A NaN component falls back: an empty item (checks/cli/parse.h, ParseListWithGaps).
    const auto item = [](double x) { return std::isnan(x) ? std::string() : FormatValue(x); };
    line.Always("--vehicle-bounds",
                name + "=" + item(b.u_tilde) + "," + item(b.v) + "," + item(b.d_tilde));
  }
  return line.Take();
}

int RunGeometry(const GeometryCommandRequest& request, const CommandIo& io) {
  const FormatGuard guard(io);
  const Scenario scenario = io::LoadScenario(request.scenario, request.overrides);
  geometry::ValidateGeometryOptions(request.options, scenario);
  const std::string dir = request.out.empty() ? "out/" + scenario.name + "/geometry" : request.out;
  io::OutputFolder folder(dir, "geometry");  // locked and staged before the run
  const SimulationResult result = Simulate(scenario);
  const geometry::GeometryReport report =
      geometry::AnalyseGeometry(scenario, result, request.options);
  const std::vector<std::string> files = geometry::WriteGeometryOutputs(report, folder.staging());
  folder.Commit();
  *io.out << scenario.name << ": geometry of " << scenario.vehicles.size() << " vehicle(s) over "
          << result.time.size() << " samples\n";
  PrintReport(report, *io.out);
  *io.out << "wrote " << files.size() << " files to " << dir << "/\n";
  if (result.diverged)
    *io.err << "shoal: the closed loop diverged at t = " << result.diverged_time << " s\n";
  return report.ExitCode();
}

}  // namespace shoal::commands
