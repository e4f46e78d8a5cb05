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
/// Allocation-free and noexcept; double only (a mode switch, not an equation to enclose).

#include <algorithm>
#include <cmath>

#include "core/common/validate.h"
#include "core/guidance/formation_path.h"

namespace shoal {

struct ThesisAvoidanceOptions {
  double jump_threshold{
      0.5};  ///< epsilon (m), > 0: a larger change of the target between two calls is a jump
  double turn_curvature{0.005};  ///< |kappa| (1/m) above which the leader is turning, > 0
};

class ThesisDiscontinuityAvoidance {
 public:
  enum class Case { kSameSegment, kLeaderInTurn, kLeaderOnStraight };

  ThesisDiscontinuityAvoidance(double dx, double dy, const Strategy3Options& options,
                               const ThesisAvoidanceOptions& thesis = {})
      : dx_(dx), dy_(dy), options_(options), thesis_(thesis) {
    ValidateStrategy3(dx, dy, options);
    RequirePositive("ThesisAvoidanceOptions.jump_threshold", thesis.jump_threshold);
    RequirePositive("ThesisAvoidanceOptions.turn_curvature", thesis.turn_curvature);
  }

  /// The target at time t (s) from the present broadcast and the USBL fix R(psi)^T (pL - p) (m).
  /// Calls come in time order, one per control step.
  FormationTarget<double> Step(double t, const LeaderBroadcast<double>& b,
                               const Vector2<double>& usbl_B, double psi) noexcept {
    const FormationTarget<double> raw =
        CalcStrategy3Target(b, usbl_B, psi, dx_, dy_, options_);  // 1.
    const double kappa = CalcLeaderCurvature(b.V_L, b.w_L, options_);
    const bool turning = std::abs(kappa) > thesis_.turn_curvature;
    if (!has_previous_ || !raw.offset_I.allFinite() || !std::isfinite(b.chi_L))
      return Remember(raw, b, t);
    // The leader's course, unwrapped here (a broadcast's chi_L may be wrapped), so that course
    // differences are never off by 2 pi.
    chi_L_ += math::WrapToPi(b.chi_L - previous_chi_L_);
    previous_chi_L_ = b.chi_L;
    // A stopped leader (|V_L| below min_speed) moves nothing: the target holds where it is (as on
    // the recorded path), whatever case it is in. (5.11) itself would take w_L / V_L = 0 for a
    // leader stopped in a turn and put the target on a straight.
    if (!(std::abs(b.V_L) >= options_.min_speed)) {
      FormationTarget<double> held;
      held.offset_I = previous_offset_;
      held.e = -usbl_B - Rotation(psi).transpose() * held.offset_I;
      held.pd_dot_I = Vector2<double>(0.0, 0.0);
      held.chi_target = previous_chi_t_ + (b.chi_L - chi_L_);
      previous_t_ = t;
      return held;
    }
    // The curvature of the leader's present (or last) turn: the largest |kappa| since it began, so
    // that an estimate of w_L that decays over a few fixes does not shrink it.
    if (turning &&
        (!was_turning_ || std::abs(kappa) > std::abs(turn_kappa_) || kappa * turn_kappa_ < 0.0)) {
      turn_kappa_ = kappa;
    }
    was_turning_ = turning;
    // In case 4 the target's course advances with the leader's present speed.
    if (case_ == Case::kLeaderOnStraight) chi_t_ += kappa_t_ * b.V_L * (t - previous_t_);
    FormationTarget<double> out;
    if (case_ != Case::kSameSegment) {
      if (CaseTarget(b, kappa, turning, usbl_B, psi, &out)) return Remember(out, b, t);
      if (case_ == Case::kLeaderOnStraight)
        turn_kappa_ = 0.0;         // that turn is behind the target now
      case_ = Case::kSameSegment;  // the case ended: step 2's test again, below
    }
    if ((raw.offset_I - previous_offset_).norm() > thesis_.jump_threshold) {  // 2.
      if (turning) {
        case_ = Case::kLeaderInTurn;  // 3.: the target on the straight before the turn
        chi_t_ = previous_chi_t_;
      } else if (std::abs(turn_kappa_) > thesis_.turn_curvature) {
        case_ = Case::kLeaderOnStraight;  // 4.: the target in the turn the leader left
        kappa_t_ = turn_kappa_;
        chi_t_ = previous_chi_t_ + kappa_t_ * b.V_L * (t - previous_t_);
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
    turn_kappa_ = 0.0;
    case_ = Case::kSameSegment;
    corrected_steps_ = 0;
  }

 private:
  // The target of case 3 or 4, or false when the case has ended (the target reached the
  // leader's segment, or the leader is no longer where the case assumes).
  bool CaseTarget(const LeaderBroadcast<double>& b, double kappa, bool turning,
                  const Vector2<double>& usbl_B, double psi, FormationTarget<double>* out) {
    if (case_ == Case::kLeaderInTurn) {
      // 3.: back along the leader's arc until the course is chi_t, then straight at chi_t.
      const double s_a = (chi_L_ - chi_t_) / kappa;
      if (!turning || !(s_a >= 0.0) || s_a >= dx_) return false;
      const Vector2<double> along(std::cos(chi_t_), std::sin(chi_t_));
      const Vector2<double> chord = CalcArcChord(s_a, b.chi_L, kappa * s_a) + along * (dx_ - s_a);
      *out = Target(chord, chi_t_, b.V_L, b, usbl_B, psi);
      return true;
    }
    // 4.: back along the straight, then along the turn the leader left; at the leader's exit the
    // whole of dx is still arc (s_a = dx, up to a step's motion).
    const double s_a = std::min((chi_L_ - chi_t_) / kappa_t_, dx_);
    if (turning || !(s_a > 0.0)) return false;
    const Vector2<double> along(std::cos(b.chi_L), std::sin(b.chi_L));
    const Vector2<double> chord = along * (dx_ - s_a) + CalcArcChord(s_a, b.chi_L, kappa_t_ * s_a);
    *out = Target(chord, chi_t_, b.V_L * (1.0 - kappa_t_ * dy_), b, usbl_B, psi);
    return true;
  }

  // (5.11) with the target's course: offset_I = R(chi_t) [0, dy] - chord, pd_dot along chi_t;
  // chi_target back on the branch of the broadcast's chi_L.
  FormationTarget<double> Target(const Vector2<double>& chord, double chi_t, double speed,
                                 const LeaderBroadcast<double>& b, const Vector2<double>& usbl_B,
                                 double psi) {
    ++corrected_steps_;
    FormationTarget<double> out;
    out.offset_I = Vector2<double>(-std::sin(chi_t), std::cos(chi_t)) * dy_ - chord;
    out.e = -usbl_B - Rotation(psi).transpose() * out.offset_I;
    out.pd_dot_I = Vector2<double>(std::cos(chi_t), std::sin(chi_t)) * speed;
    out.chi_target = chi_t + (b.chi_L - chi_L_);
    return out;
  }
  FormationTarget<double> Remember(const FormationTarget<double>& target,
                                   const LeaderBroadcast<double>& b, double t) {
    if (target.offset_I.allFinite() && std::isfinite(b.chi_L)) {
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
  Vector2<double> previous_offset_{0.0, 0.0};
  double previous_chi_t_{0.0};  // the previous target's course, on the unwrapped branch
  double previous_t_{0.0};
  double chi_L_{0.0};           // the leader's course, unwrapped
  double previous_chi_L_{0.0};  // the previous broadcast's chi_L as broadcast
  bool was_turning_{false};
  double turn_kappa_{0.0};
  double chi_t_{0.0};    // cases 3 and 4: the target's course (unwrapped branch)
  double kappa_t_{0.0};  // case 4: the curvature of the turn the target is in
  long corrected_steps_{0};
};

}  // namespace shoal
