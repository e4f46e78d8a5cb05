#include "checks/tune/tune.h"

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

TEST_CASE("Tune: a small box around the thesis's gains gives certified gains no worse than the thesis's",
          "[tune]") {
  const TuneSpec spec = SmallBox();
  const TuneResult r = Tune(spec);
  REQUIRE(r.found);
  REQUIRE(r.best.verdict == proofs::Verdict::kPassed);
  // The certificate holds for the whole chosen box and rechecks from its file.
  const std::string text = proofs::FormatCertificateJson(r.certificate);
  const proofs::RecheckResult again = proofs::RecheckCertificate(proofs::ParseCertificateJson(text, "t.json"), "t.json");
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

TEST_CASE("Tune: a box that straddles the input restriction (4.16) is never reported as certified", "[tune]") {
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
  fails([](TuneSpec& s) { s.k = {0.6, 0.4}; }, "tune.k = [0.6, 0.4]: must be a finite range with lo <= hi");
  fails([](TuneSpec& s) { s.n = {1.0, INFINITY}; }, "tune.n");
  fails([](TuneSpec& s) { s.delta = {-0.1, 0.0}; }, "tune.delta = 0: must be < 0");
  fails([](TuneSpec& s) { s.k = {0.0, 0.5}; }, "tune.k = 0: must be > 0");
  fails([](TuneSpec& s) { s.divisions = 0; }, "tune.divisions = 0");
  fails([](TuneSpec& s) { s.threads = 0; }, "tune.threads = 0");
  fails([](TuneSpec& s) { s.theta = 1.0; }, "tune.theta");
  fails([](TuneSpec& s) { s.v = -1.0; }, "tune.bound.v");
}

}  // namespace
}  // namespace shoal::tune
