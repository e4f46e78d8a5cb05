#include "core/guidance/range_only.h"

#include <algorithm>
#include <cmath>

namespace shoal {

namespace {
// Below this baseline (m) the geometry is treated as degenerate whatever min_baseline says,
// so that (5.33) never divides by (nearly) zero.
constexpr double kBaselineFloor = 1e-9;
}  // namespace

std::string_view LocalisationStatusName(LocalisationStatus status) {
  switch (status) {
    case LocalisationStatus::kOk:
      return "ok";
    case LocalisationStatus::kProjected:
      return "projected";
    case LocalisationStatus::kDegenerate:
      return "degenerate";
    case LocalisationStatus::kInvalid:
      return "invalid";
  }
  return "invalid";
}

Localisation LocaliseFromRanges(double d, double d1, double d2, int side, double min_baseline) {
  Localisation out;
  const bool finite =
      std::isfinite(d) && std::isfinite(d1) && std::isfinite(d2) && std::isfinite(min_baseline);
  if (!finite || d < 0.0 || d1 < 0.0 || d2 < 0.0 || min_baseline < 0.0 ||
      (side != 1 && side != -1)) {
    out.status = LocalisationStatus::kInvalid;
    return out;
  }
  const double sign = side;
  const double baseline = std::max(min_baseline, kBaselineFloor);
  if (d < baseline) {
    out.status = LocalisationStatus::kDegenerate;
    out.Mp = Vector2<double>(0.0, sign * 0.5 * (d1 + d2));
    out.violation = baseline - d;
  } else {
    // Triangle-inequality slacks; at most one is positive for non-negative inputs.
    const double apart = d - d1 - d2;     // circles do not meet
    const double inside_1 = d1 - d - d2;  // circle 2 inside circle 1 (beyond leader 2)
    const double inside_2 = d2 - d - d1;  // circle 1 inside circle 2 (beyond leader 1)
    const double violation = std::max({0.0, apart, inside_1, inside_2});
    if (violation > 0.0) {
      out.status = LocalisationStatus::kProjected;
      out.violation = violation;
      double x = 0.5 * (d2 - d1);
      if (inside_1 > 0.0) x = -0.5 * (d1 + d2);
      if (inside_2 > 0.0) x = 0.5 * (d1 + d2);
      out.Mp = Vector2<double>(x, 0.0);
    } else {
      out.status = LocalisationStatus::kOk;
      out.Mp = CalcRangeLocalisation<double>(d, d1, d2, side);
    }
  }
  if (!out.Mp.allFinite()) {
    // Only reachable by overflow (ranges beyond ~1e150 m).
    out = Localisation{};
  }
  return out;
}

int CalcDisambiguationSide(const Vector2<double>& p1_I, const Vector2<double>& p2_I,
                           const Vector2<double>& p_I) {
  const Vector2<double> baseline = p1_I - p2_I;
  const Vector2<double> offset = p_I - p2_I;
  // z-component of baseline x offset in [North, East, Down]: positive to the right of xM,
  // along yM = R(psi_M)[0, 1] = [-sin psi_M, cos psi_M].
  const double cross = baseline(0) * offset(1) - baseline(1) * offset(0);
  return cross >= 0.0 ? 1 : -1;
}

MobileFrame CalcMobileFrame(const Vector2<double>& p1_I, const Vector2<double>& p2_I) {
  MobileFrame frame;
  const Vector2<double> baseline = p1_I - p2_I;
  frame.pM_I = 0.5 * (p1_I + p2_I);
  frame.d = baseline.norm();
  frame.psi_M = frame.d > 0.0 ? std::atan2(baseline(1), baseline(0)) : 0.0;
  return frame;
}

SHOAL_DEFINE_TEMPLATES_ON_DEFAULT_SCALARS(SHOAL_RANGE_ONLY_TEMPLATES)

}  // namespace shoal
