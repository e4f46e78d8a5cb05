#include "checks/tune/tune.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>
#include <tuple>

#include "checks/parallel/mpi_shard.h"
#include "checks/parallel/thread_pool.h"
#include "core/common/validate.h"
#include "proofs/prop42.h"

namespace shoal::tune {

namespace {

void CheckRange(const char* name, const Range& r) {
  if (!std::isfinite(r.lo) || !std::isfinite(r.hi) || !(r.lo <= r.hi)) {
    ThrowParameterError(std::string("tune.") + name,
                        "[" + FormatValue(r.lo) + ", " + FormatValue(r.hi) + "]",
                        "must be a finite range with lo <= hi");
  }
}

using Box = std::tuple<double, double, double, double, double, double>;  // k, n, delta (lo, hi)

Box KeyOf(const Candidate& c) { return {c.k.lo, c.k.hi, c.n.lo, c.n.hi, c.delta.lo, c.delta.hi}; }

proofs::Prop42Inputs InputsFor(const TuneSpec& spec, const Candidate& c) {
  proofs::Prop42Inputs in;
  in.k11 = c.k;
  in.k22 = c.k;
  in.k12 = {0.0, 0.0};
  in.n = c.n;
  in.delta = c.delta;
  in.theta = {spec.theta, spec.theta};
  in.u_tilde = spec.u_tilde;
  in.v = spec.v;
  in.d_tilde = spec.d_tilde;
  in.w = spec.w;
  in.max_boxes = spec.max_boxes;
  in.method = spec.method;
  return in;
}

// Whether the search simulates passed boxes: for a simulated objective or a finite limit.
bool NeedsEvaluation(const TuneSpec& spec) {
  return spec.objective != Objective::kCertifiedBound || std::isfinite(spec.max_r_d) ||
         std::isfinite(spec.max_u_d) || !std::isnan(spec.safety_radius) || spec.acoustic_reach;
}

// The actuator limits and geometry constraints on an evaluated candidate.
bool WithinLimits(const TuneSpec& spec, const Performance& p) {
  const bool separated =
      std::isnan(spec.safety_radius) || p.separation_margin >= spec.safety_radius;  // NaN fails
  return p.max_r_d <= spec.max_r_d && p.max_u_d <= spec.max_u_d && separated &&
         (!spec.acoustic_reach || p.acoustic_violations == 0);
}

// A candidate's certificate and, for a passed box when the search needs it, the simulation of
// its centre.
struct Verified {
  proofs::Certificate certificate;
  bool evaluated{false};
  Performance performance;
};

Verified Verify(const TuneSpec& spec, const Candidate& c) {
  Verified out;
  out.certificate = proofs::CertifyProp42(InputsFor(spec, c));
  if (out.certificate.verdict() == proofs::Verdict::kPassed && NeedsEvaluation(spec)) {
    out.evaluated = true;
    try {
      out.performance = spec.evaluate(0.5 * (c.k.lo + c.k.hi), 0.5 * (c.n.lo + c.n.hi),
                                      0.5 * (c.delta.lo + c.delta.hi));
    } catch (const std::exception&) {
      // A simulation that fails leaves the box unscored (NaN): it is never chosen.
      constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
      out.performance = Performance{kNan, kNan, kNan, kNan, kNan, 0};
    }
  }
  return out;
}

// Exact text of a Verified, for MPI: the certificate's JSON (exact), then a line of hex floats.
std::string Encode(const Verified& v) {
  std::ostringstream os;
  os << proofs::FormatCertificateJson(v.certificate) << "\n#performance " << (v.evaluated ? 1 : 0)
     << std::hexfloat;
  const Performance& p = v.performance;
  for (double x : {p.rms_e, p.max_e, p.max_r_d, p.max_u_d, p.separation_margin}) os << ' ' << x;
  os << ' ' << p.acoustic_violations;
  return os.str();
}

Verified Decode(const std::string& text) {
  const std::size_t mark = text.rfind("\n#performance ");
  if (mark == std::string::npos)
    ThrowParameterError("tune: a result from another MPI rank", "(truncated)",
                        "must end with #performance");
  Verified out;
  out.certificate = proofs::ParseCertificateJson(text.substr(0, mark),
                                                 "tune: a certificate from another MPI rank");
  std::istringstream is(text.substr(mark + 14));
  int evaluated = 0;
  is >> evaluated;
  out.evaluated = evaluated != 0;
  Performance& p = out.performance;
  for (double* x : {&p.rms_e, &p.max_e, &p.max_r_d, &p.max_u_d, &p.separation_margin}) {
    std::string word;
    is >> word;
    *x = std::strtod(word.c_str(), nullptr);  // hex floats (and nan, inf): exact
  }
  is >> p.acoustic_violations;
  return out;
}

// Certifies the candidates `indices` of `batch` on `threads` threads; results in the order of
// `indices`. With `stop` set, no new candidate is started; `done[i]` says which finished.
// `on_done` is called after each candidate, under a lock.
std::vector<Verified> CertifyLocal(const TuneSpec& spec, const std::vector<Candidate>& batch,
                                   const std::vector<std::size_t>& indices,
                                   const std::atomic<bool>* stop, std::vector<char>* done,
                                   const std::function<void()>& on_done) {
  std::vector<Verified> out(indices.size());
  done->assign(indices.size(), 0);
  std::mutex lock;
  parallel::ForEachIndex(
      indices.size(), spec.threads,
      [&](std::size_t i) {
        out[i] = Verify(spec, batch[indices[i]]);
        (*done)[i] = 1;
        if (on_done) {
          const std::lock_guard<std::mutex> guard(lock);
          on_done();
        }
      },
      stop);
  return out;
}

// Certifies every candidate of `batch`; results by index. On one process: `spec.threads` threads
// over the batch. Under MPI: rank r certifies the candidates i with i % ranks == r (on its threads)
// and every rank receives all certificates in candidate order (exact JSON round trip), so every
// rank, and a single process, takes the same search path.
// On one process `stop` is honoured per candidate (`done` says which finished); under MPI every
// candidate of the round is certified (the ranks agree on stopping between rounds).
std::vector<Verified> CertifyAll(const TuneSpec& spec, const std::vector<Candidate>& batch,
                                 const std::atomic<bool>* stop, std::vector<char>* done,
                                 const std::function<void()>& on_done) {
  if (parallel::Size() == 1) {
    std::vector<std::size_t> all(batch.size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
    return CertifyLocal(spec, batch, all, stop, done, on_done);
  }
  done->assign(batch.size(), 1);
  const std::vector<std::string> texts =
      parallel::ShardedMap(batch.size(), [&](const std::vector<std::size_t>& mine) {
        std::vector<std::string> out;
        std::vector<char> finished;
        for (const Verified& v : CertifyLocal(spec, batch, mine, nullptr, &finished, {}))
          out.push_back(Encode(v));
        return out;
      });
  std::vector<Verified> out;
  out.reserve(texts.size());
  for (const std::string& text : texts) out.push_back(Decode(text));
  return out;
}

// The objective of a passed box (lower is better), relative to the scenario's own gains.
double Score(const TuneSpec& spec, const Candidate& c) {
  const Performance& p = c.performance;
  const Performance& r = spec.reference;
  // The ratios only where the objective uses them: the references are validated (> 0) only for
  // the simulated objectives (ValidateTuneSpec).
  const auto effort = [&] { return 0.5 * (p.max_r_d / r.max_r_d + p.max_u_d / r.max_u_d); };
  switch (spec.objective) {
    case Objective::kCertifiedBound:
      return c.bound_e;
    case Objective::kTracking:
      return p.rms_e;
    case Objective::kEffort:
      return effort();
    case Objective::kMix:
      return spec.weights.bound * (c.bound_e / spec.reference_bound_e) +
             spec.weights.tracking * (p.rms_e / r.rms_e) + spec.weights.effort * effort();
  }
  return c.bound_e;
}

// The 2^3 children of a box (halved along k, n and delta).
std::vector<Candidate> Children(const Candidate& c, int round) {
  auto halves = [](const proofs::Bounds& b) {
    const double mid = 0.5 * (b.lo + b.hi);
    return std::array<proofs::Bounds, 2>{proofs::Bounds{b.lo, mid}, proofs::Bounds{mid, b.hi}};
  };
  std::vector<Candidate> out;
  for (const proofs::Bounds& k : halves(c.k)) {
    for (const proofs::Bounds& n : halves(c.n)) {
      for (const proofs::Bounds& d : halves(c.delta)) {
        Candidate child;
        child.k = k;
        child.n = n;
        child.delta = d;
        child.round = round;
        child.from_seed = c.from_seed;
        out.push_back(child);
      }
    }
  }
  return out;
}

}  // namespace

void ValidateTuneSpec(const TuneSpec& s) {
  if (s.has_seed) {
    for (const auto& [name, value] : {std::pair<const char*, double>{"tune.seed_k", s.seed_k},
                                      {"tune.seed_n", s.seed_n},
                                      {"tune.seed_delta", s.seed_delta}}) {
      RequireFinite(name, value);
    }
    if (!(s.seed_fraction > 0.0 && s.seed_fraction < 0.5)) {
      ThrowParameterError("tune.seed_fraction", FormatValue(s.seed_fraction),
                          "must be in (0, 0.5)");
    }
  }
  CheckRange("k", s.k);
  CheckRange("n", s.n);
  CheckRange("delta", s.delta);
  if (!(s.k.lo > 0.0))
    ThrowParameterError("tune.k", FormatValue(s.k.lo), "must be > 0 (K positive definite)");
  if (!(s.n.lo > 0.0)) ThrowParameterError("tune.n", FormatValue(s.n.lo), "must be > 0 (4.11)");
  if (!(s.delta.hi < 0.0))
    ThrowParameterError("tune.delta", FormatValue(s.delta.hi), "must be < 0 (4.6)");
  if (s.divisions < 1 || s.divisions > 64) {
    ThrowParameterError("tune.divisions", std::to_string(s.divisions), "must be in [1, 64]");
  }
  if (s.refinements < 0 || s.refinements > 20) {
    ThrowParameterError("tune.refinements", std::to_string(s.refinements), "must be in [0, 20]");
  }
  if (s.threads < 1 || s.threads > 256)
    ThrowParameterError("tune.threads", std::to_string(s.threads), "must be in [1, 256]");
  if (!(s.theta > 0.0 && s.theta < 1.0))
    ThrowParameterError("tune.theta", FormatValue(s.theta), "must lie inside (0, 1)");
  RequireNonNegative("tune.bound.u_tilde", s.u_tilde);
  RequireNonNegative("tune.bound.v", s.v);
  RequireNonNegative("tune.bound.d_tilde", s.d_tilde);
  if (s.max_boxes < 1)
    ThrowParameterError("tune.max_boxes", std::to_string(s.max_boxes), "must be >= 1");
  if (s.accept_tries < 1) {
    ThrowParameterError("tune.accept_tries", std::to_string(s.accept_tries), "must be >= 1");
  }
  if (s.cross_check_max_boxes < 1) {
    ThrowParameterError("tune.cross_check_max_boxes", std::to_string(s.cross_check_max_boxes),
                        "must be >= 1");
  }
  const MixWeights& w = s.weights;
  for (const auto& [name, value] : {std::pair<const char*, double>{"tune.weights.bound", w.bound},
                                    {"tune.weights.tracking", w.tracking},
                                    {"tune.weights.effort", w.effort}}) {
    RequireNonNegative(name, value);
  }
  if (s.objective == Objective::kMix && !(w.bound + w.tracking + w.effort > 0.0)) {
    ThrowParameterError("tune.weights", "[0, 0, 0]", "need at least one positive weight");
  }
  for (const auto& [name, value] :
       {std::pair<const char*, double>{"tune.max_r_d", s.max_r_d}, {"tune.max_u_d", s.max_u_d}}) {
    if (!(value > 0.0))
      ThrowParameterError(name, FormatValue(value), "must be > 0 (+inf: no limit)");
  }
  if (!std::isnan(s.safety_radius) && !(s.safety_radius >= 0.0 && std::isfinite(s.safety_radius))) {
    ThrowParameterError("tune.safety_radius", FormatValue(s.safety_radius),
                        "must be finite and >= 0 (NaN: none)");
  }
  if (NeedsEvaluation(s)) {
    if (!s.evaluate) {
      ThrowParameterError(
          "tune.objective", std::string(ToString(s.objective)),
          "a simulated objective or an actuator limit needs an evaluator (the simulation)");
    }
    const Performance& r = s.reference;
    for (const auto& [name, value] :
         {std::pair<const char*, double>{"tune.reference.rms_e", r.rms_e},
          {"tune.reference.max_r_d", r.max_r_d},
          {"tune.reference.max_u_d", r.max_u_d}}) {
      if (!(value > 0.0 && std::isfinite(value)))
        ThrowParameterError(name, FormatValue(value), "must be finite and > 0");
    }
  }
  if (!(s.reference_bound_e > 0.0 && std::isfinite(s.reference_bound_e))) {
    ThrowParameterError("tune.reference_bound_e", FormatValue(s.reference_bound_e),
                        "must be finite and > 0");
  }
}

std::string_view ToString(Objective objective) {
  switch (objective) {
    case Objective::kCertifiedBound:
      return "bound";
    case Objective::kTracking:
      return "tracking";
    case Objective::kEffort:
      return "effort";
    case Objective::kMix:
      return "mix";
  }
  return "bound";
}

GridResult SearchGrid(const std::vector<GridAxis>& axes, int divisions, int threads,
                      const GridEvaluator& evaluate) {
  if (axes.empty())
    ThrowParameterError("tune.grid", "(no axes)", "give at least one parameter range");
  for (const GridAxis& a : axes) {
    CheckRange(a.name.c_str(), a.range);
    if (!(a.range.lo > 0.0))
      ThrowParameterError("tune." + a.name, FormatValue(a.range.lo), "must be > 0");
  }
  if (divisions < 1 || divisions > 16) {
    ThrowParameterError("tune.grid.divisions", std::to_string(divisions), "must be in [1, 16]");
  }
  if (threads < 1 || threads > 256)
    ThrowParameterError("tune.threads", std::to_string(threads), "must be in [1, 256]");
  // An axis with lo == hi is one point; the others have `divisions`.
  std::vector<std::size_t> per_axis;
  per_axis.reserve(axes.size());
  for (const GridAxis& a : axes)
    per_axis.push_back(a.range.lo == a.range.hi ? 1 : static_cast<std::size_t>(divisions));
  auto at = [&](const Range& r, std::size_t points, std::size_t i) {
    return points == 1
               ? 0.5 * (r.lo + r.hi)
               : r.lo + (r.hi - r.lo) * static_cast<double>(i) / static_cast<double>(points - 1);
  };
  std::size_t count = 1;
  for (std::size_t n : per_axis) count *= n;
  GridResult out;
  out.points.resize(count);
  parallel::ForEachIndex(count, threads, [&](std::size_t i) {
    std::vector<double> values(axes.size());
    std::size_t rest = i;
    for (std::size_t a = axes.size(); a-- > 0;) {
      values[a] = at(axes[a].range, per_axis[a], rest % per_axis[a]);
      rest /= per_axis[a];
    }
    GridPoint p = evaluate(values);
    p.values = values;
    out.points[i] = std::move(p);
  });
  for (std::size_t i = 0; i < count; ++i) {
    const GridPoint& p = out.points[i];
    if (p.feasible && std::isfinite(p.score) &&
        (!out.found || p.score < out.points[out.best].score)) {
      out.found = true;
      out.best = i;
    }
  }
  return out;
}

TuneResult Tune(const TuneSpec& spec, const TuneProgress& progress, const std::atomic<bool>* stop) {
  ValidateTuneSpec(spec);
  const auto start = std::chrono::steady_clock::now();
  TuneResult result;
  std::map<Box, std::size_t> cache;  // box -> index in result.candidates
  std::map<Box, proofs::Certificate> certificates;
  auto grid = [&](const Range& r, int i) {
    const double w = (r.hi - r.lo) / spec.divisions;
    return proofs::Bounds{r.lo + w * i, i + 1 == spec.divisions ? r.hi : r.lo + w * (i + 1)};
  };
  std::vector<Candidate> batch;
  for (int i = 0; i < spec.divisions; ++i) {
    for (int j = 0; j < spec.divisions; ++j) {
      for (int l = 0; l < spec.divisions; ++l) {
        Candidate c;
        c.k = grid(spec.k, i);
        c.n = grid(spec.n, j);
        c.delta = grid(spec.delta, l);
        batch.push_back(c);
      }
    }
  }
  // The scenario's own gains first: a small box around them, clipped to the ranges.
  std::optional<Box> seed_key;
  const auto inside = [](const Range& r, double x) { return x >= r.lo && x <= r.hi; };
  if (spec.has_seed && inside(spec.k, spec.seed_k) && inside(spec.n, spec.seed_n) &&
      inside(spec.delta, spec.seed_delta)) {
    const auto around = [&](const Range& r, double x) {
      const double half = spec.seed_fraction * std::abs(x);
      return proofs::Bounds{std::max(r.lo, x - half), std::min(r.hi, x + half)};
    };
    Candidate c;
    c.k = around(spec.k, spec.seed_k);
    c.n = around(spec.n, spec.seed_n);
    c.delta = around(spec.delta, spec.seed_delta);
    c.from_seed = true;
    seed_key = KeyOf(c);
    batch.insert(batch.begin(), c);
  }
  int finished = 0;  // candidates certified so far, all rounds
  for (int round = 0; round <= spec.refinements && !batch.empty(); ++round) {
    std::vector<Candidate> fresh;
    for (const Candidate& c : batch) {
      if (!cache.count(KeyOf(c))) fresh.push_back(c);
    }
    int done_in_round = 0;
    const int total = static_cast<int>(fresh.size());
    // The estimate: the mean time per candidate so far, times what is left of this round and the
    // children of each refinement round to come (8, or 32 while no box is certified: then up to
    // four undecided boxes are split).
    const int per_round = result.found ? 8 : 32;
    auto report = [&] {
      const double elapsed =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      const int left = (total - done_in_round) + per_round * (spec.refinements - round);
      const double remaining =
          finished > 0 ? elapsed / finished * left : std::numeric_limits<double>::quiet_NaN();
      progress(done_in_round, total, round, elapsed, remaining);
    };
    const std::function<void()> on_done = progress ? std::function<void()>([&] {
      ++done_in_round;
      ++finished;
      report();
    })
                                                   : std::function<void()>();
    std::vector<char> done;
    const std::vector<Verified> verified = CertifyAll(spec, fresh, stop, &done, on_done);
    if (parallel::Size() > 1) {
      finished += total;
      done_in_round = total;
      if (progress) report();
    }
    for (std::size_t i = 0; i < fresh.size(); ++i) {
      if (!done[i]) {
        result.interrupted = true;
        continue;
      }
      Candidate c = fresh[i];
      const proofs::Certificate& cert = verified[i].certificate;
      c.verdict = cert.verdict();
      if (const auto concluded = proofs::Prop42ConclusionsOf(cert))
        c.bound_e = concluded->ultimate_bound_e.hi;
      c.evaluated = verified[i].evaluated;
      c.performance = verified[i].performance;
      c.within_limits = !c.evaluated || WithinLimits(spec, c.performance);
      if (c.verdict == proofs::Verdict::kPassed) c.score = Score(spec, c);
      cache[KeyOf(c)] = result.candidates.size();
      certificates[KeyOf(c)] = cert;
      if (seed_key && KeyOf(c) == *seed_key) {
        result.seed_tried = true;
        result.seed = c;
        result.seed_certificate = cert;
      }
      result.candidates.push_back(c);
    }
    if (stop && parallel::AnyRank(stop->load())) result.interrupted = true;
    // The best certified box within the limits so far (ties: the earliest), refined next round.
    const Candidate* best = nullptr;
    for (const Candidate& c : result.candidates) {
      // A non-finite score (a failed or diverged simulation) is never chosen.
      if (c.verdict == proofs::Verdict::kPassed && c.within_limits && std::isfinite(c.score) &&
          (!best || c.score < best->score)) {
        best = &c;
      }
    }
    batch.clear();
    if (best) {
      result.found = true;
      result.best = *best;
    }
    if (result.interrupted) break;
    if (best) {
      batch = Children(*best, round + 1);
    } else {
      // Nothing certified yet: split the undecided boxes (budget spent), the most promising
      // first (largest k, then smallest n), at most kMaxSplits of them.
      std::vector<const Candidate*> open;
      for (const Candidate& c : result.candidates) {
        if (c.verdict == proofs::Verdict::kInconclusive && c.round == round) open.push_back(&c);
      }
      std::stable_sort(open.begin(), open.end(), [](const Candidate* a, const Candidate* b) {
        return a->k.lo != b->k.lo ? a->k.lo > b->k.lo : a->n.lo < b->n.lo;
      });
      constexpr std::size_t kMaxSplits = 4;
      for (std::size_t i = 0; i < std::min(open.size(), kMaxSplits); ++i) {
        for (const Candidate& child : Children(*open[i], round + 1)) batch.push_back(child);
      }
    }
  }
  if (result.found && spec.accept) {
    // The last test, on the certified boxes in score order (the search's own choice first).
    std::vector<const Candidate*> ranked;
    for (const Candidate& c : result.candidates) {
      if (c.verdict == proofs::Verdict::kPassed && c.within_limits && std::isfinite(c.score))
        ranked.push_back(&c);
    }
    std::stable_sort(ranked.begin(), ranked.end(),
                     [](const Candidate* a, const Candidate* b) { return a->score < b->score; });
    result.found = false;
    // Under MPI the root alone asks (a sampled certificate is minutes of work) and every rank
    // takes its answer.
    const std::size_t tries = std::min(ranked.size(), static_cast<std::size_t>(spec.accept_tries));
    for (std::size_t i = 0; !result.interrupted && i < tries; ++i) {
      const bool accepted = parallel::AnyRank(parallel::IsRoot() && spec.accept(*ranked[i]));
      result.accept_trials.emplace_back(*ranked[i], accepted);
      if (accepted) {
        result.found = true;
        result.best = *ranked[i];
        break;
      }
      // Ctrl-C between two tries stops them (not after the last: that is a refusal).
      if (i + 1 < tries && stop && parallel::AnyRank(stop->load())) result.interrupted = true;
    }
    result.refused = !result.found;
  }
  if (result.found) result.certificate = certificates.at(KeyOf(result.best));
  if (result.found && spec.method == proofs::Prop42Method::kAnalytic) {
    // The chosen box by the branch and bound on the core's own code: the cross-check of the
    // analytic candidates, and the certificate with a cover (shoal recheck's independent check).
    proofs::Prop42Inputs in = InputsFor(spec, result.best);
    in.method = proofs::Prop42Method::kBranchAndBound;
    in.max_boxes = spec.cross_check_max_boxes;
    result.cross_checked = true;
    result.cross_check = proofs::CertifyProp42(in);
    if (result.cross_check.verdict() == proofs::Verdict::kPassed) {
      result.certificate = result.cross_check;
    } else if (result.cross_check.verdict() == proofs::Verdict::kInconclusive) {
      // A wide box can exceed the budget (the centred form's dependency over six dimensions): the
      // code is then checked at the box's centre, and the analytic certificate covers the box.
      const auto centre = [](const proofs::Bounds& b) {
        const double m = 0.5 * (b.lo + b.hi);
        return proofs::Bounds{m, m};
      };
      in.k11 = in.k22 = centre(in.k11);
      in.n = centre(in.n);
      in.delta = centre(in.delta);
      result.cross_check_at_centre = true;
      result.cross_check = proofs::CertifyProp42(in);
    }
  }
  result.best_is_seed = result.found && result.best.from_seed;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace shoal::tune
