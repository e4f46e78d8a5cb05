#include "core/guidance/formation_path.h"

#include <algorithm>
#include <cmath>

#include "core/common/validate.h"

namespace shoal {

void ValidateStrategy3(double dx, double dy, const Strategy3Options& options,
                       const std::string& prefix) {
  RequirePositive(prefix + ".dx", dx);
  RequireFinite(prefix + ".dy", dy);
  RequirePositive(prefix + ".min_speed", options.min_speed);
  RequirePositive(prefix + ".max_curvature", options.max_curvature);
  if (!(std::isfinite(options.max_speed) && options.max_speed > options.min_speed)) {
    ThrowParameterError(prefix + ".max_speed", FormatValue(options.max_speed),
                        "must be finite and > min_speed = " + FormatValue(options.min_speed));
  }
  RequirePositive(prefix + ".merge_tolerance", options.merge_tolerance);
}

Strategy3PathGenerator::Strategy3PathGenerator(double dx, double dy,
                                               const Strategy3Options& options,
                                               const std::string& prefix)
    : dx_(dx), dy_(dy), options_(options) {
  ValidateStrategy3(dx, dy, options, prefix);
}

void Strategy3PathGenerator::Reset() noexcept {
  begin_ = 0;
  count_ = 0;
  history_length_ = 0.0;
  has_broadcast_ = false;
  last_ = LeaderBroadcast<double>{0.0, 0.0, 0.0};
  last_time_ = 0.0;
  last_kappa_ = 0.0;
  chi_unwrapped_ = 0.0;
  fresh_chi_ = 0.0;
  fresh_kappa_ = 0.0;
  held_length_ = 0.0;
  ignored_broadcasts_ = 0;
  dropped_pieces_ = 0;
}

void Strategy3PathGenerator::AddBroadcast(double t, const LeaderBroadcast<double>& b) noexcept {
  if (!std::isfinite(t) || !std::isfinite(b.V_L) || !std::isfinite(b.chi_L) ||
      !std::isfinite(b.w_L) || !(std::abs(b.V_L) <= options_.max_speed) || (has_broadcast_ && !(t > last_time_))) {
    ++ignored_broadcasts_;
    return;
  }
  const double kappa = CalcLeaderCurvature(b.V_L, b.w_L, options_);
  if (!has_broadcast_) {
    has_broadcast_ = true;
    last_ = b;
    last_time_ = t;
    last_kappa_ = kappa;
    chi_unwrapped_ = b.chi_L;
    fresh_chi_ = b.chi_L;
    fresh_kappa_ = kappa;
    held_length_ = 0.0;
    return;
  }
  // Arc length travelled since the previous broadcast (trapezoid in the speed).
  const double length = 0.5 * (last_.V_L + b.V_L) * (t - last_time_);
  if (!std::isfinite(length)) {
    ++ignored_broadcasts_;
    return;
  }
  // A broadcast equal to the previous one is a held message (no new acoustic packet): its
  // course is stale, so the course is dead-reckoned with the curvature. Otherwise the course
  // is the broadcast's, unwrapped next to the previous one.
  const bool held = b.V_L == last_.V_L && b.chi_L == last_.chi_L && b.w_L == last_.w_L;
  double chi;
  if (held) {
    chi = chi_unwrapped_ + kappa * length;
    if (length > 0.0) {
      RecordInterval(length, chi_unwrapped_, last_kappa_, chi, kappa);
    } else if (length < 0.0) {
      Retrace(-length);
    }
    held_length_ += length;
  } else {
    chi = chi_unwrapped_ + math::WrapToPi(b.chi_L - chi_unwrapped_);
    // A fresh broadcast after held ones: replace the dead-reckoned stretch by one interval from
    // the previous fresh broadcast, split where the curvature changed. (Held intervals share
    // the sign of the held speed; backing ones were already retraced and are not refitted.)
    const bool refit = held_length_ > 0.0;
    const double total = refit ? held_length_ + length : length;
    const double chi_from = refit ? fresh_chi_ : chi_unwrapped_;
    const double kappa_from = refit ? fresh_kappa_ : last_kappa_;
    if (refit) Retrace(held_length_);
    if (total > 0.0) {
      RecordInterval(total, chi_from, kappa_from, chi, kappa);
    } else if (total < 0.0) {
      Retrace(-total);
    }
    fresh_chi_ = chi;
    fresh_kappa_ = kappa;
    held_length_ = 0.0;
  }
  last_ = b;
  last_time_ = t;
  last_kappa_ = kappa;
  chi_unwrapped_ = chi;
}

void Strategy3PathGenerator::RecordInterval(double length, double chi_prev, double kappa_prev,
                                            double chi, double kappa) noexcept {
  // The pieces start at chi_prev and follow the curvatures; a turn they cannot explain (a
  // course jump, a clamped curvature) is left as a corner at the newest end, at the leader.
  double a = 0.0;
  if (std::abs(kappa_prev - kappa) > options_.merge_tolerance) {
    // One curvature change inside the interval (a segment change): kappa_prev over a, then
    // kappa over length - a, turning by chi - chi_prev in total.
    a = std::clamp((chi - chi_prev - kappa * length) / (kappa_prev - kappa), 0.0, length);
  }
  const double chi_split = chi_prev + kappa_prev * a;
  PushPiece(Piece{a, kappa_prev, chi_prev, chi_split});
  const double b = length - a;
  const double chi_end = chi_split + kappa * b;
  // Without a corner, end exactly on the broadcast course (the difference is rounding).
  const bool corner = std::abs(chi_end - chi) > options_.merge_tolerance;
  PushPiece(Piece{b, kappa, chi_split, corner ? chi_end : chi});
  UpdateHistoryLength();
}

void Strategy3PathGenerator::PushPiece(const Piece& piece) noexcept {
  if (!(piece.length > 0.0)) return;
  if (count_ > 0) {
    Piece& newest = pieces_[Index(count_ - 1)];
    if (std::abs(newest.kappa - piece.kappa) <= options_.merge_tolerance &&
        std::abs(newest.chi_end - piece.chi_start) <= options_.merge_tolerance) {
      // Keep both end courses exact; the curvature becomes the mean turn rate per metre.
      newest.length += piece.length;
      newest.chi_end = piece.chi_end;
      newest.kappa = (newest.chi_end - newest.chi_start) / newest.length;
      return;
    }
  }
  if (count_ == kCapacity) {
    begin_ = Index(1);
    --count_;
    ++dropped_pieces_;
  }
  pieces_[Index(count_)] = piece;
  ++count_;
}

void Strategy3PathGenerator::Retrace(double length) noexcept {
  while (length > 0.0 && count_ > 0) {
    Piece& newest = pieces_[Index(count_ - 1)];
    if (newest.length <= length) {
      length -= newest.length;
      --count_;
    } else {
      newest.length -= length;
      newest.chi_end -= newest.kappa * length;
      length = 0.0;
    }
  }
  UpdateHistoryLength();
}

void Strategy3PathGenerator::UpdateHistoryLength() noexcept {
  double sum = 0.0;
  for (std::size_t i = 0; i < count_; ++i) sum += pieces_[Index(i)].length;
  history_length_ = sum;
}

FormationTarget<double> Strategy3PathGenerator::CalcTarget(const Vector2<double>& usbl_B,
                                                           double psi) const noexcept {
  if (!options_.avoid_discontinuities) {
    return CalcStrategy3Target(last_, usbl_B, psi, dx_, dy_, options_);
  }
  // Walk back from the leader over arc length dx (5.7), newest piece first.
  Vector2<double> chord_I(0.0, 0.0);
  double remaining = dx_;
  double chi_1 = chi_unwrapped_;
  double kappa_1 = 0.0;
  bool inside = false;
  for (std::size_t i = 0; i < count_ && !inside; ++i) {
    const Piece& p = piece(i);
    if (remaining <= p.length) {
      chord_I += CalcArcChord(remaining, p.chi_end, p.kappa * remaining);
      chi_1 = p.chi_end - p.kappa * remaining;
      kappa_1 = p.kappa;
      inside = true;
    } else {
      chord_I += CalcArcChord(p.length, p.chi_end, p.chi_end - p.chi_start);
      remaining -= p.length;
      chi_1 = p.chi_start;
    }
  }
  if (!inside) {
    // Start-up (or truncated) history: a straight line with the oldest recorded course.
    chord_I += Vector2<double>(std::cos(chi_1), std::sin(chi_1)) * remaining;
  }
  const double c1 = std::cos(chi_1);
  const double s1 = std::sin(chi_1);
  FormationTarget<double> out;
  out.offset_I = Vector2<double>(-s1, c1) * dy_ - chord_I;
  out.e = -usbl_B - Rotation(psi).transpose() * out.offset_I;
  out.pd_dot_I = Vector2<double>(c1, s1) * (last_.V_L * (1.0 - kappa_1 * dy_));
  // Back on the branch of the latest broadcast's course.
  const double turns = std::round((last_.chi_L - chi_unwrapped_) / (2.0 * math::kPi));
  out.chi_target = chi_1 + 2.0 * math::kPi * turns;
  return out;
}

template double Sinc<double>(const double&);
template AutoDiffXd Sinc<AutoDiffXd>(const AutoDiffXd&);
template Vector2<double> CalcArcChord<double>(const double&, const double&, const double&);
template Vector2<AutoDiffXd> CalcArcChord<AutoDiffXd>(const AutoDiffXd&, const AutoDiffXd&,
                                                      const AutoDiffXd&);
template double CalcLeaderCurvature<double>(const double&, const double&,
                                            const Strategy3Options&);
template AutoDiffXd CalcLeaderCurvature<AutoDiffXd>(const AutoDiffXd&, const AutoDiffXd&,
                                                    const Strategy3Options&);
template FormationTarget<double> CalcStrategy1Target<double>(const LeaderBroadcast<double>&,
                                                             const Vector2<double>&,
                                                             const double&, const double&,
                                                             const double&, const double&);
template FormationTarget<AutoDiffXd> CalcStrategy1Target<AutoDiffXd>(
    const LeaderBroadcast<AutoDiffXd>&, const Vector2<AutoDiffXd>&, const AutoDiffXd&,
    const AutoDiffXd&, const AutoDiffXd&, const AutoDiffXd&);
template FormationTarget<double> CalcStrategy2Target<double>(const LeaderBroadcast<double>&,
                                                             const Vector2<double>&,
                                                             const double&, const double&,
                                                             const double&);
template FormationTarget<AutoDiffXd> CalcStrategy2Target<AutoDiffXd>(
    const LeaderBroadcast<AutoDiffXd>&, const Vector2<AutoDiffXd>&, const AutoDiffXd&,
    const AutoDiffXd&, const AutoDiffXd&);
template FormationTarget<double> CalcStrategy3Target<double>(const LeaderBroadcast<double>&,
                                                             const Vector2<double>&,
                                                             const double&, const double&,
                                                             const double&,
                                                             const Strategy3Options&);
template FormationTarget<AutoDiffXd> CalcStrategy3Target<AutoDiffXd>(
    const LeaderBroadcast<AutoDiffXd>&, const Vector2<AutoDiffXd>&, const AutoDiffXd&,
    const AutoDiffXd&, const AutoDiffXd&, const Strategy3Options&);

}  // namespace shoal
