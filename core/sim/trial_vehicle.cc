#include "core/sim/trial_vehicle.h"

#include <cmath>

#include "core/common/validate.h"

namespace shoal {

namespace {

GateConfig MakeGate(const FilterTuning& f) {
  GateConfig gate;
  gate.enabled = f.gate;
  gate.probability = f.gate_probability;
  return gate;
}

RelativeKfConfig MakeRelativeConfig(const VehicleConfig& v, const FilterTuning& f) {
  RelativeKfConfig c;
  c.sign = v.role == VehicleRole::kRanges ? -1 : +1;
  c.q_e = f.q_position * f.q_position;  // FilterTuning holds standard deviations per sqrt(s)
  const double q_c = v.role == VehicleRole::kRanges ? f.q_disturbance : f.q_current;
  c.q_c = q_c * q_c;
  c.gate = MakeGate(f);
  return c;
}

PathParameterKfConfig MakePathConfig(const RealismConfig& r) {
  PathParameterKfConfig c;
  c.q_V = r.filters.q_speed * r.filters.q_speed;
  c.q_chi = r.filters.q_course * r.filters.q_course;
  c.q_w = r.filters.q_rate * r.filters.q_rate;
  // A broadcast's error is its quantisation (uniform: step^2 / 12), with a floor.
  auto sigma = [](double step, double floor) { return std::max(step / std::sqrt(12.0), floor); };
  c.sigma_V = sigma(r.acoustic.q_speed, 1e-3);
  c.sigma_chi = sigma(r.acoustic.q_angle, 1e-3);
  c.sigma_w = sigma(r.acoustic.q_rate, 1e-4);
  // Broadcasts are not gated: they are digital messages (checksummed by the modem), and a step
  // of w_L at a segment change is the leader's manoeuvre, which a random-walk model would
  // otherwise reject broadcast after broadcast.
  c.gate.enabled = false;
  return c;
}

LeaderEkfConfig MakeEkfConfig(const VehicleConfig& v, const FilterTuning& f) {
  LeaderEkfConfig c;
  c.q_V = f.q_speed * f.q_speed;
  c.q_chi = f.q_course * f.q_course;
  c.q_w = f.q_rate * f.q_rate;
  c.q_xy = f.q_position * f.q_position;
  c.gps_sigma = std::max(v.sensors.gps_sigma, 1e-3);
  c.gate = MakeGate(f);
  return c;
}

// The covariance of a localisation from ranges (5.33)-(5.34), to first order in the range
// errors, in {M}; |Mp_y| is floored at 1 m where the Jacobian blows up on the leaders' line.
Matrix2<double> LocalisationCovariance(const AcousticMessage& ranges, const AcousticMessage& frame,
                                       const Vector2<double>& Mp, double q_range) {
  const double d = std::max(frame.baseline, 1e-3);
  const double a = Mp(0) - 0.5 * d;
  const double y = std::max(std::abs(Mp(1)), 1.0);
  Matrix2<double> J;
  J(0, 0) = -ranges.range1 / d;
  J(0, 1) = ranges.range2 / d;
  J(1, 0) = (ranges.range1 + a * ranges.range1 / d) / y;
  J(1, 1) = -(a * ranges.range2 / d) / y;
  Matrix2<double> S = Matrix2<double>::Zero();
  S(0, 0) = ranges.range_sigma1 * ranges.range_sigma1;
  S(1, 1) = ranges.range_sigma2 * ranges.range_sigma2;
  const double quantisation = q_range * q_range / 12.0;
  return J * S * J.transpose() + Matrix2<double>::Identity() * (3.0 * quantisation + 1e-4);
}

}  // namespace

void AddCounters(const FilterCounters& from, FilterCounters* to) {
  to->fused += from.fused;
  to->rejected_outlier += from.rejected_outlier;
  to->too_old += from.too_old;
  to->from_future += from.from_future;
  to->not_finite += from.not_finite;
}

std::string_view ToString(TrialMode mode) {
  switch (mode) {
    case TrialMode::kTracking:
      return "tracking";
    case TrialMode::kWaiting:
      return "waiting";
    case TrialMode::kInvalidCommand:
      return "invalid-command";
  }
  return "?";
}

TrialVehicle::TrialVehicle(const VehicleConfig& config, const RealismConfig& realism,
                           const TrialMission& mission)
    : config_(config),
      realism_(realism),
      mission_(mission),
      period_(1.0 / realism.control_rate),
      loop_(MakeVehicleLoopParameters(config)),
      relative_kf_(MakeRelativeConfig(config, realism.filters)),
      path_kf_(MakePathConfig(realism)),
      leader_ekf_(MakeEkfConfig(config, realism.filters)) {
  if (config.role == VehicleRole::kRelativePosition) {
    if (config.follower.strategy != PathStrategy::kStrategy3) {
      ThrowParameterError(
          "vehicles." + config.name + ".strategy", std::string(ToString(config.follower.strategy)),
          "under realism relative-position followers use strategy-3, as in the trials");
    }
    path_.emplace(MakeFormationStrategyConfig(config.follower));
  }
}

LeaderBroadcast<double> TrialVehicle::Broadcast(double t) const {
  if (realism_.broadcast == BroadcastSource::kEkf && ekf_ready_) {
    const auto& x = leader_ekf_.state();
    return {x(0), x(1), x(2)};
  }
  const PathSample<double> target = mission_.Evaluate(t);
  return {target.pd_dot_I.norm(), target.chi, target.chi_dot};
}

TrialOutput TrialVehicle::Step(double t, const OwnSensors& raw, const Inbox& inbox) {
  // A non-finite compass, speed or gyro reading is replaced by the last finite one (zero
  // before the first) and counted; a non-finite DVL or GPS reading is dropped.
  OwnSensors own = raw;
  auto hold = [this](double value, double* last) {
    if (std::isfinite(value)) {
      *last = value;
      return value;
    }
    ++counters_.sensor_faults;
    return *last;
  };
  own.psi = hold(raw.psi, &last_psi_);
  own.u = hold(raw.u, &last_u_);
  own.r = hold(raw.r, &last_r_);
  if (own.has_dvl && !own.dvl_I.allFinite()) {
    own.has_dvl = false;
    ++counters_.sensor_faults;
  }
  if (own.has_gps && !own.gps.allFinite()) {
    own.has_gps = false;
    ++counters_.sensor_faults;
  }
  TrialOutput out;
  switch (config_.role) {
    case VehicleRole::kLeader:
      out = StepLeader(t, own);
      break;
    case VehicleRole::kRelativePosition:
      out = StepRelative(t, own, inbox);
      break;
    case VehicleRole::kRanges:
      out = StepRanges(t, own, inbox);
      break;
  }
  Guard(&out);
  return out;
}

void TrialVehicle::Command(const Vector2<double>& e, const Vector2<double>& d_hat,
                           const OwnSensors& own, TrialOutput* out) {
  // Sway is not measured. With the surge from RPM (Remark 6) the surge loop cannot close on
  // u: its "measurement" is a function of its own output. It is the thrust map of u_d, as on
  // the MEDUSAs: the inner loops get u = u_d, so the surge command is the drag feedforward
  // d_u(u_d) u_d, the thrust that sustains u_d.
  VehicleLoopInputs<double> in = MakeVehicleLoopInputsFromError(
      e, own.psi, Rotation(own.psi), Vector3<double>(own.u, 0.0, own.r), d_hat);
  in.surge_from_command = config_.sensors.surge == SurgeSource::kRpm;
  in.period = period_;
  // (6.2)-(6.5) + PID from the error (p - pd = R(psi) e), or (4.11) + (4.22).
  const StepReport<double> step = loop_.CalcStep(in, &loop_state_);
  out->e = e;
  out->tau = step.tau;
  out->u_d = step.u_d;
  out->r_d = step.r_d;
  out->psi_d = step.psi_d;
  out->mode = TrialMode::kTracking;
  if (step.status == StepStatus::kInvalidCommand) {
    out->mode = TrialMode::kInvalidCommand;
    ++counters_.invalid_commands;
  }
}

FilterCounters TrialVehicle::RelativeCounters() const {
  FilterCounters total = relative_before_reset_;
  AddCounters(relative_kf_.counters(), &total);
  return total;
}

void TrialVehicle::Guard(TrialOutput* out) {
  if (out->tau.allFinite() && std::isfinite(out->u_d) && std::isfinite(out->r_d) &&
      std::isfinite(out->psi_d))
    return;
  out->tau.setZero();
  out->u_d = 0.0;
  out->r_d = 0.0;
  out->psi_d = 0.0;
  out->mode = TrialMode::kInvalidCommand;
  ++counters_.invalid_commands;
}

TrialOutput TrialVehicle::StepLeader(double t, const OwnSensors& own) {
  TrialOutput out;
  const bool use_ekf = realism_.broadcast == BroadcastSource::kEkf;
  if (own.has_gps) {
    if (use_ekf) {
      if (!ekf_ready_) {
        Eigen::Matrix<double, 5, 1> x0;
        const PathSample<double> nominal = mission_.Evaluate(t);
        x0 << nominal.pd_dot_I.norm(), own.psi, 0.0, own.gps(0), own.gps(1);
        Eigen::Matrix<double, 5, 5> P0 = Eigen::Matrix<double, 5, 5>::Zero();
        P0.diagonal() << 0.04, 0.1, 1e-3, 1.0, 1.0;
        leader_ekf_.Reset(x0, P0);
        ekf_ready_ = true;
      } else {
        leader_ekf_.UpdateGps(own.gps);  // (6.19)
      }
    }
    nav_p_ = own.gps;
    has_fix_ = true;
  }
  counters_.path = leader_ekf_.counters();
  if (!has_fix_) {
    out.mode = TrialMode::kWaiting;
    ++counters_.waiting_ticks;
    return out;
  }
  const PathSample<double> target = mission_.Evaluate(t);
  // The leader does not know the current: d_hat is the target's velocity (or zero).
  const Vector2<double> d_hat =
      config_.disturbance == DisturbanceSource::kZero ? Vector2<double>::Zero() : target.pd_dot_I;
  out.p_hat = nav_p_;
  out.pd_dot_I = target.pd_dot_I;
  Command(Rotation(own.psi).transpose() * (nav_p_ - target.pd_I), d_hat, own, &out);
  // Dead reckoning until the next fix, and the EKF's prediction (6.17)-(6.18).
  nav_p_ += Rotation(own.psi) * Vector2<double>(own.u, 0.0) * period_;
  if (ekf_ready_) leader_ekf_.Predict(period_);
  return out;
}

TrialOutput TrialVehicle::StepRelative(double t, const OwnSensors& own, const Inbox& inbox) {
  TrialOutput out;
  // Broadcasts first (the relative KF's input needs pL_dot), then the fixes.
  for (int i = 0; i < inbox.size(); ++i) {
    const AcousticMessage& m = inbox[i];
    if (m.kind != AcousticMessage::Kind::kBroadcast) continue;
    if (!path_ready_) {
      if (!m.broadcast.allFinite()) continue;
      Eigen::Matrix3d P0 = Eigen::Matrix3d::Zero();
      P0.diagonal() << 0.01, 0.01, 1e-4;
      path_kf_.Reset(m.broadcast, P0, t);
      path_ready_ = true;
    } else {
      path_kf_.UpdateBroadcast(std::max(0.0, t - m.t_valid), m.broadcast);  // (6.21)
    }
  }
  const Matrix2<double> R = Rotation(own.psi);
  auto leader_velocity = [this]() {
    const Eigen::Vector3d& x = path_kf_.state();
    return Vector2<double>(Rotation(x(1)) * Vector2<double>(x(0), 0.0));
  };
  // z_U = R(psi) [u, 0] - pL_dot (6.22), pL_dot from the path-parameter estimates.
  const Vector2<double> z =
      R * Vector2<double>(own.u, 0.0) - (path_ready_ ? leader_velocity() : Vector2<double>::Zero());
  for (int i = 0; i < inbox.size(); ++i) {
    const AcousticMessage& m = inbox[i];
    if (m.kind != AcousticMessage::Kind::kRelativeFix) continue;
    FusePosition(t, m.t_valid, -m.rel_I, m.covariance, z);  // e_U = p - pL
  }
  // The relay's current estimate (FilterTuning::relay_current), a measurement of c = Vc now: with
  // no DVL of its own, the follower's current is otherwise only what its sparse relayed fixes
  // tell, and a wrong one turns into a drift of its dead reckoning in a dropout. A non-finite
  // value or covariance is counted, not fused.
  for (int i = 0; i < inbox.size(); ++i) {
    const AcousticMessage& m = inbox[i];
    if (m.kind == AcousticMessage::Kind::kBroadcast && m.has_current && relative_ready_) {
      // Not gated: a step of the current reaches the relay's DVL first, and must get through.
      relative_kf_.UpdateVelocity(m.current, m.current_covariance,
                                  /*gated=*/false);  // (6.26)'s form, y' = Vc
    }
  }
  if (relative_ready_ && own.has_dvl) {
    // y'_DVL = y_DVL - R(psi) [u, 0] = Vc (+ the unmeasured sway R(psi) [0, v], + the error of
    // u, which from RPM ignores the acceleration: kSurgeModelSigma).
    const double su =
        config_.sensors.surge == SurgeSource::kRpm ? kSurgeModelSigma : config_.sensors.surge_sigma;
    const double s2 =
        config_.sensors.dvl_sigma * config_.sensors.dvl_sigma + su * su + kSwaySigma * kSwaySigma;
    relative_kf_.UpdateVelocity(own.dvl_I - R * Vector2<double>(own.u, 0.0),
                                Matrix2<double>::Identity() * s2);
  }
  counters_.relative = RelativeCounters();
  counters_.path = path_kf_.counters();
  if (!relative_ready_ || !path_ready_) {
    out.mode = TrialMode::kWaiting;
    ++counters_.waiting_ticks;
    if (path_ready_) path_kf_.Predict(period_);
    return out;
  }
  // The path generator integrates the course: feed it unwrapped (the KF wraps chi_L).
  const Eigen::Vector3d& b = path_kf_.state();
  chi_unwrapped_ = has_chi_ ? chi_unwrapped_ + math::WrapToPi(b(1) - chi_unwrapped_) : b(1);
  has_chi_ = true;
  const Vector2<double> e_U = relative_kf_.e();
  const FormationTarget<double> target =  // (5.11), (5.14), or with Sec. 5.1.2
      path_->Step(t, {b(0), chi_unwrapped_, b(2)}, R.transpose() * (-e_U), own.psi);
  out.estimate = relative_kf_.c();  // Vc_hat
  out.estimate_covariance = relative_kf_.covariance().bottomRightCorner<2, 2>();
  out.pd_dot_I = target.pd_dot_I;
  out.rel_hat = e_U;
  Command(target.e, target.pd_dot_I - out.estimate, own, &out);  // d = pd_dot - Vc
  relative_kf_.Predict(t, z, period_);
  path_kf_.Predict(period_);
  return out;
}

void TrialVehicle::FusePosition(double t, double t_valid, const Vector2<double>& y,
                                const Matrix2<double>& cov, const Vector2<double>& z) {
  // A 2x2 covariance the filter can start from: finite, symmetric, positive definite (the
  // Reset below would throw otherwise; a step never does).
  const bool usable_cov = cov.allFinite() && cov(0, 0) > 0.0 && cov(1, 1) > 0.0 &&
                          std::abs(cov(0, 1) - cov(1, 0)) <= 1e-9 * (cov(0, 0) + cov(1, 1)) &&
                          cov(0, 0) * cov(1, 1) - cov(0, 1) * cov(1, 0) > 0.0;
  if (!y.allFinite() || !usable_cov || !std::isfinite(t_valid)) {
    if (relative_ready_) relative_kf_.UpdatePosition(t_valid, y, cov);  // counted, not fused
    return;
  }
  if (relative_ready_) {
    const FusionResult result = relative_kf_.UpdatePosition(t_valid, y, cov);  // (6.23)-(6.26)
    if (result != FusionResult::kRejectedOutlier) {
      consecutive_rejections_ = 0;
      return;
    }
    // Gate lock-out: the filter rejects fix after fix, so it may be its estimate that is wrong.
    // It restarts after kMaxConsecutiveRejections gated fixes in a row of which the last two
    // agree (within their 3-sigma plus kAgreementSlack for the motion in between): a single
    // outlier cannot restart it, nor be the fix it restarts on.
    const bool agrees = consecutive_rejections_ > 0 &&
                        (y - rejected_y_).norm() <=
                            3.0 * std::sqrt((cov + rejected_cov_).trace()) + kAgreementSlack;
    ++consecutive_rejections_;
    rejected_y_ = y;
    rejected_cov_ = cov;
    if (consecutive_rejections_ < kMaxConsecutiveRejections || !agrees) return;
    ++counters_.reinitialisations;
  }
  // (Re)initialise on this fix: at its time of validity, then predicted to now; the current
  // (or d) keeps its estimate with an uncertainty of kInitialRateSigma.
  Eigen::Matrix4d P0 = Eigen::Matrix4d::Zero();
  // Not the fix's own covariance: if the fix is an outlier, the next ones must still pass.
  P0.topLeftCorner<2, 2>() =
      cov + Matrix2<double>::Identity() * (kInitialPositionSigma * kInitialPositionSigma);
  P0.bottomRightCorner<2, 2>() =
      Matrix2<double>::Identity() * (kInitialRateSigma * kInitialRateSigma);
  Eigen::Vector4d x0;
  x0 << y, Vector2<double>::Zero();  // a lock-out is most often a wrong current: start it afresh
  const double t0 = std::min(t_valid, t);
  if (relative_ready_) AddCounters(relative_kf_.counters(), &relative_before_reset_);
  relative_kf_.Reset(t0, x0, P0);
  if (t > t0) relative_kf_.Predict(t0, z, t - t0);
  relative_ready_ = true;
  consecutive_rejections_ = 0;
}

TrialOutput TrialVehicle::StepRanges(double t, const OwnSensors& own, const Inbox& inbox) {
  TrialOutput out;
  const Matrix2<double> R = Rotation(own.psi);
  const Vector2<double> z = R * Vector2<double>(own.u, 0.0);  // z_L = R(psi) [u, 0]
  for (int i = 0; i < inbox.size(); ++i) {
    const AcousticMessage& m = inbox[i];
    if (m.kind == AcousticMessage::Kind::kFrame && std::isfinite(m.baseline) &&
        std::isfinite(m.psi_M)) {
      frame_ = m;
      has_frame_ = true;
    }
  }
  for (int i = 0; i < inbox.size(); ++i) {
    const AcousticMessage& m = inbox[i];
    if (m.kind != AcousticMessage::Kind::kRanges) continue;
    if (!has_frame_) {
      ++counters_.localisation_skipped;
      continue;
    }
    const Localisation loc = LocaliseFromRanges(frame_.baseline, m.range1, m.range2, frame_.side,
                                                config_.follower.min_baseline);  // (5.33)-(5.34)
    last_Mp_ = loc.Mp;
    last_status_ = loc.status;
    if (loc.status != LocalisationStatus::kOk && loc.status != LocalisationStatus::kProjected) {
      ++counters_.localisation_skipped;
      continue;
    }
    const Matrix2<double> RM = Rotation(frame_.psi_M);
    const Vector2<double> y = RM * (loc.Mp - config_.follower.target_M);  // e_L = p - pd
    const Matrix2<double> cov =
        RM * LocalisationCovariance(m, frame_, loc.Mp, realism_.acoustic.q_range) * RM.transpose();
    FusePosition(t, m.t_valid, y, cov, z);
  }
  counters_.relative = RelativeCounters();
  out.Mp = last_Mp_;
  out.localisation = last_status_;
  if (!relative_ready_) {
    out.mode = TrialMode::kWaiting;
    ++counters_.waiting_ticks;
    return out;
  }
  out.rel_hat = relative_kf_.e();
  out.estimate = relative_kf_.c();  // d_hat = (pd_dot - Vc)_hat
  out.estimate_covariance = relative_kf_.covariance().bottomRightCorner<2, 2>();
  Command(R.transpose() * out.rel_hat, out.estimate, own, &out);  // (5.35) on the filtered e_L
  relative_kf_.Predict(t, z, period_);
  return out;
}

}  // namespace shoal
