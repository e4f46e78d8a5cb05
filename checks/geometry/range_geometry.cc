#include "checks/geometry/range_geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "checks/geometry/exact.h"
#include "core/guidance/range_only.h"

namespace shoal::geometry {

namespace {

constexpr double kPi = 3.14159265358979323846;

double TangencyAngle(double gamma) { return std::min(gamma, kPi - gamma); }

}  // namespace

RangeConditioning CalcRangeConditioning(const Vector2<double>& p1_I, const Vector2<double>& p2_I,
                                        const Vector2<double>& p_I) {
  const Vector2<double> u1 = p_I - p1_I;
  const Vector2<double> u2 = p_I - p2_I;
  const double cross = u1(0) * u2(1) - u1(1) * u2(0);
  const double dot = u1.dot(u2);
  RangeConditioning out;
  out.angle = (cross == 0.0 && dot == 0.0) ? 0.0 : std::atan2(std::abs(cross), dot);
  const double s = std::sin(out.angle);
  out.gdop = s > 0.0 ? std::sqrt(2.0) / s : std::numeric_limits<double>::infinity();
  return out;
}

RangeFollowerGeometry AnalyseRangeFollower(std::span<const double> t,
                                           std::span<const Vector2<double>> p1,
                                           std::span<const Vector2<double>> p2,
                                           std::span<const Vector2<double>> p, double weak_angle) {
  RangeFollowerGeometry out;
  const std::size_t n = t.size();
  out.angle.reserve(n);
  out.gdop.reserve(n);
  out.side.reserve(n);
  out.min_angle = std::numeric_limits<double>::infinity();
  bool in_weak = false;
  for (std::size_t k = 0; k < n; ++k) {
    const RangeConditioning c = CalcRangeConditioning(p1[k], p2[k], p[k]);
    out.angle.push_back(c.angle);
    out.gdop.push_back(c.gdop);
    const int side = CalcDisambiguationSideExact(p1[k], p2[k], p[k]);
    out.side.push_back(side);
    if (side != CalcDisambiguationSide(p1[k], p2[k], p[k])) ++out.side_disagreements;
    out.max_gdop = std::max(out.max_gdop, c.gdop);
    const double tangency = TangencyAngle(c.angle);
    if (tangency < out.min_angle) {
      out.min_angle = tangency;
      out.t_min_angle = t[k];
    }
    if (tangency < weak_angle) {
      if (!in_weak) out.weak.push_back({t[k], t[k], tangency, t[k]});
      WeakStretch& w = out.weak.back();
      w.t_end = t[k];
      if (tangency < w.min_angle) w.min_angle = tangency, w.t_min = t[k];
    }
    in_weak = tangency < weak_angle;
  }
  return out;
}

ReachResult CheckAcousticReach(std::span<const double> t, std::span<const Vector2<double>> gcv,
                               std::span<const Vector2<double>> vehicle, double range) {
  ReachResult out;
  const std::size_t n = t.size();
  bool outside = false;
  auto extend = [&](double t_out, double t_end, double distance, double t_at) {
    if (!outside) out.violations.push_back({t_out, t_end, distance, t_at});
    ReachViolation& v = out.violations.back();
    v.t_end = t_end;
    if (distance > v.max_distance) v.max_distance = distance, v.t_max = t_at;
    outside = true;
  };
  for (std::size_t k = 0; k < n; ++k) {
    const double d = (vehicle[k] - gcv[k]).norm();
    if (d > out.max_distance || k == 0) out.max_distance = d, out.t_max = t[k];
  }
  if (n == 1) {
    const double d = (vehicle[0] - gcv[0]).norm();
    if (d > range) extend(t[0], t[0], d, t[0]);
    return out;
  }
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const Vector2<double> r0 = vehicle[k] - gcv[k];
    const Vector2<double> r1 = vehicle[k + 1] - gcv[k + 1];
    const Vector2<double> dr = r1 - r0;
    const double h = t[k + 1] - t[k];
    // |r0 + s dr|^2 <= range^2 on [lo, hi] (the roots of a s^2 + 2 b s + c), or nowhere.
    const double a = dr.squaredNorm();
    const double b = r0.dot(dr);
    const double c = r0.squaredNorm() - range * range;
    double lo = 1.0, hi = 0.0;  // empty
    if (a > 0.0) {
      const double disc = b * b - a * c;
      if (disc >= 0.0) {
        const double root = std::sqrt(disc);
        lo = (-b - root) / a;
        hi = (-b + root) / a;
      }
    } else if (c <= 0.0) {
      lo = 0.0, hi = 1.0;
    }
    lo = std::max(lo, 0.0);
    hi = std::min(hi, 1.0);
    const double d0 = r0.norm(), d1 = r1.norm();
    if (lo > hi) {  // out of range over the whole interval
      extend(outside ? t[k] : t[k], t[k + 1], std::max(d0, d1), d0 >= d1 ? t[k] : t[k + 1]);
      continue;
    }
    if (lo > 0.0) extend(t[k], t[k] + lo * h, d0, t[k]);
    outside = false;  // back in range at lo (or in range from the start)
    if (hi < 1.0) extend(t[k] + hi * h, t[k + 1], d1, t[k + 1]);
  }
  return out;
}

}  // namespace shoal::geometry
