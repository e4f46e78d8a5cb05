#include "core/sim/sea_trial.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "core/comms/acoustic.h"
#include "core/comms/random.h"
#include "core/common/validate.h"
#include "core/sensors/sensors.h"
#include "core/sim/rk4.h"
#include "core/sim/segment_stats.h"
#include "core/sim/trial_vehicle.h"

namespace shoal {

namespace {

using State = VehicleState<double>;

// Random streams: one per purpose and vehicle, so runs do not shift when one is added.
enum Stream : std::uint64_t { kChannel = 1, kSensors = 100, kUsbl = 10000, kRanges = 20000 };

// A fix a relay holds for forwarding: target - relay in {I} and when it was taken.
struct HeldFix {
  bool valid{false};
  RelativeFix fix;
  double t_valid{0.0};
  bool forwarded{false};  // already part of a relayed fix: never sent twice
};

// A broadcast a relay holds for forwarding.
struct HeldBroadcast {
  bool valid{false};
  Vector3<double> value{0.0, 0.0, 0.0};
  double t_valid{0.0};
};

// What a relay (the GCV) keeps between its slots: its fix of each vehicle and the latest
// broadcast of each leader, indexed by vehicle.
struct RelayMemory {
  std::vector<HeldFix> fixes;
  std::vector<HeldBroadcast> broadcasts;
};

struct Vehicle {
  const VehicleConfig* config{nullptr};
  State state{State::Zero()};
  Vector2<double> current{0.0, 0.0};
  Vector2<double> tau{0.0, 0.0};
  std::optional<TrialVehicle> loop;
  TrialOutput last;
  OwnSensors own;
  Random sensor_rng;
  Random usbl_rng;
  Random range_rng;
  std::vector<AcousticMessage> in_flight;  // sent, not yet arrived
  Inbox inbox;
  double next_gps{0.0};
  int relay{-1};                                // whose messages reach it (followers)
  std::vector<int> leaders;                     // followers: the vehicles it follows
  std::optional<Strategy3PathGenerator> truth;  // perfect-information target (relative followers)
  std::optional<ThesisDiscontinuityAvoidance>
      truth_thesis;  // the same with avoid_discontinuities: thesis
  Vector2<double> true_e{0.0, 0.0};
  Vector2<double> true_pd{0.0, 0.0};
  Vector2<double> previous_pd{0.0, 0.0};
  bool has_previous_pd{false};
  double estimate_error{-1.0};
  int segment{0};
  RelayMemory memory;
  TrialSummary summary;
};

Vector2<double> Position(const Vehicle& v) { return v.state.head<2>(); }

class SeaTrial {
 public:
  explicit SeaTrial(const Scenario& s)
      : s_(s),
        mission_(s.mission, s.realism.faults),
        channel_(DeriveSeed(s.realism.seed, kChannel)) {
    const std::size_t n = s.vehicles.size();
    vehicles_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const VehicleConfig& c = s.vehicles[i];
      Vehicle& v = vehicles_[i];
      v.config = &c;
      v.state = c.initial;
      v.current = c.in_current ? s.current_I : Vector2<double>::Zero();
      v.loop.emplace(c, s.realism, mission_);
      v.sensor_rng.Seed(DeriveSeed(s.realism.seed, kSensors + i));
      v.usbl_rng.Seed(DeriveSeed(s.realism.seed, kUsbl + i));
      v.range_rng.Seed(DeriveSeed(s.realism.seed, kRanges + i));
      v.in_flight.reserve(64);
      v.memory.fixes.resize(n);
      v.memory.broadcasts.resize(n);
      v.summary.present = true;
      for (const std::string& name : c.follower.follows) v.leaders.push_back(FindVehicle(s, name));
      if (c.role != VehicleRole::kLeader) {
        v.relay = c.follower.relay.empty() ? (c.role == VehicleRole::kRanges ? v.leaders[0] : -1)
                                           : FindVehicle(s, c.follower.relay);
      }
      if (c.role == VehicleRole::kRelativePosition) {
        Strategy3Options options;
        options.avoid_discontinuities = c.follower.avoid_discontinuities;
        v.truth.emplace(c.follower.dx, c.follower.dy, options);
        if (c.follower.avoid_discontinuities &&
            c.follower.discontinuity_method == DiscontinuityMethod::kThesis) {
          v.truth_thesis.emplace(c.follower.dx, c.follower.dy, options);
        }
      }
    }
  }

  SimulationResult Run(const SimulationProgress& progress);

 private:
  // Slot of vehicle i: it broadcasts (leader), pings for the relay's USBL (relative follower),
  // interrogates its leaders (ranges follower) and forwards what it holds (relay).
  void Transmit(std::size_t i, double t);
  void Send(std::size_t to, AcousticMessage m, double range);
  RelativeFix Fix(std::size_t receiver, std::size_t target);
  void Tick(std::size_t i, double t);
  void UpdateTruth(std::size_t i, double t);

  const Scenario& s_;
  TrialMission mission_;
  Random channel_;
  std::vector<Vehicle> vehicles_;
};

RelativeFix SeaTrial::Fix(std::size_t receiver, std::size_t target) {
  Vehicle& rx = vehicles_[receiver];
  const SensorConfig& sensors = rx.config->sensors;
  const Vector2<double> rel = Position(vehicles_[target]) - Position(rx);
  // The receiver rotates its fix to {I} with its compass: its error enters the bearing.
  const double heading_error = sensors.compass_bias + rx.usbl_rng.Normal(sensors.compass_sigma);
  RelativeFix fix = MeasureUsbl(rel, heading_error, sensors, &rx.usbl_rng);
  if (fix.outlier) ++rx.summary.outliers_injected;
  return fix;
}

void SeaTrial::Send(std::size_t to, AcousticMessage m, double range) {
  const AcousticConfig& a = s_.realism.acoustic;
  const double t_received = m.t_arrival + range / a.sound_speed;
  Vehicle& rx = vehicles_[to];
  if (!Delivered(a, t_received, &channel_)) {
    ++rx.summary.messages_lost;
    return;
  }
  m.t_arrival = t_received + a.processing_delay;
  rx.in_flight.push_back(m);
}

void SeaTrial::Transmit(std::size_t i, double t) {
  Vehicle& me = vehicles_[i];
  const AcousticConfig& a = s_.realism.acoustic;
  const std::size_t n = vehicles_.size();
  if (me.config->role == VehicleRole::kLeader) {
    const LeaderBroadcast<double> b = me.loop->Broadcast(t);
    const Vector3<double> q(Quantize(b.V_L, a.q_speed), Quantize(b.chi_L, a.q_angle),
                            Quantize(b.w_L, a.q_rate));
    // Every vehicle that follows it directly hears the broadcast and fixes it with its USBL; a
    // relay that serves such followers keeps both for its slot.
    for (std::size_t j = 0; j < n; ++j) {
      Vehicle& f = vehicles_[j];
      const bool follows =
          f.config->role == VehicleRole::kRelativePosition && f.leaders[0] == static_cast<int>(i);
      bool serves = false;
      for (const Vehicle& g : vehicles_) {
        serves = serves || (g.relay == static_cast<int>(j) &&
                            g.config->role == VehicleRole::kRelativePosition &&
                            g.leaders[0] == static_cast<int>(i));
      }
      const bool direct = follows && f.relay < 0;
      if (!direct && !serves) continue;
      const double range = (Position(me) - Position(f)).norm();
      const double t_received = t + range / a.sound_speed;
      const bool delivered = Delivered(a, t_received, &channel_);
      const RelativeFix fix = Fix(j, i);  // drawn whether or not delivered: streams stay aligned
      if (!delivered) {
        ++f.summary.messages_lost;
        continue;
      }
      if (serves) {
        f.memory.broadcasts[i] = {true, q, t};
        f.memory.fixes[i] = {true, fix, t_received, false};
      }
      if (direct) {
        AcousticMessage m;
        m.kind = AcousticMessage::Kind::kBroadcast;
        m.t_valid = t;
        m.t_arrival = t_received + a.processing_delay;
        m.broadcast = q;
        f.in_flight.push_back(m);
        AcousticMessage fm;
        fm.kind = AcousticMessage::Kind::kRelativeFix;
        fm.t_valid = t_received;
        fm.t_arrival = t_received + a.processing_delay;
        fm.rel_I = fix.rel_I;  // own USBL: not transmitted, not quantised
        fm.covariance = fix.covariance;
        f.in_flight.push_back(fm);
      }
    }
  } else if (me.config->role == VehicleRole::kRelativePosition) {
    // The relay's USBL fixes this vehicle when it transmits.
    if (me.relay >= 0) {
      Vehicle& g = vehicles_[static_cast<std::size_t>(me.relay)];
      const double range = (Position(me) - Position(g)).norm();
      const double t_received = t + range / a.sound_speed;
      const bool delivered = Delivered(a, t_received, &channel_);
      const RelativeFix fix = Fix(static_cast<std::size_t>(me.relay), i);
      if (delivered) g.memory.fixes[i] = {true, fix, t_received, false};
    }
  } else {
    // Ranges: one interrogation of both leaders (two-way travel times).
    const Vector2<double> p = Position(me);
    const std::size_t l1 = static_cast<std::size_t>(me.leaders[0]);
    const std::size_t l2 = static_cast<std::size_t>(me.leaders[1]);
    const double d1 = (Position(vehicles_[l1]) - p).norm();
    const double d2 = (Position(vehicles_[l2]) - p).norm();
    bool outlier1 = false;
    bool outlier2 = false;
    const SensorConfig& sensors = me.config->sensors;
    const double m1 = MeasureRange(d1, sensors, &me.range_rng, &outlier1);
    const double m2 = MeasureRange(d2, sensors, &me.range_rng, &outlier2);
    me.summary.outliers_injected += (outlier1 ? 1 : 0) + (outlier2 ? 1 : 0);
    const bool ok1 = Delivered(a, t + 2.0 * d1 / a.sound_speed, &channel_);
    const bool ok2 = Delivered(a, t + 2.0 * d2 / a.sound_speed, &channel_);
    if (ok1 && ok2) {
      AcousticMessage m;
      m.kind = AcousticMessage::Kind::kRanges;
      m.t_valid = t + std::max(d1, d2) / a.sound_speed;
      m.t_arrival = t + 2.0 * std::max(d1, d2) / a.sound_speed + a.processing_delay;
      m.range1 = m1;
      m.range2 = m2;
      m.range_sigma1 = RangeSigma(d1, sensors);
      m.range_sigma2 = RangeSigma(d2, sensors);
      me.in_flight.push_back(m);
    } else {
      ++me.summary.messages_lost;
    }
  }
  // Relay duties: forward to every follower it serves.
  for (std::size_t j = 0; j < n; ++j) {
    Vehicle& f = vehicles_[j];
    if (f.relay != static_cast<int>(i) || j == i) continue;
    const double range = (Position(me) - Position(f)).norm();
    if (f.config->role == VehicleRole::kRelativePosition) {
      const std::size_t leader = static_cast<std::size_t>(f.leaders[0]);
      const HeldBroadcast& b = me.memory.broadcasts[leader];
      if (b.valid) {
        AcousticMessage m;
        m.kind = AcousticMessage::Kind::kBroadcast;
        m.t_valid = b.t_valid;
        m.t_arrival = t;
        m.broadcast = b.value;
        // Its own current estimate rides along (FilterTuning::relay_current): only an
        // upper-segment relay's estimate is a current (a ranges follower's is d).
        if (s_.realism.filters.relay_current && me.config->role == VehicleRole::kRelativePosition &&
            me.last.mode == TrialMode::kTracking) {
          const double sigma = s_.realism.filters.relay_current_sigma;
          m.has_current = true;
          m.current = Vector2<double>(Quantize(me.last.estimate(0), a.q_speed),
                                      Quantize(me.last.estimate(1), a.q_speed));
          m.current_covariance =
              me.last.estimate_covariance +
              Matrix2<double>::Identity() * (sigma * sigma + a.q_speed * a.q_speed / 12.0);
        }
        Send(j, m, range);
      }
      HeldFix& fl = me.memory.fixes[leader];
      HeldFix& ff = me.memory.fixes[j];
      // pL - p = (pL - pg)(t1) - (p - pg)(t2), each quantised for transmission. It equals
      // (pL - p)(t1) + (v_g - v_p)(t2 - t1): valid at t1, the leader's fix, with an error that
      // vanishes while the relay and the follower move alike. Only fixes of one TDMA cycle are
      // combined: with stale ones (after losses) the error grows with the age difference.
      // Each raw fix goes into one relayed fix at most: a held fix reused after a loss would
      // repeat its error (an outlier twice looks like two agreeing fixes).
      if (fl.valid && ff.valid && !fl.forwarded && !ff.forwarded &&
          std::abs(fl.t_valid - ff.t_valid) <= a.cycle) {
        fl.forwarded = true;
        ff.forwarded = true;
        AcousticMessage m;
        m.kind = AcousticMessage::Kind::kRelativeFix;
        m.t_valid = fl.t_valid;
        m.t_arrival = t;
        m.rel_I = Vector2<double>(Quantize(fl.fix.rel_I(0) - ff.fix.rel_I(0), a.q_position),
                                  Quantize(fl.fix.rel_I(1) - ff.fix.rel_I(1), a.q_position));
        m.covariance = fl.fix.covariance + ff.fix.covariance +
                       Matrix2<double>::Identity() * (a.q_position * a.q_position / 12.0);
        Send(j, m, range);
      }
    } else {
      // The frame of the lower segment: baseline and psi_M from the relay's fixes of the two
      // leaders (or its own position if it is one of them), and the disambiguation bit.
      const std::size_t l1 = static_cast<std::size_t>(f.leaders[0]);
      const std::size_t l2 = static_cast<std::size_t>(f.leaders[1]);
      auto relative = [&](std::size_t l) -> Vector2<double> {
        return l == i ? Vector2<double>::Zero() : Fix(i, l).rel_I;
      };
      const Vector2<double> baseline = relative(l1) - relative(l2);  // p1 - p2
      AcousticMessage m;
      m.kind = AcousticMessage::Kind::kFrame;
      m.t_valid = t;
      m.t_arrival = t;
      m.baseline = Quantize(baseline.norm(), a.q_range);
      m.psi_M = Quantize(std::atan2(baseline(1), baseline(0)), a.q_angle);
      m.side =
          CalcDisambiguationSide(Position(vehicles_[l1]), Position(vehicles_[l2]), Position(f));
      Send(j, m, range);
    }
  }
}

// The target a follower with perfect information would track: strategy 3 fed with the
// leader's nominal broadcasts and the true relative position; the ranges target from the
// true leaders.
void SeaTrial::UpdateTruth(std::size_t i, double t) {
  Vehicle& v = vehicles_[i];
  const Vector2<double> p = Position(v);
  const double psi = v.state(2);
  if (v.config->role == VehicleRole::kLeader) {
    const PathSample<double> target = mission_.Evaluate(t);
    v.true_pd = target.pd_I;
    v.true_e = Rotation(psi).transpose() * (p - target.pd_I);
    v.segment = target.segment;
    return;
  }
  v.segment = mission_.Evaluate(t).segment;
  if (v.config->role == VehicleRole::kRelativePosition) {
    const Vehicle& leader = vehicles_[static_cast<std::size_t>(v.leaders[0])];
    const PathSample<double> nominal = mission_.Evaluate(t);
    const LeaderBroadcast<double> perfect{nominal.pd_dot_I.norm(), nominal.chi, nominal.chi_dot};
    v.truth->AddBroadcast(t, perfect);
    const Vector2<double> usbl_B = Rotation(psi).transpose() * (Position(leader) - p);
    const FormationTarget<double> target = v.truth_thesis
                                               ? v.truth_thesis->Step(t, perfect, usbl_B, psi)
                                               : v.truth->CalcTarget(usbl_B, psi);
    v.true_e = target.e;
    v.true_pd = p - Rotation(psi) * target.e;
    v.estimate_error =
        v.last.mode == TrialMode::kTracking ? (v.last.estimate - v.current).norm() : -1.0;
    return;
  }
  const Vector2<double> p1 = Position(vehicles_[static_cast<std::size_t>(v.leaders[0])]);
  const Vector2<double> p2 = Position(vehicles_[static_cast<std::size_t>(v.leaders[1])]);
  const Vector2<double> b = p1 - p2;
  v.true_pd = 0.5 * (p1 + p2) + Rotation(std::atan2(b(1), b(0))) * v.config->follower.target_M;
  v.true_e = Rotation(psi).transpose() * (p - v.true_pd);
  const double period = 1.0 / s_.realism.control_rate;
  // d = pd_dot - Vc, pd_dot from the true target's motion over the last tick.
  v.estimate_error =
      v.has_previous_pd && v.last.mode == TrialMode::kTracking
          ? (v.last.estimate - ((v.true_pd - v.previous_pd) / period - v.current)).norm()
          : -1.0;
  v.previous_pd = v.true_pd;
  v.has_previous_pd = true;
}

void SeaTrial::Tick(std::size_t i, double t) {
  Vehicle& v = vehicles_[i];
  const SensorConfig& sensors = v.config->sensors;
  v.inbox.Clear();
  // Deliver what has arrived, in order of arrival.
  std::stable_sort(
      v.in_flight.begin(), v.in_flight.end(),
      [](const AcousticMessage& a, const AcousticMessage& b) { return a.t_arrival < b.t_arrival; });
  std::size_t delivered = 0;
  while (delivered < v.in_flight.size() && v.in_flight[delivered].t_arrival <= t + 1e-9) {
    v.inbox.Push(v.in_flight[delivered]);
    ++delivered;
  }
  v.summary.messages_delivered += static_cast<long>(delivered);
  v.in_flight.erase(v.in_flight.begin(), v.in_flight.begin() + static_cast<long>(delivered));
  // Own sensors.
  OwnSensors& own = v.own;
  own.psi = MeasureCompass(v.state(2), t, sensors, &v.sensor_rng);
  // The RPM follow the thrust the thrusters deliver (Sec. 3.5), saturated or not.
  own.u = MeasureSurge(v.state(3), ThrusterTau(v.config->thrusters, v.tau)(0), v.config->model,
                       sensors, &v.sensor_rng);
  own.r = MeasureYawRate(v.state(5), sensors, &v.sensor_rng);
  own.has_dvl = sensors.dvl;
  if (sensors.dvl) {
    const Vector2<double> ground =
        Rotation(v.state(2)) * Vector2<double>(v.state(3), v.state(4)) + v.current;
    own.dvl_I = MeasureDvl(ground, sensors, &v.sensor_rng);
  }
  own.has_gps = false;
  if (v.config->role == VehicleRole::kLeader && t + 1e-9 >= v.next_gps) {
    own.has_gps = true;
    own.gps = MeasureGps(Position(v), sensors, &v.sensor_rng);
    v.next_gps += 1.0 / sensors.gps_rate;
  }
  v.last = v.loop->Step(t, own, v.inbox);
  v.tau = v.last.tau;
}

SimulationResult SeaTrial::Run(const SimulationProgress& progress) {
  const double dt = s_.dt;
  const double duration = EffectiveDuration(s_);
  const long steps = static_cast<long>(std::ceil(duration / dt - 1e-9));
  const long output_every = std::max(1L, std::lround(1.0 / (s_.output_rate * dt)));
  const long tick_every = std::max(1L, std::lround(1.0 / (s_.realism.control_rate * dt)));
  const AcousticConfig& a = s_.realism.acoustic;
  const int slots = static_cast<int>(vehicles_.size());

  SimulationResult result;
  result.scenario = s_.name;
  result.dt = dt;
  result.duration = static_cast<double>(steps) * dt;
  for (const Vehicle& v : vehicles_) {
    const VehicleConfig& c = *v.config;
    result.AddVehicleColumns(c.name,
                             {VehicleSignals(), FollowerSignals(c.role), TrialSignals(c.role)});
    ControllerTiming timing = DescribeControllerTiming(s_, c);
    result.vehicles.push_back({c.name,
                               std::string(ToString(c.role)),
                               std::string(ToString(c.controller)),
                               std::move(timing.outer),
                               std::move(timing.inner),
                               {},
                               {}});
    if (c.role == VehicleRole::kRelativePosition) {
      const std::string relay = c.follower.relay.empty() ? "" : c.follower.relay + " -> ";
      result.information_flow.push_back(c.follower.follows[0] + " -> " + relay + c.name +
                                        ": broadcast (V_L, chi_L, w_L), every TDMA cycle");
      result.information_flow.push_back((c.follower.relay.empty() ? c.name : c.follower.relay) +
                                        " USBL -> " + c.name + ": position of " +
                                        c.follower.follows[0] + " relative to " + c.name);
      if (!c.follower.relay.empty() && s_.realism.filters.relay_current &&
          s_.vehicles[static_cast<std::size_t>(FindVehicle(s_, c.follower.relay))].role ==
              VehicleRole::kRelativePosition) {
        result.information_flow.push_back(
            c.follower.relay + " -> " + c.name + ": " + c.follower.relay +
            "'s current estimate Vc_hat and its covariance (relay_current), every TDMA cycle");
      }
    } else if (c.role == VehicleRole::kRanges) {
      result.information_flow.push_back(c.name + " interrogates " + c.follower.follows[0] + ", " +
                                        c.follower.follows[1] +
                                        ": ranges d1, d2, every TDMA cycle");
      const std::string source =
          c.follower.relay.empty() ? c.follower.follows[0] : c.follower.relay;
      result.information_flow.push_back(source + " -> " + c.name +
                                        ": psi_M, baseline d, disambiguation bit");
    }
  }
  result.columns.assign(result.column_names.size(), {});
  // Every output_every-th step and the last one: a run whose steps are not a whole number of
  // rows has one more (S3: 36,567 steps, 3,658 rows). Reserving one row short made every column
  // reallocate to twice its size at the last row (1.5 GB for 1000 vehicles).
  const std::size_t rows =
      static_cast<std::size_t>(steps / output_every + 1 + (steps % output_every != 0 ? 1 : 0));
  result.time.reserve(rows);
  for (auto& c : result.columns) c.reserve(rows);
  std::vector<SegmentStats> stats(vehicles_.size());

  auto record = [&](double t) {
    result.time.push_back(t);
    std::size_t col = 0;
    for (const Vehicle& v : vehicles_) {
      const State& x = v.state;
      const TrialOutput& c = v.last;
      const ThrusterOutput thrust = ApplyThrusters(v.config->thrusters, c.tau);
      const auto values =
          VehicleSignalValues(x, c.u_d, c.r_d, c.psi_d, v.true_e, v.true_pd,
                              Vector2<double>(c.u_d, c.r_d), c.tau, v.segment, thrust);
      for (double value : values) result.columns[col++].push_back(value);
      const VehicleRole role = v.config->role;
      if (role == VehicleRole::kRelativePosition) {
        for (double value : {c.estimate(0), c.estimate(1), c.pd_dot_I(0), c.pd_dot_I(1)})
          result.columns[col++].push_back(value);
      } else if (role == VehicleRole::kRanges) {
        for (double value : {c.estimate(0), c.estimate(1), c.Mp(0), c.Mp(1),
                             static_cast<double>(c.localisation)}) {
          result.columns[col++].push_back(value);
        }
      }
      const double mode = static_cast<double>(c.mode);
      if (role == VehicleRole::kLeader) {
        for (double value : {c.p_hat(0), c.p_hat(1), v.own.u, mode})
          result.columns[col++].push_back(value);
      } else {
        // The position the follower believes it has: the true leader (or target) plus its estimate.
        const Vector2<double> reference =
            role == VehicleRole::kRelativePosition
                ? Position(vehicles_[static_cast<std::size_t>(v.leaders[0])])
                : v.true_pd;
        const Vector2<double> p_hat =
            c.mode == TrialMode::kTracking ? Vector2<double>(reference + c.rel_hat) : Position(v);
        const TrialCounters& k = v.loop->counters();
        const double fused = static_cast<double>(k.relative.fused);
        const double rejected = static_cast<double>(k.relative.rejected_outlier);
        for (double value : {c.e(0), c.e(1), p_hat(0), p_hat(1), v.own.u, fused, rejected, mode}) {
          result.columns[col++].push_back(value);
        }
      }
    }
  };

  std::vector<double> next_slot(vehicles_.size());
  for (int i = 0; i < slots; ++i) next_slot[static_cast<std::size_t>(i)] = SlotTime(a, 0, i, slots);
  for (long k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    if (progress && k % kProgressSteps == 0 && k > 0) progress(t, duration);
    for (std::size_t i = 0; i < vehicles_.size(); ++i) {
      while (t + 1e-9 >= next_slot[i]) {
        Transmit(i, t);
        next_slot[i] += a.cycle;
      }
    }
    if (k % tick_every == 0) {
      for (std::size_t i = 0; i < vehicles_.size(); ++i) {
        Tick(i, t);
        UpdateTruth(i, t);
        const Vehicle& v = vehicles_[i];
        stats[i].Add(mission_.mission(), v.segment, t, v.true_e.norm(), v.state(3) - v.last.u_d,
                     v.state(5) - v.last.r_d, v.estimate_error);
      }
    }
    if (k % output_every == 0 || k == steps) record(t);
    if (k == steps) break;
    bool diverged = false;
    const FaultConfig& faults = s_.realism.faults;
    for (Vehicle& v : vehicles_) {
      // A sudden change of the current (fault injection) acts on every vehicle in the current.
      if (v.config->in_current) {
        v.current = s_.current_I + (t + 1e-9 >= faults.current_step_time ? faults.current_step
                                                                         : Vector2<double>::Zero());
      }
      const Vector2<double> tau =
          ThrusterTau(v.config->thrusters, v.tau);  // the thrusters' forces (Sec. 3.5)
      const Vector2<double> current = v.current;
      const VehicleModel<double>& model = v.config->model;
      v.state = Rk4Step(
          [&](double, const State& x) { return CalcStateDerivative(model, x, tau, current); }, t,
          v.state, dt);
      if (!diverged && (!v.state.allFinite() || v.state.cwiseAbs().maxCoeff() > kDivergenceLimit)) {
        diverged = true;
        result.diverged = true;
        result.diverged_vehicle = v.config->name;
        result.diverged_time = t + dt;
      }
    }
    if (diverged) break;
  }
  if (result.diverged) result.duration = result.time.back();
  for (std::size_t i = 0; i < vehicles_.size(); ++i) {
    Vehicle& v = vehicles_[i];
    const TrialCounters& k = v.loop->counters();
    TrialSummary& out = v.summary;
    const FilterCounters* filters[] = {&k.relative, &k.path};
    for (const FilterCounters* f : filters) {
      out.fused += f->fused;
      out.rejected_outlier += f->rejected_outlier;
      out.too_old += f->too_old;
      out.from_future += f->from_future;
      out.not_finite += f->not_finite;
    }
    out.localisation_skipped = k.localisation_skipped;
    out.invalid_commands = k.invalid_commands;
    out.reinitialisations = k.reinitialisations;
    out.waiting_ticks = k.waiting_ticks;
    out.sensor_faults = k.sensor_faults;
    result.vehicles[i].trial = out;
    result.vehicles[i].segments = stats[i].Finish();
  }
  return result;
}

}  // namespace

SimulationResult SimulateSeaTrial(const Scenario& scenario, const SimulationProgress& progress) {
  ValidateScenario(scenario);
  if (!scenario.realism.enabled) {
    ThrowParameterError("realism.enabled", "false",
                        "SimulateSeaTrial runs scenarios with realism enabled");
  }
  // The RK4 stage lambda of a vehicle holds its torques: a zero-order hold.
  SeaTrial trial(scenario);
  return trial.Run(progress);
}

}  // namespace shoal
