#include "checks/tune/tune.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <catch2/catch.hpp>

#include "core/common/validate.h"
#include "core/control/outer_loop.h"
#include "proofs/prop42.h"
#include "proofs/recheck.h"

namespace shoal::tune {
namespace {

// A small box around the thesis's gains (Sec. 7.1: k = 0.5, n = 5, delta = -0.02) with modest
// input bounds: W = 0.09 < theta k = 0.25.
TuneSpec SmallBox() {
  TuneSpec s;
  s.k = {0.495, 0.505};
  s.n = {4.95, 5.05};
  s.delta = {-0.0202, -0.0198};
  s.divisions = 1;
  s.refinements = 2;
  s.u_tilde = 0.05;
  s.v = 0.02;
  s.d_tilde = 0.02;
  return s;
}

TEST_CASE(
    "Tune: a small box around the thesis's gains gives certified gains no worse than the thesis's",
    "[tune]") {
  const TuneSpec spec = SmallBox();
  const TuneResult r = Tune(spec);
  REQUIRE(r.found);
  REQUIRE(r.best.verdict == proofs::Verdict::kPassed);
  // The certificate holds for the whole chosen box and rechecks from its file.
  const std::string text = proofs::FormatCertificateJson(r.certificate);
  const proofs::RecheckResult again =
      proofs::RecheckCertificate(proofs::ParseCertificateJson(text, "t.json"), "t.json");
  REQUIRE(again.ok);
  REQUIRE(again.recomputed.verdict() == proofs::Verdict::kPassed);
  REQUIRE(r.certificate.inputs.at("K.k11") == r.best.k);
  REQUIRE(r.certificate.inputs.at("n") == r.best.n);
  // The thesis's own gains under the same bounds.
  OuterLoopGains<double> thesis;
  proofs::Prop42Inputs in = proofs::Prop42InputsFromGains(thesis, spec.theta);
  in.u_tilde = spec.u_tilde;
  in.v = spec.v;
  in.d_tilde = spec.d_tilde;
  const proofs::Certificate own = proofs::CertifyProp42(in);
  REQUIRE(own.verdict() == proofs::Verdict::kPassed);
  INFO("tuned " << r.best.bound_e << ", thesis " << own.conclusions.at("ultimate_bound_e").hi);
  REQUIRE(r.best.bound_e <= own.conclusions.at("ultimate_bound_e").hi);
  // Refinement was used: the chosen box is a child of the coarse one.
  REQUIRE(r.best.round >= 1);
  REQUIRE(r.best.k.hi - r.best.k.lo < spec.k.hi - spec.k.lo);
}

TEST_CASE(
    "Tune: the box around the scenario's own gains certifies when a wide search does not, and says "
    "why when it fails",
    "[tune]") {
  // A wide box in one piece and one refinement: too wide for the branch and bound to certify by
  // itself (the seed matters there; the analytic method decides wide boxes, below).
  TuneSpec wide = SmallBox();
  wide.k = {0.2, 1.0};
  wide.n = {2.0, 10.0};
  wide.delta = {-0.5, -0.01};
  wide.refinements = 1;
  wide.method = proofs::Prop42Method::kBranchAndBound;
  const TuneResult without = Tune(wide);
  REQUIRE(!without.found);
  REQUIRE(!without.seed_tried);
  // The analytic method certifies within the wide box, and the branch and bound on the core's
  // code confirms the chosen box or, past its budget, the box's centre.
  TuneSpec analytic = wide;
  analytic.method = proofs::Prop42Method::kAnalytic;
  const TuneResult found = Tune(analytic);
  REQUIRE(found.found);
  REQUIRE(found.cross_checked);
  REQUIRE(found.cross_check.verdict() == proofs::Verdict::kPassed);
  REQUIRE(found.certificate.verdict() == proofs::Verdict::kPassed);
  REQUIRE(found.certificate.conclusions.at("ultimate_bound_e").hi == Approx(found.best.bound_e));
  // With the thesis's gains as the seed: their +-0.5 % box is the first candidate and passes.
  TuneSpec seeded = wide;
  seeded.has_seed = true;
  seeded.seed_k = 0.5;
  seeded.seed_n = 5.0;
  seeded.seed_delta = -0.02;
  const TuneResult with = Tune(seeded);
  REQUIRE(with.seed_tried);
  REQUIRE(with.seed.verdict == proofs::Verdict::kPassed);
  REQUIRE(with.seed.k.lo == Approx(0.4975));
  REQUIRE(with.seed.delta.hi == Approx(-0.0199));
  REQUIRE(with.found);
  REQUIRE(with.best_is_seed);
  REQUIRE(with.best.k.lo >= with.seed.k.lo);
  REQUIRE(with.best.k.hi <= with.seed.k.hi);
  REQUIRE(with.certificate.verdict() == proofs::Verdict::kPassed);
  // Input bounds past (4.16) for those gains: the seed fails, and its certificate says which
  // obligation and by how much.
  TuneSpec too_large = seeded;
  too_large.u_tilde = 0.5;
  too_large.v = 0.2;
  const TuneResult failed = Tune(too_large);
  REQUIRE(failed.seed_tried);
  REQUIRE(failed.seed.verdict == proofs::Verdict::kFailed);
  REQUIRE(!failed.found);
  bool named = false;
  for (const proofs::Obligation& o : failed.seed_certificate.obligations) {
    if (o.verdict == proofs::Verdict::kFailed) named = named || o.margin.lo < 0.0;
  }
  REQUIRE(named);
  // A seed outside the ranges is not a candidate; a bad fraction is an error naming the field.
  TuneSpec outside = seeded;
  outside.seed_k = 2.0;
  REQUIRE(!Tune(outside).seed_tried);
  TuneSpec bad = seeded;
  bad.seed_fraction = 0.0;
  REQUIRE_THROWS_WITH(ValidateTuneSpec(bad), Catch::Contains("tune.seed_fraction = 0"));
}

TEST_CASE("Tune: a box that straddles the input restriction (4.16) is never reported as certified",
          "[tune]") {
  TuneSpec s;
  // W = v = 0.2, theta = 0.5: (4.16) holds only for k > 0.4.
  s.k = {0.38, 0.42};
  s.n = {5.0, 5.0};
  s.delta = {-0.02, -0.02};
  s.divisions = 2;
  s.refinements = 2;
  s.v = 0.2;
  s.max_boxes = 2000;  // boxes at the boundary spend their budget (inconclusive): keep it small
  const TuneResult r = Tune(s);
  REQUIRE_FALSE(r.candidates.empty());
  for (const Candidate& c : r.candidates) {
    INFO("k in [" << c.k.lo << ", " << c.k.hi << "] " << proofs::ToString(c.verdict));
    if (c.verdict == proofs::Verdict::kPassed) REQUIRE(0.5 * c.k.lo > 0.2);
    if (0.5 * c.k.lo <= 0.2) REQUIRE(c.verdict != proofs::Verdict::kPassed);
  }
}

TEST_CASE("Tune: the result does not depend on the number of threads", "[tune]") {
  TuneSpec one = SmallBox();
  one.divisions = 2;
  one.refinements = 1;
  TuneSpec two = one;
  two.threads = 2;
  const TuneResult a = Tune(one), b = Tune(two);
  REQUIRE(a.candidates.size() == b.candidates.size());
  for (std::size_t i = 0; i < a.candidates.size(); ++i) {
    REQUIRE(a.candidates[i].k == b.candidates[i].k);
    REQUIRE(a.candidates[i].n == b.candidates[i].n);
    REQUIRE(a.candidates[i].delta == b.candidates[i].delta);
    REQUIRE(a.candidates[i].verdict == b.candidates[i].verdict);
    REQUIRE(a.candidates[i].bound_e == b.candidates[i].bound_e);
  }
  REQUIRE(proofs::FormatCertificateJson([&] {
            proofs::Certificate c = a.certificate;
            c.seconds = 0;
            return c;
          }()) == proofs::FormatCertificateJson([&] {
            proofs::Certificate c = b.certificate;
            c.seconds = 0;
            return c;
          }()));
}

TEST_CASE("Tune: bad bounds are errors that name the field", "[tune][errors]") {
  auto fails = [](void (*edit)(TuneSpec&), const char* message) {
    TuneSpec s = SmallBox();
    edit(s);
    REQUIRE_THROWS_WITH(Tune(s), Catch::Contains(message));
  };
  fails(
      [](TuneSpec& s) {
        s.k = {0.6, 0.4};
      },
      "tune.k = [0.6, 0.4]: must be a finite range with lo <= hi");
  fails([](TuneSpec& s) { s.n = {1.0, INFINITY}; }, "tune.n");
  fails([](TuneSpec& s) { s.delta = {-0.1, 0.0}; }, "tune.delta = 0: must be < 0");
  fails([](TuneSpec& s) { s.k = {0.0, 0.5}; }, "tune.k = 0: must be > 0");
  fails([](TuneSpec& s) { s.divisions = 0; }, "tune.divisions = 0");
  fails([](TuneSpec& s) { s.threads = 0; }, "tune.threads = 0");
  fails([](TuneSpec& s) { s.theta = 1.0; }, "tune.theta");
  fails([](TuneSpec& s) { s.v = -1.0; }, "tune.bound.v");
  fails([](TuneSpec& s) { s.objective = Objective::kTracking; },
        "tune.objective = tracking: a simulated objective");
  fails([](TuneSpec& s) { s.max_r_d = 0.0; }, "tune.max_r_d = 0");
  fails([](TuneSpec& s) { s.weights.effort = -1.0; }, "tune.weights.effort");
  fails(
      [](TuneSpec& s) {
        s.objective = Objective::kMix;
        s.weights = {0.0, 0.0, 0.0};
      },
      "tune.weights = [0, 0, 0]");
  fails(
      [](TuneSpec& s) {
        s.objective = Objective::kEffort;
        s.evaluate = [](double, double, double) { return Performance{}; };
        s.reference.rms_e = 0.1;
        s.reference.max_u_d = 0.5;
      },
      "tune.reference.max_r_d = 0");
}

// A synthetic evaluator, fast and exact: tracking improves with k, effort grows with k.
Performance Synthetic(double k, double n, double delta) {
  Performance p;
  p.rms_e = 0.05 / k + 0.001 * n;
  p.max_e = 2.0 * p.rms_e;
  p.max_r_d = 0.4 * k - delta;
  p.max_u_d = 0.5 + 0.1 * k;
  return p;
}

TuneSpec SyntheticBox(Objective objective) {
  TuneSpec s = SmallBox();
  s.k = {0.48, 0.52};
  s.divisions = 2;
  s.refinements = 1;
  s.objective = objective;
  s.evaluate = Synthetic;
  s.reference = Synthetic(0.5, 5.0, -0.02);
  return s;
}

TEST_CASE("Tune: the objective chooses among the certified boxes, and a limit excludes boxes",
          "[tune]") {
  const TuneResult tracking = Tune(SyntheticBox(Objective::kTracking));
  const TuneResult effort = Tune(SyntheticBox(Objective::kEffort));
  REQUIRE(tracking.found);
  REQUIRE(effort.found);
  // Every certified box was simulated once, and scored by the objective; the best is the minimum.
  for (const TuneResult* r : {&tracking, &effort}) {
    for (const Candidate& c : r->candidates) {
      REQUIRE(c.evaluated == (c.verdict == proofs::Verdict::kPassed));
      if (c.verdict == proofs::Verdict::kPassed) REQUIRE(r->best.score <= c.score);
    }
  }
  // Tracking wants the stiffest k of the box, effort the softest.
  REQUIRE(tracking.best.k.hi == 0.52);
  REQUIRE(effort.best.k.lo == 0.48);
  REQUIRE(tracking.best.score == Approx(Synthetic(0.5 * (tracking.best.k.lo + 0.52), 0, 0).rms_e +
                                        0.0005 * (tracking.best.n.lo + tracking.best.n.hi)));
  // The certified-bound objective needs no simulation.
  const TuneResult bound = Tune(SmallBox());
  for (const Candidate& c : bound.candidates) REQUIRE_FALSE(c.evaluated);
  // An actuator limit on |r_d| that the stiff half breaks: tracking must choose from the soft half.
  TuneSpec limited = SyntheticBox(Objective::kTracking);
  limited.max_r_d = 0.4 * 0.5 + 0.02;  // max_r_d = 0.4 k - delta > this for k > ~0.5
  const TuneResult within = Tune(limited);
  REQUIRE(within.found);
  REQUIRE(within.best.within_limits);
  REQUIRE(within.best.performance.max_r_d <= limited.max_r_d);
  bool excluded = false;
  for (const Candidate& c : within.candidates) excluded = excluded || !c.within_limits;
  REQUIRE(excluded);
  REQUIRE(within.best.k.hi <= 0.5 + 1e-12);
  // A limit nothing meets: nothing is chosen, though boxes are certified.
  limited.max_r_d = 1e-3;
  const TuneResult none = Tune(limited);
  REQUIRE_FALSE(none.found);
  bool certified = false;
  for (const Candidate& c : none.candidates)
    certified = certified || c.verdict == proofs::Verdict::kPassed;
  REQUIRE(certified);
  // The mix of bound, tracking and effort is their weighted sum, each relative to the reference.
  TuneSpec mix = SyntheticBox(Objective::kMix);
  mix.weights = {0.0, 1.0, 0.0};
  const TuneResult tracking_only = Tune(mix);
  REQUIRE(tracking_only.best.k == tracking.best.k);
  REQUIRE(tracking_only.best.score == Approx(tracking.best.score / mix.reference.rms_e));
}

TEST_CASE(
    "Tune: a last acceptance test tries the certified boxes in score order and chooses the first "
    "it accepts, or nothing",
    "[tune]") {
  const TuneResult plain = Tune(SyntheticBox(Objective::kTracking));
  REQUIRE(plain.found);
  REQUIRE(plain.accept_trials.empty());
  std::vector<const Candidate*> ranked;
  for (const Candidate& c : plain.candidates) {
    if (c.verdict == proofs::Verdict::kPassed && c.within_limits) ranked.push_back(&c);
  }
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const Candidate* a, const Candidate* b) { return a->score < b->score; });
  REQUIRE(ranked.size() >= 3);
  REQUIRE(ranked.front()->k == plain.best.k);
  // Refuse the search's own choice: the next box in score order is chosen and cross-checked.
  TuneSpec spec = SyntheticBox(Objective::kTracking);
  int calls = 0;
  spec.accept = [&](const Candidate& c) {
    ++calls;
    return !(c.k == plain.best.k && c.n == plain.best.n && c.delta == plain.best.delta);
  };
  const TuneResult second = Tune(spec);
  REQUIRE(calls == 2);
  REQUIRE(second.found);
  REQUIRE_FALSE(second.refused);
  REQUIRE(second.accept_trials.size() == 2);
  REQUIRE_FALSE(second.accept_trials[0].second);
  REQUIRE(second.accept_trials[1].second);
  REQUIRE(second.best.k == ranked[1]->k);
  REQUIRE(second.best.n == ranked[1]->n);
  REQUIRE(second.best.score == ranked[1]->score);
  REQUIRE(second.certificate.inputs.at("K.k11") == second.best.k);
  REQUIRE(second.certificate.verdict() == proofs::Verdict::kPassed);
  // Refuse everything: at most accept_tries boxes are asked, and nothing is found.
  spec.accept = [&](const Candidate&) {
    ++calls;
    return false;
  };
  spec.accept_tries = 2;
  calls = 0;
  const TuneResult none = Tune(spec);
  REQUIRE(calls == 2);
  REQUIRE_FALSE(none.found);
  REQUIRE(none.refused);
  REQUIRE(none.accept_trials.size() == 2);
  REQUIRE(none.accept_trials[0].first.k == plain.best.k);
  spec.accept_tries = 0;
  REQUIRE_THROWS_WITH(Tune(spec), Catch::Contains("tune.accept_tries"));
}

TEST_CASE("Tune: a box whose simulation fails or is not finite is never chosen", "[tune]") {
  // The stiff half (k > 0.5) would track best, but its simulations give NaN; those of the upper
  // half in n throw.
  TuneSpec spec = SyntheticBox(Objective::kTracking);
  spec.threads = 2;
  spec.evaluate = [](double k, double n, double delta) {
    if (n > 5.0) throw std::runtime_error("diverged");
    Performance p = Synthetic(k, n, delta);
    if (k > 0.5) p.rms_e = std::nan("");
    return p;
  };
  const TuneResult r = Tune(spec);
  REQUIRE(r.found);
  REQUIRE(r.best.k.hi <= 0.5 + 1e-12);
  REQUIRE(r.best.n.hi <= 5.0 + 1e-12);
  REQUIRE(std::isfinite(r.best.score));
  bool unscored = false;
  for (const Candidate& c : r.candidates)
    unscored = unscored || (c.evaluated && !std::isfinite(c.score));
  REQUIRE(unscored);
  // The same for a grid point with a NaN score.
  const GridResult grid =
      SearchGrid({{"k_r", {5.0, 20.0}}}, 3, 1, [](const std::vector<double>& x) {
        GridPoint p;
        p.feasible = true;
        p.score = x[0] > 15.0 ? std::nan("") : 1.0 / x[0];
        return p;
      });
  REQUIRE(grid.points[grid.best].values[0] == 12.5);
}

TEST_CASE("Tune: progress reports every candidate with an estimate of the time left", "[tune]") {
  TuneSpec spec = SyntheticBox(Objective::kTracking);
  spec.threads = 2;
  std::vector<int> done_seen;
  std::vector<double> remaining_seen;
  int rounds = -1;
  const TuneResult r =
      Tune(spec, [&](int done, int total, int round, double elapsed, double remaining) {
        REQUIRE(done >= 1);
        REQUIRE(done <= total);
        REQUIRE(elapsed >= 0.0);
        rounds = std::max(rounds, round);
        done_seen.push_back(done);
        remaining_seen.push_back(remaining);
      });
  REQUIRE(done_seen.size() == r.candidates.size());
  REQUIRE(rounds == spec.refinements);
  for (double remaining : remaining_seen) REQUIRE(std::isfinite(remaining));
  REQUIRE(remaining_seen.back() == 0.0);  // the last candidate of the last round
}

TEST_CASE("SearchGrid: every point of the grid, the best feasible one, independent of threads",
          "[tune]") {
  const std::vector<GridAxis> axes = {
      {"k_u", {5.0, 20.0}}, {"k_r", {2.0, 2.0}}, {"w1", {0.5, 1.5}}};
  // Feasible below k_u = 15; the score prefers w1 near 1 and large k_u.
  const GridEvaluator evaluate = [](const std::vector<double>& x) {
    GridPoint p;
    p.feasible = x[0] < 15.0;
    p.reason = p.feasible ? "" : "k_u too large";
    p.score = std::abs(x[2] - 1.0) - 0.01 * x[0];
    p.measured["k_r"] = x[1];
    return p;
  };
  const GridResult one = SearchGrid(axes, 3, 1, evaluate);
  REQUIRE(one.points.size() == 9);  // 3 x 1 (a fixed axis is one point) x 3
  REQUIRE(one.points[0].values == std::vector<double>{5.0, 2.0, 0.5});
  REQUIRE(one.points[1].values == std::vector<double>{5.0, 2.0, 1.0});
  REQUIRE(one.points[8].values == std::vector<double>{20.0, 2.0, 1.5});
  REQUIRE(one.found);
  REQUIRE(one.points[one.best].values == std::vector<double>{12.5, 2.0, 1.0});
  for (const GridPoint& p : one.points) {
    if (p.feasible) REQUIRE(one.points[one.best].score <= p.score);
  }
  const GridResult two = SearchGrid(axes, 3, 2, evaluate);
  REQUIRE(two.best == one.best);
  for (std::size_t i = 0; i < one.points.size(); ++i)
    REQUIRE(two.points[i].values == one.points[i].values);
  // One division: the midpoints. Nothing feasible: not found.
  const GridResult mid =
      SearchGrid(axes, 1, 1, [](const std::vector<double>&) { return GridPoint{}; });
  REQUIRE(mid.points.size() == 1);
  REQUIRE(mid.points[0].values == std::vector<double>{12.5, 2.0, 1.0});
  REQUIRE_FALSE(mid.found);
  // Bad grids name the field.
  REQUIRE_THROWS_WITH(SearchGrid({}, 3, 1, evaluate), Catch::Contains("tune.grid"));
  REQUIRE_THROWS_WITH(SearchGrid({{"k_u", {20.0, 5.0}}}, 3, 1, evaluate),
                      Catch::Contains("tune.k_u = [20, 5]"));
  REQUIRE_THROWS_WITH(SearchGrid({{"w1", {0.0, 1.0}}}, 3, 1, evaluate),
                      Catch::Contains("tune.w1 = 0: must be > 0"));
  REQUIRE_THROWS_WITH(SearchGrid(axes, 17, 1, evaluate),
                      Catch::Contains("tune.grid.divisions = 17"));
}

}  // namespace
}  // namespace shoal::tune
