#include "checks/soak/soak.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <functional>
#include <iterator>
#include <limits>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "checks/parallel/thread_pool.h"
#include "core/comms/random.h"
#include "core/common/validate.h"
#include "core/guidance/mission.h"
#include "core/io/atomic_file.h"
#include "core/io/svg_plot.h"
#include "core/math/scalar.h"
#include "core/sim/simulation.h"
#include "core/io/json_number.h"

namespace shoal::soak {

namespace {

using Json = nlohmann::ordered_json;

constexpr double kDegToRad = math::kPi / 180.0;

// The acceptance's combined case: loss and outliers throughout (issue 9).
constexpr double kCombinedLoss = 0.2;
constexpr double kCombinedOutliers = 0.05;

// Evaluation window of a step fault's excursion (s): the peak after the onset is searched in
// [onset, onset + kStepWindow].
constexpr double kStepWindow = 120.0;

constexpr FaultKind kAllKinds[] = {
    FaultKind::kBaseline,    FaultKind::kLoss,        FaultKind::kOutliers,   FaultKind::kDropout,
    FaultKind::kCompassBias, FaultKind::kCurrentStep, FaultKind::kLeaderStop, FaultKind::kCombined};

// JSON has no NaN: a non-finite number is written as null.

std::string Fixed(double v, int digits) {
  if (!std::isfinite(v)) return "-";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, v);
  return buffer;
}

std::string Compact(double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%g", v);
  return buffer;
}

bool OnStraight(const Mission& mission, double segment) {
  if (!std::isfinite(segment) || segment < 0.0) return false;
  const auto j = static_cast<std::size_t>(segment);
  return j < mission.segments().size() && mission.segments()[j].kind == SegmentSpec::Kind::kLine;
}

// The time the recovery is measured from: the fault's end, or a step's onset.
double ReferenceTime(const SoakFormation& f, const FaultLevel& fault) {
  switch (fault.kind) {
    case FaultKind::kDropout:
    case FaultKind::kCombined:
    case FaultKind::kLeaderStop:
      return f.fault_time + fault.level;
    default:
      return f.fault_time;
  }
}

bool IsStep(FaultKind kind) {
  return kind == FaultKind::kCompassBias || kind == FaultKind::kCurrentStep;
}

std::string Label(const LevelResult& level) {
  if (level.fault.kind == FaultKind::kBaseline) return level.formation + " baseline";
  return level.formation + " " + std::string(ToString(level.fault.kind)) + " " +
         Compact(level.fault.level) +
         (level.fault.kind == FaultKind::kLoss || level.fault.kind == FaultKind::kOutliers
              ? ""
              : " " + std::string(LevelUnit(level.fault.kind)));
}

}  // namespace

std::string_view ToString(FaultKind kind) {
  switch (kind) {
    case FaultKind::kBaseline:
      return "baseline";
    case FaultKind::kLoss:
      return "loss";
    case FaultKind::kOutliers:
      return "outliers";
    case FaultKind::kDropout:
      return "dropout";
    case FaultKind::kCompassBias:
      return "compass-bias";
    case FaultKind::kCurrentStep:
      return "current-step";
    case FaultKind::kLeaderStop:
      return "leader-stop";
    case FaultKind::kCombined:
      return "combined";
  }
  return "?";
}

std::string_view LevelUnit(FaultKind kind) {
  switch (kind) {
    case FaultKind::kBaseline:
      return "-";
    case FaultKind::kLoss:
    case FaultKind::kOutliers:
      return "probability";
    case FaultKind::kDropout:
    case FaultKind::kLeaderStop:
    case FaultKind::kCombined:
      return "s";
    case FaultKind::kCompassBias:
      return "deg";
    case FaultKind::kCurrentStep:
      return "m/s";
  }
  return "?";
}

FaultKind ParseFaultKind(std::string_view text, std::string_view option) {
  std::string allowed;
  for (FaultKind k : kAllKinds) {
    if (ToString(k) == text) return k;
    if (k != FaultKind::kBaseline)
      allowed += (allowed.empty() ? "" : ", ") + std::string(ToString(k));
  }
  ThrowParameterError(option, text, "unknown fault kind; allowed: " + allowed);
}

bool HasRecovery(FaultKind kind) {
  return kind == FaultKind::kDropout || kind == FaultKind::kCombined ||
         kind == FaultKind::kLeaderStop || IsStep(kind);
}

void ValidateFaultLevel(const FaultLevel& fault, std::string_view option) {
  const std::string value = std::string(ToString(fault.kind)) + "=" + FormatValue(fault.level);
  if (!std::isfinite(fault.level)) ThrowParameterError(option, value, "the level must be finite");
  switch (fault.kind) {
    case FaultKind::kBaseline:
      if (fault.level != 0.0) ThrowParameterError(option, value, "the baseline has no level (0)");
      break;
    case FaultKind::kLoss:
    case FaultKind::kOutliers:
      if (fault.level < 0.0 || fault.level > 1.0)
        ThrowParameterError(option, value, "a probability in [0, 1]");
      break;
    case FaultKind::kDropout:
    case FaultKind::kLeaderStop:
    case FaultKind::kCombined:
      if (fault.level <= 0.0) ThrowParameterError(option, value, "a duration > 0 s");
      break;
    case FaultKind::kCompassBias:
      if (std::abs(fault.level) > 180.0)
        ThrowParameterError(option, value, "a bias step in [-180, 180] deg");
      break;
    case FaultKind::kCurrentStep:
      if (std::abs(fault.level) > 2.0)
        ThrowParameterError(option, value, "a current step with |level| <= 2 m/s");
      break;
  }
}

const std::vector<std::string>& SoakFormationKeys() {
  static const std::vector<std::string> kKeys = {"S4", "S4-morph", "S3"};
  return kKeys;
}

SoakFormation MakeSoakFormation(std::string_view key) {
  SoakFormation f;
  f.key = std::string(key);
  if (key == "S4" || key == "S4-morph") {
    // The first straight runs from 0 to 250 s; the start-up transient is over by 120 s. The soak
    // tries shoal's implementation, improvements included: S4-improved (the relayed current is what
    // lets the LSV recover from a dropout, docs/realism.md).
    f.scenario = MakeBuiltinScenario(std::string(key) + "-improved");
    f.transient = 120.0;
    f.fault_time = 130.0;
    return f;
  }
  if (key == "S3") {
    // S3 under the implementation of Ch. 6. Its straights run 0-80 s, 142.8-222.8 s and
    // 285.6-365.6 s; the faults start on the second one.
    f.scenario = MakeBuiltinScenario("S3");
    f.scenario.realism.enabled = true;
    f.scenario.dt = 0.02;
    f.scenario.output_rate = 5.0;
    for (VehicleConfig& v : f.scenario.vehicles) {
      v.controller = ControllerKind::kHeadingSurge;
      v.control_rate = 0.0;
    }
    f.scenario.vehicles[static_cast<std::size_t>(FindVehicle(f.scenario, "v2"))].sensors.dvl = true;
    f.transient = 120.0;
    f.fault_time = 145.0;
    return f;
  }
  std::string known;
  for (const std::string& k : SoakFormationKeys()) known += (known.empty() ? "" : ", ") + k;
  ThrowParameterError("formation", key, "unknown soak formation; allowed: " + known);
}

Scenario MakeSoakScenario(const SoakFormation& formation, const FaultLevel& fault,
                          std::uint64_t seed, double duration) {
  ValidateFaultLevel(fault, "fault");
  Scenario s = formation.scenario;
  s.realism.seed = seed;
  s.duration = duration;
  const double t = formation.fault_time;
  AcousticConfig& net = s.realism.acoustic;
  auto outliers = [&](double p) {
    for (VehicleConfig& v : s.vehicles) v.sensors.usbl_outlier_probability = p;
  };
  switch (fault.kind) {
    case FaultKind::kBaseline:
      break;
    case FaultKind::kLoss:
      net.loss_probability = fault.level;
      break;
    case FaultKind::kOutliers:
      outliers(fault.level);
      break;
    case FaultKind::kCombined:
      net.loss_probability = kCombinedLoss;
      outliers(kCombinedOutliers);
      [[fallthrough]];
    case FaultKind::kDropout:
      net.burst_start = t;
      net.burst_duration = fault.level;
      break;
    case FaultKind::kCompassBias:
      for (VehicleConfig& v : s.vehicles) {
        if (v.role == VehicleRole::kLeader) continue;
        v.sensors.compass_bias_step = fault.level * kDegToRad;
        v.sensors.compass_bias_time = t;
      }
      break;
    case FaultKind::kCurrentStep:
      s.realism.faults.current_step_time = t;
      s.realism.faults.current_step = Vector2<double>(fault.level, 0.0);  // towards North
      break;
    case FaultKind::kLeaderStop:
      s.realism.faults.leader_stop_time = t;
      s.realism.faults.leader_stop_duration = fault.level;
      break;
  }
  return s;
}

SoakOptions FullSoakOptions() {
  SoakOptions o;
  o.formations = SoakFormationKeys();
  o.seeds = 10;
  for (double p : {0.1, 0.2, 0.3, 0.5}) o.faults.push_back({FaultKind::kLoss, p});
  for (double p : {0.02, 0.05, 0.1}) o.faults.push_back({FaultKind::kOutliers, p});
  for (double d : {10.0, 30.0, 60.0, 120.0}) o.faults.push_back({FaultKind::kDropout, d});
  for (double b : {2.0, 5.0, 10.0}) o.faults.push_back({FaultKind::kCompassBias, b});
  for (double c : {0.1, 0.2}) o.faults.push_back({FaultKind::kCurrentStep, c});
  for (double d : {30.0, 60.0}) o.faults.push_back({FaultKind::kLeaderStop, d});
  o.faults.push_back({FaultKind::kCombined, 60.0});
  return o;
}

SoakOptions ShortSoakOptions() {
  SoakOptions o;
  o.formations = {"S4"};
  o.seeds = 1;
  o.duration = 300.0;
  o.faults = {{FaultKind::kLoss, 0.2},        {FaultKind::kLoss, 0.5},
              {FaultKind::kOutliers, 0.05},   {FaultKind::kOutliers, 0.1},
              {FaultKind::kDropout, 60.0},    {FaultKind::kDropout, 120.0},
              {FaultKind::kCompassBias, 5.0}, {FaultKind::kCurrentStep, 0.2},
              {FaultKind::kLeaderStop, 30.0}, {FaultKind::kCombined, 60.0}};
  return o;
}

void ValidateSoakOptions(const SoakOptions& o) {
  if (o.formations.empty()) ThrowParameterError("--formation", "(none)", "at least one formation");
  for (const std::string& key : o.formations) {
    const auto& keys = SoakFormationKeys();
    if (std::find(keys.begin(), keys.end(), key) == keys.end()) {
      std::string known;
      for (const std::string& k : keys) known += (known.empty() ? "" : ", ") + k;
      ThrowParameterError("--formation", key, "unknown soak formation; allowed: " + known);
    }
    if (std::count(o.formations.begin(), o.formations.end(), key) > 1) {
      ThrowParameterError("--formation", key, "each formation at most once");
    }
  }
  for (const FaultLevel& f : o.faults) {
    if (f.kind == FaultKind::kBaseline) {
      ThrowParameterError("--fault", "baseline", "the baseline always runs; list faults only");
    }
    ValidateFaultLevel(f, "--fault");
  }
  if (o.seeds < 1 || o.seeds > 1000)
    ThrowParameterError("--seeds", std::to_string(o.seeds), "must be in [1, 1000]");
  // Run j's realism.seed is RunSeed(base_seed, j) (core/comms/random.h), always a scenario file's
  // seed; the base itself is one too (the tool's one seed type, [0, 2^53]).
  constexpr std::uint64_t kMaxSeed = 1ULL << 53;
  if (o.base_seed > kMaxSeed) {
    ThrowParameterError("--seed", std::to_string(o.base_seed), "must be in [0, 2^53]");
  }
  if (o.threads < 0 || o.threads > 1024) {
    ThrowParameterError("--threads", std::to_string(o.threads),
                        "must be in [0, 1024] (0 = the hardware's)");
  }
  if (!std::isfinite(o.duration) || o.duration < 0.0 || (o.duration > 0.0 && o.duration < 10.0)) {
    ThrowParameterError("--duration", FormatValue(o.duration),
                        "must be 0 (the whole mission) or >= 10 s");
  }
  if (!std::isfinite(o.threshold_floor) || o.threshold_floor <= 0.0) {
    ThrowParameterError("--threshold-floor", FormatValue(o.threshold_floor), "must be > 0 m");
  }
  if (!std::isfinite(o.threshold_factor) || o.threshold_factor < 0.0) {
    ThrowParameterError("--threshold-factor", FormatValue(o.threshold_factor), "must be >= 0");
  }
  if (!std::isfinite(o.recovery_hold_cycles) || o.recovery_hold_cycles <= 0.0) {
    ThrowParameterError("--hold-cycles", FormatValue(o.recovery_hold_cycles),
                        "must be > 0 TDMA cycles");
  }
  const AcceptanceCriteria& a = o.acceptance;
  RequireFinite("acceptance.max_loss", a.max_loss);
  RequireFinite("acceptance.max_outliers", a.max_outliers);
  RequirePositive("acceptance.peak_limit", a.peak_limit);
  RequirePositive("acceptance.dropout", a.dropout);
  RequirePositive("acceptance.recovery_cycles", a.recovery_cycles);
}

RunMetrics MeasureRun(const SoakFormation& formation, const FaultLevel& fault,
                      const Scenario& scenario, const SimulationResult& result,
                      const std::vector<double>& baseline_peaks, const SoakOptions& options) {
  RunMetrics m;
  m.seed = scenario.realism.seed;
  m.diverged = result.diverged;
  m.duration = result.time.empty() ? 0.0 : result.time.back();
  for (double t : result.time) m.nan = m.nan || !std::isfinite(t);
  for (const std::vector<double>& column : result.columns) {
    for (double v : column) m.nan = m.nan || !std::isfinite(v);
  }
  for (const VehicleSummary& v : result.vehicles) {
    m.messages_lost += v.trial.messages_lost;
    m.rejected_outlier += v.trial.rejected_outlier;
    m.reinitialisations += v.trial.reinitialisations;
    m.outliers_injected += v.trial.outliers_injected;
    m.invalid_commands += v.trial.invalid_commands;
  }

  const Mission mission(scenario.mission);
  std::vector<const std::vector<double>*> errors;
  double sum_squares = 0.0;
  long samples = 0;
  for (const VehicleConfig& v : scenario.vehicles) {
    if (v.role == VehicleRole::kLeader) continue;
    FollowerMetrics f;
    f.name = v.name;
    f.role = std::string(ToString(v.role));
    const std::vector<double>& e = result.Series(v.name, Signal::kE);
    const std::vector<double>& segment = result.Series(v.name, Signal::kSegment);
    double squares = 0.0;
    long n = 0;
    for (std::size_t k = 0; k < result.time.size(); ++k) {
      if (result.time[k] < formation.transient || !OnStraight(mission, segment[k])) continue;
      // A non-finite error counts as unbounded (and is flagged as NaN above).
      const double value = std::isfinite(e[k]) ? e[k] : std::numeric_limits<double>::infinity();
      f.peak_e = std::max(f.peak_e, value);
      squares += value * value;
      ++n;
    }
    f.rms_e = n > 0 ? std::sqrt(squares / static_cast<double>(n)) : 0.0;
    sum_squares += squares;
    samples += n;
    m.peak_e = std::max(m.peak_e, f.peak_e);
    m.followers.push_back(f);
    errors.push_back(&e);
  }
  m.rms_e = samples > 0 ? std::sqrt(sum_squares / static_cast<double>(samples)) : 0.0;
  for (std::size_t i = 0; i < m.followers.size(); ++i) {
    const double reference = baseline_peaks.empty() ? m.followers[i].peak_e : baseline_peaks.at(i);
    m.followers[i].threshold =
        std::max(options.threshold_floor, options.threshold_factor * reference);
  }

  m.has_recovery = HasRecovery(fault.kind);
  if (!m.has_recovery || result.time.empty()) return m;
  m.t_ref = ReferenceTime(formation, fault);
  const std::vector<double>& t = result.time;
  // The worst follower relative to its threshold at sample k.
  auto ratio = [&](std::size_t k) {
    double worst = 0.0;
    for (std::size_t i = 0; i < errors.size(); ++i) {
      const double e = (*errors[i])[k];
      worst = std::max(worst, std::isfinite(e) ? e / m.followers[i].threshold
                                               : std::numeric_limits<double>::infinity());
    }
    return worst;
  };
  std::size_t k0 = 0;
  while (k0 < t.size() && t[k0] < m.t_ref - 1e-9) ++k0;
  if (k0 == t.size()) return m;  // the fault ends after the run: not recovered
  if (IsStep(fault.kind)) {
    // A step's excursion: the recovery is measured after its worst point, if it left the band.
    std::size_t worst = k0;
    for (std::size_t k = k0; k < t.size() && t[k] <= m.t_ref + kStepWindow; ++k) {
      if (ratio(k) > ratio(worst)) worst = k;
    }
    if (ratio(worst) <= 1.0) {
      m.recovered = true;
      m.recovery_time = 0.0;
      return m;
    }
    k0 = worst;
  }
  const double hold = options.recovery_hold_cycles * scenario.realism.acoustic.cycle;
  // The first sample from which every follower stays under its threshold for `hold` seconds.
  std::size_t start = k0;
  for (std::size_t k = k0; k < t.size(); ++k) {
    if (ratio(k) > 1.0) {
      start = k + 1;
      continue;
    }
    if (t[k] - t[start] >= hold - 1e-9) {
      m.recovered = true;
      m.recovery_time = std::max(0.0, t[start] - m.t_ref);
      return m;
    }
  }
  return m;
}

AcceptanceResult EvaluateAcceptance(const std::vector<LevelResult>& levels,
                                    const SoakOptions& options) {
  AcceptanceResult a;
  const AcceptanceCriteria& c = options.acceptance;
  auto check = [&](bool ok, const std::string& text) {
    a.checked.push_back((ok ? "pass: " : "FAIL: ") + text);
    if (!ok) a.failures.push_back(text);
  };
  for (const LevelResult& level : levels) {
    if (level.nan || level.diverged) {
      check(false,
            Label(level) + ": " + (level.nan ? "a NaN in the time series" : "the run diverged"));
    }
  }
  if (a.failures.empty())
    check(true,
          "no NaN and no divergence in any of the " + std::to_string(levels.size()) + " levels");
  for (const LevelResult& level : levels) {
    if (std::find(c.formations.begin(), c.formations.end(), level.formation) == c.formations.end())
      continue;
    const FaultKind kind = level.fault.kind;
    const double x = level.fault.level;
    const bool bounded = kind == FaultKind::kBaseline ||
                         (kind == FaultKind::kLoss && x <= c.max_loss + 1e-12) ||
                         (kind == FaultKind::kOutliers && x <= c.max_outliers + 1e-12) ||
                         (kind == FaultKind::kCombined && std::abs(x - c.dropout) < 1e-9);
    if (bounded) {
      check(level.peak_e < c.peak_limit, Label(level) + ": peak |e| on straights " +
                                             Fixed(level.peak_e, 2) + " m < " +
                                             Compact(c.peak_limit) + " m");
    }
    if ((kind == FaultKind::kDropout || kind == FaultKind::kCombined) &&
        std::abs(x - c.dropout) < 1e-9) {
      const double cycle = MakeSoakFormation(level.formation).scenario.realism.acoustic.cycle;
      const double limit = c.recovery_cycles * cycle;
      check(level.recovered && level.recovery_time <= limit + 1e-9,
            Label(level) + ": recovered " +
                (level.recovered ? "in " + Fixed(level.recovery_time, 1) + " s"
                                 : std::string("never")) +
                ", within " + Compact(c.recovery_cycles) + " TDMA cycles = " + Compact(limit) +
                " s");
    }
  }
  a.passed = a.failures.empty();
  return a;
}

SoakReport RunSoak(const SoakOptions& options) {
  ValidateSoakOptions(options);
  const int threads = parallel::ThreadCount(options.threads);
  const auto seeds = static_cast<std::size_t>(options.seeds);
  std::vector<SoakFormation> formations;
  formations.reserve(options.formations.size());
  for (const std::string& key : options.formations) formations.push_back(MakeSoakFormation(key));
  auto seed_of = [&](std::size_t j) { return RunSeed(options.base_seed, j); };
  const FaultLevel baseline{FaultKind::kBaseline, 0.0};

  // Phase 1: the baselines (their peaks are the thresholds of phase 2).
  const std::vector<RunMetrics> base =
      parallel::ParallelMap<RunMetrics>(formations.size() * seeds, threads, [&](std::size_t i) {
        const SoakFormation& f = formations[i / seeds];
        const Scenario s = MakeSoakScenario(f, baseline, seed_of(i % seeds), options.duration);
        return MeasureRun(f, baseline, s, Simulate(s), {}, options);
      });
  // Phase 2: every fault level.
  const std::size_t per_formation = options.faults.size() * seeds;
  const std::vector<RunMetrics> faulty = parallel::ParallelMap<RunMetrics>(
      formations.size() * per_formation, threads, [&](std::size_t i) {
        const std::size_t fi = i / per_formation;
        const FaultLevel& fault = options.faults[(i % per_formation) / seeds];
        const std::size_t j = i % seeds;
        const SoakFormation& f = formations[fi];
        const Scenario s = MakeSoakScenario(f, fault, seed_of(j), options.duration);
        std::vector<double> peaks;
        for (const FollowerMetrics& b : base[fi * seeds + j].followers) peaks.push_back(b.peak_e);
        return MeasureRun(f, fault, s, Simulate(s), peaks, options);
      });

  SoakReport report;
  report.options = options;
  report.runs = static_cast<long>(base.size() + faulty.size());
  for (std::size_t fi = 0; fi < formations.size(); ++fi) {
    for (std::size_t li = 0; li <= options.faults.size(); ++li) {
      LevelResult level;
      level.formation = formations[fi].key;
      level.fault = li == 0 ? baseline : options.faults[li - 1];
      for (std::size_t j = 0; j < seeds; ++j) {
        level.runs.push_back(li == 0 ? base[fi * seeds + j]
                                     : faulty[fi * per_formation + (li - 1) * seeds + j]);
      }
      level.has_recovery = HasRecovery(level.fault.kind);
      level.recovered = level.has_recovery;
      double squares = 0.0;
      for (const RunMetrics& r : level.runs) {
        level.peak_e = std::max(level.peak_e, r.peak_e);
        squares += r.rms_e * r.rms_e;
        level.recovered = level.recovered && r.recovered;
        if (r.recovered) level.recovery_time = std::max(level.recovery_time, r.recovery_time);
        level.nan = level.nan || r.nan;
        level.diverged = level.diverged || r.diverged;
        level.messages_lost += r.messages_lost;
        level.rejected_outlier += r.rejected_outlier;
        level.reinitialisations += r.reinitialisations;
      }
      level.rms_e = std::sqrt(squares / static_cast<double>(seeds));
      std::vector<double> peaks;
      for (const RunMetrics& r : level.runs) {
        peaks.push_back(r.peak_e);
        if (!(r.peak_e < options.acceptance.peak_limit)) ++level.runs_over_limit;
      }
      std::sort(peaks.begin(), peaks.end());
      const std::size_t mid = peaks.size() / 2;
      level.median_peak_e =
          peaks.size() % 2 == 1 ? peaks[mid] : 0.5 * (peaks[mid - 1] + peaks[mid]);
      level.followers = level.runs.front().followers;
      for (std::size_t i = 0; i < level.followers.size(); ++i) {
        double follower_squares = 0.0;
        for (const RunMetrics& r : level.runs) {
          level.followers[i].peak_e = std::max(level.followers[i].peak_e, r.followers[i].peak_e);
          level.followers[i].threshold =
              std::min(level.followers[i].threshold, r.followers[i].threshold);
          follower_squares += r.followers[i].rms_e * r.followers[i].rms_e;
        }
        level.followers[i].rms_e = std::sqrt(follower_squares / static_cast<double>(seeds));
      }
      report.levels.push_back(std::move(level));
    }
  }
  report.acceptance = EvaluateAcceptance(report.levels, options);
  return report;
}

std::string FormatSoakJson(const SoakReport& report) {
  const SoakOptions& o = report.options;
  Json j;
  j["tool"] = "shoal soak";
  j["kind"] = "falsifier: a soak can show the acceptance failing, never prove it";
  Json opts;
  opts["formations"] = o.formations;
  opts["seeds"] = o.seeds;
  opts["base_seed"] = o.base_seed;
  opts["duration"] = o.duration;
  opts["threshold_floor"] = o.threshold_floor;
  opts["threshold_factor"] = o.threshold_factor;
  opts["recovery_hold_cycles"] = o.recovery_hold_cycles;
  Json faults = Json::array();
  for (const FaultLevel& f : o.faults)
    faults.push_back({{"kind", std::string(ToString(f.kind))}, {"level", f.level}});
  opts["faults"] = faults;
  opts["acceptance"] = {{"formations", o.acceptance.formations},
                        {"max_loss", o.acceptance.max_loss},
                        {"max_outliers", o.acceptance.max_outliers},
                        {"peak_limit", o.acceptance.peak_limit},
                        {"dropout", o.acceptance.dropout},
                        {"recovery_cycles", o.acceptance.recovery_cycles}};
  j["options"] = opts;
  j["runs"] = report.runs;
  Json formations = Json::array();
  for (const std::string& key : o.formations) {
    const SoakFormation f = MakeSoakFormation(key);
    formations.push_back({{"key", key},
                          {"scenario", f.scenario.name},
                          {"transient", f.transient},
                          {"fault_time", f.fault_time},
                          {"tdma_cycle", f.scenario.realism.acoustic.cycle}});
  }
  j["formations"] = formations;
  auto followers = [](const std::vector<FollowerMetrics>& list) {
    Json out = Json::array();
    for (const FollowerMetrics& f : list) {
      out.push_back({{"name", f.name},
                     {"role", f.role},
                     {"peak_e", io::JsonNumber<Json>(f.peak_e)},
                     {"rms_e", io::JsonNumber<Json>(f.rms_e)},
                     {"threshold", io::JsonNumber<Json>(f.threshold)}});
    }
    return out;
  };
  Json levels = Json::array();
  for (const LevelResult& l : report.levels) {
    Json level;
    level["formation"] = l.formation;
    level["fault"] = std::string(ToString(l.fault.kind));
    level["level"] = l.fault.level;
    level["unit"] = std::string(LevelUnit(l.fault.kind));
    level["peak_e"] = io::JsonNumber<Json>(l.peak_e);
    level["median_peak_e"] = io::JsonNumber<Json>(l.median_peak_e);
    level["runs_over_limit"] = l.runs_over_limit;
    level["rms_e"] = io::JsonNumber<Json>(l.rms_e);
    level["followers"] = followers(l.followers);
    if (l.has_recovery) {
      level["recovered"] = l.recovered;
      level["recovery_time"] = l.recovered ? io::JsonNumber<Json>(l.recovery_time) : Json();
    }
    level["nan"] = l.nan;
    level["diverged"] = l.diverged;
    level["messages_lost"] = l.messages_lost;
    level["rejected_outlier"] = l.rejected_outlier;
    level["reinitialisations"] = l.reinitialisations;
    Json runs = Json::array();
    for (const RunMetrics& r : l.runs) {
      Json run;
      run["seed"] = r.seed;
      run["peak_e"] = io::JsonNumber<Json>(r.peak_e);
      run["rms_e"] = io::JsonNumber<Json>(r.rms_e);
      run["followers"] = followers(r.followers);
      if (r.has_recovery) {
        run["t_ref"] = r.t_ref;
        run["recovered"] = r.recovered;
        run["recovery_time"] = r.recovered ? io::JsonNumber<Json>(r.recovery_time) : Json();
      }
      run["nan"] = r.nan;
      run["diverged"] = r.diverged;
      run["duration"] = r.duration;
      run["messages_lost"] = r.messages_lost;
      run["rejected_outlier"] = r.rejected_outlier;
      run["reinitialisations"] = r.reinitialisations;
      run["outliers_injected"] = r.outliers_injected;
      run["invalid_commands"] = r.invalid_commands;
      runs.push_back(run);
    }
    level["runs"] = runs;
    levels.push_back(level);
  }
  j["levels"] = levels;
  j["acceptance"] = {{"passed", report.acceptance.passed},
                     {"checked", report.acceptance.checked},
                     {"failures", report.acceptance.failures}};
  return j.dump(2) + "\n";
}

std::string FormatSoakMarkdown(const SoakReport& report) {
  const SoakOptions& o = report.options;
  std::ostringstream md;
  md << "| formation | fault | level | peak \\|e\\| (m) | median peak (m) | seeds >= "
     << Compact(o.acceptance.peak_limit)
     << " m | RMS \\|e\\| (m) | peak per follower (m) | recovery (s) | NaN | diverged | lost | "
        "rejected | re-inits |\n";
  md << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  const double n = static_cast<double>(o.seeds);
  for (const LevelResult& l : report.levels) {
    std::string per;
    for (const FollowerMetrics& f : l.followers)
      per += (per.empty() ? "" : ", ") + f.name + " " + Fixed(f.peak_e, 2);
    std::string level = "-";
    if (l.fault.kind != FaultKind::kBaseline) {
      level = l.fault.kind == FaultKind::kLoss || l.fault.kind == FaultKind::kOutliers
                  ? Compact(100.0 * l.fault.level) + "%"
                  : Compact(l.fault.level) + " " + std::string(LevelUnit(l.fault.kind));
    }
    const std::string recovery = !l.has_recovery ? "-"
                                 : l.recovered   ? Fixed(l.recovery_time, 1)
                                                 : "not recovered";
    md << "| " << l.formation << " | " << ToString(l.fault.kind) << " | " << level << " | "
       << Fixed(l.peak_e, 2) << " | " << Fixed(l.median_peak_e, 2) << " | " << l.runs_over_limit
       << "/" << o.seeds << " | " << Fixed(l.rms_e, 2) << " | " << per << " | " << recovery << " | "
       << (l.nan ? "**yes**" : "no") << " | " << (l.diverged ? "**yes**" : "no") << " | "
       << Fixed(static_cast<double>(l.messages_lost) / n, 0) << " | "
       << Fixed(static_cast<double>(l.rejected_outlier) / n, 0) << " | "
       << Fixed(static_cast<double>(l.reinitialisations) / n, 1) << " |\n";
  }
  md << "\n"
     << report.runs << " runs, " << o.seeds << " seed(s) per level (run j: realism.seed = RunSeed("
     << o.base_seed << ", j), listed in soak.json)"
     << (o.duration > 0.0 ? ", truncated to " + Compact(o.duration) + " s"
                          : std::string(", whole missions"))
     << "; peak and RMS of the followers' true |e| on straights after the start-up transient, max "
        "(peak) and "
        "RMS over the seeds; recovery: the worst seed's, to max("
     << Compact(o.threshold_floor) << " m, " << Compact(o.threshold_factor)
     << " x the baseline peak) held for " << Compact(o.recovery_hold_cycles)
     << " TDMA cycle(s); lost, rejected, re-inits: per run, summed over the vehicles.\n\n";
  md << "Acceptance (" << (report.acceptance.passed ? "passed" : "FAILED") << "):\n\n";
  for (const std::string& line : report.acceptance.checked) md << "- " << line << "\n";
  return md.str();
}

std::string RenderSoakSvg(const SoakReport& report) {
  static const char* kColors[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9"};
  const FaultKind kinds[] = {FaultKind::kLoss,        FaultKind::kOutliers,
                             FaultKind::kDropout,     FaultKind::kCompassBias,
                             FaultKind::kCurrentStep, FaultKind::kLeaderStop};
  std::vector<io::Panel> panels;
  for (const char* role : {"relative-position", "ranges"}) {
    const bool upper = std::string(role) == "relative-position";
    // Runaway seeds reach hundreds of metres: the axes are clipped so the bounded cases stay
    // legible.
    const double clip = upper ? 10.0 : 50.0;
    for (FaultKind kind : kinds) {
      io::Panel panel;
      panel.title = std::string(upper ? "Upper segment (USBL): " : "Lower segment (ranges): ") +
                    std::string(ToString(kind));
      panel.x_label = std::string(ToString(kind)) + " (" + std::string(LevelUnit(kind)) + ")";
      panel.y_label = "peak |e| (m), clipped at " + Compact(clip) + " m";
      double x_max = 0.0;
      for (std::size_t fi = 0; fi < report.options.formations.size(); ++fi) {
        const std::string& key = report.options.formations[fi];
        io::Series line;
        line.label = key + " (median seed)";
        line.color = kColors[fi % std::size(kColors)];
        io::Series dots;
        dots.label = key + " (worst seed)";
        dots.color = line.color;
        dots.markers = true;
        for (const LevelResult& l : report.levels) {
          if (l.formation != key || (l.fault.kind != kind && l.fault.kind != FaultKind::kBaseline))
            continue;
          double worst = -1.0;
          for (const FollowerMetrics& f : l.followers) {
            if (f.role == role) worst = std::max(worst, f.peak_e);
          }
          if (worst < 0.0) continue;
          // The median over the seeds of this segment's peak.
          std::vector<double> peaks;
          for (const RunMetrics& r : l.runs) {
            double peak = 0.0;
            for (const FollowerMetrics& f : r.followers) {
              if (f.role == role) peak = std::max(peak, f.peak_e);
            }
            peaks.push_back(peak);
          }
          std::sort(peaks.begin(), peaks.end());
          const std::size_t mid = peaks.size() / 2;
          line.x.push_back(l.fault.level);
          line.y.push_back(std::min(
              clip, peaks.size() % 2 == 1 ? peaks[mid] : 0.5 * (peaks[mid - 1] + peaks[mid])));
          dots.x.push_back(l.fault.level);
          dots.y.push_back(std::min(clip, worst));
          x_max = std::max(x_max, l.fault.level);
        }
        if (line.x.size() < 2) continue;  // the baseline alone: this kind was not run
        panel.series.push_back(line);
        panel.series.push_back(dots);
      }
      if (panel.series.empty()) continue;
      if (upper) {
        io::Series limit;
        limit.label = "acceptance " + Compact(report.options.acceptance.peak_limit) + " m";
        limit.x = {0.0, x_max};
        limit.y = {report.options.acceptance.peak_limit, report.options.acceptance.peak_limit};
        limit.color = "#999999";
        limit.dashed = true;
        panel.series.push_back(limit);
      }
      panels.push_back(panel);
    }
  }
  io::FigureOptions options;
  options.columns = 3;
  options.panel_width = 420;
  options.panel_height = 280;
  options.title =
      "shoal soak: peak true |e| on straights after the transient, median and worst of " +
      std::to_string(report.options.seeds) + " seed(s) (level 0 = the baseline)";
  if (panels.empty()) {
    io::Panel empty;
    empty.title = "no fault levels";
    panels.push_back(empty);
  }
  return io::RenderSvgFigure(panels, options);
}

std::vector<std::string> WriteSoakOutputs(const SoakReport& report, const std::string& dir) {
  namespace fs = std::filesystem;
  const fs::path base(dir);
  const std::string json = (base / "soak.json").string();
  const std::string md = (base / "soak.md").string();
  const std::string svg = (base / "soak.svg").string();
  // Render everything first: a failure leaves no file half-written or out of step.
  const std::string json_text = FormatSoakJson(report);
  const std::string md_text = "# shoal soak\n\n" + FormatSoakMarkdown(report);
  const std::string svg_text = RenderSoakSvg(report);
  io::WriteFileAtomically(json, json_text);
  io::WriteFileAtomically(md, md_text);
  io::WriteFileAtomically(svg, svg_text);
  return {json, md, svg};
}

}  // namespace shoal::soak
