#include "checks/geometry/separation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "checks/geometry/exact.h"
#include "checks/geometry/neighbours.h"
#include "core/common/validate.h"

namespace shoal::geometry {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Minkowski difference A - B of two footprints centred at the origin, as the 16 corner
// differences (their convex hull is the set).
std::array<Vector2<double>, 16> MinkowskiDifference(const Footprint& a, double psi_a,
                                                    const Footprint& b, double psi_b) {
  const std::array<Vector2<double>, 4> ca = FootprintCorners(a, Vector2<double>::Zero(), psi_a);
  const std::array<Vector2<double>, 4> cb = FootprintCorners(b, Vector2<double>::Zero(), psi_b);
  std::array<Vector2<double>, 16> out;
  for (std::size_t i = 0; i < 4; ++i) {
    for (std::size_t j = 0; j < 4; ++j) out[4 * i + j] = ca[i] - cb[j];
  }
  return out;
}

std::uint64_t PairKey(int i, int j) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(i)) << 32) |
         static_cast<std::uint32_t>(j);
}

}  // namespace

void ValidateFootprint(const Footprint& footprint, const std::string& field) {
  RequireNonNegative(field + ".length", footprint.length);
  RequireNonNegative(field + ".width", footprint.width);
}

double Circumradius(const Footprint& footprint) {
  return 0.5 * std::hypot(footprint.length, footprint.width);
}

std::array<Vector2<double>, 4> FootprintCorners(const Footprint& footprint,
                                                const Vector2<double>& p_I, double psi) {
  const Matrix2<double> R = Rotation(psi);
  const double l = 0.5 * footprint.length;
  const double w = 0.5 * footprint.width;
  return {Vector2<double>(p_I + R * Vector2<double>(-l, -w)),
          Vector2<double>(p_I + R * Vector2<double>(l, -w)),
          Vector2<double>(p_I + R * Vector2<double>(l, w)),
          Vector2<double>(p_I + R * Vector2<double>(-l, w))};
}

double CalcFootprintDistance(const Footprint& a, const Vector2<double>& p_a, double psi_a,
                             const Footprint& b, const Vector2<double>& p_b, double psi_b) {
  const VehiclePose pa{p_a, psi_a};
  const VehiclePose pb{p_b, psi_b};
  return CalcIntervalApproach(a, pa, pa, b, pb, pb).distance;
}

IntervalApproach CalcIntervalApproach(const Footprint& a, const VehiclePose& a0,
                                      const VehiclePose& a1, const Footprint& b,
                                      const VehiclePose& b0, const VehiclePose& b1) {
  const double turn_a = math::WrapToPi(a1.psi - a0.psi);
  const double turn_b = math::WrapToPi(b1.psi - b0.psi);
  // dist(A + a(t), B + b(t)) = dist(b(t) - a(t), A - B) for the footprints A, B at the origin.
  const std::array<Vector2<double>, 16> difference =
      MinkowskiDifference(a, a0.psi + 0.5 * turn_a, b, b0.psi + 0.5 * turn_b);
  const SegmentPolygonApproach approach =
      CalcSegmentPolygonApproach(b0.p - a0.p, b1.p - a1.p, difference);
  const double allowance =
      0.5 * (Circumradius(a) * std::abs(turn_a) + Circumradius(b) * std::abs(turn_b));
  return {std::max(0.0, approach.distance - allowance), approach.s, approach.contact};
}

void CalcStepApproaches(std::span<const Footprint> footprints, std::span<const VehiclePose> before,
                        std::span<const VehiclePose> after, double search_radius,
                        std::vector<PairApproach>* out) {
  out->clear();
  const std::size_t n = footprints.size();
  // Swept discs: over the interval a footprint stays within |dp|/2 + its circumradius of the
  // midpoint of its centre's motion.
  thread_local std::vector<Vector2<double>> centres;
  thread_local std::vector<double> radii;
  thread_local std::vector<std::pair<int, int>> candidates;
  centres.resize(n);
  radii.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    centres[i] = 0.5 * (before[i].p + after[i].p);
    radii[i] = 0.5 * (after[i].p - before[i].p).norm() + Circumradius(footprints[i]);
  }
  FindNeighbourPairs(centres, radii, search_radius, &candidates);
  for (const auto& [i, j] : candidates) {
    const auto ui = static_cast<std::size_t>(i);
    const auto uj = static_cast<std::size_t>(j);
    const IntervalApproach approach = CalcIntervalApproach(footprints[ui], before[ui], after[ui],
                                                           footprints[uj], before[uj], after[uj]);
    if (approach.distance <= search_radius) out->push_back({i, j, approach});
  }
}

void ValidateTracks(const Tracks& tracks) {
  if (tracks.vehicles.empty()) {
    ThrowParameterError("tracks.vehicles", "[] (0 vehicles)", "at least one vehicle is needed");
  }
  if (tracks.t.empty())
    ThrowParameterError("tracks.t", "[] (0 samples)", "at least one sample is needed");
  for (std::size_t k = 0; k < tracks.t.size(); ++k) {
    RequireFinite("tracks.t[" + std::to_string(k) + "]", tracks.t[k]);
    if (k > 0 && !(tracks.t[k] > tracks.t[k - 1])) {
      ThrowParameterError("tracks.t[" + std::to_string(k) + "]", FormatValue(tracks.t[k]),
                          "times must increase (previous " + FormatValue(tracks.t[k - 1]) + ")");
    }
  }
  for (std::size_t i = 0; i < tracks.vehicles.size(); ++i) {
    const Track& v = tracks.vehicles[i];
    const std::string field = "tracks.vehicles[" + std::to_string(i) + "]";
    ValidateFootprint(v.footprint, field + ".footprint");
    if (v.poses.size() != tracks.t.size()) {
      ThrowParameterError(field + ".poses", std::to_string(v.poses.size()) + " samples",
                          "must have one pose per time (" + std::to_string(tracks.t.size()) + ")");
    }
    for (std::size_t k = 0; k < v.poses.size(); ++k) {
      const VehiclePose& p = v.poses[k];
      if (!std::isfinite(p.p(0)) || !std::isfinite(p.p(1)) || !std::isfinite(p.psi)) {
        ThrowParameterError(field + ".poses[" + std::to_string(k) + "]",
                            "[" + FormatValue(p.p(0)) + ", " + FormatValue(p.p(1)) + ", " +
                                FormatValue(p.psi) + "]",
                            "must be finite");
      }
    }
  }
}

SeparationReport CalcMissionSeparation(const Tracks& tracks, const SeparationOptions& options) {
  ValidateTracks(tracks);
  RequireNonNegative("separation.search_radius", options.search_radius);
  if (options.min_separation)
    RequireNonNegative("separation.min_separation", *options.min_separation);
  const std::size_t n = tracks.vehicles.size();
  const std::size_t samples = tracks.t.size();
  const std::size_t intervals = samples > 1 ? samples - 1 : 1;
  std::vector<Footprint> footprints(n);
  for (std::size_t i = 0; i < n; ++i) footprints[i] = tracks.vehicles[i].footprint;
  std::vector<VehiclePose> before(n), after(n);
  std::vector<PairApproach> step;
  SeparationReport report;
  std::unordered_map<std::uint64_t, std::size_t> index;  // pair -> position in report.pairs
  // Open violation stretch per pair (index into report.violations), and the interval it was
  // last extended in.
  std::unordered_map<std::uint64_t, std::pair<std::size_t, std::size_t>> open;

  for (std::size_t k = 0; k < intervals; ++k) {
    const std::size_t k1 = samples > 1 ? k + 1 : k;
    const double t0 = tracks.t[k];
    const double h = tracks.t[k1] - t0;
    for (std::size_t i = 0; i < n; ++i) {
      before[i] = tracks.vehicles[i].poses[k];
      after[i] = tracks.vehicles[i].poses[k1];
    }
    CalcStepApproaches(footprints, before, after, options.search_radius, &step);
    for (const PairApproach& pa : step) {
      const std::uint64_t key = PairKey(pa.i, pa.j);
      auto [it, inserted] = index.try_emplace(key, report.pairs.size());
      if (inserted) {
        ClosestApproach c;
        c.i = pa.i;
        c.j = pa.j;
        c.distance = std::numeric_limits<double>::infinity();
        report.pairs.push_back(c);
        if (options.keep_series) report.series.emplace_back(intervals, kNaN);
      }
      ClosestApproach& c = report.pairs[it->second];
      const IntervalApproach& a = pa.approach;
      if (options.keep_series) report.series[it->second][k] = a.distance;
      const double t = t0 + a.s * h;
      if (a.distance < c.distance) {
        const auto ui = static_cast<std::size_t>(pa.i);
        const auto uj = static_cast<std::size_t>(pa.j);
        c.distance = a.distance;
        c.t = t;
        c.p_i = before[ui].p + a.s * (after[ui].p - before[ui].p);
        c.p_j = before[uj].p + a.s * (after[uj].p - before[uj].p);
        c.contact = a.contact;
      }
      if (options.min_separation && a.distance < *options.min_separation) {
        auto o = open.find(key);
        if (o != open.end() && o->second.second + 1 == k) {
          SeparationViolation& v = report.violations[o->second.first];
          v.t_end = tracks.t[k1];
          if (a.distance < v.min_distance) {
            v.min_distance = a.distance;
            v.t_min = t;
          }
          o->second.second = k;
        } else {
          report.violations.push_back({pa.i, pa.j, t0, tracks.t[k1], t, a.distance});
          open[key] = {report.violations.size() - 1, k};
        }
      }
    }
  }
  report.pairs_beyond = static_cast<long>(n * (n - 1) / 2) - static_cast<long>(report.pairs.size());
  // Sort pairs by (i, j), carrying their series along.
  std::vector<std::size_t> order(report.pairs.size());
  for (std::size_t p = 0; p < order.size(); ++p) order[p] = p;
  std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
    return std::pair(report.pairs[x].i, report.pairs[x].j) <
           std::pair(report.pairs[y].i, report.pairs[y].j);
  });
  std::vector<ClosestApproach> pairs;
  std::vector<std::vector<double>> series;
  for (std::size_t p : order) {
    pairs.push_back(report.pairs[p]);
    if (options.keep_series) series.push_back(std::move(report.series[p]));
  }
  report.pairs = std::move(pairs);
  report.series = std::move(series);
  for (std::size_t p = 0; p < report.pairs.size(); ++p) {
    if (report.minimum < 0 || report.pairs[p].distance <
                                  report.pairs[static_cast<std::size_t>(report.minimum)].distance) {
      report.minimum = static_cast<int>(p);
    }
  }
  std::stable_sort(report.violations.begin(), report.violations.end(),
                   [](const SeparationViolation& x, const SeparationViolation& y) {
                     return x.t_start < y.t_start;
                   });
  return report;
}

BallSeparationResult CheckBallSeparation(std::span<const double> t,
                                         std::span<const BallTrack> balls, std::size_t k_from,
                                         double horizon) {
  BallSeparationResult result;
  result.horizon = horizon;
  result.margin = horizon;
  const std::size_t n = balls.size();
  std::vector<Vector2<double>> centres(n);
  std::vector<double> radii(n);
  std::vector<std::pair<int, int>> candidates;
  const std::size_t last = t.size() > 1 ? t.size() - 1 : 1;
  for (std::size_t k = k_from; k < last; ++k) {
    const std::size_t k1 = t.size() > 1 ? k + 1 : k;
    for (std::size_t i = 0; i < n; ++i) {
      const Vector2<double>& c0 = balls[i].centres[k];
      const Vector2<double>& c1 = balls[i].centres[k1];
      centres[i] = 0.5 * (c0 + c1);
      radii[i] = 0.5 * (c1 - c0).norm() + balls[i].radius;
    }
    FindNeighbourPairs(centres, radii, horizon, &candidates);
    ++result.intervals;
    for (const auto& [i, j] : candidates) {
      const BallTrack& a = balls[static_cast<std::size_t>(i)];
      const BallTrack& b = balls[static_cast<std::size_t>(j)];
      ++result.predicates;
      const bool apart = MovingBallsStayApart(a.centres[k], a.centres[k1], a.radius, b.centres[k],
                                              b.centres[k1], b.radius);
      const double margin = MovingBallsMarginLowerBound(a.centres[k], a.centres[k1], a.radius,
                                                        b.centres[k], b.centres[k1], b.radius);
      if (margin < result.margin) {
        result.margin = margin;
        result.margin_i = i;
        result.margin_j = j;
        result.margin_t = t[k];
      }
      if (!apart) {
        result.passed = false;
        result.fail_i = i;
        result.fail_j = j;
        result.fail_t_start = t[k];
        result.fail_t_end = t[k1];
        result.fail_margin = margin;
        return result;
      }
    }
  }
  result.passed = true;
  return result;
}

}  // namespace shoal::geometry
