#pragma once
/// @file
/// Certified gain selection (`shoal tune`): a search over boxes of the outer-loop gains
/// (K = diag(k, k), n, delta) in which every box is accepted or rejected as a whole by the
/// interval certificate of Prop. 4.2 (proofs/prop42.h), for stated input bounds, so the chosen
/// gains come with a certificate that holds for every gain in their box. The default objective is
/// the certified ultimate bound on |e| (4.17) over the box (its supremum).
///
/// The objective is selectable (Objective): the certified bound, or, through a caller-supplied
/// evaluator that simulates a box's centre (`shoal tune` runs the scenario), the simulated
/// tracking error, the control effort, or a weighted mix, each relative to the scenario's own
/// gains. Actuator limits on the simulated commands are constraints: a certified box whose centre
/// exceeds them is kept in the report but never chosen.
///
/// Strategy: a coarse grid of boxes, then local refinement: the best certified box is split in
/// two along every dimension and its 8 children are certified, for a number of rounds. While no
/// box is certified, the undecided boxes of the last round (the certificate's budget was spent:
/// the box is too wide, not necessarily bad) are split instead, the most promising four first. Each
/// candidate's verdict is cached by its box. Candidates are certified on a pool of threads and
/// collected by index, so the result does not depend on the thread count.

#include <atomic>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "proofs/certificate.h"
#include "proofs/prop42.h"

namespace shoal::tune {

/// A closed range [lo, hi] of one gain.
struct Range {
  double lo{0.0};
  double hi{0.0};
};

/// What a candidate is chosen by. Every objective is minimised over the certified boxes within
/// the actuator limits; the simulated ones use the box's centre.
enum class Objective {
  kCertifiedBound,  ///< the certified sup of the ultimate bound on |e| (4.17) over the box
  kTracking,        ///< simulated RMS |e| after the measuring time
  kEffort,          ///< simulated peak |r_d| / reference + peak |u_d| / reference, halved
  kMix,             ///< weights . (bound / reference, tracking / reference, effort)
};

/// A simulation of a box's centre: RMS and peak |e| (m), peak |r_d| (rad/s), peak |u_d| (m/s).
/// (The certificate's input bounds are the one input-bound policy's, checks/bounds/input_bounds.h.)
/// With the geometry constraints (TuneSpec::safety_radius, acoustic_reach): the certified
/// separation margin of the whole formation (checks/geometry, its balls from the run's measured
/// bounds; NaN when the proof did not pass) and the times a served vehicle left the GCV's reach.
struct Performance {
  double rms_e{0.0}, max_e{0.0}, max_r_d{0.0}, max_u_d{0.0};
  double separation_margin{std::numeric_limits<double>::quiet_NaN()};
  long acoustic_violations{0};
};

/// Simulates gains (k, n, delta); called from the search's threads, so it must be thread-safe
/// and deterministic. A box whose evaluation throws or gives a non-finite score is never chosen.
using Evaluator = std::function<Performance(double k, double n, double delta)>;

struct MixWeights {
  double bound{1.0}, tracking{1.0}, effort{1.0};
};

struct Candidate;

struct TuneSpec {
  Range k{0.2, 1.0};         ///< K = diag(k, k) (1/s)
  Range n{2.0, 10.0};        ///< (m)
  Range delta{-0.5, -0.01};  ///< (m), < 0
  int divisions{3};          ///< coarse grid: boxes per dimension (>= 1)
  int refinements{2};        ///< rounds of refinement of the best box (>= 0)
  double theta{0.5};         ///< theta of Prop. 4.2
  // Input bounds of (4.12)-(4.16), assumed to hold for every candidate.
  double u_tilde{0.0};
  double v{0.0};
  double d_tilde{0.0};
  /// |w| of (4.12) used directly instead of the components when >= 0 (Prop42Inputs::w).
  double w{-1.0};
  int max_boxes{
      20000};      ///< branch-and-bound budget of each certificate (small: wide boxes are split)
  int threads{1};  ///< >= 1; the result does not depend on it
  Objective objective{Objective::kCertifiedBound};
  MixWeights weights;  ///< kMix: >= 0, not all 0
  /// Actuator limits on the simulated commands of a box's centre (+inf: none).
  double max_r_d{std::numeric_limits<double>::infinity()};  ///< rad/s
  double max_u_d{std::numeric_limits<double>::infinity()};  ///< m/s
  /// Geometry constraints, checked on the simulation of a box's centre (the evaluator fills
  /// Performance::separation_margin and acoustic_violations): the certified separation margin
  /// must be at least this (m; NaN: no constraint), and with acoustic_reach no served vehicle may
  /// leave the GCV's acoustic range.
  double safety_radius{std::numeric_limits<double>::quiet_NaN()};
  bool acoustic_reach{false};
  /// The scenario's own gains' numbers: the references the simulated objectives are relative to
  /// (reference_bound_e: their certified bound, or 1 m when they are not certified).
  Performance reference;
  double reference_bound_e{1.0};
  /// Needed by every objective but kCertifiedBound and by finite limits; unused otherwise.
  Evaluator evaluate;
  /// The scenario's own gains (k, n, delta): when given, the box of +-seed_fraction around them
  /// (within the ranges) is the first candidate of round 0, so the search certifies a box
  /// whenever the neighbourhood of those gains certifies, and says why when it does not
  /// (TuneResult::seed). Ignored when the point is outside the ranges.
  bool has_seed{false};
  double seed_k{0.0}, seed_n{0.0}, seed_delta{0.0};
  double seed_fraction{0.005};  ///< in (0, 0.5)
  /// How each candidate's decrease is proved. kAnalytic (the default): the algebra of (4.11),
  /// microseconds a box; the chosen box is then certified again by the branch and bound
  /// (TuneResult::cross_check), whose certificate, with its cover for the independent checker,
  /// is the result's when it passes. kBranchAndBound: every candidate by the branch and bound.
  proofs::Prop42Method method{proofs::Prop42Method::kAnalytic};
  /// The branch and bound's budget in the cross-check of the chosen box.
  int cross_check_max_boxes{100000};
  /// A last test of a box beyond its Prop. 4.2 certificate (shoal tune --rate: the sampled-data
  /// certificate of the box's centre gains with (4.11) sampled at a given rate, issue 16 part 5;
  /// under MPI it is asked on the root rank only and its answer shared). Empty:
  /// none. When set, the certified boxes within the limits are tried after the search in score
  /// order (ties: the earliest), at most accept_tries of them, and the first it accepts is the
  /// chosen box (then cross-checked); when it accepts none, nothing is found. Called on one thread,
  /// not after an interruption (an interrupted search chooses nothing then).
  std::function<bool(const Candidate& box)> accept;
  int accept_tries{3};  ///< >= 1
};

/// One certified (or rejected) box of gains.
struct Candidate {
  proofs::Bounds k, n, delta;
  proofs::Verdict verdict{proofs::Verdict::kInconclusive};
  double bound_e{0.0};    ///< certified sup of the ultimate bound on |e| over the box (passed only)
  int round{0};           ///< 0: coarse grid; r > 0: refinement round r
  bool from_seed{false};  ///< the seed box (TuneSpec::has_seed) or a refinement of it
  bool evaluated{false};  ///< simulated (passed boxes, when the objective or a limit needs it)
  Performance performance;   ///< of the box's centre, when evaluated
  bool within_limits{true};  ///< the simulated commands respect max_r_d and max_u_d, and the
                             ///< geometry constraints hold
  double score{0.0};         ///< the objective (passed boxes within the limits; lower is better)
};

struct TuneResult {
  std::vector<Candidate> candidates;  ///< every box certified, in evaluation order
  bool found{false};                  ///< some box passed within the actuator limits
  Candidate best;                     ///< that box with the smallest score
  proofs::Certificate certificate;    ///< the best box's certificate (holds for the whole box)
  double seconds{0.0};
  /// The search was stopped by `stop` (Ctrl-C): `candidates` holds the boxes certified until then
  /// (a round stopped part-way keeps the candidates it finished), `best` is the best of them.
  bool interrupted{false};
  /// The box around TuneSpec's seed, when it was a candidate: its verdict, and its certificate
  /// (whose failed or inconclusive obligations say why the scenario's gains did not certify).
  bool seed_tried{false};
  Candidate seed;
  proofs::Certificate seed_certificate;
  /// The chosen box is the seed box or one of its refinements (Candidate::from_seed): no box of
  /// the search beat the neighbourhood of the scenario's own gains.
  bool best_is_seed{false};
  /// With TuneSpec::method kAnalytic and a box found: the branch and bound's verdict on it (the
  /// core's code against the algebra; anything but passed is reported), and its certificate.
  bool cross_checked{false};
  proofs::Certificate cross_check;
  /// The box's branch and bound was inconclusive (its budget): cross_check is then the branch and
  /// bound at the box's centre, and `certificate` the analytic one for the box.
  bool cross_check_at_centre{false};
  /// With TuneSpec::accept: the boxes it was asked about, in order, and its answers.
  std::vector<std::pair<Candidate, bool>> accept_trials;
  /// With TuneSpec::accept: certified boxes within the limits existed but none tried was accepted
  /// (or the search was interrupted before they could be tried).
  bool refused{false};
};

/// @throws ParameterError naming the field for empty or reversed ranges, non-finite values,
/// delta ranges that reach 0, non-positive k or n, divisions < 1, refinements < 0, threads < 1,
/// theta outside (0, 1), negative input bounds or a non-positive budget, negative or all-zero mix
/// weights, non-positive limits or references, a simulated objective or a limit without an
/// evaluator.
void ValidateTuneSpec(const TuneSpec& spec);

/// "bound", "tracking", "effort", "mix".
std::string_view ToString(Objective objective);

/// Progress: after each candidate of a round (on one process; under MPI after each round) with
/// the candidates finished and the total of the round, the round, the seconds since the search
/// began and an estimate of the seconds left in the whole search (from the mean time per
/// candidate so far and the rounds still to come, each taken as 8 boxes, or 32 while no box is
/// certified; an estimate, since the search decides each round from the last). Called from one
/// thread at a time.
using TuneProgress =
    std::function<void(int done, int total, int round, double elapsed_s, double remaining_s)>;

/// Runs the search. Never reports a box as certified unless its Prop. 4.2 certificate passed
/// for the whole box. When `stop` becomes true (a SIGINT handler sets it) the search stops at a
/// candidate boundary: no new candidate is started, the ones being certified finish, and the
/// result is marked interrupted. Under MPI the ranks agree on stopping at the end of a round.
/// @throws ParameterError as ValidateTuneSpec.
TuneResult Tune(const TuneSpec& spec, const TuneProgress& progress = {},
                const std::atomic<bool>* stop = nullptr);

/// The stage before the certified search, over parameters the Prop. 4.2 certificate sees only
/// through its input bounds: the inner-loop gains (k_u, k_r), which set the inner-loop error
/// u_tilde, and a follower's observer poles (damping, w1, w2), which set its estimate error
/// d_tilde. Each point of a grid is simulated by the caller's evaluator, which says whether it is
/// feasible (actuator limits, the observer's own certificate) and scores it by the bound the
/// certificate will have to assume; the best feasible point's parameters go into the scenario
/// the certified search then runs on.
struct GridAxis {
  std::string name;  ///< e.g. "k_u"; errors name it as "tune.<name>"
  Range range;
};

struct GridPoint {
  std::vector<double> values;  ///< one per axis, in the axes' order
  bool feasible{false};
  double score{0.0};                       ///< lower is better (feasible points)
  std::string reason;                      ///< why it is infeasible
  std::map<std::string, double> measured;  ///< what the evaluator measured, for the report
};

struct GridResult {
  std::vector<GridPoint> points;  ///< in grid order (the first axis slowest)
  bool found{false};              ///< some point is feasible
  std::size_t best{
      0};  ///< index of the feasible point with the smallest finite score (ties: the first)
};

/// Fills feasible, score, reason and measured for the point `values`; thread-safe, deterministic.
using GridEvaluator = std::function<GridPoint(const std::vector<double>& values)>;

/// `divisions` points per axis, evenly spaced from lo to hi inclusive (one: the midpoint; an axis
/// with lo == hi is that one point),
/// evaluated on `threads` threads and collected by index (the result does not depend on threads).
/// @throws ParameterError for no axes, a range that is empty, reversed, non-finite or not > 0
/// (named "tune.<axis>"), divisions outside [1, 16] or threads outside [1, 256].
GridResult SearchGrid(const std::vector<GridAxis>& axes, int divisions, int threads,
                      const GridEvaluator& evaluate);

}  // namespace shoal::tune
