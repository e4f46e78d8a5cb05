#pragma once
/// @file
/// Formation with range-only measurements (Sec. 5.2): two-leader range localisation in the
/// mobile frame {M} (5.28)-(5.34) and the range-only path generator (5.35)-(5.38).
///
/// Frame {M}: origin pM at the midpoint of leaders 1 and 2; xM points from leader 2 to
/// leader 1 at angle psi_M (NED, clockwise from North, like headings); yM = R(psi_M)[0, 1],
/// to the right (starboard) of xM. p_I = pM + R(psi_M) Mp (5.36). Mp1 = [d/2, 0],
/// Mp2 = [-d/2, 0], d1 = |Mp - Mp1| (range to leader 1), d2 = |Mp - Mp2| (5.28)-(5.29).

#include <string_view>

#include "core/math/scalar.h"

namespace shoal {

/// Outcome of LocaliseFromRanges. Mp is finite in every case.
enum class LocalisationStatus {
  kOk,          ///< ranges consistent: Mp from (5.33)-(5.34)
  kProjected,   ///< triangle inequality broken (noise): nearest feasible point, on the xM axis
  kDegenerate,  ///< baseline d below min_baseline: Mp is a fallback, hold the previous fix
  kInvalid,     ///< negative or non-finite input, or side not +-1: Mp = [0, 0], hold
};

std::string_view LocalisationStatusName(LocalisationStatus status);

/// A follower's position in {M} from its two ranges.
struct Localisation {
  Vector2<double> Mp{Vector2<double>::Zero()};  ///< position in {M} (m), always finite
  LocalisationStatus status{LocalisationStatus::kInvalid};
  /// How far (m) the inputs are from the condition that set the status: kProjected, the
  /// triangle-inequality slack max(|d1 - d2| - d, d - d1 - d2) > 0; kDegenerate,
  /// min_baseline - d; 0 for kOk and kInvalid.
  double violation{0.0};
};

/// Two-leader range localisation (5.33)-(5.34), never NaN, never throws, allocation-free.
///
/// - kOk: Mp_x = -(d1^2 - d2^2) / (2 d) (5.33), Mp_y = side sqrt(d1^2 - (Mp_x - d/2)^2)
///   (5.34), through CalcRangeLocalisation.
/// - kProjected (the root argument of (5.34) is negative, i.e. |d1 - d2| > d or d1 + d2 < d):
///   Mp = [x, 0] with x the midpoint of the two circles' closest approach on the xM axis:
///   (d2 - d1)/2 if d > d1 + d2 (circles apart), -(d1 + d2)/2 if d1 > d + d2,
///   (d1 + d2)/2 if d2 > d + d1 (one circle inside the other). Both range residuals there are
///   violation / 2 (the min-max residual point); x is continuous with (5.33) at violation = 0.
/// - kDegenerate (d < max(min_baseline, 1e-9)): the leaders coincide as far as the geometry
///   can tell, xM is undefined and (5.33) divides by ~0. Mp = [0, side (d1 + d2)/2], the
///   d -> 0 limit of (5.33)-(5.34) with d1 = d2 (perpendicular to the baseline at the mean
///   range); the caller should hold its previous fix.
/// - kInvalid (d, d1, d2 or min_baseline negative or not finite, or side not +-1): Mp = [0, 0].
///
/// @param d distance between the leaders (m); @param d1, d2 ranges to leaders 1 and 2 (m);
/// @param side the disambiguation bit: +1 if the follower is on the +yM side, -1 otherwise
/// (CalcDisambiguationSide); @param min_baseline smallest usable d (m).
Localisation LocaliseFromRanges(double d, double d1, double d2, int side,
                                double min_baseline = 0.5);

/// (5.33)-(5.34) for any scalar (the kOk branch of LocaliseFromRanges), for AutoDiff. The root
/// argument is evaluated in the factored (Heron) form
///   d1^2 - (Mp_x - d/2)^2 = (d + d1 - d2)(d - d1 + d2)(d1 + d2 - d)(d1 + d2 + d) / (4 d^2),
/// which is better conditioned near the leaders' line, and clamped at 0.
/// @pre d > 0 and the triangle inequality holds; side = +1 or -1 (any negative value is -1).
template <typename T>
Vector2<T> CalcRangeLocalisation(const T& d, const T& d1, const T& d2, int side) {
  using std::sqrt;
  const T two_d = d * T(2.0);
  const T sum = d1 + d2;
  const T diff = d2 - d1;
  const T product = sum * diff;
  const T x = product / two_d;  // (5.33): -(d1^2 - d2^2) / (2 d)
  const T a = d - diff;         // d + d1 - d2
  const T b = d + diff;         // d - d1 + d2
  const T c = sum - d;          // d1 + d2 - d
  const T e = sum + d;          // d1 + d2 + d
  const T ab = a * b;
  const T ce = c * e;
  const T heron = ab * ce;
  const T radicand = math::Max(heron, T(0.0));
  const T root = sqrt(radicand);
  const T y_abs = root / two_d;  // (5.34)
  const T sign = T(side < 0 ? -1.0 : 1.0);
  const T y = sign * y_abs;
  return Vector2<T>(x, y);
}

/// The disambiguation bit of Sec. 5.2.1 (broadcast by the GCV, which knows all positions):
/// +1 if p_I lies on the +yM side of the line from leader 2 to leader 1, i.e. to its right
/// (starboard) looking along xM, else -1. In NED coordinates [North, East] this is the sign of
/// the cross product (p1 - p2) x (p - p2); a follower exactly on the line gets +1 (both
/// choices give Mp_y = 0). Plain double arithmetic (an exact-predicate version is in checks/).
int CalcDisambiguationSide(const Vector2<double>& p1_I, const Vector2<double>& p2_I,
                           const Vector2<double>& p_I);

/// The mobile frame {M} of leaders at p1_I, p2_I: pM = (p1 + p2)/2, psi_M = atan2 of p1 - p2
/// (angle of xM from North, clockwise), d = |p1 - p2|. psi_M = 0 if the leaders coincide.
/// Used by the GCV side and the simulation truth; the follower receives psi_M and d.
struct MobileFrame {
  Vector2<double> pM_I{Vector2<double>::Zero()};
  double psi_M{0.0};
  double d{0.0};
};
MobileFrame CalcMobileFrame(const Vector2<double>& p1_I, const Vector2<double>& p2_I);

/// Range-only path generator, body-frame error (5.37):
///   e = R(psi)^T R(psi_M) (Mp - Mpd) = R(psi_M - psi) (Mp - Mpd).
/// @param Mp follower position in {M} (m), from LocaliseFromRanges; @param Mpd the target's
/// fixed position in {M} (m); @param psi_M angle of {M} (rad, broadcast by the GCV);
/// @param psi follower heading (rad). @return e in {B} (m).
template <typename T>
Vector2<T> CalcRangeOnlyError(const Vector2<T>& Mp, const Vector2<T>& Mpd, const T& psi_M,
                              const T& psi) {
  const T relative = psi_M - psi;
  const Vector2<T> offset_M = Mp - Mpd;
  const Matrix2<T> R_BM = Rotation(relative);
  return R_BM * offset_M;
}

/// Range-only target velocity (5.38): pd_dot = pM_dot + R(psi_M) S(psi_M_dot) Mpd, in {I}
/// (m/s), from the target position (5.35) pd = pM + R(psi_M) Mpd. Not available to the
/// follower (pM_dot and psi_M_dot are not broadcast, hence the lower observer (5.43)); used for
/// the simulation's truth and tests. @param pM_dot velocity of {M}'s origin in {I} (m/s);
/// @param psi_M_dot its angular rate (rad/s).
template <typename T>
Vector2<T> CalcRangeOnlyTargetVelocity(const Vector2<T>& pM_dot, const T& psi_M, const T& psi_M_dot,
                                       const Vector2<T>& Mpd) {
  const Matrix2<T> R_IM = Rotation(psi_M);
  const Matrix2<T> S = Skew(psi_M_dot);
  const Vector2<T> rate_M = S * Mpd;
  const Vector2<T> rate_I = R_IM * rate_M;
  return pM_dot + rate_I;
}

// NOLINTBEGIN(bugprone-macro-parentheses): PREFIX is "template" or "extern template"
#define SHOAL_RANGE_ONLY_TEMPLATES(PREFIX, T)                                             \
  PREFIX Vector2<T> CalcRangeLocalisation<T>(const T&, const T&, const T&, int);          \
  PREFIX Vector2<T> CalcRangeOnlyError<T>(const Vector2<T>&, const Vector2<T>&, const T&, \
                                          const T&);                                      \
  PREFIX Vector2<T> CalcRangeOnlyTargetVelocity<T>(const Vector2<T>&, const T&, const T&, \
                                                   const Vector2<T>&);
// NOLINTEND(bugprone-macro-parentheses)
SHOAL_DECLARE_TEMPLATES_ON_DEFAULT_SCALARS(SHOAL_RANGE_ONLY_TEMPLATES)

}  // namespace shoal
