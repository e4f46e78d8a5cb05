#include "core/guidance/mission.h"

#include <algorithm>

#include "core/common/validate.h"

namespace shoal {

Mission::Mission(const MissionSpec& spec, const std::string& prefix) : spec_(spec) {
  if (spec.segments.empty()) {
    ThrowParameterError(prefix + ".segments", "[]", "a mission needs at least one segment");
  }
  RequireFinite(prefix + ".start[0]", spec.start_I(0));
  RequireFinite(prefix + ".start[1]", spec.start_I(1));
  RequireFinite(prefix + ".course", spec.course);
  RequirePositive(prefix + ".speed", spec.speed);
  Vector2<double> p = spec.start_I;
  double chi = spec.course;
  double s = 0.0;
  segments_.reserve(spec.segments.size());
  for (std::size_t i = 0; i < spec.segments.size(); ++i) {
    const SegmentSpec& in = spec.segments[i];
    const std::string field = prefix + ".segments[" + std::to_string(i) + "]";
    Segment seg{in.kind,
                s,
                0.0,
                p,
                chi,
                0.0,
                Vector2<double>::Zero(),
                Vector2<double>(std::cos(chi), std::sin(chi))};
    if (in.kind == SegmentSpec::Kind::kLine) {
      RequirePositive(field + ".length", in.length);
      seg.length = in.length;
      p += seg.tangent0 * in.length;
    } else {
      if (std::isfinite(in.radius) && in.radius < 0.0) {
        ThrowParameterError(field + ".radius", FormatValue(in.radius),
                            "a turn radius must be > 0; turn left with a negative angle");
      }
      RequirePositive(field + ".radius", in.radius);
      if (!std::isfinite(in.angle) || in.angle == 0.0) {
        ThrowParameterError(field + ".angle", FormatValue(in.angle),
                            "must be finite and nonzero (> 0 turns right, < 0 left)");
      }
      seg.length = in.radius * std::abs(in.angle);
      seg.curvature = (in.angle > 0.0 ? 1.0 : -1.0) / in.radius;
      const Vector2<double> centre = p + Rotation(chi) * Vector2<double>(0.0, 1.0 / seg.curvature);
      seg.centre_I = centre;
      chi += in.angle;
      p = centre - Rotation(chi) * Vector2<double>(0.0, 1.0 / seg.curvature);
    }
    s += seg.length;
    segments_.push_back(seg);
  }
  length_ = s;
}

int Mission::FindSegment(double s) const {
  // The last segment whose start is <= s.
  const auto it =
      std::upper_bound(segments_.begin(), segments_.end(), s,
                       [](double value, const Segment& seg) { return value < seg.s_start; });
  if (it == segments_.begin()) return 0;
  return static_cast<int>(std::distance(segments_.begin(), it)) - 1;
}

MissionSpec MakeLawnmowerSpec(double speed, double leg_length, double turn_radius) {
  MissionSpec spec;
  spec.start_I = Vector2<double>(0.0, 0.0);
  spec.course = math::kPi / 2.0;  // East
  spec.speed = speed;
  spec.segments = {SegmentSpec::Line(leg_length), SegmentSpec::Arc(turn_radius, math::kPi),
                   SegmentSpec::Line(leg_length), SegmentSpec::Arc(turn_radius, -math::kPi),
                   SegmentSpec::Line(leg_length)};
  return spec;
}

SHOAL_DEFINE_TEMPLATES_ON_DEFAULT_SCALARS(SHOAL_MISSION_TEMPLATES)

}  // namespace shoal
