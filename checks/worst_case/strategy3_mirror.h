#pragma once
// Internal to checks/worst_case: Strategy3PathGenerator (core/guidance/formation_path.h, Sec.
// 5.1.2) on a scalar T, operation for operation, so that forward-mode AutoDiff carries exact
// derivatives of the recorded path (and of the target) with respect to the leader's broadcasts.
// Every branch is decided on values, as the double generator decides it; for T = double it
// gives the generator's results (tests/checks/worst_case_follower_test.cpp checks both).
// Only what a follower in the worst-case search uses: fresh or held broadcasts, forward motion,
// avoid_discontinuities = true or false.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

#include "core/guidance/formation_path.h"
#include "core/math/scalar.h"

namespace shoal::checks::internal {

template <typename T>
class Strategy3Mirror {
 public:
  static constexpr std::size_t kCapacity = Strategy3PathGenerator::kCapacity;
  struct Piece {
    T length;
    T kappa;
    T chi_start;
    T chi_end;
  };

  Strategy3Mirror(double dx, double dy, const Strategy3Options& options) : dx_(dx), dy_(dy), options_(options) {}

  /// The same state on another scalar (values only: derivatives start at zero).
  template <typename U>
  static Strategy3Mirror From(const Strategy3Mirror<U>& o) {
    Strategy3Mirror out(o.dx_, o.dy_, o.options_);
    for (std::size_t i = 0; i < kCapacity; ++i) {
      const auto& p = o.pieces_[i];
      out.pieces_[i] = Piece{T(V(p.length)), T(V(p.kappa)), T(V(p.chi_start)), T(V(p.chi_end))};
    }
    out.begin_ = o.begin_;
    out.count_ = o.count_;
    out.history_length_ = T(V(o.history_length_));
    out.has_broadcast_ = o.has_broadcast_;
    out.last_ = LeaderBroadcast<T>{T(V(o.last_.V_L)), T(V(o.last_.chi_L)), T(V(o.last_.w_L))};
    out.last_time_ = o.last_time_;
    out.last_kappa_ = T(V(o.last_kappa_));
    out.chi_unwrapped_ = T(V(o.chi_unwrapped_));
    out.fresh_chi_ = T(V(o.fresh_chi_));
    out.fresh_kappa_ = T(V(o.fresh_kappa_));
    out.held_length_ = T(V(o.held_length_));
    return out;
  }

  void AddBroadcast(double t, const LeaderBroadcast<T>& b) {
    using std::abs;
    if (!std::isfinite(t) || !std::isfinite(V(b.V_L)) || !std::isfinite(V(b.chi_L)) || !std::isfinite(V(b.w_L)) ||
        !(std::abs(V(b.V_L)) <= options_.max_speed) || (has_broadcast_ && !(t > last_time_))) {
      return;
    }
    const T kappa = CalcLeaderCurvature(b.V_L, b.w_L, options_);
    if (!has_broadcast_) {
      has_broadcast_ = true;
      last_ = b;
      last_time_ = t;
      last_kappa_ = kappa;
      chi_unwrapped_ = b.chi_L;
      fresh_chi_ = b.chi_L;
      fresh_kappa_ = kappa;
      held_length_ = T(0.0);
      return;
    }
    const T length = T(0.5) * (last_.V_L + b.V_L) * T(t - last_time_);
    if (!std::isfinite(V(length))) return;
    const bool held = V(b.V_L) == V(last_.V_L) && V(b.chi_L) == V(last_.chi_L) && V(b.w_L) == V(last_.w_L);
    T chi;
    if (held) {
      chi = chi_unwrapped_ + kappa * length;
      if (V(length) > 0.0) {
        RecordInterval(length, chi_unwrapped_, last_kappa_, chi, kappa);
      } else if (V(length) < 0.0) {
        Retrace(T(-length));
      }
      held_length_ += length;
    } else {
      chi = chi_unwrapped_ + math::WrapToPi(T(b.chi_L - chi_unwrapped_));
      const bool refit = V(held_length_) > 0.0;
      const T total = refit ? T(held_length_ + length) : length;
      const T chi_from = refit ? fresh_chi_ : chi_unwrapped_;
      const T kappa_from = refit ? fresh_kappa_ : last_kappa_;
      if (refit) Retrace(held_length_);
      if (V(total) > 0.0) {
        RecordInterval(total, chi_from, kappa_from, chi, kappa);
      } else if (V(total) < 0.0) {
        Retrace(T(-total));
      }
      fresh_chi_ = chi;
      fresh_kappa_ = kappa;
      held_length_ = T(0.0);
    }
    last_ = b;
    last_time_ = t;
    last_kappa_ = kappa;
    chi_unwrapped_ = chi;
  }

  FormationTarget<T> CalcTarget(const Vector2<T>& usbl_B, const T& psi) const {
    using std::cos;
    using std::sin;
    if (!options_.avoid_discontinuities) {
      return CalcStrategy3Target(last_, usbl_B, psi, T(dx_), T(dy_), options_);
    }
    Vector2<T> chord_I(T(0.0), T(0.0));
    T remaining = T(dx_);
    T chi_1 = chi_unwrapped_;
    T kappa_1 = T(0.0);
    bool inside = false;
    for (std::size_t i = 0; i < count_ && !inside; ++i) {
      const Piece& p = piece(i);
      if (V(remaining) <= V(p.length)) {
        chord_I += CalcArcChord(remaining, p.chi_end, T(p.kappa * remaining));
        chi_1 = p.chi_end - p.kappa * remaining;
        kappa_1 = p.kappa;
        inside = true;
      } else {
        chord_I += CalcArcChord(p.length, p.chi_end, T(p.chi_end - p.chi_start));
        remaining -= p.length;
        chi_1 = p.chi_start;
      }
    }
    if (!inside) chord_I += Vector2<T>(cos(chi_1), sin(chi_1)) * remaining;
    const T c1 = cos(chi_1);
    const T s1 = sin(chi_1);
    FormationTarget<T> out;
    const T minus_s1 = -s1;
    out.offset_I = Vector2<T>(minus_s1, c1) * T(dy_) - chord_I;
    out.e = -usbl_B - Rotation(psi).transpose() * out.offset_I;
    const T scale = T(1.0) - kappa_1 * T(dy_);
    out.pd_dot_I = Vector2<T>(c1, s1) * T(last_.V_L * scale);
    const double turns = std::round((V(last_.chi_L) - V(chi_unwrapped_)) / (2.0 * math::kPi));
    out.chi_target = chi_1 + T(2.0 * math::kPi * turns);
    return out;
  }

  std::size_t piece_count() const { return count_; }
  const Piece& piece(std::size_t i) const { return pieces_[Index(count_ - 1 - i)]; }

 private:
  template <typename U>
  friend class Strategy3Mirror;

  static double V(double x) { return x; }
  template <typename D>
  static double V(const Eigen::AutoDiffScalar<D>& x) {
    return x.value();
  }

  std::size_t Index(std::size_t i) const { return (begin_ + i) % kCapacity; }

  void RecordInterval(const T& length, const T& chi_prev, const T& kappa_prev, const T& chi, const T& kappa) {
    using std::abs;
    T a = T(0.0);
    if (std::abs(V(kappa_prev) - V(kappa)) > options_.merge_tolerance) {
      const T ratio = (chi - chi_prev - kappa * length) / (kappa_prev - kappa);
      // std::clamp(ratio, 0, length) on values.
      a = V(ratio) < 0.0 ? T(0.0) : (V(length) < V(ratio) ? length : ratio);
    }
    const T chi_split = chi_prev + kappa_prev * a;
    PushPiece(Piece{a, kappa_prev, chi_prev, chi_split});
    const T b = length - a;
    const T chi_end = chi_split + kappa * b;
    const bool corner = std::abs(V(chi_end) - V(chi)) > options_.merge_tolerance;
    PushPiece(Piece{b, kappa, chi_split, corner ? chi_end : chi});
    UpdateHistoryLength();
  }

  void PushPiece(const Piece& piece) {
    if (!(V(piece.length) > 0.0)) return;
    if (count_ > 0) {
      Piece& newest = pieces_[Index(count_ - 1)];
      if (std::abs(V(newest.kappa) - V(piece.kappa)) <= options_.merge_tolerance &&
          std::abs(V(newest.chi_end) - V(piece.chi_start)) <= options_.merge_tolerance) {
        newest.length += piece.length;
        newest.chi_end = piece.chi_end;
        newest.kappa = (newest.chi_end - newest.chi_start) / newest.length;
        return;
      }
    }
    if (count_ == kCapacity) {
      begin_ = Index(1);
      --count_;
    }
    pieces_[Index(count_)] = piece;
    ++count_;
  }

  void Retrace(T length) {
    while (V(length) > 0.0 && count_ > 0) {
      Piece& newest = pieces_[Index(count_ - 1)];
      if (V(newest.length) <= V(length)) {
        length -= newest.length;
        --count_;
      } else {
        newest.length -= length;
        newest.chi_end -= newest.kappa * length;
        length = T(0.0);
      }
    }
    UpdateHistoryLength();
  }

  void UpdateHistoryLength() {
    T sum = T(0.0);
    for (std::size_t i = 0; i < count_; ++i) sum += pieces_[Index(i)].length;
    history_length_ = sum;
  }

  double dx_;
  double dy_;
  Strategy3Options options_;
  std::array<Piece, kCapacity> pieces_{};
  std::size_t begin_{0};
  std::size_t count_{0};
  T history_length_{0.0};
  bool has_broadcast_{false};
  LeaderBroadcast<T> last_{T(0.0), T(0.0), T(0.0)};
  double last_time_{0.0};
  T last_kappa_{0.0};
  T chi_unwrapped_{0.0};
  T fresh_chi_{0.0};
  T fresh_kappa_{0.0};
  T held_length_{0.0};
};

}  // namespace shoal::checks::internal
