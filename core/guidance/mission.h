#pragma once
/// @file
/// Missions built from straight lines and constant-radius arcs, followed at constant speed by
/// a virtual target: pd(t), pd_dot(t), course chi(t) and course rate chi_dot(t).
/// Segments are chained so that position and course are continuous across joins.

#include <string>
#include <vector>

#include "core/math/scalar.h"

namespace shoal {

/// One piece of a mission as a user writes it.
struct SegmentSpec {
  enum class Kind { kLine, kArc };
  Kind kind{Kind::kLine};
  double length{0.0};  ///< kLine: length (m), > 0
  double radius{0.0};  ///< kArc: turn radius (m), > 0
  double angle{0.0};   ///< kArc: turned angle (rad), nonzero; > 0 turns right (clockwise)

  static SegmentSpec Line(double length_m) { return {Kind::kLine, length_m, 0.0, 0.0}; }
  static SegmentSpec Arc(double radius_m, double angle_rad) {
    return {Kind::kArc, 0.0, radius_m, angle_rad};
  }
};

/// A mission as a user writes it: where it starts, its first course, its speed, its pieces.
struct MissionSpec {
  Vector2<double> start_I{0.0, 0.0};  ///< first point in {I} (NED, m)
  double course{0.0};                 ///< initial course (rad, clockwise from North)
  double speed{0.5};                  ///< target speed along the path (m/s), > 0
  std::vector<SegmentSpec> segments;
};

/// A chained segment: where it starts on the path, its start point and course, its curvature.
struct Segment {
  SegmentSpec::Kind kind;
  double s_start;        ///< arc length at the segment's start (m)
  double length;         ///< arc length of the segment (m)
  Vector2<double> p0_I;  ///< start point (m)
  double chi0;           ///< start course (rad)
  double curvature;      ///< signed curvature (1/m): 0 on lines, +1/radius for right turns
  Vector2<double> centre_I{0.0, 0.0};  ///< arcs: centre p0 + R(chi0) [0, 1/curvature] (m)
  Vector2<double> tangent0{1.0, 0.0};  ///< [cos chi0, sin chi0]: a line's direction, kept
};

/// The target's state at one instant.
template <typename T>
struct PathSample {
  Vector2<T> pd_I;      ///< position (m)
  Vector2<T> pd_dot_I;  ///< velocity (m/s)
  T chi;                ///< course (rad)
  T chi_dot;            ///< course rate (rad/s)
  int segment;          ///< index of the segment; after the end, the last index
};

/// An immutable, validated mission. Evaluation is allocation-free.
class Mission {
 public:
  /// @throws ParameterError for an empty mission, a non-positive or non-finite length, radius
  /// or speed, a zero or non-finite arc angle, or a non-finite start. `prefix` names the
  /// owner in messages ("mission").
  explicit Mission(const MissionSpec& spec, const std::string& prefix = "mission");

  const MissionSpec& spec() const { return spec_; }
  const std::vector<Segment>& segments() const { return segments_; }
  double length() const { return length_; }
  double speed() const { return spec_.speed; }
  /// Time the target needs to reach the end, length / speed (s).
  double duration() const { return length_ / spec_.speed; }

  /// The target at arc length s (m), moving at the mission speed. Past the end the target
  /// stops at the last point (zero velocity and course rate); before 0 it waits at the start.
  template <typename T>
  PathSample<T> EvaluateAtArcLength(const T& s) const;

  /// The target at time t (s): arc length speed * t.
  template <typename T>
  PathSample<T> Evaluate(const T& t) const {
    return EvaluateAtArcLength<T>(t * T(spec_.speed));
  }

  /// Index of the segment that holds arc length s (binary search; the last one past the end).
  int FindSegment(double s) const;

 private:
  MissionSpec spec_;
  std::vector<Segment> segments_;
  double length_{0.0};
};

/// The lawnmower of SCENARIOS.md used by S1-S3: three 40 m legs, 20 m apart, joined by a right
/// and a left 180 deg turn of the given radius; starting at (0, 0) heading East.
MissionSpec MakeLawnmowerSpec(double speed = 0.5, double leg_length = 40.0,
                              double turn_radius = 10.0);

template <typename T>
PathSample<T> Mission::EvaluateAtArcLength(const T& s_in) const {
  using std::cos;
  using std::sin;
  const double s_value = math::ToDouble(s_in);
  const int index = FindSegment(s_value);
  const Segment& seg = segments_[index];
  const bool before = s_value < 0.0;
  const bool after = s_value > length_;
  // Outside [0, length] the target rests at an end; otherwise it moves at the mission speed.
  const T s_local = before ? T(0.0) : after ? T(seg.length) : s_in - T(seg.s_start);
  const T speed = (before || after) ? T(0.0) : T(spec_.speed);
  PathSample<T> out;
  out.segment = index;
  if (seg.kind == SegmentSpec::Kind::kLine) {
    out.chi = T(seg.chi0);
    out.chi_dot = T(0.0);
  } else {
    out.chi = T(seg.chi0) + T(seg.curvature) * s_local;
    out.chi_dot = speed * T(seg.curvature);
  }
  // On a line the course is constant: its direction is stored, no sin or cos per call.
  const bool line = seg.kind == SegmentSpec::Kind::kLine;
  const T c = line ? T(seg.tangent0(0)) : T(cos(out.chi));
  const T s = line ? T(seg.tangent0(1)) : T(sin(out.chi));
  if (seg.kind == SegmentSpec::Kind::kLine) {
    out.pd_I = seg.p0_I.cast<T>() + Vector2<T>(c, s) * s_local;
  } else {
    // p(s) = c - R(chi) [0, 1/kappa] = centre + [sin chi, -cos chi] / kappa.
    const T inv_kappa = T(1.0 / seg.curvature);
    out.pd_I = seg.centre_I.cast<T>() + Vector2<T>(s, T(-c)) * inv_kappa;
  }
  out.pd_dot_I = Vector2<T>(c, s) * speed;
  return out;
}

// NOLINTBEGIN(bugprone-macro-parentheses): PREFIX is "template" or "extern template"
#define SHOAL_MISSION_TEMPLATES(PREFIX, T) \
  PREFIX PathSample<T> Mission::EvaluateAtArcLength<T>(const T&) const;
// NOLINTEND(bugprone-macro-parentheses)
SHOAL_DECLARE_TEMPLATES_ON_DEFAULT_SCALARS(SHOAL_MISSION_TEMPLATES)

}  // namespace shoal
