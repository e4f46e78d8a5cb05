#pragma once
/// @file
/// The thesis's own discontinuity avoidance for strategy 3 (Sec. 5.1.2, "Avoiding path
/// discontinuities"), beside shoal's recorded-path generator (Strategy3PathGenerator). It keeps
/// only the present broadcast and a little state about the target, and relaxes assumption 2 to
/// "the target is in the leader's segment or in the previous one":
///  1. compute e and pd_dot by (5.11), (5.14) (CalcStrategy3Target);
///  2. if the generated target is more than a threshold epsilon from the current one, the leader
///     and the target are not in the same segment: go to 3 or 4; otherwise 1 is right;
///  3. leader turning (w_L != 0): the target is on the previous straight, of the course chi_t it
///     had. Integrate back along the leader's arc with the present w_L until the path's course is
///     chi_t (an arc of length s_a = (chi_L - chi_t) / kappa), then the rest of dx straight at
///     chi_t; (5.11)'s last term and (5.14)'s first use chi_t, and (5.14)'s last term vanishes;
///  4. leader on a straight (w_L = 0): the target is in the previous turn, of curvature kappa_t,
///     its course advancing at kappa_t V_L. Integrate back along the straight, then along that
///     arc for s_a = (chi_L - chi_t) / kappa_t; pd_dot = R(chi_t) [V_L (1 - kappa_t dy), 0].
/// The case ends when the target reaches the leader's segment: in 3 when s_a reaches dx, in 4 when
/// chi_t reaches chi_L; both ends are continuous with 1. A broadcast's w_L is "non-zero" when
/// |w_L / V_L| exceeds `turn_curvature` (a Kalman estimate of w_L is never exactly 0). A leader
/// slower than Strategy3Options::min_speed is stopped: the target holds still.
/// Allocation-free; noexcept in double.
///
/// Scalars: templated on the scalar T of its broadcasts and outputs, as the recorded-path
/// generator (BasicStrategy3PathGenerator) is, so that the worst-case search carries AutoDiff
/// derivatives through this very code. Every discrete choice (the threshold test, the case, the
/// turning test, a case's end) is made on values (math::ToDouble), so the derivatives are those
/// of the branch taken; it is not instantiated with the interval scalar (a mode switch, not an
/// equation to enclose). ThesisDiscontinuityAvoidance is the double instantiation.

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "core/common/validate.h"
#include "core/guidance/formation_path.h"

namespace shoal {

struct ThesisAvoidanceOptions {
  double jump_threshold{
      0.5};  ///< epsilon (m), > 0: a larger change of the target between two calls is a jump
  double turn_curvature{0.005};  ///< |kappa| (1/m) above which the leader is turning, > 0
};

template <typename T>
class BasicThesisDiscontinuityAvoidance {
 public:
  enum class Case { kSameSegment, kLeaderInTurn, kLeaderOnStraight };

  BasicThesisDiscontinuityAvoidance(double dx, double dy, const Strategy3Options& options,
                                    const ThesisAvoidanceOptions& thesis = {})
      : dx_(dx), dy_(dy), options_(options), thesis_(thesis) {
    ValidateStrategy3(dx, dy, options);
    RequirePositive("ThesisAvoidanceOptions.jump_threshold", thesis.jump_threshold);
    RequirePositive("ThesisAvoidanceOptions.turn_curvature", thesis.turn_curvature);
  }

  /// The same state on another scalar, values only (AutoDiff derivatives start at zero).
  template <typename U>
  static BasicThesisDiscontinuityAvoidance CastFrom(
      const BasicThesisDiscontinuityAvoidance<U>& other) {
    const auto value = [](const U& x) { return T(math::ToDouble(x)); };
    BasicThesisDiscontinuityAvoidance out(other.dx_, other.dy_, other.options_, other.thesis_);
    out.case_ = static_cast<Case>(static_cast<int>(other.case_));
    out.has_previous_ = other.has_previous_;
    out.previous_offset_ =
        Vector2<T>(value(other.previous_offset_(0)), value(other.previous_offset_(1)));
    out.previous_chi_t_ = value(other.previous_chi_t_);
    out.previous_t_ = other.previous_t_;
    out.chi_L_ = value(other.chi_L_);
    out.previous_chi_L_ = value(other.previous_chi_L_);
    out.was_turning_ = other.was_turning_;
    out.turn_kappa_ = value(other.turn_kappa_);
    out.chi_t_ = value(other.chi_t_);
    out.kappa_t_ = value(other.kappa_t_);
    out.corrected_steps_ = other.corrected_steps_;
    return out;
  }

  /// The target at time t (s) from the present broadcast and the USBL fix R(psi)^T (pL - p) (m).
  /// Calls come in time order, one per control step.
  FormationTarget<T> Step(double t, const LeaderBroadcast<T>& b, const Vector2<T>& usbl_B,
                          const T& psi) noexcept(kNoexcept) {
    using math::ToDouble;
    const FormationTarget<T> raw =
        CalcStrategy3Target(b, usbl_B, psi, T(dx_), T(dy_), options_);  // 1.
    const T kappa = CalcLeaderCurvature(b.V_L, b.w_L, options_);
    const bool turning = std::abs(ToDouble(kappa)) > thesis_.turn_curvature;
    if (!has_previous_ || !Finite(raw.offset_I) || !std::isfinite(ToDouble(b.chi_L)))
      return Remember(raw, b, t);
    // The leader's course, unwrapped here (a broadcast's chi_L may be wrapped), so that course
    // differences are never off by 2 pi.
    chi_L_ += math::WrapToPi(T(b.chi_L - previous_chi_L_));
    previous_chi_L_ = b.chi_L;
    // A stopped leader (|V_L| below min_speed) moves nothing: the target holds where it is (as on
    // the recorded path), whatever case it is in. (5.11) itself would take w_L / V_L = 0 for a
    // leader stopped in a turn and put the target on a straight.
    if (!(std::abs(ToDouble(b.V_L)) >= options_.min_speed)) {
      FormationTarget<T> held;
      held.offset_I = previous_offset_;
      held.e = -usbl_B - Rotation(psi).transpose() * held.offset_I;
      held.pd_dot_I = Vector2<T>(T(0.0), T(0.0));
      held.chi_target = previous_chi_t_ + (b.chi_L - chi_L_);
      previous_t_ = t;
      return held;
    }
    // The curvature of the leader's present (or last) turn: the largest |kappa| since it began, so
    // that an estimate of w_L that decays over a few fixes does not shrink it.
    if (turning && (!was_turning_ || std::abs(ToDouble(kappa)) > std::abs(ToDouble(turn_kappa_)) ||
                    ToDouble(kappa) * ToDouble(turn_kappa_) < 0.0)) {
      turn_kappa_ = kappa;
    }
    was_turning_ = turning;
    // In case 4 the target's course advances with the leader's present speed.
    if (case_ == Case::kLeaderOnStraight) chi_t_ += kappa_t_ * b.V_L * T(t - previous_t_);
    FormationTarget<T> out;
    if (case_ != Case::kSameSegment) {
      if (CaseTarget(b, kappa, turning, usbl_B, psi, &out)) return Remember(out, b, t);
      if (case_ == Case::kLeaderOnStraight)
        turn_kappa_ = T(0.0);      // that turn is behind the target now
      case_ = Case::kSameSegment;  // the case ended: step 2's test again, below
    }
    const Vector2<double> jump(ToDouble(raw.offset_I(0)) - ToDouble(previous_offset_(0)),
                               ToDouble(raw.offset_I(1)) - ToDouble(previous_offset_(1)));
    if (jump.norm() > thesis_.jump_threshold) {  // 2.
      if (turning) {
        case_ = Case::kLeaderInTurn;  // 3.: the target on the straight before the turn
        chi_t_ = previous_chi_t_;
      } else if (std::abs(ToDouble(turn_kappa_)) > thesis_.turn_curvature) {
        case_ = Case::kLeaderOnStraight;  // 4.: the target in the turn the leader left
        kappa_t_ = turn_kappa_;
        chi_t_ = previous_chi_t_ + kappa_t_ * b.V_L * T(t - previous_t_);
      }
      if (case_ != Case::kSameSegment && CaseTarget(b, kappa, turning, usbl_B, psi, &out))
        return Remember(out, b, t);
      case_ = Case::kSameSegment;
    }
    return Remember(raw, b, t);
  }

  Case current_case() const { return case_; }
  /// Calls that found the target in the previous segment (cases 3 and 4).
  long corrected_steps() const { return corrected_steps_; }
  void Reset() {
    has_previous_ = false;
    was_turning_ = false;
    turn_kappa_ = T(0.0);
    case_ = Case::kSameSegment;
    corrected_steps_ = 0;
  }

 private:
  template <typename U>
  friend class BasicThesisDiscontinuityAvoidance;

  static constexpr bool kNoexcept = std::is_same_v<T, double>;

  static bool Finite(const Vector2<T>& x) {
    return std::isfinite(math::ToDouble(x(0))) && std::isfinite(math::ToDouble(x(1)));
  }

  // The target of case 3 or 4, or false when the case has ended (the target reached the
  // leader's segment, or the leader is no longer where the case assumes).
  bool CaseTarget(const LeaderBroadcast<T>& b, const T& kappa, bool turning,
                  const Vector2<T>& usbl_B, const T& psi,
                  FormationTarget<T>* out) noexcept(kNoexcept) {
    using math::ToDouble;
    using std::cos;
    using std::sin;
    if (case_ == Case::kLeaderInTurn) {
      // 3.: back along the leader's arc until the course is chi_t, then straight at chi_t. (The
      // turning test first: a broadcast's w_L may be exactly 0, and kappa with it.)
      if (!turning) return false;
      const T s_a = (chi_L_ - chi_t_) / kappa;
      if (!(ToDouble(s_a) >= 0.0) || ToDouble(s_a) >= dx_) return false;
      const Vector2<T> along(cos(chi_t_), sin(chi_t_));
      const T turn = kappa * s_a;
      const T straight = T(dx_) - s_a;
      const Vector2<T> chord = CalcArcChord(s_a, b.chi_L, turn) + along * straight;
      *out = Target(chord, chi_t_, b.V_L, b, usbl_B, psi);
      return true;
    }
    // 4.: back along the straight, then along the turn the leader left; at the leader's exit the
    // whole of dx is still arc (s_a = dx, up to a step's motion). (std::min's choice: dx only
    // when it is smaller.)
    if (turning) return false;
    const T ratio = (chi_L_ - chi_t_) / kappa_t_;
    const T s_a = dx_ < ToDouble(ratio) ? T(dx_) : ratio;
    if (!(ToDouble(s_a) > 0.0)) return false;
    const Vector2<T> along(cos(b.chi_L), sin(b.chi_L));
    const T straight = T(dx_) - s_a;
    const T turn = kappa_t_ * s_a;
    const Vector2<T> chord = along * straight + CalcArcChord(s_a, b.chi_L, turn);
    const T scale = T(1.0) - kappa_t_ * T(dy_);
    const T speed = b.V_L * scale;
    *out = Target(chord, chi_t_, speed, b, usbl_B, psi);
    return true;
  }

  // (5.11) with the target's course: offset_I = R(chi_t) [0, dy] - chord, pd_dot along chi_t;
  // chi_target back on the branch of the broadcast's chi_L.
  FormationTarget<T> Target(const Vector2<T>& chord, const T& chi_t, const T& speed,
                            const LeaderBroadcast<T>& b, const Vector2<T>& usbl_B,
                            const T& psi) noexcept(kNoexcept) {
    using std::cos;
    using std::sin;
    ++corrected_steps_;
    const T c = cos(chi_t);
    const T s = sin(chi_t);
    const T minus_s = -s;
    FormationTarget<T> out;
    out.offset_I = Vector2<T>(minus_s, c) * T(dy_) - chord;
    out.e = -usbl_B - Rotation(psi).transpose() * out.offset_I;
    out.pd_dot_I = Vector2<T>(c, s) * speed;
    out.chi_target = chi_t + (b.chi_L - chi_L_);
    return out;
  }
  FormationTarget<T> Remember(const FormationTarget<T>& target, const LeaderBroadcast<T>& b,
                              double t) noexcept(kNoexcept) {
    if (Finite(target.offset_I) && std::isfinite(math::ToDouble(b.chi_L))) {
      if (!has_previous_) {
        chi_L_ = b.chi_L;
        previous_chi_L_ = b.chi_L;
      }
      previous_offset_ = target.offset_I;
      previous_chi_t_ = target.chi_target + (chi_L_ - b.chi_L);  // on the unwrapped branch
      previous_t_ = t;
      has_previous_ = true;
    }
    return target;
  }

  double dx_;
  double dy_;
  Strategy3Options options_;
  ThesisAvoidanceOptions thesis_;
  Case case_{Case::kSameSegment};
  bool has_previous_{false};
  Vector2<T> previous_offset_{T(0.0), T(0.0)};
  T previous_chi_t_{0.0};  // the previous target's course, on the unwrapped branch
  double previous_t_{0.0};
  T chi_L_{0.0};           // the leader's course, unwrapped
  T previous_chi_L_{0.0};  // the previous broadcast's chi_L as broadcast
  bool was_turning_{false};
  T turn_kappa_{0.0};
  T chi_t_{0.0};    // cases 3 and 4: the target's course (unwrapped branch)
  T kappa_t_{0.0};  // case 4: the curvature of the turn the target is in
  long corrected_steps_{0};
};

/// The thesis's discontinuity avoidance in double: what the simulator and the sea trials run.
using ThesisDiscontinuityAvoidance = BasicThesisDiscontinuityAvoidance<double>;

}  // namespace shoal
