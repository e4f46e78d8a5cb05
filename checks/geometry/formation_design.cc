#include "checks/geometry/formation_design.h"

#include <cmath>
#include <limits>

#include "checks/geometry/exact.h"
#include "core/common/validate.h"
#include "core/guidance/formation_path.h"
#include "core/guidance/range_only.h"

namespace shoal::geometry {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool HasClosedForm(const VehicleConfig& v) {
  return v.role == VehicleRole::kLeader || (v.role == VehicleRole::kRelativePosition &&
                                            v.follower.strategy == PathStrategy::kStrategy3);
}

// (dx, dy) of a vehicle with a closed form: the leader's own target is (0, 0).
std::pair<double, double> Offsets(const VehicleConfig& v) {
  return v.role == VehicleRole::kLeader ? std::pair(0.0, 0.0)
                                        : std::pair(v.follower.dx, v.follower.dy);
}

double ConstructedDistance(const std::vector<Vector2<double>>& targets, std::size_t i,
                           std::size_t j) {
  return std::sqrt(PointSquaredDistance(targets[i], targets[j], KernelKind::kEpeck));
}

// Golden-section minimum of a function on [lo, hi] (unimodal there, to ~1e-12 in kappa).
template <typename F>
std::pair<double, double> GoldenMinimum(F f, double lo, double hi) {
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double a = lo, b = hi;
  double c = b - g * (b - a), d = a + g * (b - a);
  double fc = f(c), fd = f(d);
  for (int it = 0; it < 100 && b - a > 1e-13; ++it) {
    if (fc < fd) {
      b = d, d = c, fd = fc;
      c = b - g * (b - a), fc = f(c);
    } else {
      a = c, c = d, fc = fd;
      d = a + g * (b - a), fd = f(d);
    }
  }
  return fc < fd ? std::pair(c, fc) : std::pair(d, fd);
}

// The minimum of f over the grid, refined by golden section between the grid neighbours.
template <typename F>
std::pair<double, double> GridMinimum(F f, const std::vector<double>& grid) {
  std::size_t best = 0;
  double best_value = f(grid[0]);
  for (std::size_t k = 1; k < grid.size(); ++k) {
    const double value = f(grid[k]);
    if (value < best_value) best = k, best_value = value;
  }
  const double lo = grid[best > 0 ? best - 1 : 0];
  const double hi = grid[best + 1 < grid.size() ? best + 1 : best];
  if (hi > lo) {
    const auto [kappa, value] = GoldenMinimum(f, lo, hi);
    if (value < best_value) return {kappa, value};
  }
  return {grid[best], best_value};
}

}  // namespace

double CalcStrategy3TargetDistance(double dx_i, double dy_i, double dx_j, double dy_j,
                                   double kappa) {
  const double D = dx_i - dx_j;
  const double chord = D * Sinc(0.5 * kappa * D);  // 2 sin(kappa D / 2) / kappa
  const double lateral = dy_i - dy_j;
  const double d2 = lateral * lateral + (1.0 - kappa * dy_i) * (1.0 - kappa * dy_j) * chord * chord;
  return std::sqrt(std::max(d2, 0.0));
}

std::vector<Vector2<double>> CalcSteadyStateTargets(const Scenario& scenario, double kappa) {
  const std::size_t n = scenario.vehicles.size();
  std::vector<Vector2<double>> targets(n, Vector2<double>(kNaN, kNaN));
  const LeaderBroadcast<double> broadcast{1.0, 0.0, kappa};  // V_L = 1: w_L = kappa
  const Vector2<double> usbl_B = Vector2<double>::Zero();    // offset_I does not depend on it
  Strategy3Options options;
  options.max_curvature = std::max(options.max_curvature, std::abs(kappa));
  // Leaders and strategy-3 followers first, then range-only followers in graph order (the
  // graph is acyclic, so n passes reach every one).
  for (std::size_t i = 0; i < n; ++i) {
    const VehicleConfig& v = scenario.vehicles[i];
    if (v.role == VehicleRole::kLeader) targets[i] = Vector2<double>::Zero();
    if (HasClosedForm(v) && v.role != VehicleRole::kLeader) {
      targets[i] =
          CalcStrategy3Target(broadcast, usbl_B, 0.0, v.follower.dx, v.follower.dy, options)
              .offset_I;
    }
  }
  for (std::size_t pass = 0; pass < n; ++pass) {
    for (std::size_t i = 0; i < n; ++i) {
      const VehicleConfig& v = scenario.vehicles[i];
      if (v.role != VehicleRole::kRanges || std::isfinite(targets[i](0))) continue;
      const int l1 = FindVehicle(scenario, v.follower.follows[0]);
      const int l2 = FindVehicle(scenario, v.follower.follows[1]);
      const Vector2<double>& p1 = targets[static_cast<std::size_t>(l1)];
      const Vector2<double>& p2 = targets[static_cast<std::size_t>(l2)];
      if (!std::isfinite(p1(0)) || !std::isfinite(p2(0))) continue;
      const MobileFrame frame = CalcMobileFrame(p1, p2);
      targets[i] = frame.pM_I + Rotation(frame.psi_M) * v.follower.target_M;  // (5.35)
    }
  }
  return targets;
}

double MissionMinTurnRadius(const Scenario& scenario) {
  double radius = std::numeric_limits<double>::infinity();
  for (const SegmentSpec& s : scenario.mission.segments) {
    if (s.kind == SegmentSpec::Kind::kArc) radius = std::min(radius, s.radius);
  }
  return radius;
}

FormationDesignReport CheckFormationDesign(const Scenario& scenario, double min_turn_radius,
                                           int samples) {
  ValidateScenario(scenario);
  if (!(min_turn_radius > 0.0) || std::isnan(min_turn_radius)) {
    ThrowParameterError("--min-turn-radius", FormatValue(min_turn_radius),
                        "must be > 0 (inf: straight paths only)");
  }
  if (samples < 3) ThrowParameterError("design.samples", std::to_string(samples), "must be >= 3");
  FormationDesignReport report;
  report.min_turn_radius = min_turn_radius;
  report.samples = samples;
  const double kappa_max = 1.0 / min_turn_radius;
  std::vector<double> grid;
  grid.reserve(static_cast<std::size_t>(samples));
  for (int k = 0; k < samples; ++k)
    grid.push_back(-kappa_max + 2.0 * kappa_max * k / (samples - 1));
  if (samples % 2 == 1)
    grid[static_cast<std::size_t>(samples / 2)] = 0.0;  // the straight line, exactly

  const std::size_t n = scenario.vehicles.size();
  std::vector<std::vector<Vector2<double>>> at_grid;
  at_grid.reserve(grid.size());
  for (double kappa : grid) at_grid.push_back(CalcSteadyStateTargets(scenario, kappa));
  std::vector<bool> covered(n, false);
  for (std::size_t i = 0; i < n; ++i) {
    covered[i] = std::isfinite(at_grid[0][i](0));
    if (!covered[i]) {
      report.skipped.push_back(scenario.vehicles[i].name + ": " +
                               std::string(ToString(scenario.vehicles[i].follower.strategy)) +
                               " targets depend on more than the leader's path");
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      if (!covered[i] || !covered[j]) continue;
      DesignPair pair;
      pair.i = static_cast<int>(i);
      pair.j = static_cast<int>(j);
      auto constructed = [&](double kappa) {
        return ConstructedDistance(CalcSteadyStateTargets(scenario, kappa), i, j);
      };
      std::tie(pair.kappa_at_min, pair.min_distance) = GridMinimum(constructed, grid);
      const VehicleConfig& a = scenario.vehicles[i];
      const VehicleConfig& b = scenario.vehicles[j];
      if (HasClosedForm(a) && HasClosedForm(b)) {
        const auto [dx_i, dy_i] = Offsets(a);
        const auto [dx_j, dy_j] = Offsets(b);
        // Copies: a lambda cannot capture structured bindings before C++20 in clang 14.
        auto closed = [dx_i = dx_i, dy_i = dy_i, dx_j = dx_j, dy_j = dy_j](double kappa) {
          return CalcStrategy3TargetDistance(dx_i, dy_i, dx_j, dy_j, kappa);
        };
        std::tie(pair.analytic_kappa, pair.analytic_min) = GridMinimum(closed, grid);
        pair.max_discrepancy = 0.0;
        for (std::size_t k = 0; k < grid.size(); ++k) {
          pair.max_discrepancy =
              std::max(pair.max_discrepancy,
                       std::abs(closed(grid[k]) - ConstructedDistance(at_grid[k], i, j)));
        }
      } else {
        pair.analytic_min = pair.analytic_kappa = pair.max_discrepancy = kNaN;
      }
      report.pairs.push_back(pair);
      if (report.minimum < 0 ||
          pair.min_distance < report.pairs[static_cast<std::size_t>(report.minimum)].min_distance) {
        report.minimum = static_cast<int>(report.pairs.size() - 1);
      }
    }
  }
  return report;
}

}  // namespace shoal::geometry
