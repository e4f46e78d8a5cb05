#include "checks/geometry/separation.h"

#include <rapidcheck/catch.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>

#include "checks/geometry/neighbours.h"
#include "core/common/validate.h"

namespace shoal::geometry {
namespace {

constexpr double kPi = 3.14159265358979323846;
const Footprint kMedusa{1.0, 0.45};
const Footprint kPoint{0.0, 0.0};

rc::Gen<double> GenReal(double lo, double hi) {
  return rc::gen::map(rc::gen::inRange(0, 1000001),
                      [lo, hi](int k) { return lo + (hi - lo) * (k / 1000000.0); });
}

// Independent static distance between two convex polygons in plain doubles: 0 if a separating
// axis test finds no gap, else the smallest vertex-to-edge distance either way.
double PointSegment(const Vector2<double>& p, const Vector2<double>& a, const Vector2<double>& b) {
  const Vector2<double> d = b - a;
  const double len2 = d.squaredNorm();
  const double s = len2 > 0.0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
  return (a + s * d - p).norm();
}

double BruteStaticDistance(const std::array<Vector2<double>, 4>& a,
                           const std::array<Vector2<double>, 4>& b) {
  auto separated_along = [](const std::array<Vector2<double>, 4>& p,
                            const std::array<Vector2<double>, 4>& q) {
    for (std::size_t i = 0; i < 4; ++i) {
      const Vector2<double> e = p[(i + 1) % 4] - p[i];
      const Vector2<double> normal(e(1), -e(0));
      double pmax = -1e300, qmin = 1e300, pmin = 1e300, qmax = -1e300;
      for (const auto& x : p)
        pmax = std::max(pmax, normal.dot(x)), pmin = std::min(pmin, normal.dot(x));
      for (const auto& x : q)
        qmin = std::min(qmin, normal.dot(x)), qmax = std::max(qmax, normal.dot(x));
      if (qmin > pmax || pmin > qmax) return true;
    }
    return false;
  };
  const bool degenerate_a = (a[0] - a[2]).norm() == 0.0, degenerate_b = (b[0] - b[2]).norm() == 0.0;
  if (!degenerate_a && !degenerate_b && !separated_along(a, b) && !separated_along(b, a))
    return 0.0;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < 4; ++i) {
    for (std::size_t j = 0; j < 4; ++j) {
      best = std::min(best, PointSegment(a[i], b[j], b[(j + 1) % 4]));
      best = std::min(best, PointSegment(b[j], a[i], a[(i + 1) % 4]));
    }
  }
  return best;
}

// Dense sampling of the motion model: positions and headings interpolated linearly.
double BruteIntervalDistance(const Footprint& fa, const VehiclePose& a0, const VehiclePose& a1,
                             const Footprint& fb, const VehiclePose& b0, const VehiclePose& b1,
                             int samples) {
  double best = std::numeric_limits<double>::infinity();
  const double turn_a = math::WrapToPi(a1.psi - a0.psi), turn_b = math::WrapToPi(b1.psi - b0.psi);
  for (int k = 0; k <= samples; ++k) {
    const double s = static_cast<double>(k) / samples;
    const Vector2<double> pa = a0.p + s * (a1.p - a0.p), pb = b0.p + s * (b1.p - b0.p);
    best = std::min(best, BruteStaticDistance(FootprintCorners(fa, pa, a0.psi + s * turn_a),
                                              FootprintCorners(fb, pb, b0.psi + s * turn_b)));
  }
  return best;
}

Tracks StraightTracks(const std::vector<std::pair<VehiclePose, Vector2<double>>>& start_velocity,
                      const Footprint& f, double dt, int steps) {
  Tracks tracks;
  for (int k = 0; k <= steps; ++k) tracks.t.push_back(k * dt);
  for (std::size_t i = 0; i < start_velocity.size(); ++i) {
    Track track;
    track.name = "v" + std::to_string(i + 1);
    track.footprint = f;
    for (double t : tracks.t) {
      track.poses.push_back(
          {start_velocity[i].first.p + t * start_velocity[i].second, start_velocity[i].first.psi});
    }
    tracks.vehicles.push_back(track);
  }
  return tracks;
}

TEST_CASE("Separation: parallel straight paths give the exact separation",
          "[geometry][separation]") {
  // Two MEDUSAs heading North side by side, 5 m apart: the hulls are 5 - 0.45 m apart.
  const Tracks side_by_side = StraightTracks(
      {{{Vector2<double>(0, 0), 0.0}, {0.5, 0}}, {{Vector2<double>(0, 5), 0.0}, {0.5, 0}}}, kMedusa,
      0.1, 100);
  SeparationReport r = CalcMissionSeparation(side_by_side, {});
  REQUIRE(r.pairs.size() == 1);
  REQUIRE(r.pairs[0].distance == Approx(4.55).epsilon(1e-12));
  REQUIRE_FALSE(r.pairs[0].contact);
  // In line, 10 m apart centre to centre, heading East: 10 - 1.0 m of water between the hulls.
  const Tracks in_line = StraightTracks({{{Vector2<double>(0, 0), kPi / 2}, {0, 0.5}},
                                         {{Vector2<double>(0, -10), kPi / 2}, {0, 0.5}}},
                                        kMedusa, 0.1, 50);
  r = CalcMissionSeparation(in_line, {});
  REQUIRE(r.pairs[0].distance == Approx(9.0).epsilon(1e-12));
  // Converging parallel lanes: the gap shrinks linearly, the minimum is at the end.
  const Tracks converging = StraightTracks(
      {{{Vector2<double>(0, 0), 0.0}, {0.5, 0}}, {{Vector2<double>(0, 6), 0.0}, {0.5, -0.01}}},
      kPoint, 1.0, 100);
  r = CalcMissionSeparation(converging, {});
  REQUIRE(r.pairs[0].distance == Approx(5.0).epsilon(1e-12));
  REQUIRE(r.pairs[0].t == Approx(100.0));
}

TEST_CASE("Separation: crossing paths give zero at the right time", "[geometry][separation]") {
  // Points: A North along E = 0, B East along N = 0, both at the origin at t = 10 s, which falls
  // between samples (dt = 0.7 s): a point-sampled check would see 0.7 m at best.
  const Tracks points = StraightTracks(
      {{{Vector2<double>(-10, 0), 0.0}, {1, 0}}, {{Vector2<double>(0, -10), kPi / 2}, {0, 1}}},
      kPoint, 0.7, 30);
  SeparationReport r = CalcMissionSeparation(points, {});
  REQUIRE(r.pairs[0].distance == 0.0);
  REQUIRE(r.pairs[0].contact);
  REQUIRE(r.pairs[0].t == Approx(10.0).epsilon(1e-12));
  // Footprints: A spans N +-0.5 and E +-0.225, B (heading East) N +-0.225 and E +-0.5. They first
  // touch when both centres are 0.5 + 0.225 m before the origin: t = 10 - 0.725 s.
  Tracks hulls = points;
  for (Track& t : hulls.vehicles) t.footprint = kMedusa;
  r = CalcMissionSeparation(hulls, {});
  REQUIRE(r.pairs[0].distance == 0.0);
  REQUIRE(r.pairs[0].t == Approx(9.275).epsilon(1e-12));
  REQUIRE(r.pairs[0].p_i(0) == Approx(-0.725));
  // A safety radius turns it into a violation with its times.
  SeparationOptions o;
  o.min_separation = 1.0;
  r = CalcMissionSeparation(hulls, o);
  REQUIRE(r.violations.size() == 1);
  REQUIRE(r.violations[0].min_distance == 0.0);
  REQUIRE(r.violations[0].t_start < 9.275);
  REQUIRE(r.violations[0].t_end > 9.275);
}

TEST_CASE("Separation: two rotated rectangles have a hand-computed distance",
          "[geometry][separation]") {
  // A at the origin heading North; B 2 m North of it, turned 45 deg. B's lowest corner,
  // R(45 deg) [-0.5, 0.225], is (0.725 / sqrt 2) m south of B's centre and 0.194 m West, within
  // A's width, so the gap is to A's bow face: 2 - 0.5 - 0.725 / sqrt(2).
  const double d = CalcFootprintDistance(kMedusa, Vector2<double>(0, 0), 0.0, kMedusa,
                                         Vector2<double>(2, 0), kPi / 4);
  REQUIRE(d == Approx(1.5 - 0.725 / std::sqrt(2.0)).epsilon(1e-12));
  // Corner to corner: A heading East (spans N +-0.225, E +-0.5), B at (2, 3) heading North (N
  // +-0.5, E +-0.225): corners (0.225, 0.5) and (1.5, 2.775).
  const double corner = CalcFootprintDistance(kMedusa, Vector2<double>(0, 0), kPi / 2, kMedusa,
                                              Vector2<double>(2, 3), 0.0);
  REQUIRE(corner == Approx(std::hypot(1.275, 2.275)).epsilon(1e-12));
  // Overlapping hulls are 0 apart, and the distance is symmetric.
  REQUIRE(CalcFootprintDistance(kMedusa, Vector2<double>(0, 0), 0.3, kMedusa,
                                Vector2<double>(0.5, 0.2), 1.2) == 0.0);
  REQUIRE(CalcFootprintDistance(kMedusa, Vector2<double>(2, 0), kPi / 4, kMedusa,
                                Vector2<double>(0, 0), 0.0) == Approx(d).epsilon(1e-12));
}

TEST_CASE("Separation: the interval minimum is never above a dense brute force and agrees with it",
          "[geometry][separation]") {
  rc::prop("rotating, translating footprints over one interval", [] {
    const Footprint fa{*GenReal(0.0, 2.0), *GenReal(0.0, 1.0)};
    const Footprint fb{*GenReal(0.0, 2.0), *GenReal(0.0, 1.0)};
    auto pose = [] {
      return VehiclePose{Vector2<double>(*GenReal(-4, 4), *GenReal(-4, 4)), *GenReal(-kPi, kPi)};
    };
    const VehiclePose a0 = pose(), b0 = pose();
    VehiclePose a1 = a0, b1 = b0;
    a1.p += Vector2<double>(*GenReal(-3, 3), *GenReal(-3, 3));
    b1.p += Vector2<double>(*GenReal(-3, 3), *GenReal(-3, 3));
    a1.psi += *GenReal(-0.1, 0.1);
    b1.psi += *GenReal(-0.1, 0.1);
    const IntervalApproach fast = CalcIntervalApproach(fa, a0, a1, fb, b0, b1);
    constexpr int kSamples = 4000;
    const double brute = BruteIntervalDistance(fa, a0, a1, fb, b0, b1, kSamples);
    RC_ASSERT(fast.distance <= brute + 1e-9);
    // Equal within twice the rotation allowance (the midpoint headings are off by up to half the
    // turn either way) plus how far the relative motion moves between brute-force samples
    // (|dr| / kSamples, and the rotation of the hulls between them).
    const double allowance = 0.5 * (Circumradius(fa) * std::abs(math::WrapToPi(a1.psi - a0.psi)) +
                                    Circumradius(fb) * std::abs(math::WrapToPi(b1.psi - b0.psi)));
    const double sampling = ((b1.p - b0.p) - (a1.p - a0.p)).norm() / kSamples +
                            0.2 * (Circumradius(fa) + Circumradius(fb)) / kSamples;
    RC_ASSERT(brute - fast.distance <= 2.0 * allowance + sampling + 1e-9);
    // With constant headings the model is exact.
    a1.psi = a0.psi;
    b1.psi = b0.psi;
    const double exact = CalcIntervalApproach(fa, a0, a1, fb, b0, b1).distance;
    const double brute_fixed = BruteIntervalDistance(fa, a0, a1, fb, b0, b1, kSamples);
    RC_ASSERT(exact <= brute_fixed + 1e-9);
    RC_ASSERT(brute_fixed - exact <= ((b1.p - b0.p) - (a1.p - a0.p)).norm() / kSamples + 1e-9);
  });
}

TEST_CASE("Separation: a whole mission matches a brute force over every pair and sample",
          "[geometry][separation]") {
  std::mt19937 rng(20140107);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Tracks tracks;
  const int steps = 60;
  for (int k = 0; k <= steps; ++k) tracks.t.push_back(0.5 * k);
  for (int i = 0; i < 6; ++i) {
    Track track;
    track.name = "v" + std::to_string(i);
    track.footprint = {0.5 + 0.5 * std::abs(u(rng)), 0.2 + 0.3 * std::abs(u(rng))};
    Vector2<double> p(6.0 * u(rng), 6.0 * u(rng));
    double psi = kPi * u(rng);
    for (int k = 0; k <= steps; ++k) {
      track.poses.push_back({p, psi});
      psi += 0.05 * u(rng);
      p += 0.25 * Vector2<double>(std::cos(psi), std::sin(psi)) +
           0.1 * Vector2<double>(u(rng), u(rng));
    }
    tracks.vehicles.push_back(track);
  }
  const SeparationReport r = CalcMissionSeparation(tracks, {});
  REQUIRE(r.pairs.size() == 15);
  for (const ClosestApproach& c : r.pairs) {
    const Track& a = tracks.vehicles[static_cast<std::size_t>(c.i)];
    const Track& b = tracks.vehicles[static_cast<std::size_t>(c.j)];
    double brute = std::numeric_limits<double>::infinity(), allowance = 0.0;
    for (int k = 0; k < steps; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      brute =
          std::min(brute, BruteIntervalDistance(a.footprint, a.poses[uk], a.poses[uk + 1],
                                                b.footprint, b.poses[uk], b.poses[uk + 1], 400));
      allowance = std::max(
          allowance,
          0.5 * (Circumradius(a.footprint) * std::abs(a.poses[uk + 1].psi - a.poses[uk].psi) +
                 Circumradius(b.footprint) * std::abs(b.poses[uk + 1].psi - b.poses[uk].psi)));
    }
    REQUIRE(c.distance <= brute + 1e-9);
    REQUIRE(brute - c.distance <= 2.0 * allowance + 0.01);
  }
}

TEST_CASE("Separation: the kd-tree neighbour search finds exactly the pairs a brute force finds",
          "[geometry][separation]") {
  rc::prop("random discs", [] {
    const int n = *rc::gen::inRange(0, 120);
    std::vector<Vector2<double>> centres;
    std::vector<double> radii;
    for (int i = 0; i < n; ++i) {
      centres.emplace_back(*GenReal(-50, 50), *GenReal(-50, 50));
      radii.push_back(*GenReal(0, 3));
    }
    const double gap = *GenReal(0, 10);
    std::vector<std::pair<int, int>> found;
    FindNeighbourPairs(centres, radii, gap, &found);
    std::vector<std::pair<int, int>> brute;
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) {
        const auto ui = static_cast<std::size_t>(i), uj = static_cast<std::size_t>(j);
        if ((centres[ui] - centres[uj]).norm() <= radii[ui] + radii[uj] + gap + kNeighbourSlack)
          brute.emplace_back(i, j);
      }
    }
    RC_ASSERT(found == brute);
  });
}

TEST_CASE("Separation: bad input is rejected by field, value and rule", "[geometry][separation]") {
  Tracks tracks = StraightTracks({{{Vector2<double>(0, 0), 0.0}, {0.5, 0}}}, kMedusa, 0.1, 10);
  tracks.vehicles[0].footprint.width = -0.45;
  REQUIRE_THROWS_WITH(CalcMissionSeparation(tracks, {}),
                      "tracks.vehicles[0].footprint.width = -0.45: must be finite and >= 0");
  tracks.vehicles[0].footprint.width = 0.45;
  SeparationOptions o;
  o.min_separation = std::numeric_limits<double>::quiet_NaN();
  REQUIRE_THROWS_WITH(CalcMissionSeparation(tracks, o),
                      "separation.min_separation = nan: must be finite and >= 0");
  o.min_separation = std::numeric_limits<double>::infinity();
  REQUIRE_THROWS_AS(CalcMissionSeparation(tracks, o), ParameterError);
  Tracks empty;
  empty.t = {0.0};
  REQUIRE_THROWS_WITH(CalcMissionSeparation(empty, {}),
                      "tracks.vehicles = [] (0 vehicles): at least one vehicle is needed");
  tracks.vehicles[0].poses.pop_back();
  REQUIRE_THROWS_WITH(CalcMissionSeparation(tracks, {}),
                      "tracks.vehicles[0].poses = 10 samples: must have one pose per time (11)");
  // One vehicle is fine: no pairs.
  tracks.vehicles[0].poses.push_back(tracks.vehicles[0].poses.back());
  REQUIRE(CalcMissionSeparation(tracks, {}).pairs.empty());
}

}  // namespace
}  // namespace shoal::geometry
