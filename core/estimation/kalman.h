#pragma once
/// @file
/// The Kalman filters of the thesis's Ch. 6 (Sec. 6.3), run at 5 Hz on the vehicles:
/// - LeaderEkf (6.16)-(6.19): the leader's own EKF of [V_L, chi_L, w_L, x, y] from GPS;
/// - PathParameterKf (6.20)-(6.21): a follower's KF of the leader's broadcast [V_L, chi_L, w_L];
/// - RelativeKf (6.22)-(6.26): a follower's KF of [e, c] (relative position and current, or, on
///   the lower segment, e_L = p - pd and d = pd_dot - Vc), from delayed position fixes and an
///   optional DVL.
/// docs/filters.md describes the models, the defaults and their sources.
///
/// Common behaviour
/// - Covariance updates in Joseph form, P = (I - K H) P (I - K H)^T + K R K^T, then
///   symmetrised, so P stays symmetric positive semidefinite.
/// - Measurement-update steps return a FusionResult and count it in counters(); they never
///   throw and never allocate, and a step whose result would not be finite leaves the filter
///   as it was (reported as kNotFinite). Constructors and Reset validate and throw
///   ParameterError naming the field ("filters.relative.q_c = -1: must be finite and >= 0");
///   Reset with valid arguments allocates nothing (it may be called from a vehicle loop).
/// - Optional chi-square (Mahalanobis) gate: a measurement with normalised innovation squared
///   nu^T S^-1 nu above the chi-square quantile of GateConfig::probability, for the
///   measurement's dimension, is rejected (kRejectedOutlier).
/// - Delayed measurements (PathParameterKf, RelativeKf) are fused at their time of validity by
///   a fixed-capacity history (std::array rings): checkpoints of (t, dt, input, x, P) at every
///   Predict and a log of the fused measurements; a delayed measurement rolls back to the
///   newest checkpoint at or before its time, propagates exactly to its time (replaying the
///   logged measurements in between), is fused there, and the filter is re-propagated to now
///   with the stored inputs, re-applying the later logged measurements. The models are linear
///   with nilpotent A, so the forward-Euler discretisation (6.19) of the thesis is exact and
///   the process noise Q(tau) is the exact integral for white noise of the stated densities:
///   splitting a step at the time of validity changes nothing but rounding.
///
/// Additions to the lead's API (all compatible):
/// - FusionResult::kNotApplicable (last enumerator): RelativeKf::UpdateVelocity on a
///   lower-segment filter (sign = -1), whose c = d is not what a DVL measures.
/// - FilterCounters::not_applicable and ::predict_skipped (Predict calls that could not be
///   used: non-finite, negative or too long steps; non-finite inputs are replaced, see
///   RelativeKf::Predict). Predict returns bool (true if it propagated).
/// - Measurement overloads taking an explicit covariance R; an invalid R (not finite, not
///   symmetric positive definite) is reported as kNotFinite ("not a valid measurement").
/// - PathParameterKf keeps its own clock: Reset(x0, P0, t0 = 0), time(), and
///   UpdateBroadcastAt(t_valid, z[, R]) next to UpdateBroadcast(age, z[, R]).
/// - last_nis() (the last normalised innovation squared, for tuning the gate) and
///   history_start() (the oldest time of validity that can still be fused).
/// - RelativeKf::UpdateVelocity(y, R, gated): `gated = false` fuses one measurement of Vc without
///   the chi-square gate (a relay's current estimate, docs/realism.md).

#include <array>
#include <string_view>

#include <Eigen/Core>

#include "core/math/scalar.h"

namespace shoal {

/// Why a measurement was or was not fused.
enum class FusionResult {
  kFused,            ///< fused (at its time of validity)
  kRejectedOutlier,  ///< failed the chi-square gate; the filter is unchanged
  kTooOld,           ///< older than the history (or the Reset); not fused
  kFromFuture,       ///< time of validity after the filter's time; not fused
  kNotFinite,        ///< a non-finite value or time, or an invalid covariance; not fused
  kNotApplicable,    ///< [addition] the filter cannot use this measurement (DVL on sign = -1)
};

/// "fused", "rejected_outlier", "too_old", "from_future", "not_finite", "not_applicable".
std::string_view ToString(FusionResult result);

/// How many measurements ended in each FusionResult, and how many Predict calls were skipped.
struct FilterCounters {
  long fused{0};
  long rejected_outlier{0};
  long too_old{0};
  long from_future{0};
  long not_finite{0};
  long not_applicable{0};   ///< [addition]
  long predict_skipped{0};  ///< [addition] Predict calls that did not propagate (or degraded)
  /// Adds one to the counter of `result`.
  void Count(FusionResult result);
};

/// Chi-square innovation gate (Mahalanobis): reject when nu^T S^-1 nu > threshold, the
/// chi-square quantile of `probability` for the measurement's dimension (2 or 3). The default
/// 0.9973 is the probability of a 1-D Gaussian within 3 sigma; thresholds 11.83 (2-D) and
/// 14.16 (3-D).
struct GateConfig {
  bool enabled{true};
  double probability{0.9973};
};

/// CDF of the chi-square distribution with `dof` degrees of freedom: P(dof/2, x/2), the
/// regularised lower incomplete gamma function (series below a + 1, Lentz's continued fraction
/// above). 0 for x <= 0. @throws ParameterError if dof < 1 or x is NaN.
double ChiSquareCdf(double x, int dof);

/// Inverse of ChiSquareCdf: the x with P(X <= x) = p. dof = 2 in closed form, -2 ln(1 - p);
/// otherwise a Wilson-Hilferty start refined by safeguarded Newton steps on the regularised
/// gamma (on its complement for p > 0.5), to a relative accuracy of about 1e-13.
/// @throws ParameterError unless 0 < p < 1 ("chi_square.p") and dof >= 1 ("chi_square.dof").
double ChiSquareQuantile(double p, int dof);

/// A step longer than this (s) is not propagated (Predict returns false and counts it).
inline constexpr double kMaxPredictStep = 3600.0;
/// Times of validity within this (s) of a history checkpoint, or of the filter's time, are
/// taken to be at it (absorbs rounding in the caller's clock).
inline constexpr double kTimeTolerance = 1e-9;

using Vector4d = Eigen::Matrix<double, 4, 1>;
using Vector5d = Eigen::Matrix<double, 5, 1>;
using Matrix4d = Eigen::Matrix<double, 4, 4>;
using Matrix5d = Eigen::Matrix<double, 5, 5>;

namespace kalman_detail {

/// A fixed-capacity ring, oldest first; pushing onto a full ring drops the oldest item.
template <typename Item, int Capacity>
class Ring {
 public:
  static_assert(Capacity > 1);
  int size() const { return size_; }
  bool empty() const { return size_ == 0; }
  bool full() const { return size_ == Capacity; }
  void clear() {
    head_ = 0;
    size_ = 0;
  }
  Item& operator[](int i) { return items_[static_cast<std::size_t>((head_ + i) % Capacity)]; }
  const Item& operator[](int i) const {
    return items_[static_cast<std::size_t>((head_ + i) % Capacity)];
  }
  Item& back() { return (*this)[size_ - 1]; }
  const Item& front() const { return (*this)[0]; }
  void pop_front() {
    head_ = (head_ + 1) % Capacity;
    --size_;
  }
  void push_back(const Item& item) {
    if (full()) pop_front();
    (*this)[size_] = item;
    ++size_;
  }
  /// Inserts at index i (0 <= i <= size), shifting the newer items. @pre !full().
  void insert(int i, const Item& item) {
    for (int j = size_; j > i; --j) (*this)[j] = (*this)[j - 1];
    (*this)[i] = item;
    ++size_;
  }

 private:
  std::array<Item, static_cast<std::size_t>(Capacity)> items_{};
  int head_{0};
  int size_{0};
};

/// The filter as it was at the start of a Predict interval [t, t + dt] with input u held over
/// it; x and P include every measurement valid at or before t.
template <int N, int NU>
struct Checkpoint {
  double t{0.0};
  double dt{0.0};
  Eigen::Matrix<double, NU, 1> u{Eigen::Matrix<double, NU, 1>::Zero()};
  Eigen::Matrix<double, N, 1> x{Eigen::Matrix<double, N, 1>::Zero()};
  Eigen::Matrix<double, N, N> P{Eigen::Matrix<double, N, N>::Zero()};
};

/// A fused measurement, kept for replay after a later-arriving, earlier-valid one.
template <int NY>
struct LoggedFix {
  double t{0.0};
  int kind{0};
  Eigen::Matrix<double, NY, 1> y{Eigen::Matrix<double, NY, 1>::Zero()};
  Eigen::Matrix<double, NY, NY> R{Eigen::Matrix<double, NY, NY>::Identity()};
};

/// The delayed-fusion history of a filter with N states, NU inputs and NY-dimensional fixes.
template <int N, int NU, int NY, int Capacity>
struct History {
  Ring<Checkpoint<N, NU>, Capacity> checkpoints;
  Ring<LoggedFix<NY>, 2 * Capacity> log;
  /// The latest time of validity of a logged fix that was dropped because the log was full:
  /// no rollback to a checkpoint before it is possible. -inf when none was dropped.
  double dropped_after{-1e300};
  void Clear() {
    checkpoints.clear();
    log.clear();
    dropped_after = -1e300;
  }
};

}  // namespace kalman_detail

// -------------------------------------------------------------------------------------------
// (6.16)-(6.19): the leader's EKF.

/// Noise of the leader's EKF. Process noises are continuous white-noise spectral densities,
/// discretised as Q_d = diag(q) dt; none is given by the thesis (documented assumptions,
/// docs/filters.md): a nearly constant speed and course rate, position noise absorbing the
/// forward-Euler error on arcs.
struct LeaderEkfConfig {
  double q_V{1e-4};       ///< (m/s)^2/s on V_L
  double q_chi{1e-6};     ///< rad^2/s on chi_L
  double q_w{1e-6};       ///< (rad/s)^2/s on w_L = chi_L_dot (segment changes)
  double q_xy{1e-2};      ///< m^2/s on x and y
  double gps_sigma{0.5};  ///< GPS noise per axis (m), as core/sensors' default
  GateConfig gate;
};

/// @throws ParameterError naming "filters.leader_ekf.<field>" if a q is not finite and >= 0,
/// gps_sigma not finite and > 0, or gate.probability not in (0, 1).
void ValidateLeaderEkfConfig(const LeaderEkfConfig& config);

/// EKF on the leader (6.16)-(6.19): x = [V_L, chi_L, w_L, x, y] ({I}: x North, y East, chi
/// from North), V_dot = 0, chi_dot = w, w_dot = 0, [x, y]_dot = R(chi) [V, 0] (6.16); GPS
/// measures [x, y] (6.17); forward-Euler discretisation x_{k+1} = x_k + f(x_k) dt
/// (6.18)-(6.19), linearised at x_k for the covariance. chi_L is kept in [-pi, pi).
class LeaderEkf {
 public:
  static constexpr int kV = 0, kChi = 1, kW = 2, kX = 3, kY = 4;

  /// Starts at x = 0 with P = 1e4 I (uninformative) until Reset.
  /// @throws ParameterError as ValidateLeaderEkfConfig.
  explicit LeaderEkf(const LeaderEkfConfig& config);

  /// @throws ParameterError if x0 is not finite ("filters.leader_ekf.x0") or P0 is not finite,
  /// symmetric and positive semidefinite ("filters.leader_ekf.P0"). Clears the counters.
  void Reset(const Vector5d& x0, const Matrix5d& P0);

  /// Forward-Euler prediction (6.19) over dt (s): x += f(x) dt, P = F P F^T + diag(q) dt with
  /// F = I + df/dx dt. Returns false (and counts predict_skipped) unless 0 <= dt <=
  /// kMaxPredictStep and finite.
  bool Predict(double dt);

  /// GPS fix (6.17) of [x, y] in {I} (m), noise gps_sigma per axis; fused now.
  FusionResult UpdateGps(const Vector2<double>& xy);
  /// As above with an explicit 2x2 noise covariance R (m^2).
  FusionResult UpdateGps(const Vector2<double>& xy, const Matrix2<double>& R);

  const Vector5d& state() const { return x_; }
  const Matrix5d& covariance() const { return P_; }
  const FilterCounters& counters() const { return counters_; }
  const LeaderEkfConfig& config() const { return config_; }
  double V() const { return x_(kV); }
  double chi() const { return x_(kChi); }
  double w() const { return x_(kW); }
  Vector2<double> position() const { return x_.tail<2>(); }
  /// nu^T S^-1 nu of the last measurement that reached the gate (0 before any).
  double last_nis() const { return last_nis_; }

 private:
  LeaderEkfConfig config_;
  double gate_threshold_2_;
  Vector5d x_{Vector5d::Zero()};
  Matrix5d P_{Matrix5d::Identity() * 1e4};
  FilterCounters counters_;
  double last_nis_{0.0};
};

// -------------------------------------------------------------------------------------------
// (6.20)-(6.21): the follower's KF of the leader's path parameters.

/// Noise of the path-parameter KF. Process noises are white-noise densities (exact Q(tau));
/// broadcast noises are per component (the leader's estimation error plus quantisation);
/// thesis gives none (documented assumptions, docs/filters.md).
struct PathParameterKfConfig {
  double q_V{1e-5};        ///< (m/s)^2/s on V_L
  double q_chi{1e-5};      ///< rad^2/s on chi_L
  double q_w{1e-6};        ///< (rad/s)^2/s on w_L (follows a segment change in 1-2 broadcasts)
  double sigma_V{0.02};    ///< broadcast V_L noise (m/s)
  double sigma_chi{0.01};  ///< broadcast chi_L noise (rad)
  double sigma_w{0.001};   ///< broadcast w_L noise (rad/s)
  GateConfig gate;
};

/// @throws ParameterError naming "filters.path.<field>" (q >= 0, sigma > 0, gate in (0, 1)).
void ValidatePathParameterKfConfig(const PathParameterKfConfig& config);

/// The follower's KF of the leader's path parameters (6.20)-(6.21): x = [V_L, chi_L, w_L],
/// V_dot = 0, chi_dot = w, w_dot = 0 (6.20); each broadcast measures x directly, y = x (6.21).
/// Between broadcasts it predicts (chi += w dt). chi is kept in [-pi, pi) and the chi
/// innovation is wrapped to [-pi, pi). Transition F(tau) = [[1,0,0],[0,1,tau],[0,0,1]]
/// (forward Euler (6.19), exact here); Q(tau) the exact integral: q_V tau on V, and on
/// (chi, w) [[q_chi tau + q_w tau^3/3, q_w tau^2/2], [q_w tau^2/2, q_w tau]].
class PathParameterKf {
 public:
  static constexpr int kV = 0, kChi = 1, kW = 2;
  /// Predict steps kept for delayed broadcasts (51.2 s at 5 Hz).
  static constexpr int kHistoryCapacity = 256;

  /// Starts at x = 0, P = 1e4 I, time 0 until Reset. @throws ParameterError as
  /// ValidatePathParameterKfConfig.
  explicit PathParameterKf(const PathParameterKfConfig& config);

  /// @throws ParameterError if x0 or t0 is not finite or P0 not finite, symmetric and positive
  /// semidefinite ("filters.path.x0", "filters.path.t0", "filters.path.P0"). Clears the history
  /// and the counters.
  void Reset(const Eigen::Vector3d& x0, const Eigen::Matrix3d& P0, double t0 = 0.0);

  /// Prediction (6.20) over dt (s), time() += dt. Returns false (counted) unless 0 <= dt <=
  /// kMaxPredictStep and finite.
  bool Predict(double dt);

  /// A broadcast z = [V_L (m/s), chi_L (rad), w_L (rad/s)] (6.21) that was valid `age` seconds
  /// ago (age = now - t_valid >= 0), fused at its time of validity; noise from the config.
  FusionResult UpdateBroadcast(double age, const Eigen::Vector3d& z);
  /// As above with an explicit 3x3 noise covariance R.
  FusionResult UpdateBroadcast(double age, const Eigen::Vector3d& z, const Eigen::Matrix3d& R);
  /// As above with the time of validity on the filter's clock.
  FusionResult UpdateBroadcastAt(double t_valid, const Eigen::Vector3d& z);
  FusionResult UpdateBroadcastAt(double t_valid, const Eigen::Vector3d& z,
                                 const Eigen::Matrix3d& R);

  double V() const { return x_(kV); }
  double chi() const { return x_(kChi); }
  double w() const { return x_(kW); }
  const Eigen::Vector3d& state() const { return x_; }
  const Eigen::Matrix3d& covariance() const { return P_; }
  const FilterCounters& counters() const { return counters_; }
  const PathParameterKfConfig& config() const { return config_; }
  double time() const { return time_; }
  double last_nis() const { return last_nis_; }
  /// The oldest time of validity that can still be fused (time() right after Reset).
  double history_start() const;

 private:
  PathParameterKfConfig config_;
  Eigen::Matrix3d R_default_;
  double gate_threshold_3_;
  double time_{0.0};
  Eigen::Vector3d x_{Eigen::Vector3d::Zero()};
  Eigen::Matrix3d P_{Eigen::Matrix3d::Identity() * 1e4};
  FilterCounters counters_;
  double last_nis_{0.0};
  kalman_detail::History<3, 1, 3, kHistoryCapacity> history_;
};

// -------------------------------------------------------------------------------------------
// (6.22)-(6.26): the follower's KF of relative position and current.

/// Noise of the relative-position/current KF; white-noise densities, exact Q(tau). The thesis
/// gives none (documented assumptions, docs/filters.md).
struct RelativeKfConfig {
  /// +1: upper segment, e = p - pL, c = Vc, z = R(psi)[u, 0] - pL_dot (6.22)-(6.24);
  /// -1: lower segment, e = p - pd, c = d = pd_dot - Vc, z = R(psi)[u, 0] (as (5.42)).
  int sign{+1};
  /// m^2/s on e: the unmodelled sway v, the surge error of Remark 6, the leader's velocity
  /// error (6.23).
  double q_e{1e-2};
  /// (m/s)^2/s on c: a slowly varying current (or d on the lower segment).
  double q_c{1e-5};
  GateConfig gate;
};

/// @throws ParameterError naming "filters.relative.<field>" (sign = +-1, q >= 0, gate in
/// (0, 1)).
void ValidateRelativeKfConfig(const RelativeKfConfig& config);

/// The follower's KF of relative position and current (6.22)-(6.26), with the conventions of
/// core/estimation/observer.h: x = [e (2, {I}, m), c (2, {I}, m/s)], e_dot = z + s c, c_dot = 0
/// (+ process noise), so A = [[0, s I2], [0, 0]], B = [I2; 0]. Position fixes y = e + noise
/// (the USBL, or the range localisation) (6.25)-(6.26) are fused at their time of validity;
/// the DVL's y' = y_DVL - R(psi)[u, 0] = Vc (6.26) measures c now (upper segment only).
/// Transition F(tau) = [[I, s tau I], [0, I]], input [tau z; 0] (forward Euler, exact here);
/// Q(tau) per axis [[q_e tau + q_c tau^3/3, s q_c tau^2/2], [s q_c tau^2/2, q_c tau]].
class RelativeKf {
 public:
  /// Predict steps kept for delayed fixes (51.2 s at 5 Hz); the log of fused fixes holds
  /// twice as many.
  static constexpr int kHistoryCapacity = 256;

  /// Starts at x = 0, P = 1e4 I, time 0 until Reset. @throws ParameterError as
  /// ValidateRelativeKfConfig.
  explicit RelativeKf(const RelativeKfConfig& config);

  /// @throws ParameterError if t0 or x0 is not finite or P0 not finite, symmetric and positive
  /// semidefinite ("filters.relative.t0", ".x0", ".P0"). Clears the history and the counters.
  void Reset(double t0, const Vector4d& x0, const Matrix4d& P0);

  /// Prediction (6.24) with input z (m/s, {I}) held from time() to t + dt; t is the caller's
  /// time of the step's start and should be time() (a difference from rounding in the
  /// caller's clock is absorbed). A non-finite z is replaced by the last finite one (zero
  /// before any), the step still propagates, and predict_skipped is counted. Returns false
  /// (counted, nothing changes) if t or dt is not finite, t + dt < time(), or the step exceeds
  /// kMaxPredictStep.
  bool Predict(double t, const Vector2<double>& z, double dt);

  /// A position fix y = e + noise (6.25)-(6.26) in {I} (m) valid at t_valid (s, <= time()),
  /// noise covariance R (m^2, symmetric positive definite), fused at t_valid.
  FusionResult UpdatePosition(double t_valid, const Vector2<double>& y, const Matrix2<double>& R);

  /// The DVL measurement y' = y_DVL - R(psi)[u, 0] = Vc (6.26) (m/s, {I}), fused now, or any
  /// other measurement of Vc (a relay's current estimate). `gated` false skips the chi-square
  /// gate for this one measurement (an estimate from another filter, not a raw sensor: a real
  /// change of the current must get through). kNotApplicable on a lower-segment filter
  /// (sign = -1).
  FusionResult UpdateVelocity(const Vector2<double>& y, const Matrix2<double>& R,
                              bool gated = true);

  Vector2<double> e() const { return x_.head<2>(); }
  Vector2<double> c() const { return x_.tail<2>(); }
  const Vector4d& state() const { return x_; }
  const Matrix4d& covariance() const { return P_; }
  const FilterCounters& counters() const { return counters_; }
  const RelativeKfConfig& config() const { return config_; }
  double time() const { return time_; }
  double last_nis() const { return last_nis_; }
  /// The oldest time of validity that can still be fused (time() right after Reset).
  double history_start() const;

 private:
  RelativeKfConfig config_;
  double gate_threshold_2_;
  double time_{0.0};
  Vector4d x_{Vector4d::Zero()};
  Matrix4d P_{Matrix4d::Identity() * 1e4};
  Vector2<double> z_held_{Vector2<double>::Zero()};
  FilterCounters counters_;
  double last_nis_{0.0};
  kalman_detail::History<4, 2, 2, kHistoryCapacity> history_;
};

}  // namespace shoal
