#include "checks/montecarlo/montecarlo.h"

#include <algorithm>
#include <atomic>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <boost/math/distributions/students_t.hpp>
#include <nlohmann/json.hpp>

#include "checks/parallel/mpi_shard.h"
#include "checks/parallel/thread_pool.h"
#include "core/common/validate.h"
#include "core/comms/random.h"
#include "core/guidance/mission.h"
#include "core/io/atomic_file.h"
#include "core/io/svg_plot.h"
#include "core/io/json_number.h"

namespace shoal::montecarlo {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Student's t in double precision (Boost.Math, header-only; an overflow gives inf, not a throw).
using StudentT = boost::math::students_t_distribution<
    double, boost::math::policies::policy<
                boost::math::policies::promote_double<false>,
                boost::math::policies::overflow_error<boost::math::policies::ignore_error>>>;

void RequireDof(double dof) {
  if (!(dof >= 1.0) || !std::isfinite(dof)) {
    ThrowParameterError("degrees of freedom", FormatValue(dof), "must be finite and >= 1");
  }
}

bool OnStraight(const Mission& mission, double segment) {
  if (!std::isfinite(segment) || segment < 0.0) return false;
  const auto j = static_cast<std::size_t>(segment);
  return j < mission.segments().size() && mission.segments()[j].kind == SegmentSpec::Kind::kLine;
}

// "%a": exact, and strtod reads it back (nan and inf included).
std::string Hex(double x) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%a", x);
  return buffer;
}

nlohmann::json ToJson(const Statistics& s) {
  if (s.count == 0) return {{"count", 0}};
  return {{"count", s.count},
          {"mean", s.mean},
          {"stddev", s.stddev},
          {"ci_low", s.has_interval ? io::JsonNumber(s.ci_low) : nlohmann::json(nullptr)},
          {"ci_high", s.has_interval ? io::JsonNumber(s.ci_high) : nlohmann::json(nullptr)},
          {"median", s.median},
          {"q05", s.q05},
          {"q95", s.q95},
          {"min", s.min},
          {"max", s.max}};
}

struct MetricInfo {
  const char* key;    // in file names and JSON
  const char* title;  // in tables and figures
  const char* unit;
  Statistics VehicleStatistics::*stats;
  double (*value)(const VehicleRun&);
};

const std::vector<MetricInfo>& Metrics() {
  static const std::vector<MetricInfo> kMetrics = {
      {"rms_e", "RMS |e| on straights", "m", &VehicleStatistics::rms_e,
       [](const VehicleRun& v) { return v.rms_e; }},
      {"peak_e", "peak |e| on straights", "m", &VehicleStatistics::peak_e,
       [](const VehicleRun& v) { return v.peak_e; }},
      {"estimate", "RMS estimate error (Vc or d)", "m/s", &VehicleStatistics::estimate_rms,
       [](const VehicleRun& v) { return v.estimate_rms; }},
      {"lost_fraction", "fraction of messages lost", "-", &VehicleStatistics::lost_fraction,
       [](const VehicleRun& v) { return v.lost_fraction; }},
      {"rejected", "fixes rejected (gate)", "count", &VehicleStatistics::rejected,
       [](const VehicleRun& v) { return static_cast<double>(v.rejected); }},
  };
  return kMetrics;
}

std::string Fixed(double x, int digits) {
  if (!std::isfinite(x)) return "-";
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << x;
  std::string text = s.str();
  // A small negative number rounds to "-0.000": print 0.000.
  if (text[0] == '-' && text.find_first_not_of("-0.") == std::string::npos) text.erase(0, 1);
  return text;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

double StudentTCdf(double t, double dof) {
  RequireDof(dof);
  if (std::isnan(t)) return kNaN;
  if (std::isinf(t)) return t > 0.0 ? 1.0 : 0.0;
  return boost::math::cdf(StudentT(dof), t);
}

double StudentTQuantile(double p, double dof) {
  RequireDof(dof);
  if (!(p > 0.0 && p < 1.0)) ThrowParameterError("p", FormatValue(p), "must be in (0, 1)");
  if (p == 0.5) return 0.0;
  // The lower tail directly (1 - p would round for small p); the upper one through 1 - p, which is
  // exact for p >= 1/2: so t(1 - p) = -t(p) whenever 1 - p is exact, and small p keep full
  // precision.
  if (p < 0.5) return boost::math::quantile(StudentT(dof), p);
  return -boost::math::quantile(StudentT(dof), 1.0 - p);
}

double Quantile(const std::vector<double>& sorted, double p) {
  if (sorted.empty())
    ThrowParameterError("samples", "(empty)", "a quantile needs at least one sample");
  if (!(p >= 0.0 && p <= 1.0)) ThrowParameterError("p", FormatValue(p), "must be in [0, 1]");
  const double h = static_cast<double>(sorted.size() - 1) * p;
  const auto j = static_cast<std::size_t>(std::floor(h));
  if (j + 1 >= sorted.size()) return sorted.back();
  return sorted[j] + (h - static_cast<double>(j)) * (sorted[j + 1] - sorted[j]);
}

Statistics Summarise(const std::vector<double>& samples, double confidence) {
  if (!(confidence > 0.0 && confidence < 1.0)) {
    ThrowParameterError("confidence", FormatValue(confidence), "must be in (0, 1)");
  }
  std::vector<double> x;
  for (double v : samples) {
    if (std::isnan(v)) continue;
    if (!std::isfinite(v))
      ThrowParameterError("sample", FormatValue(v), "must be finite (NaN = not available)");
    x.push_back(v);
  }
  Statistics s;
  s.count = static_cast<int>(x.size());
  if (x.empty()) return s;
  const double n = static_cast<double>(x.size());
  double sum = 0.0;
  for (double v : x) sum += v;
  s.mean = sum / n;
  double squares = 0.0;
  for (double v : x) squares += (v - s.mean) * (v - s.mean);
  s.stddev = x.size() > 1 ? std::sqrt(squares / (n - 1.0)) : 0.0;
  if (x.size() > 1) {
    const double half =
        StudentTQuantile(0.5 * (1.0 + confidence), n - 1.0) * s.stddev / std::sqrt(n);
    s.has_interval = true;
    s.ci_low = s.mean - half;
    s.ci_high = s.mean + half;
  }
  std::sort(x.begin(), x.end());
  s.median = Quantile(x, 0.5);
  s.q05 = Quantile(x, 0.05);
  s.q95 = Quantile(x, 0.95);
  s.min = x.front();
  s.max = x.back();
  return s;
}

void ValidateOptions(const MonteCarloOptions& o) {
  if (o.runs < 2 || o.runs > 1000000) {
    ThrowParameterError(
        "--runs", std::to_string(o.runs),
        "must be an integer in [2, 1000000] (a confidence interval needs two runs)");
  }
  if (o.threads < 0 || o.threads > 1024) {
    ThrowParameterError("--threads", std::to_string(o.threads),
                        "must be in [0, 1024] (0 = the hardware's)");
  }
  if (!(o.transient >= 0.0) || !std::isfinite(o.transient)) {
    ThrowParameterError("--transient", FormatValue(o.transient), "must be finite and >= 0 (s)");
  }
  if (!(o.confidence > 0.0 && o.confidence < 1.0)) {
    ThrowParameterError("--confidence", FormatValue(o.confidence), "must be in (0, 1), e.g. 0.95");
  }
  if (o.loss && !(*o.loss >= 0.0 && *o.loss <= 1.0)) {
    ThrowParameterError("--loss", FormatValue(*o.loss), "must be a probability in [0, 1]");
  }
  if (o.outliers && !(*o.outliers >= 0.0 && *o.outliers <= 1.0)) {
    ThrowParameterError("--outliers", FormatValue(*o.outliers), "must be a probability in [0, 1]");
  }
}

Scenario PrepareScenario(const Scenario& scenario, const MonteCarloOptions& options) {
  ValidateOptions(options);
  if (!scenario.realism.enabled) {
    ThrowParameterError(
        "realism.enabled", "false",
        "shoal montecarlo needs a scenario with the Ch. 6 realism (realism.enabled: true, as in "
        "S4, S5, S6 and their -morph variants): the continuous simulations have no random draws");
  }
  Scenario s = scenario;
  if (options.loss) s.realism.acoustic.loss_probability = *options.loss;
  if (options.outliers) {
    for (VehicleConfig& v : s.vehicles) {
      v.sensors.usbl_outlier_probability = *options.outliers;
      v.sensors.range_outlier_probability = *options.outliers;
    }
  }
  ValidateScenario(s);
  const double duration = EffectiveDuration(s);
  if (!(options.transient < duration)) {
    ThrowParameterError("--transient", FormatValue(options.transient),
                        "must be below the run's duration (" + FormatValue(duration) +
                            " s): the metrics start there");
  }
  return s;
}

RunResult MeasureRun(const Scenario& scenario, const SimulationResult& result, double transient) {
  RunResult run;
  run.seed = scenario.realism.seed;
  run.diverged = result.diverged;
  run.duration = result.duration;
  const Mission mission(scenario.mission);
  const std::vector<double>& t = result.time;
  const FaultConfig& faults = scenario.realism.faults;
  for (std::size_t i = 0; i < scenario.vehicles.size(); ++i) {
    const VehicleConfig& config = scenario.vehicles[i];
    const TrialSummary& trial = result.vehicles.at(i).trial;
    const std::vector<double>& e = result.Series(i, Signal::kE);
    const std::vector<double>& segment = result.Series(i, Signal::kSegment);
    const std::vector<double>* mode =
        config.role == VehicleRole::kLeader ? nullptr : &result.Series(i, Signal::kMode);
    const std::vector<double>* est_x = nullptr;
    const std::vector<double>* est_y = nullptr;
    const std::vector<double>* pd_x = nullptr;
    const std::vector<double>* pd_y = nullptr;
    if (config.role == VehicleRole::kRelativePosition) {
      est_x = &result.Series(i, Signal::kVcHatX);
      est_y = &result.Series(i, Signal::kVcHatY);
    } else if (config.role == VehicleRole::kRanges) {
      est_x = &result.Series(i, Signal::kDHatX);
      est_y = &result.Series(i, Signal::kDHatY);
      pd_x = &result.Series(i, Signal::kPdX);
      pd_y = &result.Series(i, Signal::kPdY);
    }
    VehicleRun v;
    double e_squares = 0.0, estimate_squares = 0.0;
    long estimate_samples = 0;
    for (std::size_t k = 0; k < t.size(); ++k) {
      if (t[k] < transient || !OnStraight(mission, segment[k])) continue;
      const double value = std::isfinite(e[k]) ? e[k] : std::numeric_limits<double>::infinity();
      v.peak_e = std::max(v.peak_e, value);
      e_squares += value * value;
      ++v.samples;
      if (est_x == nullptr || (*mode)[k] != 0.0) continue;
      // The current the vehicle is in (sea_trial.cc: the scenario's, plus the fault step).
      Vector2<double> current = Vector2<double>::Zero();
      if (config.in_current) {
        current = scenario.current_I + (t[k] + 1e-9 >= faults.current_step_time
                                            ? faults.current_step
                                            : Vector2<double>::Zero());
      }
      Vector2<double> truth = current;
      if (pd_x != nullptr) {
        if (k == 0 || k + 1 >= t.size()) continue;
        const double h = t[k + 1] - t[k - 1];
        const Vector2<double> pd_dot(((*pd_x)[k + 1] - (*pd_x)[k - 1]) / h,
                                     ((*pd_y)[k + 1] - (*pd_y)[k - 1]) / h);
        truth = pd_dot - current;
      }
      const double error = std::hypot((*est_x)[k] - truth(0), (*est_y)[k] - truth(1));
      estimate_squares += error * error;
      ++estimate_samples;
    }
    v.rms_e = v.samples > 0 ? std::sqrt(e_squares / static_cast<double>(v.samples)) : kNaN;
    if (v.samples == 0) v.peak_e = kNaN;
    v.estimate_rms = estimate_samples > 0
                         ? std::sqrt(estimate_squares / static_cast<double>(estimate_samples))
                         : kNaN;
    v.messages_lost = trial.messages_lost;
    v.messages_delivered = trial.messages_delivered;
    const long addressed = trial.messages_lost + trial.messages_delivered;
    v.lost_fraction =
        addressed > 0 ? static_cast<double>(trial.messages_lost) / static_cast<double>(addressed)
                      : kNaN;
    v.rejected = trial.rejected_outlier;
    v.outliers_injected = trial.outliers_injected;
    v.reinitialisations = trial.reinitialisations;
    run.vehicles.push_back(v);
  }
  return run;
}

std::string SerialiseRun(const RunResult& run) {
  std::ostringstream s;
  s << run.seed << ' ' << (run.diverged ? 1 : 0) << ' ' << Hex(run.duration) << ' '
    << run.vehicles.size();
  for (const VehicleRun& v : run.vehicles) {
    s << ' ' << Hex(v.rms_e) << ' ' << Hex(v.peak_e) << ' ' << Hex(v.estimate_rms) << ' '
      << Hex(v.lost_fraction) << ' ' << v.rejected << ' ' << v.messages_lost << ' '
      << v.messages_delivered << ' ' << v.outliers_injected << ' ' << v.reinitialisations << ' '
      << v.samples;
  }
  return s.str();
}

RunResult ParseRun(const std::string& text, std::size_t vehicles) {
  std::istringstream in(text);
  auto fail = [&] {
    throw std::runtime_error("montecarlo: a malformed run from another MPI rank: \"" + text + "\"");
  };
  auto real = [&] {
    std::string token;
    if (!(in >> token)) fail();
    char* end = nullptr;
    const double x = std::strtod(token.c_str(), &end);
    if (end == token.c_str() || *end != '\0') fail();
    return x;
  };
  auto integer = [&]<typename I>(I* out) {
    if (!(in >> *out)) fail();
  };
  RunResult run;
  int diverged = 0;
  std::size_t count = 0;
  integer(&run.seed);
  integer(&diverged);
  run.diverged = diverged != 0;
  run.duration = real();
  integer(&count);
  if (count != vehicles) fail();
  for (std::size_t i = 0; i < count; ++i) {
    VehicleRun v;
    v.rms_e = real();
    v.peak_e = real();
    v.estimate_rms = real();
    v.lost_fraction = real();
    integer(&v.rejected);
    integer(&v.messages_lost);
    integer(&v.messages_delivered);
    integer(&v.outliers_injected);
    integer(&v.reinitialisations);
    integer(&v.samples);
    run.vehicles.push_back(v);
  }
  std::string rest;
  if (in >> rest) fail();
  return run;
}

MonteCarloResult RunMonteCarlo(const Scenario& scenario, const MonteCarloOptions& options,
                               const Progress& progress) {
  const Scenario prepared = PrepareScenario(scenario, options);
  const auto count = static_cast<std::size_t>(options.runs);
  const int threads = parallel::ThreadCount(options.threads);

  // This rank's runs on `threads` threads (checks/parallel/thread_pool.h), each into its slot; the
  // first failure by index is rethrown after every thread has stopped.
  auto local = [&](const std::vector<std::size_t>& mine) {
    std::mutex progress_mutex;
    int done = 0;
    return parallel::ParallelMap<std::string>(mine.size(), threads, [&](std::size_t j) {
      Scenario s = prepared;
      s.realism.seed = RunSeed(options.base_seed, mine[j]);
      std::string run = SerialiseRun(MeasureRun(s, Simulate(s), options.transient));
      // A progress callback that throws (the Python module's Ctrl-C) ends the Monte Carlo as a
      // failed run does.
      if (progress) {
        const std::lock_guard<std::mutex> lock(progress_mutex);
        progress(++done, static_cast<int>(mine.size()));
      }
      return run;
    });
  };
  // Every run goes through its text form, with one process too, so a single process and N ranks
  // build the result from the same bytes.
  const std::vector<std::string> texts = parallel::ShardedMap(count, local);

  MonteCarloResult result;
  result.scenario = prepared.name;
  result.options = options;
  result.duration = EffectiveDuration(prepared);
  for (const std::string& text : texts) {
    result.runs.push_back(ParseRun(text, prepared.vehicles.size()));
    if (result.runs.back().diverged) ++result.diverged_runs;
  }
  for (std::size_t i = 0; i < prepared.vehicles.size(); ++i) {
    VehicleStatistics v;
    v.name = prepared.vehicles[i].name;
    v.role = std::string(ToString(prepared.vehicles[i].role));
    for (const MetricInfo& m : Metrics()) {
      std::vector<double> samples;
      for (const RunResult& run : result.runs) samples.push_back(m.value(run.vehicles[i]));
      v.*m.stats = Summarise(samples, options.confidence);
    }
    result.vehicles.push_back(v);
  }
  return result;
}

std::string FormatJson(const MonteCarloResult& r) {
  nlohmann::json j;
  j["scenario"] = r.scenario;
  j["runs"] = r.options.runs;
  j["base_seed"] = r.options.base_seed;
  j["seed_rule"] =
      "run i: realism.seed = splitmix64 output i + 1 from base_seed (RunSeed, core/comms/random.h)";
  j["transient"] = r.options.transient;
  j["window"] = "samples with t >= transient on line segments (straights)";
  j["confidence"] = r.options.confidence;
  j["duration"] = r.duration;
  j["loss"] = r.options.loss ? nlohmann::json(*r.options.loss) : nlohmann::json(nullptr);
  j["outliers"] =
      r.options.outliers ? nlohmann::json(*r.options.outliers) : nlohmann::json(nullptr);
  j["diverged_runs"] = r.diverged_runs;
  j["vehicles"] = nlohmann::json::array();
  for (const VehicleStatistics& v : r.vehicles) {
    nlohmann::json stats;
    for (const MetricInfo& m : Metrics()) stats[m.key] = ToJson(v.*m.stats);
    j["vehicles"].push_back({{"name", v.name}, {"role", v.role}, {"statistics", stats}});
  }
  j["per_run"] = nlohmann::json::array();
  for (std::size_t k = 0; k < r.runs.size(); ++k) {
    const RunResult& run = r.runs[k];
    nlohmann::json vehicles = nlohmann::json::object();
    for (std::size_t i = 0; i < run.vehicles.size(); ++i) {
      const VehicleRun& v = run.vehicles[i];
      vehicles[r.vehicles[i].name] = {{"rms_e", io::JsonNumber(v.rms_e)},
                                      {"peak_e", io::JsonNumber(v.peak_e)},
                                      {"estimate", io::JsonNumber(v.estimate_rms)},
                                      {"lost_fraction", io::JsonNumber(v.lost_fraction)},
                                      {"rejected", v.rejected},
                                      {"messages_lost", v.messages_lost},
                                      {"messages_delivered", v.messages_delivered},
                                      {"outliers_injected", v.outliers_injected},
                                      {"reinitialisations", v.reinitialisations},
                                      {"samples", v.samples}};
    }
    j["per_run"].push_back(
        {{"run", k}, {"seed", run.seed}, {"diverged", run.diverged}, {"vehicles", vehicles}});
  }
  return j.dump(2) + "\n";
}

std::string FormatMarkdown(const MonteCarloResult& r) {
  std::ostringstream md;
  const int percent = static_cast<int>(std::lround(100.0 * r.options.confidence));
  md << "# Monte Carlo: " << r.scenario << "\n\n"
     << r.options.runs << " runs of " << Fixed(r.duration, 1) << " s, base seed "
     << r.options.base_seed
     << " (run i: realism.seed = RunSeed(base, i), listed in montecarlo.json)";
  if (r.options.loss) md << ", message loss " << FormatValue(*r.options.loss);
  if (r.options.outliers) md << ", outliers " << FormatValue(*r.options.outliers);
  md << ". Metrics on straights after t = " << FormatValue(r.options.transient) << " s; " << percent
     << "% CI: Student-t confidence interval of the mean over the runs. " << r.diverged_runs
     << " run(s) diverged.\n\n";
  md << "| Vehicle | Metric | Mean | " << percent
     << "% CI of the mean | SD | Median | 5% | 95% | Min | Max | Runs |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const VehicleStatistics& v : r.vehicles) {
    for (const MetricInfo& m : Metrics()) {
      const Statistics& s = v.*m.stats;
      if (s.count == 0) continue;
      const int digits =
          std::string(m.key) == "rejected" ? 1 : (std::string(m.unit) == "m/s" ? 4 : 3);
      std::string title;  // '|' would end the table cell
      for (const char c : std::string(m.title))
        title += c == '|' ? std::string("\\|") : std::string(1, c);
      md << "| " << v.name << " | " << title << " (" << m.unit << ") | " << Fixed(s.mean, digits)
         << " | ";
      if (s.has_interval) {
        md << "[" << Fixed(s.ci_low, digits) << ", " << Fixed(s.ci_high, digits) << "]";
      } else {
        md << "-";
      }
      md << " | " << Fixed(s.stddev, digits) << " | " << Fixed(s.median, digits) << " | "
         << Fixed(s.q05, digits) << " | " << Fixed(s.q95, digits) << " | " << Fixed(s.min, digits)
         << " | " << Fixed(s.max, digits) << " | " << s.count << " |\n";
    }
  }
  return md.str();
}

std::vector<std::string> WriteOutputs(const MonteCarloResult& r, const std::string& dir) {
  std::vector<std::string> files;
  const std::filesystem::path folder(dir);
  auto write = [&](const std::string& name, const std::string& content) {
    const std::string path = (folder / name).string();
    io::WriteFileAtomically(path, content);
    files.push_back(path);
  };
  write("montecarlo.json", FormatJson(r));
  write("montecarlo.md", FormatMarkdown(r));
  const int percent = static_cast<int>(std::lround(100.0 * r.options.confidence));
  for (std::size_t i = 0; i < r.vehicles.size(); ++i) {
    const VehicleStatistics& v = r.vehicles[i];
    for (const MetricInfo& m : Metrics()) {
      const std::string key = m.key;
      if (key != "rms_e" && key != "peak_e" && key != "estimate") continue;
      const Statistics& s = v.*m.stats;
      if (s.count == 0) continue;
      std::vector<double> values;
      for (const RunResult& run : r.runs) {
        const double x = m.value(run.vehicles[i]);
        if (std::isfinite(x)) values.push_back(x);
      }
      // Bins: about sqrt(runs), at least 5, at most 30, over [min, max] (padded if constant).
      const int bins = std::clamp(
          static_cast<int>(std::ceil(std::sqrt(static_cast<double>(values.size())))), 5, 30);
      double lo = s.min, hi = s.max;
      if (!(hi > lo)) {
        const double pad = lo != 0.0 ? 0.05 * std::abs(lo) : 1e-3;
        lo -= pad;
        hi += pad;
      }
      const double width = (hi - lo) / bins;
      std::vector<int> counts(static_cast<std::size_t>(bins), 0);
      for (double x : values) {
        const int b = std::clamp(static_cast<int>(std::floor((x - lo) / width)), 0, bins - 1);
        ++counts[static_cast<std::size_t>(b)];
      }
      io::Series bars;
      bars.label = "runs per bin";
      bars.color = "#0072b2";
      bars.x.push_back(lo);
      bars.y.push_back(0.0);
      int peak = 0;
      for (int b = 0; b < bins; ++b) {
        const double left = lo + b * width, right = lo + (b + 1) * width;
        const double c = counts[static_cast<std::size_t>(b)];
        peak = std::max(peak, counts[static_cast<std::size_t>(b)]);
        for (const auto& [x, y] :
             {std::pair{left, c}, std::pair{right, c}, std::pair{right, 0.0}}) {
          bars.x.push_back(x);
          bars.y.push_back(y);
        }
      }
      auto vertical = [&](const std::string& label, double x, const std::string& color,
                          bool dashed) {
        io::Series line;
        line.label = label;
        line.x = {x, x};
        line.y = {0.0, static_cast<double>(peak)};
        line.color = color;
        line.dashed = dashed;
        return line;
      };
      io::Panel panel;
      panel.title = v.name + ": " + m.title + " over " + std::to_string(s.count) + " runs";
      panel.x_label = std::string(m.key) + " [" + m.unit + "]";
      panel.y_label = "Runs (count)";
      panel.series.push_back(bars);
      panel.series.push_back(vertical("mean", s.mean, "#d55e00", false));
      if (s.has_interval) {
        panel.series.push_back(
            vertical(std::to_string(percent) + "% CI of the mean", s.ci_low, "#009e73", true));
        panel.series.push_back(vertical("", s.ci_high, "#009e73", true));
      }
      const std::string path = (folder / (v.name + "_" + key + "_hist.svg")).string();
      io::WriteSvgFigure(path, {panel});
      files.push_back(path);
    }
  }
  return files;
}

}  // namespace shoal::montecarlo
