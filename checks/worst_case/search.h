#pragma once
/// @file
/// Worst-case search over a parametrised disturbance: Ipopt (interior point, limited-memory
/// Hessian, exact gradients) with seeded multi-start, and a seeded random search with the same
/// bounds for comparison. Ipopt is private to checks/worst_case/search.cc.
///
/// The problem is abstract (SampledProblem): parameters p in a box, optionally with pairs of
/// them in a Euclidean ball, and the samples g_0..g_S of a scalar signal along the trajectory p
/// produces. Two objectives:
/// - kFinal: maximise g_S.
/// - kPeak: maximise max_k g_k through the epigraph  max s  s.t.  G(p, tau) - s >= 0, where the
///   peak time tau is a variable and G is the C1 Catmull-Rom interpolant of the samples, so the
///   problem is smooth although the peak is not. The reported objective is the discrete peak
///   max_k g_k of the final p (what a replay reproduces).

#include <atomic>
#include <chrono>
#include <cstdint>
#include <exception>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Core>

#include "checks/worst_case/adjoint.h"

namespace shoal::checks {

/// Box bounds on every parameter, and pairs (norm_pairs[i], norm_pairs[i] + 1) with
/// |(p_a, p_b)| <= norm_bound.
struct ParameterSpace {
  Eigen::VectorXd lower;
  Eigen::VectorXd upper;
  std::vector<int> norm_pairs;
  double norm_bound{0.0};
};

class SampledProblem {
 public:
  virtual ~SampledProblem() = default;
  virtual const ParameterSpace& space() const = 0;
  /// Time between samples (s); sample k is at k * sample_period() from the window's start.
  virtual double sample_period() const = 0;
  /// g_0..g_S along the trajectory of p (double forward pass).
  virtual void Samples(const Eigen::VectorXd& p, std::vector<double>* g) const = 0;
  /// Exact gradient of sum_k c_k g_k with respect to p.
  virtual Eigen::VectorXd WeightedGradient(const Eigen::VectorXd& p,
                                           const SampleWeights& c) const = 0;
  int num_parameters() const { return static_cast<int>(space().lower.size()); }
  /// Threads a gradient may use (its independent AutoDiff pieces), at least 1. Execution only:
  /// every result is the same bit for bit whatever the count.
  int threads() const { return threads_; }
  void set_threads(int threads) { threads_ = threads < 1 ? 1 : threads; }

 private:
  int threads_{1};
};

enum class ObjectiveForm { kPeak, kFinal };

/// The objective of p: max_k g_k (kPeak) or g_S (kFinal).
double EvaluateObjective(const SampledProblem& problem, ObjectiveForm form,
                         const Eigen::VectorXd& p);

/// Catmull-Rom interpolant of samples g_0..g_{S} at u = tau / period (clamped to [0, S]):
/// fills the weights c_i of G = sum c_i g_i and dc_i/du. C1 in u; equal to g_k at u = k.
void CatmullRomWeights(int num_samples, double u, SampleWeights* c, SampleWeights* dc_du);

/// G(p, tau) and its gradient (dG/dp, dG/dtau): the smooth peak of the epigraph.
double EvaluatePeakInterpolant(const SampledProblem& problem, const Eigen::VectorXd& p, double tau,
                               Eigen::VectorXd* grad_p, double* grad_tau);

/// p clipped to the box and each norm pair scaled into its ball.
Eigen::VectorXd ProjectToSpace(const ParameterSpace& space, const Eigen::VectorXd& p);

struct SearchProgress {
  int start{0};
  int starts{0};
  int iteration{0};
  double objective{0.0};       ///< best objective of this start so far (Ipopt's, -f)
  double best_objective{0.0};  ///< best over finished starts
  double seconds{0.0};
};

struct SearchOptions {
  ObjectiveForm form{ObjectiveForm::kPeak};
  int starts{4};  ///< seeded starts (start 0 is the zero signal when it lies in the box)
  /// CPU time for all starts, split evenly (Ipopt's max_cpu_time per start). 0: no time limit,
  /// so max_iterations and screening_samples bound the work and the result is the same bit for
  /// bit run to run (`shoal worst-case`'s default).
  double budget_s{10.0};
  std::uint64_t seed{1};
  int max_iterations{200};  ///< per start
  double tolerance{1e-7};   ///< Ipopt's tol
  /// Ipopt's acceptable_tol and acceptable_obj_change_tol: a start also ends after 5
  /// iterations in a row within these (the objective has settled).
  double acceptable_tolerance{1e-2};
  double acceptable_objective_change{1e-4};
  /// Seeded random screening before the starts: points of the space (half on its boundary, half
  /// inside, as RandomSearch draws them) are evaluated, and starts 1..K-1 begin at the best
  /// starts - 1 of them instead of at single seeded points (multimodal problems: the worst signals
  /// are often bang-bang, at corners a local ascent from one random point does not reach).
  /// screening_samples > 0: exactly that many points (bit-for-bit repeatable); 0: as many as fit
  /// in screening_fraction of budget_s (thread CPU time, at least one, at most 4096); the rest of
  /// the budget is split over the starts. screening_fraction = 0 and screening_samples = 0 (the
  /// default): no screening (`shoal worst-case` screens a quarter of its budget by default).
  long screening_samples{0};
  double screening_fraction{0.0};
  /// After each start, up to this many conditional-gradient (Frank-Wolfe) vertex steps: the
  /// maximiser over the space of the objective's linearisation at the start's result (each
  /// free parameter at the bound its gradient points to, each norm pair on its circle along its
  /// gradient), kept only when it is worse for the vehicle. Bang-bang worst cases sit there and
  /// the interior point method's barrier keeps its iterates off them. 0: none.
  int vertex_steps{2};
  /// Threads for the screening, the random search and each gradient (parallel::ThreadCount: 0 =
  /// the hardware's). Execution only: the result is the same bit for bit whatever the count
  /// (with budget_s > 0 the number of points that fit in the time does change).
  int threads{1};
  /// Called about once a second and after each start.
  std::function<void(const SearchProgress&)> progress;
  /// When it becomes true (Ctrl-C in the Python module), the search ends early: the screening
  /// and the random search stop at their next point, the running Ipopt start at its next
  /// iteration, no new start begins, and the result says `stopped`. Not owned; nullptr: never.
  const std::atomic<bool>* stop{nullptr};
};

struct StartResult {
  std::string status;  ///< Ipopt's ApplicationReturnStatus, e.g. "Solve_Succeeded"
  int iterations{0};
  double seconds{0.0};
  double objective{0.0};  ///< the objective of the start's final p (after projection)
  double initial{0.0};    ///< the objective of its starting point
  int vertex_steps{0};    ///< accepted vertex steps (SearchOptions::vertex_steps)
};

struct SearchResult {
  std::string method;     ///< "ipopt" or "random"
  Eigen::VectorXd worst;  ///< the worst p found (inside the space)
  double objective{0.0};
  double peak_time{0.0};  ///< kPeak: time of the discrete peak from the window start (s)
  std::vector<StartResult> starts;
  int evaluations{0};  ///< objective evaluations (forward passes)
  int gradients{0};    ///< gradient evaluations (adjoint passes)
  double seconds{0.0};
  long screened{0};               ///< Ipopt: points evaluated by the screening (SearchOptions)
  double screened_best{0.0};      ///< the best of them (-inf without screening)
  double screening_seconds{0.0};  ///< its thread CPU time
  bool stopped{false};            ///< ended early by SearchOptions::stop: a partial search
  /// Random search by RandomSearchBeside: how many of its signals were evaluated beside the
  /// caller's work (timing only: it depends on the machine, the result does not); -1 otherwise.
  long evaluated_beside{-1};
};

/// @throws ParameterError if the options are invalid (starts < 1, budget < 0 or not finite,
/// max_iterations < 1, screening_samples < 0, screening_fraction outside [0, 0.9] or given with
/// no budget, vertex_steps < 0).
SearchResult SearchWithIpopt(const SampledProblem& problem, const SearchOptions& options);

/// The worst of seeded random signals with the same bounds: half uniform in the space, half on
/// its boundary (every norm pair on its circle, every other parameter at a bound). Stops after
/// `budget_s` or `max_samples` (if > 0), whichever comes first; with max_samples only, the result
/// is bit-for-bit repeatable. @throws ParameterError for a non-positive budget and no sample cap.
/// `stop` as SearchOptions::stop; `threads` as SearchOptions::threads (with max_samples the
/// result is the same whatever the count).
SearchResult RandomSearch(const SampledProblem& problem, ObjectiveForm form, double budget_s,
                          std::uint64_t seed, long max_samples = 0,
                          const std::atomic<bool>* stop = nullptr, int threads = 1);

/// RandomSearch(problem, form, 0, seed, N, stop, threads) for a count N known only later (`shoal
/// worst-case` gives the random search as many simulations as Ipopt ran, RunWorstCase). From
/// construction a thread of its own draws the same signals from the same stream and evaluates
/// them in order, one at a time, at the lowest scheduling priority (Linux's nice 19), so that it
/// takes the core time that the caller's work leaves idle. Finish(N, threads) stops it, keeps the
/// first N values and evaluates what is missing of them in batches on `threads`. The result is
/// RandomSearch's, bit for bit, but `seconds` (the wall time from construction to the end of
/// Finish) and, after a stop, `stopped` (false when the thread had drawn all N before it). The
/// problem must outlive the object and be safe to evaluate from two threads at once (every
/// SampledProblem's const methods are). The destructor stops and joins the thread.
class RandomSearchBeside {
 public:
  RandomSearchBeside(const SampledProblem& problem, ObjectiveForm form, std::uint64_t seed,
                     const std::atomic<bool>* stop = nullptr);
  ~RandomSearchBeside();
  RandomSearchBeside(const RandomSearchBeside&) = delete;
  RandomSearchBeside& operator=(const RandomSearchBeside&) = delete;
  RandomSearchBeside(RandomSearchBeside&&) = delete;
  RandomSearchBeside& operator=(RandomSearchBeside&&) = delete;

  /// The search of `samples` signals. Once only. @throws ParameterError for samples < 1 or a
  /// second call; what an evaluation threw, as RandomSearch would have.
  SearchResult Finish(long samples, int threads);
  /// Signals the thread has evaluated so far.
  long evaluated() const { return evaluated_.load(std::memory_order_relaxed); }

 private:
  void Run();

  const SampledProblem& problem_;
  ObjectiveForm form_;
  std::uint64_t seed_;
  const std::atomic<bool>* stop_;
  std::chrono::steady_clock::time_point begin_;
  std::atomic<bool> halt_{false};
  std::atomic<long> evaluated_{0};
  std::vector<double> values_;  // written by the thread; read after it has been joined
  std::exception_ptr error_;
  bool finished_{false};
  std::thread thread_;
};

}  // namespace shoal::checks
