#include "checks/tune/tune.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <thread>
#include <tuple>

#include "checks/parallel/mpi_shard.h"
#include "core/common/validate.h"
#include "proofs/prop42.h"

namespace shoal::tune {

namespace {

void CheckRange(const char* name, const Range& r) {
  if (!std::isfinite(r.lo) || !std::isfinite(r.hi) || !(r.lo <= r.hi)) {
    ThrowParameterError(std::string("tune.") + name, "[" + FormatValue(r.lo) + ", " + FormatValue(r.hi) + "]",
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
  in.max_boxes = spec.max_boxes;
  return in;
}

// Certifies the candidates `indices` of `batch` on `threads` threads; results in the order of
// `indices`.
// With `stop` set, no new candidate is started; `done[i]` says which finished.
std::vector<proofs::Certificate> CertifyLocal(const TuneSpec& spec, const std::vector<Candidate>& batch,
                                              const std::vector<std::size_t>& indices, const std::atomic<bool>* stop,
                                              std::vector<char>* done) {
  std::vector<proofs::Certificate> out(indices.size());
  done->assign(indices.size(), 0);
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (std::size_t i = next++; i < indices.size(); i = next++) {
      if (stop && stop->load()) return;
      out[i] = proofs::CertifyProp42(InputsFor(spec, batch[indices[i]]));
      (*done)[i] = 1;
    }
  };
  const int threads = std::min<int>(spec.threads, static_cast<int>(std::max<std::size_t>(indices.size(), 1)));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  return out;
}

// Certifies every candidate of `batch`; results by index. On one process: `spec.threads` threads
// over the batch. Under MPI: rank r certifies the candidates i with i % ranks == r (on its threads)
// and every rank receives all certificates in candidate order (exact JSON round trip), so every
// rank, and a single process, takes the same search path.
// On one process `stop` is honoured per candidate (`done` says which finished); under MPI every
// candidate of the round is certified (the ranks agree on stopping between rounds).
std::vector<proofs::Certificate> CertifyAll(const TuneSpec& spec, const std::vector<Candidate>& batch,
                                            const std::atomic<bool>* stop, std::vector<char>* done) {
  if (parallel::Size() == 1) {
    std::vector<std::size_t> all(batch.size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
    return CertifyLocal(spec, batch, all, stop, done);
  }
  done->assign(batch.size(), 1);
  const std::vector<std::string> texts = parallel::ShardedMap(batch.size(), [&](const std::vector<std::size_t>& mine) {
    std::vector<std::string> out;
    std::vector<char> finished;
    for (const proofs::Certificate& c : CertifyLocal(spec, batch, mine, nullptr, &finished)) {
      out.push_back(proofs::FormatCertificateJson(c));
    }
    return out;
  });
  std::vector<proofs::Certificate> out;
  out.reserve(texts.size());
  for (const std::string& text : texts) out.push_back(proofs::ParseCertificateJson(text, "tune: a certificate from another MPI rank"));
  return out;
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
        out.push_back(child);
      }
    }
  }
  return out;
}

}  // namespace

void ValidateTuneSpec(const TuneSpec& s) {
  CheckRange("k", s.k);
  CheckRange("n", s.n);
  CheckRange("delta", s.delta);
  if (!(s.k.lo > 0.0)) ThrowParameterError("tune.k", FormatValue(s.k.lo), "must be > 0 (K positive definite)");
  if (!(s.n.lo > 0.0)) ThrowParameterError("tune.n", FormatValue(s.n.lo), "must be > 0 (4.11)");
  if (!(s.delta.hi < 0.0)) ThrowParameterError("tune.delta", FormatValue(s.delta.hi), "must be < 0 (4.6)");
  if (s.divisions < 1 || s.divisions > 64) {
    ThrowParameterError("tune.divisions", std::to_string(s.divisions), "must be in [1, 64]");
  }
  if (s.refinements < 0 || s.refinements > 20) {
    ThrowParameterError("tune.refinements", std::to_string(s.refinements), "must be in [0, 20]");
  }
  if (s.threads < 1 || s.threads > 256) ThrowParameterError("tune.threads", std::to_string(s.threads), "must be in [1, 256]");
  if (!(s.theta > 0.0 && s.theta < 1.0)) ThrowParameterError("tune.theta", FormatValue(s.theta), "must lie inside (0, 1)");
  RequireNonNegative("tune.bound.u_tilde", s.u_tilde);
  RequireNonNegative("tune.bound.v", s.v);
  RequireNonNegative("tune.bound.d_tilde", s.d_tilde);
  if (s.max_boxes < 1) ThrowParameterError("tune.max_boxes", std::to_string(s.max_boxes), "must be >= 1");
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
  for (int round = 0; round <= spec.refinements && !batch.empty(); ++round) {
    std::vector<Candidate> fresh;
    for (const Candidate& c : batch) {
      if (!cache.count(KeyOf(c))) fresh.push_back(c);
    }
    std::vector<char> done;
    const std::vector<proofs::Certificate> certs = CertifyAll(spec, fresh, stop, &done);
    for (std::size_t i = 0; i < fresh.size(); ++i) {
      if (!done[i]) {
        result.interrupted = true;
        continue;
      }
      Candidate c = fresh[i];
      c.verdict = certs[i].verdict();
      if (c.verdict == proofs::Verdict::kPassed) c.bound_e = certs[i].conclusions.at("ultimate_bound_e").hi;
      cache[KeyOf(c)] = result.candidates.size();
      certificates[KeyOf(c)] = certs[i];
      result.candidates.push_back(c);
    }
    if (progress) progress(static_cast<int>(fresh.size()), static_cast<int>(batch.size()), round);
    if (stop && parallel::AnyRank(stop->load())) result.interrupted = true;
    // The best certified box so far (ties: the earliest), refined next round.
    const Candidate* best = nullptr;
    for (const Candidate& c : result.candidates) {
      if (c.verdict == proofs::Verdict::kPassed && (!best || c.bound_e < best->bound_e)) best = &c;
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
  if (result.found) result.certificate = certificates.at(KeyOf(result.best));
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace shoal::tune
