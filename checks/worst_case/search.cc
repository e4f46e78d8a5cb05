#include "checks/worst_case/search.h"

#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <limits>
#include <utility>

#ifdef __linux__
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>
#endif

#include "checks/parallel/thread_pool.h"
#include "core/comms/random.h"
#include "core/common/validate.h"

namespace shoal::checks {

namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// CPU time of the calling thread (s): the screening's budget, like Ipopt's max_cpu_time, is
// CPU time, so a loaded machine does not starve it.
double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

int ArgMax(const std::vector<double>& g) {
  return static_cast<int>(std::max_element(g.begin(), g.end()) - g.begin());
}

std::string StatusName(Ipopt::ApplicationReturnStatus status) {
  switch (status) {
    case Ipopt::Solve_Succeeded:
      return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level:
      return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected:
      return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small:
      return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates:
      return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop:
      return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found:
      return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded:
      return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed:
      return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation:
      return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded:
      return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
      return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition:
      return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option:
      return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected:
      return "Invalid_Number_Detected";
    default:
      return "Ipopt_Error_" + std::to_string(static_cast<int>(status));
  }
}

// A seeded point of the space: uniform inside it, or on its boundary.
// The project's generator (core/comms/random.h), not <random>'s distributions, whose output is
// the standard library's choice: the same seed gives the same points on any platform.
Eigen::VectorXd RandomPoint(const ParameterSpace& space, Random* rng, bool boundary) {
  const auto unit = [](Random& r) { return r.Uniform(); };
  const int n = static_cast<int>(space.lower.size());
  Eigen::VectorXd p(n);
  std::vector<bool> paired(static_cast<std::size_t>(n), false);
  for (int a : space.norm_pairs) {
    const double angle = 2.0 * std::acos(-1.0) * unit(*rng);
    const double radius = space.norm_bound * (boundary ? 1.0 : std::sqrt(unit(*rng)));
    p(a) = radius * std::cos(angle);
    p(a + 1) = radius * std::sin(angle);
    paired[static_cast<std::size_t>(a)] = paired[static_cast<std::size_t>(a) + 1] = true;
  }
  for (int i = 0; i < n; ++i) {
    if (paired[static_cast<std::size_t>(i)]) continue;
    const double s = boundary ? (unit(*rng) < 0.5 ? 0.0 : 1.0) : unit(*rng);
    p(i) = space.lower(i) + s * (space.upper(i) - space.lower(i));
  }
  return ProjectToSpace(space, p);
}

// The vertex of the space that maximises grad^T p: each free parameter at the bound the gradient
// points to (kept where the gradient is zero), each norm pair on its circle along its gradient.
Eigen::VectorXd LinearisationMaximiser(const ParameterSpace& space, const Eigen::VectorXd& grad,
                                       const Eigen::VectorXd& p) {
  Eigen::VectorXd v = p;
  std::vector<bool> paired(static_cast<std::size_t>(p.size()), false);
  for (int a : space.norm_pairs) {
    paired[static_cast<std::size_t>(a)] = paired[static_cast<std::size_t>(a) + 1] = true;
    const double norm = std::hypot(grad(a), grad(a + 1));
    if (norm > 0.0) {
      v(a) = space.norm_bound * grad(a) / norm;
      v(a + 1) = space.norm_bound * grad(a + 1) / norm;
    }
  }
  for (int i = 0; i < p.size(); ++i) {
    if (paired[static_cast<std::size_t>(i)]) continue;
    if (grad(i) > 0.0) v(i) = space.upper(i);
    if (grad(i) < 0.0) v(i) = space.lower(i);
  }
  return ProjectToSpace(space, v);
}

// The screening of SearchOptions: the best `keep` of seeded random points, best first.
struct Screening {
  std::vector<std::pair<double, Eigen::VectorXd>> best;
  long samples{0};
  double seconds{0.0};
};

bool Stopped(const std::atomic<bool>* stop) {
  return stop != nullptr && stop->load(std::memory_order_relaxed);
}

// The objectives of `points` on `threads` threads, each into its own slot (the same values
// whatever the count).
std::vector<double> EvaluateAll(const SampledProblem& problem, ObjectiveForm form,
                                const std::vector<Eigen::VectorXd>& points, int threads) {
  std::vector<double> values(points.size());
  parallel::ForEachIndex(points.size(), threads, [&](std::size_t i) {
    values[i] = EvaluateObjective(problem, form, points[i]);
  });
  return values;
}

// Points drawn in batches: enough for every thread a few times over, few enough that a time
// budget or a stop is checked often.
std::size_t BatchSize(int threads) { return static_cast<std::size_t>(8 * std::max(1, threads)); }

Screening Screen(const SampledProblem& problem, const SearchOptions& options, std::size_t keep) {
  Screening out;
  const bool by_count = options.screening_samples > 0;
  if (keep == 0 || (!by_count && options.screening_fraction <= 0.0)) return out;
  const double budget = options.budget_s * options.screening_fraction;
  const double cpu0 = ThreadCpuSeconds();
  // Its own stream: the starts' jitter and the random search do not shift with it. By time, at
  // most kMaxTimedScreening points: a budget far above what the iterations need (for a
  // repeatable, iteration-capped search) must not turn into hours of screening.
  constexpr long kMaxTimedScreening = 4096;
  // The points are drawn in order from that stream and evaluated a batch at a time on the
  // threads, then taken in order, so the best `keep` do not depend on the thread count. By time
  // the budget is the thread CPU time of the caller between batches (sequential: threads = 1).
  Random rng(options.seed ^ 0x5C4EE9A1D3B7F02BULL);
  const int threads = by_count ? parallel::ThreadCount(options.threads) : 1;
  std::vector<Eigen::VectorXd> batch;
  for (long i = 0;
       by_count ? i < options.screening_samples
                : (i == 0 || (i < kMaxTimedScreening && ThreadCpuSeconds() - cpu0 < budget));) {
    if (Stopped(options.stop)) break;
    batch.clear();
    const long end = by_count ? std::min<long>(options.screening_samples,
                                               i + static_cast<long>(BatchSize(threads)))
                              : i + 1;
    for (; i < end; ++i) batch.push_back(RandomPoint(problem.space(), &rng, i % 2 == 1));
    const std::vector<double> values = EvaluateAll(problem, options.form, batch, threads);
    for (std::size_t b = 0; b < batch.size(); ++b) {
      const double value = values[b];
      ++out.samples;
      if (!std::isfinite(value)) continue;
      if (out.best.size() == keep && !(value > out.best.back().first)) continue;
      if (out.best.size() == keep) out.best.pop_back();
      const auto at = std::find_if(out.best.begin(), out.best.end(),
                                   [&](const auto& e) { return value > e.first; });
      out.best.insert(at, {value, std::move(batch[b])});
    }
  }
  out.seconds = ThreadCpuSeconds() - cpu0;
  return out;
}

// The NLP Ipopt sees. Variables z = [p; tau; s] (kPeak) or z = p (kFinal).
//   kPeak:  min -s   s.t.  G(p, tau) - s >= 0,  |p_pair|^2 <= b^2
//   kFinal: min -g_S s.t.  |p_pair|^2 <= b^2
class WorstCaseNlp : public Ipopt::TNLP {
 public:
  WorstCaseNlp(const SampledProblem& problem, ObjectiveForm form, Eigen::VectorXd start,
               std::function<void(int, double)> on_iteration, const std::atomic<bool>* stop)
      : problem_(problem),
        form_(form),
        start_(std::move(start)),
        on_iteration_(std::move(on_iteration)),
        stop_(stop) {
    np_ = problem.num_parameters();
    std::vector<double> g;
    problem_.Samples(start_, &g);
    num_samples_ = static_cast<int>(g.size());
    start_tau_ = ArgMax(g) * problem_.sample_period();
    start_s_ = g[static_cast<std::size_t>(ArgMax(g))];
  }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g,
                    Ipopt::Index& nnz_h_lag, IndexStyleEnum& index_style) override {
    n = num_variables();
    m = num_constraints();
    const int pairs = static_cast<int>(problem_.space().norm_pairs.size());
    nnz_jac_g = 2 * pairs + (peak() ? np_ + 2 : 0);
    nnz_h_lag = 0;
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m,
                       Ipopt::Number* g_l, Ipopt::Number* g_u) override {
    (void)n;
    const ParameterSpace& space = problem_.space();
    for (int i = 0; i < np_; ++i) {
      x_l[i] = space.lower(i);
      x_u[i] = space.upper(i);
    }
    int c = 0;
    if (peak()) {
      x_l[np_] = 0.0;
      x_u[np_] = (num_samples_ - 1) * problem_.sample_period();
      x_l[np_ + 1] = -1e19;
      x_u[np_ + 1] = 1e19;
      g_l[c] = 0.0;
      g_u[c] = 1e19;
      ++c;
    }
    for (; c < m; ++c) {
      g_l[c] = -1e19;
      g_u[c] = space.norm_bound * space.norm_bound;
    }
    return true;
  }

  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool init_z,
                          Ipopt::Number*, Ipopt::Number*, Ipopt::Index, bool init_lambda,
                          Ipopt::Number*) override {
    (void)n;
    if (!init_x || init_z || init_lambda) return false;
    for (int i = 0; i < np_; ++i) x[i] = start_(i);
    if (peak()) {
      x[np_] = start_tau_;
      x[np_ + 1] = start_s_;
    }
    return true;
  }

  bool eval_f(Ipopt::Index, const Ipopt::Number* x, bool new_x, Ipopt::Number& f) override {
    if (peak()) {
      f = -x[np_ + 1];
      return true;
    }
    Update(x, new_x);
    f = -final_value_;
    return std::isfinite(f);
  }

  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x,
                   Ipopt::Number* grad) override {
    std::fill(grad, grad + n, 0.0);
    if (peak()) {
      grad[np_ + 1] = -1.0;
      return true;
    }
    Update(x, new_x);
    const Eigen::VectorXd gp = problem_.WeightedGradient(p_, {{num_samples_ - 1, 1.0}});
    ++gradients_;
    for (int i = 0; i < np_; ++i) grad[i] = -gp(i);
    return gp.allFinite();
  }

  bool eval_g(Ipopt::Index, const Ipopt::Number* x, bool new_x, Ipopt::Index m,
              Ipopt::Number* g) override {
    Update(x, new_x);
    int c = 0;
    if (peak()) g[c++] = peak_value_ - x[np_ + 1];
    for (int a : problem_.space().norm_pairs) {
      if (c >= m) break;
      g[c++] = x[a] * x[a] + x[a + 1] * x[a + 1];
    }
    return !peak() || std::isfinite(peak_value_);
  }

  bool eval_jac_g(Ipopt::Index, const Ipopt::Number* x, bool new_x, Ipopt::Index, Ipopt::Index,
                  Ipopt::Index* rows, Ipopt::Index* cols, Ipopt::Number* values) override {
    int e = 0;
    int c = 0;
    if (values == nullptr) {
      if (peak()) {
        for (int i = 0; i < np_ + 2; ++i, ++e) {
          rows[e] = 0;
          cols[e] = i;
        }
        c = 1;
      }
      for (int a : problem_.space().norm_pairs) {
        rows[e] = c;
        cols[e++] = a;
        rows[e] = c++;
        cols[e++] = a + 1;
      }
      return true;
    }
    Update(x, new_x);
    if (peak()) {
      if (!gradient_valid_) {
        peak_value_ = EvaluatePeakInterpolant(problem_, p_, tau_, &peak_grad_p_, &peak_grad_tau_);
        ++gradients_;
        gradient_valid_ = true;
      }
      for (int i = 0; i < np_; ++i) values[e++] = peak_grad_p_(i);
      values[e++] = peak_grad_tau_;
      values[e++] = -1.0;
    }
    for (int a : problem_.space().norm_pairs) {
      values[e++] = 2.0 * x[a];
      values[e++] = 2.0 * x[a + 1];
    }
    return peak_grad_p_.allFinite() || !peak();
  }

  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index, const Ipopt::Number* x,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Index,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    solution_ = Eigen::Map<const Eigen::VectorXd>(x, np_);
  }

  bool intermediate_callback(Ipopt::AlgorithmMode, Ipopt::Index iter, Ipopt::Number obj_value,
                             Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number,
                             Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Index,
                             const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    iterations_ = iter;
    if (on_iteration_) on_iteration_(iter, -obj_value);
    return !Stopped(stop_);  // false: Ipopt ends the start (User_Requested_Stop)
  }

  const Eigen::VectorXd& solution() const { return solution_; }
  int iterations() const { return iterations_; }
  int evaluations() const { return evaluations_; }
  int gradients() const { return gradients_; }

 private:
  bool peak() const { return form_ == ObjectiveForm::kPeak; }
  int num_variables() const { return np_ + (peak() ? 2 : 0); }
  int num_constraints() const {
    return static_cast<int>(problem_.space().norm_pairs.size()) + (peak() ? 1 : 0);
  }

  // Caches the forward pass (and, for kPeak, G) for the current x.
  void Update(const Ipopt::Number* x, bool new_x) {
    if (!new_x && have_x_) return;
    have_x_ = true;
    gradient_valid_ = false;
    p_ = Eigen::Map<const Eigen::VectorXd>(x, np_);
    ++evaluations_;
    if (peak()) {
      tau_ = x[np_];
      peak_value_ = EvaluatePeakInterpolant(problem_, p_, tau_, nullptr, nullptr);
    } else {
      std::vector<double> g;
      problem_.Samples(p_, &g);
      final_value_ = g.back();
    }
  }

  const SampledProblem& problem_;
  ObjectiveForm form_;
  Eigen::VectorXd start_;
  std::function<void(int, double)> on_iteration_;
  const std::atomic<bool>* stop_;
  int np_{0};
  int num_samples_{0};
  double start_tau_{0.0};
  double start_s_{0.0};
  bool have_x_{false};
  bool gradient_valid_{false};
  Eigen::VectorXd p_;
  double tau_{0.0};
  double peak_value_{0.0};
  double final_value_{0.0};
  Eigen::VectorXd peak_grad_p_;
  double peak_grad_tau_{0.0};
  Eigen::VectorXd solution_;
  int iterations_{0};
  int evaluations_{0};
  int gradients_{0};
};

}  // namespace

double EvaluateObjective(const SampledProblem& problem, ObjectiveForm form,
                         const Eigen::VectorXd& p) {
  std::vector<double> g;
  problem.Samples(p, &g);
  return form == ObjectiveForm::kPeak ? *std::max_element(g.begin(), g.end()) : g.back();
}

void CatmullRomWeights(int num_samples, double u, SampleWeights* c, SampleWeights* dc_du) {
  const int last = num_samples - 1;
  u = std::clamp(u, 0.0, static_cast<double>(last));
  int k = std::min(static_cast<int>(std::floor(u)), std::max(0, last - 1));
  const double a = u - k;
  auto at = [&](int i) { return std::clamp(i, 0, last); };
  // P(a) = 0.5 [2 g1 + (g2 - g0) a + (2 g0 - 5 g1 + 4 g2 - g3) a^2 + (-g0 + 3 g1 - 3 g2 + g3) a^3].
  const double a2 = a * a;
  const double a3 = a2 * a;
  const double w[4] = {0.5 * (-a + 2.0 * a2 - a3), 0.5 * (2.0 - 5.0 * a2 + 3.0 * a3),
                       0.5 * (a + 4.0 * a2 - 3.0 * a3), 0.5 * (-a2 + a3)};
  const double dw[4] = {0.5 * (-1.0 + 4.0 * a - 3.0 * a2), 0.5 * (-10.0 * a + 9.0 * a2),
                        0.5 * (1.0 + 8.0 * a - 9.0 * a2), 0.5 * (-2.0 * a + 3.0 * a2)};
  c->clear();
  dc_du->clear();
  for (int i = 0; i < 4; ++i) {
    const int index = last == 0 ? 0 : at(k - 1 + i);
    c->emplace_back(index, last == 0 ? (i == 1 ? 1.0 : 0.0) : w[i]);
    dc_du->emplace_back(index, last == 0 ? 0.0 : dw[i]);
  }
}

double EvaluatePeakInterpolant(const SampledProblem& problem, const Eigen::VectorXd& p, double tau,
                               Eigen::VectorXd* grad_p, double* grad_tau) {
  std::vector<double> g;
  problem.Samples(p, &g);
  SampleWeights c;
  SampleWeights dc;
  const double h = problem.sample_period();
  CatmullRomWeights(static_cast<int>(g.size()), tau / h, &c, &dc);
  double value = 0.0;
  double slope = 0.0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    value += c[i].second * g[static_cast<std::size_t>(c[i].first)];
    slope += dc[i].second * g[static_cast<std::size_t>(dc[i].first)];
  }
  if (grad_p != nullptr) *grad_p = problem.WeightedGradient(p, c);
  if (grad_tau != nullptr) *grad_tau = slope / h;
  return value;
}

Eigen::VectorXd ProjectToSpace(const ParameterSpace& space, const Eigen::VectorXd& p) {
  Eigen::VectorXd out = p.cwiseMax(space.lower).cwiseMin(space.upper);
  for (int a : space.norm_pairs) {
    const double norm = std::hypot(out(a), out(a + 1));
    if (norm > space.norm_bound) {
      // Scaled strictly inside: the replayed signal must satisfy the bound after rounding.
      const double scale = space.norm_bound / norm * (1.0 - 1e-15);
      out(a) *= scale;
      out(a + 1) *= scale;
    }
  }
  return out;
}

SearchResult SearchWithIpopt(const SampledProblem& problem, const SearchOptions& options) {
  if (options.starts < 1)
    ThrowParameterError("starts", std::to_string(options.starts), "must be >= 1");
  if (!(options.budget_s >= 0.0 && std::isfinite(options.budget_s))) {
    ThrowParameterError(
        "budget_s", FormatValue(options.budget_s),
        "must be finite and >= 0 (s of CPU time; 0: no time limit, the iteration cap and a counted "
        "screening bound the work)");
  }
  if (options.budget_s == 0.0 && options.screening_fraction > 0.0 &&
      options.screening_samples == 0) {
    ThrowParameterError(
        "screening_fraction", FormatValue(options.screening_fraction),
        "is a share of budget_s, which is 0 (no time limit): give screening_samples instead");
  }
  if (options.max_iterations < 1) {
    ThrowParameterError("max_iterations", std::to_string(options.max_iterations), "must be >= 1");
  }
  if (options.screening_samples < 0) {
    ThrowParameterError("screening_samples", std::to_string(options.screening_samples),
                        "must be >= 0");
  }
  if (options.vertex_steps < 0)
    ThrowParameterError("vertex_steps", std::to_string(options.vertex_steps), "must be >= 0");
  if (!(options.screening_fraction >= 0.0 && options.screening_fraction <= 0.9)) {
    ThrowParameterError("screening_fraction", FormatValue(options.screening_fraction),
                        "must be in [0, 0.9]");
  }
  const Clock::time_point begin = Clock::now();
  const ParameterSpace& space = problem.space();
  Random rng(options.seed);
  SearchResult result;
  result.method = "ipopt";
  result.objective = -std::numeric_limits<double>::infinity();
  const Screening screening =
      Screen(problem, options, static_cast<std::size_t>(options.starts - 1));
  result.screened = screening.samples;
  result.screened_best = screening.best.empty() ? -std::numeric_limits<double>::infinity()
                                                : screening.best.front().first;
  result.screening_seconds = screening.seconds;
  result.evaluations += static_cast<int>(screening.samples);
  Clock::time_point last_report = begin;
  // Every start gets its share of the budget as CPU time: on a loaded machine the wall time
  // runs ahead of it, and a wall-time rule would leave the later (seeded) starts no time.
  const double share = std::max(0.0, options.budget_s - screening.seconds) / options.starts;
  for (int start = 0; start < options.starts; ++start) {
    if (Stopped(options.stop)) break;
    // Start 0: zero where allowed (the nominal run); then the screening's best points, best
    // first, or (without screening) seeded points, alternately on the boundary (bang-bang) and
    // inside.
    const auto screened = static_cast<std::size_t>(start - 1);
    Eigen::VectorXd p0 =
        start == 0 ? ProjectToSpace(space, Eigen::VectorXd::Zero(problem.num_parameters()))
        : screened < screening.best.size() ? screening.best[screened].second
                                           : RandomPoint(space, &rng, start % 2 == 1);
    if (start == 0) p0 = ProjectToSpace(space, p0 + 0.1 * RandomPoint(space, &rng, true));
    const Clock::time_point start_begin = Clock::now();
    auto on_iteration = [&](int iteration, double objective) {
      if (!options.progress || SecondsSince(last_report) < 1.0) return;
      last_report = Clock::now();
      options.progress(
          {start, options.starts, iteration, objective, result.objective, SecondsSince(begin)});
    };
    Ipopt::SmartPtr<WorstCaseNlp> nlp =
        new WorstCaseNlp(problem, options.form, p0, on_iteration, options.stop);
    Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
    app->Options()->SetStringValue("hessian_approximation", "limited-memory");
    app->Options()->SetIntegerValue("print_level", 0);
    app->Options()->SetStringValue("sb", "yes");
    app->Options()->SetIntegerValue("max_iter", options.max_iterations);
    app->Options()->SetNumericValue("tol", options.tolerance);
    if (options.budget_s > 0.0)
      app->Options()->SetNumericValue("max_cpu_time", std::max(1e-3, share));
    app->Options()->SetStringValue("mu_strategy", "adaptive");
    // L-BFGS on the epigraph reaches the worst value long before the dual infeasibility meets
    // tol: stop once the objective has settled.
    app->Options()->SetNumericValue("acceptable_tol", options.acceptable_tolerance);
    app->Options()->SetIntegerValue("acceptable_iter", 5);
    app->Options()->SetNumericValue("acceptable_obj_change_tol",
                                    options.acceptable_objective_change);
    StartResult sr;
    if (app->Initialize() != Ipopt::Solve_Succeeded) {
      sr.status = "Ipopt_Initialize_Failed";
    } else {
      sr.status = StatusName(app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(nlp))));
    }
    Eigen::VectorXd p = nlp->solution().size() == problem.num_parameters() ? nlp->solution() : p0;
    p = ProjectToSpace(space, p);
    sr.iterations = nlp->iterations();
    sr.objective = EvaluateObjective(problem, options.form, p);
    ++result.evaluations;
    // An unsuccessful start can end worse than it began: keep the better of the two.
    const double initial = EvaluateObjective(problem, options.form, p0);
    ++result.evaluations;
    sr.initial = initial;
    if (!(sr.objective >= initial)) {
      p = p0;
      sr.objective = initial;
    }
    // Conditional-gradient vertex steps from there, kept while they are worse for the vehicle.
    for (int step = 0; step < options.vertex_steps; ++step) {
      std::vector<double> g;
      problem.Samples(p, &g);
      const int at =
          options.form == ObjectiveForm::kPeak ? ArgMax(g) : static_cast<int>(g.size()) - 1;
      const Eigen::VectorXd grad = problem.WeightedGradient(p, {{at, 1.0}});
      ++result.gradients;
      const Eigen::VectorXd vertex = LinearisationMaximiser(space, grad, p);
      const double value = EvaluateObjective(problem, options.form, vertex);
      ++result.evaluations;
      if (!(value > sr.objective)) break;
      p = vertex;
      sr.objective = value;
      ++sr.vertex_steps;
    }
    sr.seconds = SecondsSince(start_begin);
    result.evaluations += nlp->evaluations();
    result.gradients += nlp->gradients();
    if (sr.objective > result.objective) {
      result.objective = sr.objective;
      result.worst = p;
    }
    result.starts.push_back(sr);
    if (options.progress) {
      last_report = Clock::now();
      options.progress({start, options.starts, sr.iterations, sr.objective, result.objective,
                        SecondsSince(begin)});
    }
  }
  result.stopped = Stopped(options.stop);
  if (result.worst.size() != problem.num_parameters()) {  // stopped before any start ended
    result.worst = ProjectToSpace(space, Eigen::VectorXd::Zero(problem.num_parameters()));
    result.objective = EvaluateObjective(problem, options.form, result.worst);
  }
  std::vector<double> g;
  problem.Samples(result.worst, &g);
  result.peak_time = ArgMax(g) * problem.sample_period();
  result.seconds = SecondsSince(begin);
  return result;
}

namespace {

// The random search's signals from index `i` on, drawn in order from `rng` (alternately inside the
// space and on its boundary) and evaluated a batch at a time on the threads, taken in order: with
// a count the result is the same whatever the thread count. Until `max_samples` signals (if > 0)
// or `budget_s` after `begin` (if > 0); the budget and the stop are checked between batches, and
// from i = 0 one batch always runs.
void ContinueRandomSearch(const SampledProblem& problem, ObjectiveForm form, double budget_s,
                          Clock::time_point begin, long max_samples, const std::atomic<bool>* stop,
                          int threads, Random* rng, long i, SearchResult* result) {
  threads = parallel::ThreadCount(threads);
  std::vector<Eigen::VectorXd> batch;
  while (max_samples <= 0 || i < max_samples) {
    if (budget_s > 0.0 && i > 0 && SecondsSince(begin) >= budget_s) break;
    if (i > 0 && Stopped(stop)) {
      result->stopped = true;
      break;
    }
    batch.clear();
    const long size = static_cast<long>(BatchSize(threads));
    const long end = max_samples > 0 ? std::min(max_samples, i + size) : i + size;
    for (; i < end; ++i) batch.push_back(RandomPoint(problem.space(), rng, i % 2 == 1));
    const std::vector<double> values = EvaluateAll(problem, form, batch, threads);
    for (std::size_t b = 0; b < batch.size(); ++b) {
      ++result->evaluations;
      if (values[b] > result->objective) {
        result->objective = values[b];
        result->worst = batch[b];
      }
    }
  }
}

SearchResult EmptyRandomResult() {
  SearchResult result;
  result.method = "random";
  result.objective = -std::numeric_limits<double>::infinity();
  return result;
}

void FinishRandomResult(const SampledProblem& problem, Clock::time_point begin,
                        SearchResult* result) {
  std::vector<double> g;
  problem.Samples(result->worst, &g);
  result->peak_time = ArgMax(g) * problem.sample_period();
  result->seconds = SecondsSince(begin);
}

}  // namespace

SearchResult RandomSearch(const SampledProblem& problem, ObjectiveForm form, double budget_s,
                          std::uint64_t seed, long max_samples, const std::atomic<bool>* stop,
                          int threads) {
  if (max_samples <= 0) RequirePositive("budget_s", budget_s);
  const Clock::time_point begin = Clock::now();
  Random rng(seed);
  SearchResult result = EmptyRandomResult();
  ContinueRandomSearch(problem, form, budget_s, begin, max_samples, stop, threads, &rng, 0,
                       &result);
  FinishRandomResult(problem, begin, &result);
  return result;
}

RandomSearchBeside::RandomSearchBeside(const SampledProblem& problem, ObjectiveForm form,
                                       std::uint64_t seed, const std::atomic<bool>* stop)
    : problem_(problem), form_(form), seed_(seed), stop_(stop), begin_(Clock::now()) {
  thread_ = std::thread([this] { Run(); });
}

RandomSearchBeside::~RandomSearchBeside() {
  halt_ = true;
  if (thread_.joinable()) thread_.join();
}

void RandomSearchBeside::Run() {
#ifdef __linux__
  // This thread only (Linux's nice is per thread); failing that it runs at the normal priority.
  (void)setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), 19);
#endif
  // At most what Finish could ask for in practice: Ipopt's evaluations are capped by its
  // iterations (RunWorstCase), far below this.
  constexpr long kMaxAhead = 1L << 22;
  try {
    Random rng(seed_);
    for (long i = 0; i < kMaxAhead && !halt_.load(std::memory_order_relaxed) && !Stopped(stop_);
         ++i) {
      const Eigen::VectorXd p = RandomPoint(problem_.space(), &rng, i % 2 == 1);
      values_.push_back(EvaluateObjective(problem_, form_, p));
      evaluated_.store(i + 1, std::memory_order_relaxed);
    }
  } catch (...) {
    error_ = std::current_exception();
  }
}

SearchResult RandomSearchBeside::Finish(long samples, int threads) {
  if (samples < 1) ThrowParameterError("samples", std::to_string(samples), "must be >= 1");
  if (finished_) ThrowParameterError("RandomSearchBeside", "finished", "Finish may be called once");
  finished_ = true;
  halt_ = true;
  if (thread_.joinable()) thread_.join();
  const long ahead = std::min(samples, static_cast<long>(values_.size()));
  // An evaluation that threw within the first `samples` throws here, as RandomSearch's would.
  if (error_ && ahead < samples) std::rethrow_exception(error_);
  // The signals evaluated beside, replayed from the stream in order, then the rest.
  Random rng(seed_);
  SearchResult result = EmptyRandomResult();
  long i = 0;
  for (; i < ahead; ++i) {
    Eigen::VectorXd p = RandomPoint(problem_.space(), &rng, i % 2 == 1);
    ++result.evaluations;
    if (values_[static_cast<std::size_t>(i)] > result.objective) {
      result.objective = values_[static_cast<std::size_t>(i)];
      result.worst = std::move(p);
    }
  }
  result.evaluated_beside = ahead;
  ContinueRandomSearch(problem_, form_, 0.0, begin_, samples, stop_, threads, &rng, i, &result);
  FinishRandomResult(problem_, begin_, &result);
  return result;
}

}  // namespace shoal::checks
