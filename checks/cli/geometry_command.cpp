// `shoal geometry`: separation, formation design, certified separation, range-only geometry and
// acoustic reach of a simulated scenario (checks/geometry/analysis.h, docs/geometry.md).
#include <cmath>
#include <iomanip>
#include <iostream>
#include <string>
#include <vector>

#include "checks/cli/commands.h"
#include "checks/cli/parse.h"
#include "checks/commands/commands.h"
#include "checks/geometry/analysis.h"
#include "core/common/validate.h"
#include "core/io/output_folder.h"
#include "core/io/scenario_yaml.h"
#include "core/sim/simulation.h"

namespace shoal::cli {

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// "LxW" (metres) -> footprint, validated.
geometry::Footprint ParseFootprint(const std::string& text, const std::string& option) {
  const std::vector<double> size =
      ParseList(option, text, text, "LENGTHxWIDTH in metres, e.g. 1.0x0.45", 2, 'x');
  geometry::Footprint f{size[0], size[1]};
  geometry::ValidateFootprint(f, option);
  return f;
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
  cmd->add_option("--out", o->out, "Output folder (default: out/<scenario name>/geometry)");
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
                  "NAME=U_TILDE,V,D_TILDE for one vehicle (repeatable; an empty item, as in "
                  "v1=0.1,,0, falls back to --u-tilde, --v, --d-tilde or the measurement)");
  return [o, cmd] {
    geometry::GeometryOptions options;
    options.footprint = ParseFootprint(o->footprint, "--footprint");
    for (const std::string& text : o->vehicle_footprints) {
      const auto [name, size] = ParseAssignment("--vehicle-footprint", text, "NAME=LENGTHxWIDTH");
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
      const auto [name, list] = ParseAssignment("--vehicle-bounds", text, form);
      const std::vector<double> b = ParseListWithGaps("--vehicle-bounds", text, list, form, 3);
      c.per_vehicle[name] = {b[0], b[1], b[2]};
    }
    commands::GeometryCommandRequest request;
    request.scenario = o->scenario;
    request.overrides = o->overrides;
    request.out = o->out;
    request.options = options;
    return commands::RunGeometry(request, {&std::cout, &std::cerr});
  };
}

}  // namespace shoal::cli
