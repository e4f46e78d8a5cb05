#pragma once
/// @file
/// Formation strategies 1-3 of Sec. 5.1.1 and the path generator of Sec. 5.1.2, which turns the
/// leader's broadcast (V_L, chi_L, w_L = chi_L_dot) and a USBL fix into the target error e and
/// velocity pd_dot that the tracking controller of Ch. 4 needs: (5.4), (5.7), (5.11), (5.14).
///
/// Conventions (EQUATIONS.md Sec. 1): {I} is NED, courses and headings are clockwise from North,
/// R(chi) [0, dy] points dy metres to the right of direction chi. The USBL measures the leader
/// in the follower's body frame, usbl_B = R(psi)^T (pL - p). Every strategy returns the same
/// FormationTarget; e = R(psi)^T (p - pd) = -usbl_B - R(psi)^T offset_I with offset_I = pd - pL.
///
/// Stopped or reversing leaders (**[beyond]**, the thesis divides by V_L): the path curvature
/// w_L / V_L is computed as kappa = clamp(w_L / max(V_L, min_speed), -max_curvature,
/// max_curvature) (CalcLeaderCurvature), so no output is ever NaN or infinite for finite input.
/// See docs/formation-strategies.md for the full behaviour and its tests.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <string>
#include <type_traits>

#include "core/math/scalar.h"

namespace shoal {

/// What the leader broadcasts (Sec. 5.1.2): three numbers, whatever the number of followers.
template <typename T>
struct LeaderBroadcast {
  T V_L;    ///< speed (m/s); negative means the leader backs along -chi_L
  T chi_L;  ///< course (rad, clockwise from North); need not be wrapped
  T w_L;    ///< course rate chi_L_dot (rad/s), > 0 turning right
};

/// A formation strategy's output: the target relative to the leader, the tracking error of
/// (4.1) and the feedforward velocity, for the controller of Ch. 4.
template <typename T>
struct FormationTarget {
  Vector2<T> offset_I;  ///< pd - pL in {I} (m), (5.7) without pL
  Vector2<T> e;         ///< e = R(psi)^T (p - pd) in {B} (m), (5.11)
  Vector2<T> pd_dot_I;  ///< target velocity in {I} (m/s), (5.14)
  T chi_target;         ///< course of the target chi_1 (rad), (5.4); not wrapped
};

/// Options of strategy 3 and its path generator.
struct Strategy3Options {
  /// Floor on V_L when converting the course rate into curvature, kappa = w_L / max(V_L,
  /// min_speed) (m/s), > 0. Below it the leader's path is taken to turn no tighter than
  /// w_L / min_speed; negative speeds use the floor too.
  double min_speed{0.05};
  /// Bound on |kappa| (1/m), > 0. A leader turning faster (w_L != 0 at V_L ~ 0, a course
  /// reversal) is recorded with this curvature and, in the generator, a corner.
  double max_curvature{1.0};
  /// Bound on |V_L| (m/s), > min_speed. A broadcast claiming a faster leader is implausible and
  /// ignored (counted), so that |pd_dot| <= max_speed (1 + max_curvature |dy|) stays finite.
  double max_speed{100.0};
  /// true: Strategy3PathGenerator::CalcTarget integrates along the recorded path (continuous
  /// across segment changes); false: it returns the raw CalcStrategy3Target (jumps, Fig. 7.6).
  bool avoid_discontinuities{true};
  /// Consecutive recorded pieces whose curvatures differ by at most this (1/m) and whose
  /// courses at the join differ by at most this (rad) are merged into one piece, > 0.
  double merge_tolerance{1e-6};
};

/// Checks the formation parameters of strategy 3 (dx, dy of Sec. 5.1.1, Fig. 5.1) and the
/// options of its generator (Sec. 5.1.2).
/// @throws ParameterError ("<prefix>.<field> = <value>: <rule>") unless dx is finite and > 0,
/// dy is finite, and options.min_speed, options.max_curvature and options.merge_tolerance are
/// finite and > 0.
void ValidateStrategy3(double dx, double dy, const Strategy3Options& options,
                       const std::string& prefix = "formation");

/// sinc(x) = sin(x) / x, and 1 at x = 0. Below |x| = 0.1 a Taylor series through x^10
/// (truncation error < 2e-22), so it is smooth at 0 and AutoDiff derivatives are exact there.
/// Used by the closed form of the integral of (5.2)/(5.7)/(5.11) (CalcArcChord).
template <typename T>
T Sinc(const T& x) {
  using std::sin;
  const double value = math::ToDouble(x);
  if (value * value < 1e-2) {
    const T x2 = x * x;
    return T(1.0) +
           x2 * (T(-1.0 / 6.0) + x2 * (T(1.0 / 120.0) +
                                       x2 * (T(-1.0 / 5040.0) + x2 * (T(1.0 / 362880.0) +
                                                                      x2 * T(-1.0 / 39916800.0)))));
  }
  return sin(x) / x;
}

/// Closed form of the integral of (5.2), (5.7) and (5.11): with T = dx / V_L and theta = w_L T,
///   Int_0^T R(chi_L - w_L t) [V_L, 0] dt = dx sinc(theta/2) [cos(chi_L - theta/2),
///                                                            sin(chi_L - theta/2)].
/// It is the chord from the point dx back along a constant-curvature path (curvature theta/dx)
/// to the leader: its length is dx sinc(theta/2) and its direction the mean of the course at
/// the leader (chi_L) and at the target (chi_L - theta). Smooth in theta, also at 0.
/// @param dx arc length (m); @param chi_L course at the leader (rad); @param theta the turn
/// w_L dx / V_L between target and leader (rad).
template <typename T>
Vector2<T> CalcArcChord(const T& dx, const T& chi_L, const T& theta) {
  using std::cos;
  using std::sin;
  const T half = theta * T(0.5);
  const T sinc_half = Sinc(half);
  const T length = dx * sinc_half;
  const T direction = chi_L - half;
  const T c = cos(direction);
  const T s = sin(direction);
  return Vector2<T>(length * c, length * s);
}

/// Curvature of the leader's path from its broadcast, the w_L / V_L of (5.4) made total:
/// kappa = clamp(w_L / max(V_L, min_speed), -max_curvature, max_curvature) (1/m).
/// Equals w_L / V_L whenever V_L >= min_speed and |w_L / V_L| <= max_curvature.
/// @pre options pass ValidateStrategy3.
template <typename T>
T CalcLeaderCurvature(const T& V_L, const T& w_L, const Strategy3Options& options) {
  const T speed = math::Max(V_L, T(options.min_speed));
  const T kappa = w_L / speed;
  return math::Saturate(kappa, T(-options.max_curvature), T(options.max_curvature));
}

/// Strategy 1 of Sec. 5.1.1 (after [44] of the thesis): the leader's position is constant in
/// the follower's body frame {B}, at delta = [dx, -dy] (the leader dx ahead and dy to the left,
/// i.e. the follower dx behind and dy to the right of the leader along its own heading).
///   pd = pL - R(psi) delta = pL + R(psi) [-dx, dy],   e = -usbl_B + delta,
///   pd_dot = R(chi_L) [V_L, 0] + R(psi) S(r) [-dx, dy]   (depends on the follower's own r).
/// chi_target is psi (the frame the target is fixed in).
/// @param usbl_B leader position in {B}, R(psi)^T (pL - p) (m); @param psi, r the follower's
/// heading (rad) and yaw rate (rad/s); @param dx, dy formation parameters (m).
template <typename T>
FormationTarget<T> CalcStrategy1Target(const LeaderBroadcast<T>& broadcast,
                                       const Vector2<T>& usbl_B, const T& psi, const T& r,
                                       const T& dx, const T& dy) {
  using std::cos;
  using std::sin;
  const T minus_dx = -dx;
  const Vector2<T> d_B(minus_dx, dy);
  const Matrix2<T> R_psi = Rotation(psi);
  FormationTarget<T> out;
  out.offset_I = R_psi * d_B;
  out.e = -usbl_B - d_B;
  const Vector2<T> pL_dot_I =
      Vector2<T>(cos(broadcast.chi_L), sin(broadcast.chi_L)) * broadcast.V_L;
  const Vector2<T> rotating_B = Skew(r) * d_B;
  out.pd_dot_I = pL_dot_I + R_psi * rotating_B;
  out.chi_target = psi;
  return out;
}

/// Strategy 2 of Sec. 5.1.1: a rigid frame at the leader aligned with its course, the target
/// dx behind and dy to the right in it:
///   pd = pL + R(chi_L) [-dx, dy],   pd_dot = R(chi_L) [V_L, 0] + R(chi_L) S(w_L) [-dx, dy]
///      = R(chi_L) [V_L - w_L dy, -w_L dx].
/// On an arc the target runs on a concentric arc, faster by the w_L dx term; at a line/arc
/// change pd_dot jumps (the two drawbacks the thesis names). chi_target is chi_L.
/// @param usbl_B R(psi)^T (pL - p) (m); @param psi follower heading (rad); @param dx, dy (m).
template <typename T>
FormationTarget<T> CalcStrategy2Target(const LeaderBroadcast<T>& broadcast,
                                       const Vector2<T>& usbl_B, const T& psi, const T& dx,
                                       const T& dy) {
  const T minus_dx = -dx;
  const Vector2<T> d_L(minus_dx, dy);
  const Matrix2<T> R_chi = Rotation(broadcast.chi_L);
  FormationTarget<T> out;
  out.offset_I = R_chi * d_L;
  out.e = -usbl_B - Rotation(psi).transpose() * out.offset_I;
  const Vector2<T> rotating = Skew(broadcast.w_L) * d_L;
  const Vector2<T> in_frame = Vector2<T>(broadcast.V_L, T(0.0)) + rotating;
  out.pd_dot_I = R_chi * in_frame;
  out.chi_target = broadcast.chi_L;
  return out;
}

/// Strategy 3, raw path generator of Sec. 5.1.2 with the present broadcast only (constant
/// curvature assumed back to the target, so it jumps at segment changes, Fig. 7.6):
///   kappa = CalcLeaderCurvature(V_L, w_L)   (w_L / V_L),   theta = kappa dx   (w_L T),
///   chi_1 = chi_L - theta                                                        (5.4)
///   offset_I = pd - pL = -CalcArcChord(dx, chi_L, theta) + R(chi_1) [0, dy]      (5.7)
///   e = -usbl_B - R(psi)^T offset_I   (= (5.11), usbl_B = R(psi)^T (pL - p))     (5.11)
///   pd_dot = R(chi_1) [V_L (1 - kappa dy), 0]   (= R(chi_1) [V_L - w_L dy, 0])    (5.14)
/// With kappa = w_L / V_L these are exactly (5.4), (5.7), (5.11), (5.14). For a stopped leader
/// (V_L = 0) pd_dot = 0 and theta = kappa dx stays bounded by max_curvature dx.
/// @param usbl_B R(psi)^T (pL - p) (m); @param psi follower heading (rad); @param dx > 0 and
/// dy formation parameters (m). @pre ValidateStrategy3(dx, dy, options) passes.
template <typename T>
FormationTarget<T> CalcStrategy3Target(const LeaderBroadcast<T>& broadcast,
                                       const Vector2<T>& usbl_B, const T& psi, const T& dx,
                                       const T& dy, const Strategy3Options& options) {
  using std::cos;
  using std::sin;
  const T kappa = CalcLeaderCurvature(broadcast.V_L, broadcast.w_L, options);
  const T theta = kappa * dx;
  const T chi_1 = broadcast.chi_L - theta;
  const Vector2<T> chord_I = CalcArcChord(dx, broadcast.chi_L, theta);
  const T c1 = cos(chi_1);
  const T s1 = sin(chi_1);
  const Vector2<T> tangent_I(c1, s1);
  const Vector2<T> right_I(-s1, c1);
  FormationTarget<T> out;
  out.offset_I = right_I * dy - chord_I;
  out.e = -usbl_B - Rotation(psi).transpose() * out.offset_I;
  const T kappa_dy = kappa * dy;
  const T scale = T(1.0) - kappa_dy;
  const T speed = broadcast.V_L * scale;
  out.pd_dot_I = tangent_I * speed;
  out.chi_target = chi_1;
  return out;
}

/// Strategy 3 path generator that avoids the discontinuities at segment changes (Sec. 5.1.2,
/// "Avoiding path discontinuities"), by recording the leader's path instead of detecting jumps.
///
/// Each broadcast interval [t_prev, t] is recorded as at most two constant-curvature pieces:
/// length L = (V_prev + V) (t - t_prev) / 2 (trapezoid: exact for constant or linearly varying
/// speed), the first with the previous curvature kappa_prev, the second with the new kappa, split
/// so that the course turns from chi_prev to chi (a = (dchi - kappa L) / (kappa_prev - kappa),
/// clamped to [0, L]). This is exact when the leader's path has at most one curvature change per
/// interval. Courses are unwrapped internally; what the curvatures cannot explain (a course jump,
/// a turn tighter than max_curvature, w_L != 0 while stopped) is kept as a corner at the newest
/// end, at the leader; the target jumps by 2 dy sin(corner / 2) when it passes it. Pieces are
/// merged (Strategy3Options::merge_tolerance), so a straight line or an arc is one piece.
/// A broadcast identical to the previous one (a message held between acoustic updates) carries
/// a stale course: the course is then dead-reckoned, chi += kappa L. When the next different
/// (fresh) broadcast arrives, the dead-reckoned stretch is retraced and recorded again as one
/// interval from the previous fresh broadcast, split as above; so the recorded path is exact
/// again once an update arrives (one curvature change per update interval at most).
///
/// CalcTarget walks back from the leader over arc length dx, piece by piece in closed form
/// (CalcArcChord), so the target is the point exactly dx back along the recorded path and dy to
/// its right, continuous across segment changes, and dx may be longer than a segment.
///
/// Defined behaviour: before the first broadcast the leader is taken as {0, 0, 0}. When the
/// recorded path is shorter than dx (start-up) it is extended backwards as a straight line with
/// the oldest piece's start course (kappa_1 = 0 there). A broadcast with a non-finite field, a
/// time not after the previous one or an overflowing L is ignored and counted. A negative L (the
/// leader backs up, V_L < 0) removes L metres from the newest end of the history: the leader
/// retraces its path. L = 0 (stopped) records nothing, so a leader turning on the spot leaves the
/// target where it is. The history holds kCapacity pieces; when full the oldest is dropped and
/// counted, and history_truncated() reports when that has made the recorded path shorter than dx.
///
/// The last broadcast is taken to describe the leader at the instant of the USBL fix; a caller
/// with older broadcasts predicts them first (the KF of (6.20)-(6.21)).
///
/// Scalars: the generator is templated on the scalar T of its broadcasts and outputs, so that the
/// worst-case search (checks/worst_case/follower_problem.cc) carries forward-mode AutoDiff
/// derivatives of the recorded path and the target with respect to the broadcasts through this
/// very code. Every discrete choice (held or fresh, which piece, merge, clamp, corner) is made on
/// values (math::ToDouble), so for AutoDiff the derivatives are those of the branch taken, and
/// the generator is not instantiated with the interval scalar (its branches would not be
/// enclosures). Strategy3PathGenerator is the double instantiation. For T = double (and any
/// fixed-size AutoDiff) AddBroadcast and CalcTarget never allocate; for double they never throw.
template <typename T>
class BasicStrategy3PathGenerator {
 public:
  /// Pieces in the ring buffer.
  static constexpr std::size_t kCapacity = 64;

  /// One constant-curvature piece of the leader's recorded path. Courses are unwrapped.
  struct Piece {
    T length;     ///< arc length (m), > 0
    T kappa;      ///< curvature (1/m), > 0 turning right
    T chi_start;  ///< course at the older end (rad)
    T chi_end;    ///< course at the newer end (rad)
  };

  /// dx, dy: the formation parameters of strategy 3 (Sec. 5.1.1), along and right of the path (m).
  /// @throws ParameterError if ValidateStrategy3(dx, dy, options, prefix) fails.
  BasicStrategy3PathGenerator(double dx, double dy, const Strategy3Options& options = {},
                              const std::string& prefix = "formation")
      : dx_(dx), dy_(dy), options_(options) {
    ValidateStrategy3(dx, dy, options, prefix);
  }

  /// The same state on another scalar, values only (AutoDiff derivatives start at zero).
  template <typename U>
  static BasicStrategy3PathGenerator CastFrom(const BasicStrategy3PathGenerator<U>& other);

  /// Records the leader's broadcast (V_L, chi_L, w_L) of Sec. 5.1.2 at time t (s) as pieces of
  /// its path (see the class comment). Non-finite or out-of-order broadcasts are ignored and
  /// counted (ignored_broadcasts()). Never allocates; never throws for double.
  void AddBroadcast(double t, const LeaderBroadcast<T>& broadcast) noexcept(kNoexcept);

  /// Target of strategy 3: offset_I, e (5.11), pd_dot (5.14), chi_target (5.4) along the
  /// recorded path. pd_dot = R(chi_1) [V_L (1 - kappa_1 dy), 0], V_L the latest speed, kappa_1 the
  /// recorded curvature at the target (0 on the start-up extension); this is (5.14) when the
  /// curvature is constant. chi_target is on the branch of the latest broadcast's chi_L. With
  /// options.avoid_discontinuities = false, returns CalcStrategy3Target on the latest broadcast.
  /// @param usbl_B leader position in {B}, R(psi)^T (pL - p) (m); @param psi heading (rad).
  FormationTarget<T> CalcTarget(const Vector2<T>& usbl_B, const T& psi) const noexcept(kNoexcept);

  /// Forgets all broadcasts and counters.
  void Reset() noexcept(kNoexcept);

  double dx() const { return dx_; }
  double dy() const { return dy_; }
  const Strategy3Options& options() const { return options_; }
  bool has_broadcast() const { return has_broadcast_; }
  /// The latest accepted broadcast ({0, 0, 0} before the first) and its time.
  const LeaderBroadcast<T>& last_broadcast() const { return last_; }
  double last_time() const { return last_time_; }
  /// Number of recorded pieces, <= kCapacity.
  std::size_t piece_count() const { return count_; }
  /// Piece i, counted from the newest (i = 0, ending at the leader). @pre i < piece_count().
  const Piece& piece(std::size_t i) const { return pieces_[Index(count_ - 1 - i)]; }
  /// Total arc length of the recorded pieces (m).
  const T& history_length() const { return history_length_; }
  long ignored_broadcasts() const { return ignored_broadcasts_; }
  long dropped_pieces() const { return dropped_pieces_; }
  /// True when pieces have been dropped (full buffer) and the rest is shorter than dx, so
  /// the target lies on the straight extension although the leader's path there was recorded.
  bool history_truncated() const {
    return dropped_pieces_ > 0 && math::ToDouble(history_length_) < dx_;
  }

 private:
  template <typename U>
  friend class BasicStrategy3PathGenerator;

  static constexpr bool kNoexcept = std::is_same_v<T, double>;

  std::size_t Index(std::size_t i) const { return (begin_ + i) % kCapacity; }
  void RecordInterval(const T& length, const T& chi_prev, const T& kappa_prev, const T& chi,
                      const T& kappa) noexcept(kNoexcept);
  void PushPiece(const Piece& piece) noexcept(kNoexcept);
  void Retrace(T length) noexcept(kNoexcept);
  void UpdateHistoryLength() noexcept(kNoexcept);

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
  T chi_unwrapped_{0.0};  // latest course on the internal (unwrapped) branch
  T fresh_chi_{0.0};      // course and curvature at the latest non-held broadcast
  T fresh_kappa_{0.0};
  T held_length_{0.0};  // arc length dead-reckoned since then (m)
  long ignored_broadcasts_{0};
  long dropped_pieces_{0};
};

/// The path generator of Sec. 5.1.2 in double: what the simulator and the vehicle loop run.
using Strategy3PathGenerator = BasicStrategy3PathGenerator<double>;

template <typename T>
template <typename U>
BasicStrategy3PathGenerator<T> BasicStrategy3PathGenerator<T>::CastFrom(
    const BasicStrategy3PathGenerator<U>& o) {
  const auto value = [](const U& x) { return T(math::ToDouble(x)); };
  BasicStrategy3PathGenerator out(o.dx_, o.dy_, o.options_);
  for (std::size_t i = 0; i < kCapacity; ++i) {
    const auto& p = o.pieces_[i];
    out.pieces_[i] = Piece{value(p.length), value(p.kappa), value(p.chi_start), value(p.chi_end)};
  }
  out.begin_ = o.begin_;
  out.count_ = o.count_;
  out.history_length_ = value(o.history_length_);
  out.has_broadcast_ = o.has_broadcast_;
  out.last_ = LeaderBroadcast<T>{value(o.last_.V_L), value(o.last_.chi_L), value(o.last_.w_L)};
  out.last_time_ = o.last_time_;
  out.last_kappa_ = value(o.last_kappa_);
  out.chi_unwrapped_ = value(o.chi_unwrapped_);
  out.fresh_chi_ = value(o.fresh_chi_);
  out.fresh_kappa_ = value(o.fresh_kappa_);
  out.held_length_ = value(o.held_length_);
  out.ignored_broadcasts_ = o.ignored_broadcasts_;
  out.dropped_pieces_ = o.dropped_pieces_;
  return out;
}

template <typename T>
void BasicStrategy3PathGenerator<T>::Reset() noexcept(kNoexcept) {
  begin_ = 0;
  count_ = 0;
  history_length_ = T(0.0);
  has_broadcast_ = false;
  last_ = LeaderBroadcast<T>{T(0.0), T(0.0), T(0.0)};
  last_time_ = 0.0;
  last_kappa_ = T(0.0);
  chi_unwrapped_ = T(0.0);
  fresh_chi_ = T(0.0);
  fresh_kappa_ = T(0.0);
  held_length_ = T(0.0);
  ignored_broadcasts_ = 0;
  dropped_pieces_ = 0;
}

template <typename T>
void BasicStrategy3PathGenerator<T>::AddBroadcast(double t,
                                                  const LeaderBroadcast<T>& b) noexcept(kNoexcept) {
  using math::ToDouble;
  if (!std::isfinite(t) || !std::isfinite(ToDouble(b.V_L)) || !std::isfinite(ToDouble(b.chi_L)) ||
      !std::isfinite(ToDouble(b.w_L)) || !(std::abs(ToDouble(b.V_L)) <= options_.max_speed) ||
      (has_broadcast_ && !(t > last_time_))) {
    ++ignored_broadcasts_;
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
  // Arc length travelled since the previous broadcast (trapezoid in the speed).
  const T length = T(0.5) * (last_.V_L + b.V_L) * T(t - last_time_);
  if (!std::isfinite(ToDouble(length))) {
    ++ignored_broadcasts_;
    return;
  }
  // A broadcast equal to the previous one is a held message (no new acoustic packet): its
  // course is stale, so the course is dead-reckoned with the curvature. Otherwise the course
  // is the broadcast's, unwrapped next to the previous one.
  const bool held = ToDouble(b.V_L) == ToDouble(last_.V_L) &&
                    ToDouble(b.chi_L) == ToDouble(last_.chi_L) &&
                    ToDouble(b.w_L) == ToDouble(last_.w_L);
  T chi;
  if (held) {
    chi = chi_unwrapped_ + kappa * length;
    if (ToDouble(length) > 0.0) {
      RecordInterval(length, chi_unwrapped_, last_kappa_, chi, kappa);
    } else if (ToDouble(length) < 0.0) {
      Retrace(T(-length));
    }
    held_length_ += length;
  } else {
    chi = chi_unwrapped_ + math::WrapToPi(T(b.chi_L - chi_unwrapped_));
    // A fresh broadcast after held ones: replace the dead-reckoned stretch by one interval from
    // the previous fresh broadcast, split where the curvature changed. (Held intervals share
    // the sign of the held speed; backing ones were already retraced and are not refitted.)
    const bool refit = ToDouble(held_length_) > 0.0;
    const T total = refit ? T(held_length_ + length) : length;
    const T chi_from = refit ? fresh_chi_ : chi_unwrapped_;
    const T kappa_from = refit ? fresh_kappa_ : last_kappa_;
    if (refit) Retrace(held_length_);
    if (ToDouble(total) > 0.0) {
      RecordInterval(total, chi_from, kappa_from, chi, kappa);
    } else if (ToDouble(total) < 0.0) {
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

template <typename T>
void BasicStrategy3PathGenerator<T>::RecordInterval(const T& length, const T& chi_prev,
                                                    const T& kappa_prev, const T& chi,
                                                    const T& kappa) noexcept(kNoexcept) {
  using math::ToDouble;
  // The pieces start at chi_prev and follow the curvatures; a turn they cannot explain (a
  // course jump, a clamped curvature) is left as a corner at the newest end, at the leader.
  T a = T(0.0);
  if (std::abs(ToDouble(kappa_prev) - ToDouble(kappa)) > options_.merge_tolerance) {
    // One curvature change inside the interval (a segment change): kappa_prev over a, then
    // kappa over length - a, turning by chi - chi_prev in total.
    const T ratio = (chi - chi_prev - kappa * length) / (kappa_prev - kappa);
    a = math::Saturate(ratio, T(0.0), length);
  }
  const T chi_split = chi_prev + kappa_prev * a;
  PushPiece(Piece{a, kappa_prev, chi_prev, chi_split});
  const T b = length - a;
  const T chi_end = chi_split + kappa * b;
  // Without a corner, end exactly on the broadcast course (the difference is rounding).
  const bool corner = std::abs(ToDouble(chi_end) - ToDouble(chi)) > options_.merge_tolerance;
  PushPiece(Piece{b, kappa, chi_split, corner ? chi_end : chi});
  UpdateHistoryLength();
}

template <typename T>
void BasicStrategy3PathGenerator<T>::PushPiece(const Piece& piece) noexcept(kNoexcept) {
  using math::ToDouble;
  if (!(ToDouble(piece.length) > 0.0)) return;
  if (count_ > 0) {
    Piece& newest = pieces_[Index(count_ - 1)];
    if (std::abs(ToDouble(newest.kappa) - ToDouble(piece.kappa)) <= options_.merge_tolerance &&
        std::abs(ToDouble(newest.chi_end) - ToDouble(piece.chi_start)) <=
            options_.merge_tolerance) {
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

template <typename T>
void BasicStrategy3PathGenerator<T>::Retrace(T length) noexcept(kNoexcept) {
  using math::ToDouble;
  while (ToDouble(length) > 0.0 && count_ > 0) {
    Piece& newest = pieces_[Index(count_ - 1)];
    if (ToDouble(newest.length) <= ToDouble(length)) {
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

template <typename T>
void BasicStrategy3PathGenerator<T>::UpdateHistoryLength() noexcept(kNoexcept) {
  T sum = T(0.0);
  for (std::size_t i = 0; i < count_; ++i) sum += pieces_[Index(i)].length;
  history_length_ = sum;
}

template <typename T>
FormationTarget<T> BasicStrategy3PathGenerator<T>::CalcTarget(const Vector2<T>& usbl_B,
                                                              const T& psi) const
    noexcept(kNoexcept) {
  using math::ToDouble;
  using std::cos;
  using std::sin;
  if (!options_.avoid_discontinuities) {
    return CalcStrategy3Target(last_, usbl_B, psi, T(dx_), T(dy_), options_);
  }
  // Walk back from the leader over arc length dx (5.7), newest piece first.
  Vector2<T> chord_I(T(0.0), T(0.0));
  T remaining = T(dx_);
  T chi_1 = chi_unwrapped_;
  T kappa_1 = T(0.0);
  bool inside = false;
  for (std::size_t i = 0; i < count_ && !inside; ++i) {
    const Piece& p = piece(i);
    if (ToDouble(remaining) <= ToDouble(p.length)) {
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
  if (!inside) {
    // Start-up (or truncated) history: a straight line with the oldest recorded course.
    chord_I += Vector2<T>(cos(chi_1), sin(chi_1)) * remaining;
  }
  const T c1 = cos(chi_1);
  const T s1 = sin(chi_1);
  const T minus_s1 = -s1;
  FormationTarget<T> out;
  out.offset_I = Vector2<T>(minus_s1, c1) * T(dy_) - chord_I;
  out.e = -usbl_B - Rotation(psi).transpose() * out.offset_I;
  const T scale = T(1.0) - kappa_1 * T(dy_);
  out.pd_dot_I = Vector2<T>(c1, s1) * T(last_.V_L * scale);
  // Back on the branch of the latest broadcast's course.
  const double turns =
      std::round((ToDouble(last_.chi_L) - ToDouble(chi_unwrapped_)) / (2.0 * math::kPi));
  out.chi_target = chi_1 + T(2.0 * math::kPi * turns);
  return out;
}

extern template class BasicStrategy3PathGenerator<double>;

// NOLINTBEGIN(bugprone-macro-parentheses): PREFIX is "template" or "extern template"
#define SHOAL_FORMATION_PATH_TEMPLATES(PREFIX, T)                                                \
  PREFIX T Sinc<T>(const T&);                                                                    \
  PREFIX Vector2<T> CalcArcChord<T>(const T&, const T&, const T&);                               \
  PREFIX T CalcLeaderCurvature<T>(const T&, const T&, const Strategy3Options&);                  \
  PREFIX FormationTarget<T> CalcStrategy1Target<T>(const LeaderBroadcast<T>&, const Vector2<T>&, \
                                                   const T&, const T&, const T&, const T&);      \
  PREFIX FormationTarget<T> CalcStrategy2Target<T>(const LeaderBroadcast<T>&, const Vector2<T>&, \
                                                   const T&, const T&, const T&);                \
  PREFIX FormationTarget<T> CalcStrategy3Target<T>(const LeaderBroadcast<T>&, const Vector2<T>&, \
                                                   const T&, const T&, const T&,                 \
                                                   const Strategy3Options&);
// NOLINTEND(bugprone-macro-parentheses)
SHOAL_DECLARE_TEMPLATES_ON_DEFAULT_SCALARS(SHOAL_FORMATION_PATH_TEMPLATES)

}  // namespace shoal
