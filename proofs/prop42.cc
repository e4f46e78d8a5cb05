#include "proofs/prop42.h"

#include <chrono>
#include <cmath>
#include <vector>

#include "core/control/outer_loop.h"
#include "proofs/branch_and_bound.h"
#include "proofs/interval/interval.h"
#include "proofs/interval/jet.h"
#include "proofs/obligation_helpers.h"

namespace shoal::proofs {

namespace {

using I = Interval;
using internal::Decide;
using internal::ToBounds;
using internal::ToInterval;

void CheckBounds(const char* name, const Bounds& b) {
  if (!std::isfinite(b.lo) || !std::isfinite(b.hi) || !(b.lo <= b.hi)) {
    ThrowParameterError(std::string("prop42.") + name,
                        "[" + FormatValue(b.lo) + ", " + FormatValue(b.hi) + "]",
                        "must be a finite interval with lo <= hi");
  }
}

// f(e') = V_dot at the worst admissible w plus (1 - theta) e'^T K e' tanh(|e'|/n)/|e'|, on the
// polar box r x phi; the obligation is f <= 0. The nominal part e'^T Gamma u_bar_d comes from
// the core's OuterLoopController (4.11) at psi = 0 and d_hat = d = 0 (in {B} psi drops out, and
// the linear inputs are all in w); e'^T w <= |e'| W analytically. T is Interval (the value at a
// point) or Jet (value and derivatives over a box, for the centred form).
template <typename T>
T CalcDecreaseSlack(const OuterLoopController<T>& controller, const T& k11, const T& k12,
                    const T& k22, const T& n, const T& theta, const T& delta, const T& W,
                    const T& r, const T& phi) {
  using std::cos;
  using std::sin;
  using std::tanh;
  const T c = cos(phi);
  const T s = sin(phi);
  const Vector2<T> e_prime(r * c, r * s);
  const Vector2<T> e(e_prime(0) + delta, e_prime(1));
  const OuterLoopCommand<T> cmd =
      controller.CalcControlFromError(e, T(0.0), Vector2<T>(T(0.0), T(0.0)));
  // Gamma u_bar_d = [u_d, -delta r_d] (4.7).
  const T nominal = e_prime(0) * cmd.u_d - e_prime(1) * (delta * cmd.r_d);
  const T quadratic = r * r * (k11 * c * c + k12 * c * s * 2.0 + k22 * s * s);
  const T required = (T(1.0) - theta) * quadratic * tanh(r / n) / r;
  return nominal + r * W + required;
}

// A box of the branch and bound: the polar state (r, phi) and the gains, which are split too
// when a gain box is given, so that the gains' dependency between terms shrinks.
// A box of the search: r, phi (polar e'), then k11, k12, k22, n.
using Box = IntervalBox<6>;
enum Dim : std::size_t { kR, kPhi, kK11, kK12, kK22, kN };

// Relative widths; the widest is split. (Splitting where the centred form's width comes from,
// |df/dx_i| w_i, was tried: it stalls on the thin margin at the inner radius.)
std::size_t WidestDimension(const Box& b) {
  const auto rel = [](const I& x) { return x.width() / std::max(std::abs(x.mid()), 1e-300); };
  const double widths[] = {
      rel(b[kR]),   b[kPhi].width(),
      rel(b[kK11]), b[kK12].width() / std::max(std::abs(b[kK11].mid()), 1e-300),
      rel(b[kK22]), rel(b[kN])};
  std::size_t best = 0;
  for (std::size_t i = 1; i < 6; ++i) {
    if (widths[i] > widths[best]) best = i;
  }
  return best;
}

// The slack over a box in the centred form (jet.h): the value at the box's centre plus the
// derivative enclosures over the box times the offsets, intersected with the naive enclosure
// (the jet's value, so no separate naive evaluation is needed). Sound for every point of the
// box; tighter than the naive enclosure by a factor that grows as the box shrinks, which is
// what lets the branch and bound stop early. N = 6 differentiates in (r, phi) and the four
// gains; N = 2, for a point gain set, in (r, phi) only (the gains are constants), at a third of
// the derivative arithmetic.
template <int N>
I EvaluateSlack(const Box& box, const I& theta, const I& delta, const I& W) {
  using J = Jet<N>;
  const Box& parts = box;
  std::array<J, 6> x;
  std::array<I, 6> centre;
  std::array<I, N> offsets;
  for (std::size_t k = 0; k < 6; ++k) {
    if (k < static_cast<std::size_t>(N)) {
      x[k] = J::Variable(parts[k], static_cast<int>(k));
      centre[k] = I(parts[k].mid());
      offsets[k] = parts[k] - centre[k];
    } else {
      x[k] = J(parts[k]);  // a point (N = 2 is used only for point gains)
      centre[k] = parts[k];
    }
  }
  OuterLoopGains<J> jet_gains;
  jet_gains.K << x[2], x[3], x[3], x[4];
  jet_gains.n = x[5];
  jet_gains.delta = J(delta);
  const J over_box = CalcDecreaseSlack<J>(OuterLoopController<J>(jet_gains), x[2], x[3], x[4], x[5],
                                          J(theta), J(delta), J(W), x[0], x[1]);
  OuterLoopGains<I> gains;
  gains.K << centre[2], centre[3], centre[3], centre[4];
  gains.n = centre[5];
  gains.delta = delta;
  const I at_centre =
      CalcDecreaseSlack<I>(OuterLoopController<I>(gains), centre[2], centre[3], centre[4],
                           centre[5], theta, delta, W, centre[0], centre[1]);
  return CentredForm(over_box, at_centre, offsets);
}

// The conclusions' names in the file: the one place they are spelled (Prop42ConclusionsOf reads
// them back).
constexpr const char* kUltimateBoundEPrime = "ultimate_bound_e_prime";
constexpr const char* kUltimateBoundE = "ultimate_bound_e";
constexpr const char* kDecreaseRadius = "decrease_radius";
constexpr const char* kLambdaMinK = "lambda_min_K";

void SetConclusions(const Prop42Conclusions& c, Certificate* cert) {
  cert->conclusions[kUltimateBoundEPrime] = c.ultimate_bound_e_prime;
  cert->conclusions[kUltimateBoundE] = c.ultimate_bound_e;
  cert->conclusions[kDecreaseRadius] = c.decrease_radius;
  cert->conclusions[kLambdaMinK] = c.lambda_min_K;
}

// The analytic method's obligation: `worst` encloses r_in g(r_in), the sup of the slack over
// the annulus [r_in, r_out] (CertifyProp42).
void AnalyticDecrease(Obligation* o, const I& worst, double r_in, double r_out) {
  o->name = "lyapunov_decrease_analytic";
  o->statement =
      "V_dot <= -(1 - theta) e'^T K e' tanh(|e'|/n)/|e'| for every |w| <= W on inner_factor rho <= "
      "|e'| <= outer_radius: "
      "the slack is at most |e'| (W - theta lambda_min(K) tanh(|e'|/n)), decreasing in |e'|, so at "
      "most its value at the "
      "inner radius";
  o->enclosure = {r_in, r_out};
  o->margin = ToBounds(-worst);
  o->verdict = Decide(-worst);
  o->detail =
      "analytic (the algebra of (4.11), not the core's code; no cover): sup of the slack <= " +
      FormatValue(worst.hi()) + " at |e'| = " + FormatValue(r_in);
}

// The initial cover of the annulus: kInitialPhiBoxes equal sectors times shells whose radii grow
// by kInitialRadiusRatio. The slack's enclosure widens with |e'| (every term grows with r) and
// with the sector's angle, so a bisection from the whole annulus spent about half its boxes on
// parents that could not be decided; this cover is decided at once outside a few metres and
// leaves the thin margin near the inner radius to the bisection (3100 to about 1800 boxes for
// the thesis's gains; not fewer in every case: theta = 0.9 takes 1376 against 1135, since the
// cover alone is 48 boxes a shell).
constexpr int kInitialPhiBoxes = 48;
// The most leaves a certificate keeps for the independent checker (at most about 12 MB of JSON).
constexpr std::size_t kMaxCoverLeaves = 40000;
constexpr double kInitialRadiusRatio = 1.2;

std::vector<Box> InitialCover(double r_in, double r_out, const I& k11, const I& k12, const I& k22,
                              const I& n) {
  int shells = 0;
  for (double r = r_in; r < r_out; r *= kInitialRadiusRatio) ++shells;
  std::vector<Box> boxes;
  boxes.reserve(static_cast<std::size_t>(shells) * kInitialPhiBoxes);
  double lo = r_in;
  while (lo < r_out) {
    const double hi = lo * kInitialRadiusRatio < r_out ? lo * kInitialRadiusRatio : r_out;
    for (int j = 0; j < kInitialPhiBoxes; ++j) {
      // Sector bounds as fractions of [0, 2 pi] in doubles: any cover of the circle will do, so
      // they need not be exact multiples of pi, only consecutive (b of one sector is the same
      // expression, so the same double, as a of the next). The first starts at 0, the last ends
      // at 2 Pi().hi() (exact doubling), above the real 2 pi: the circle is covered.
      const double a = j == 0 ? 0.0 : 2.0 * math::kPi * j / kInitialPhiBoxes;
      const double b = j + 1 == kInitialPhiBoxes ? 2.0 * I::Pi().hi()
                                                 : 2.0 * math::kPi * (j + 1) / kInitialPhiBoxes;
      boxes.push_back({I(lo, hi), I(a, b), k11, k12, k22, n});  // in Dim order
    }
    lo = hi;
  }
  return boxes;
}

}  // namespace

std::optional<Prop42Conclusions> Prop42ConclusionsOf(const Certificate& c) {
  if (c.proposition != Proposition::kProp42 || c.verdict() != Verdict::kPassed) return std::nullopt;
  return Prop42Conclusions{
      RequireConclusion(c, kUltimateBoundEPrime), RequireConclusion(c, kUltimateBoundE),
      RequireConclusion(c, kDecreaseRadius), RequireConclusion(c, kLambdaMinK)};
}

Prop42Inputs Prop42InputsFromGains(const OuterLoopGains<double>& gains, double theta) {
  const auto point = [](double x) { return Bounds{x, x}; };
  Prop42Inputs in;
  in.k11 = point(gains.K(0, 0));
  in.k12 = point(gains.K(0, 1));
  in.k22 = point(gains.K(1, 1));
  in.n = point(gains.n);
  in.delta = point(gains.delta);
  in.theta = point(theta);
  return in;
}

std::map<std::string, Bounds> ToInputMap(const Prop42Inputs& in) {
  std::map<std::string, Bounds> out{
      {"K.k11", in.k11},
      {"K.k12", in.k12},
      {"K.k22", in.k22},
      {"n", in.n},
      {"theta", in.theta},
      {"delta", in.delta},
      {"bound.u_tilde", {in.u_tilde, in.u_tilde}},
      {"bound.v", {in.v, in.v}},
      {"bound.d_tilde", {in.d_tilde, in.d_tilde}},
      {"bound.w", {in.w, in.w}},
      {"search.inner_factor", {in.inner_factor, in.inner_factor}},
      {"search.outer_radius", {in.outer_radius, in.outer_radius}},
      {"search.max_boxes", {static_cast<double>(in.max_boxes), static_cast<double>(in.max_boxes)}}};
  if (in.method == Prop42Method::kAnalytic) out["search.analytic"] = {1.0, 1.0};
  return out;
}

Prop42Inputs Prop42InputsFromCertificate(const Certificate& c, const std::string& source) {
  auto get = [&](const char* key) -> Bounds {
    const auto it = c.inputs.find(key);
    if (it == c.inputs.end()) throw CertificateError(source + ": inputs." + key + ": missing");
    return it->second;
  };
  Prop42Inputs in;
  in.k11 = get("K.k11");
  in.k12 = get("K.k12");
  in.k22 = get("K.k22");
  in.n = get("n");
  in.theta = get("theta");
  in.delta = get("delta");
  in.u_tilde = get("bound.u_tilde").hi;
  in.v = get("bound.v").hi;
  in.d_tilde = get("bound.d_tilde").hi;
  in.w = get("bound.w").hi;
  in.inner_factor = get("search.inner_factor").hi;
  in.outer_radius = get("search.outer_radius").hi;
  const double boxes = get("search.max_boxes").hi;
  if (!(boxes >= 1.0 && boxes <= 1e8))
    throw CertificateError(source + ": inputs.search.max_boxes: must be in [1, 1e8]");
  in.max_boxes = static_cast<int>(boxes);
  const auto analytic = c.inputs.find("search.analytic");
  if (analytic != c.inputs.end()) {
    if (!(analytic->second.lo == 1.0 && analytic->second.hi == 1.0)) {
      throw CertificateError(
          source + ": inputs.search.analytic: must be [1, 1] (the analytic method) or absent");
    }
    in.method = Prop42Method::kAnalytic;
  }
  return in;
}

Certificate CertifyProp42(const Prop42Inputs& in) {
  RequireRoundToNearest("prop42");
  const auto start = std::chrono::steady_clock::now();
  for (const auto& [name, b] :
       std::initializer_list<std::pair<const char*, Bounds>>{{"k11", in.k11},
                                                             {"k12", in.k12},
                                                             {"k22", in.k22},
                                                             {"n", in.n},
                                                             {"theta", in.theta},
                                                             {"delta", in.delta}}) {
    CheckBounds(name, b);
  }
  RequireNonNegative("prop42.bound.u_tilde", in.u_tilde);
  RequireNonNegative("prop42.bound.v", in.v);
  RequireNonNegative("prop42.bound.d_tilde", in.d_tilde);
  if (!(in.w == -1.0 || (in.w >= 0.0 && std::isfinite(in.w)))) {
    ThrowParameterError("prop42.bound.w", FormatValue(in.w),
                        "must be finite and >= 0, or -1 (not given)");
  }
  if (!(in.theta.lo > 0.0 && in.theta.hi < 1.0)) {
    ThrowParameterError("prop42.theta",
                        "[" + FormatValue(in.theta.lo) + ", " + FormatValue(in.theta.hi) + "]",
                        "must lie inside (0, 1)");
  }
  if (!(in.n.lo > 0.0)) ThrowParameterError("prop42.n", FormatValue(in.n.lo), "must be > 0 (4.11)");
  if (!(in.delta.hi < 0.0))
    ThrowParameterError("prop42.delta", FormatValue(in.delta.hi), "must be < 0 (4.6)");
  if (!(in.inner_factor >= 1.0 && std::isfinite(in.inner_factor))) {
    ThrowParameterError("prop42.search.inner_factor", FormatValue(in.inner_factor),
                        "must be finite and >= 1");
  }
  RequirePositive("prop42.search.outer_radius", in.outer_radius);
  if (in.max_boxes < 1)
    ThrowParameterError("prop42.search.max_boxes", std::to_string(in.max_boxes), "must be >= 1");

  Certificate cert;
  cert.proposition = Proposition::kProp42;
  cert.title = "Outer-loop ISS (Prop. 4.1/4.2): input restriction (4.16), decrease radius (4.17)";
  cert.inputs = ToInputMap(in);
  cert.assumptions = {"vehicle model (3.11)-(3.13) with a constant, uniform current",
                      "outer loop (4.11) with K = K^T, n > 0, delta < 0; Gamma = diag(1, -delta)",
                      "input w = Gamma u_tilde + [0, v] - R(psi)^T d_tilde (4.12) with |w| <= W, W "
                      "from the component bounds "
                      "or given directly (bound.w >= 0)",
                      "the component bounds hold along the trajectory (they are inputs: measured "
                      "or assumed, not proved here)"};
  const I k11 = ToInterval(in.k11), k12 = ToInterval(in.k12), k22 = ToInterval(in.k22);
  const I n = ToInterval(in.n), theta = ToInterval(in.theta), delta = ToInterval(in.delta);

  // 1. K symmetric (by construction) and positive definite: enclose lambda_min(K).
  const I lambda = internal::LambdaMinSymmetric2(k11, k12, k22);
  Obligation spd{
      "K_positive_definite", "lambda_min(K) > 0 for every K in the box (K = K^T by construction)",
      ToBounds(lambda),      ToBounds(lambda),
      Decide(lambda),        ""};
  cert.obligations.push_back(spd);

  // 2. The input restriction (4.16): W < theta lambda_min(K).
  const double gamma_norm = std::max(1.0, std::abs(in.delta.lo));
  const bool direct = in.w >= 0.0;
  const I W =
      direct ? I(in.w) : I(gamma_norm) * I(in.u_tilde) + I(in.v) + I(in.d_tilde);  // (4.12)-(4.16)
  const I restriction_margin = theta * lambda - W;
  Obligation restriction{
      "input_restriction_4_16",
      direct ? "W = bound.w (given directly) < theta lambda_min(K) (4.16)"
             : "W = |Gamma| u_tilde + v + d_tilde < theta lambda_min(K) (4.16)",
      ToBounds(W),
      ToBounds(restriction_margin),
      Decide(restriction_margin),
      direct ? "|w| <= bound.w" : "|Gamma| = max(1, |delta|) = " + FormatValue(gamma_norm)};
  if (spd.verdict != Verdict::kPassed) {
    restriction.verdict =
        spd.verdict == Verdict::kFailed ? Verdict::kFailed : Verdict::kInconclusive;
    restriction.detail = "lambda_min(K) is not certainly positive";
  }
  cert.obligations.push_back(restriction);

  // 3. The decrease radius (4.17), which is also the ultimate bound on |e'| (V = |e'|^2 / 2).
  Obligation radius{"decrease_radius_4_17",
                    "rho = n artanh(W / (theta lambda_min(K))) (4.17)",
                    {0.0, 0.0},
                    {0.0, 0.0},
                    Verdict::kInconclusive,
                    "needs the input restriction"};
  Obligation bnb{"lyapunov_decrease_bnb",
                 "V_dot <= -(1 - theta) e'^T K e' tanh(|e'|/n)/|e'| for every |w| <= W on "
                 "inner_factor rho <= |e'| <= outer_radius",
                 {0.0, 0.0},
                 {0.0, 0.0},
                 Verdict::kInconclusive,
                 "needs the decrease radius"};
  if (restriction.verdict == Verdict::kPassed) {
    using std::atanh;
    const I rho = n * atanh(W / (theta * lambda));
    radius.enclosure = ToBounds(rho);
    radius.margin = ToBounds(I(in.outer_radius) - rho);
    radius.verdict = Decide(I(in.outer_radius) - rho);
    radius.detail =
        radius.verdict == Verdict::kPassed ? "" : "rho is not below the search's outer radius";
    if (radius.verdict == Verdict::kPassed) {
      // 4. Branch and bound over the annulus, in polar coordinates.
      const double r_in = std::max(rho.hi() * in.inner_factor, 1e-9);
      if (in.method == Prop42Method::kAnalytic && r_in < in.outer_radius) {
        // 4'. The analytic slack (docs/prop42.md): for (4.11),
        //   f = -theta e'^T K e' tanh(r/n)/r + r W <= r g(r),
        //   g(r) = W - theta lambda_min(K) tanh(r/n).
        // tanh increases, so g decreases in r; with g(r_in) < 0, every r >= r_in > 0 has
        // r g(r) <= r g(r_in) <= r_in g(r_in) < 0.
        // The interval g(r_in) encloses g at r_in for every gain of the box.
        using std::tanh;
        const I r(r_in);
        const I g = W - theta * lambda * tanh(r / n);
        AnalyticDecrease(&bnb, r * g, r_in, in.outer_radius);
      } else if (!(r_in < in.outer_radius)) {
        // Nothing to search (and nothing would be checked): inconclusive, no conclusions.
        bnb.detail = "empty annulus: inner_factor rho = " + FormatValue(r_in) +
                     " >= outer_radius = " + FormatValue(in.outer_radius) +
                     "; raise search.outer_radius";
      } else {
        std::vector<Box> stack = InitialCover(r_in, in.outer_radius, k11, k12, k22, n);
        // The engine's range is unused: WidestDimension judges relative widths itself.
        const std::array<double, 6> range{1.0, 1.0, 1.0, 1.0, 1.0, 1.0};
        const bool point_gains = k11.IsPoint() && k12.IsPoint() && k22.IsPoint() && n.IsPoint();
        // The leaves, for the independent checker (proofs/checker): kept if the search passes.
        Cover cover;
        cover.obligation = bnb.name;
        cover.dims = {"r", "phi"};
        cover.region = {{r_in, in.outer_radius}, {0.0, 2.0 * I::Pi().hi()}};
        if (!point_gains) {
          cover.dims.insert(cover.dims.end(), {"k11", "k12", "k22", "n"});
          cover.region.insert(cover.region.end(),
                              {ToBounds(k11), ToBounds(k12), ToBounds(k22), ToBounds(n)});
        }
        const auto enclose = [&](const Box& box) {
          return point_gains ? EvaluateSlack<2>(box, theta, delta, W)
                             : EvaluateSlack<6>(box, theta, delta, W);
        };
        const auto admissible = [](const Box&) { return Admissibility::kInside; };
        const auto split = [](const Box& box, std::size_t) { return WidestDimension(box); };
        std::vector<std::pair<Box, I>> leaves;
        const SearchOutcome<6> result = SearchNegative<6>(
            std::move(stack), range, in.max_boxes, enclose, admissible, split, &leaves,
            {.centre_witness = false, .lower_half_first = false, .strict_box_witness = true});
        for (const auto& [box, slack] : leaves) {
          Cover::Leaf leaf{{ToBounds(box[kR]), ToBounds(box[kPhi])}, ToBounds(slack)};
          if (!point_gains) {
            leaf.box.insert(leaf.box.end(), {ToBounds(box[kK11]), ToBounds(box[kK12]),
                                             ToBounds(box[kK22]), ToBounds(box[kN])});
          }
          cover.leaves.push_back(std::move(leaf));
        }
        if (result.counterexample) {
          const Box& w = result.witness;
          bnb.detail = "V_dot exceeds the bound on r in [" + FormatValue(w[kR].lo()) + ", " +
                       FormatValue(w[kR].hi()) + "], phi in [" + FormatValue(w[kPhi].lo()) + ", " +
                       FormatValue(w[kPhi].hi()) + "]";
        }
        bnb.enclosure = {r_in, in.outer_radius};
        internal::RecordSearch(&bnb, result.counterexample, result.undecided, result.worst,
                               result.evaluated, in.max_boxes);
        // A cover too large for a certificate file (16 MiB) is not kept: recheck then says the
        // independent check cannot run.
        if (bnb.verdict == Verdict::kPassed && cover.leaves.size() <= kMaxCoverLeaves)
          cert.cover = std::move(cover);
      }
      if (r_in < in.outer_radius) {
        // The decrease is proved on r_in <= |e'| only: the bound is the radius the search left out
        // (with W = 0, rho = 0 but r_in = 1e-9).
        const I covered(std::max(r_in, (rho * in.inner_factor).hi()));
        SetConclusions({.ultimate_bound_e_prime = {0.0, covered.hi()},
                        .ultimate_bound_e = {0.0, (covered + I(-in.delta.lo)).hi()},
                        .decrease_radius = ToBounds(rho),
                        .lambda_min_K = ToBounds(lambda)},
                       &cert);
        cert.scope = "for a trajectory with |e'(t0)| <= search.outer_radius = " +
                     FormatValue(in.outer_radius) +
                     " m along which the input bounds hold (|w| <= W): |e'(t)| <= max(|e'(t0)|, "
                     "ultimate_bound_e_prime) "
                     "for every t >= t0 and |e'(t)| <= ultimate_bound_e_prime after a finite time; "
                     "|e| <= |e'| + |delta| "
                     "gives ultimate_bound_e; a thruster saturation enters only through |w| "
                     "(u_tilde), so the input bounds "
                     "must hold on the thrusters that run";
      }
    }
  }
  cert.obligations.push_back(radius);
  cert.obligations.push_back(bnb);
  // A bound is concluded only from a proof: an inconclusive or failed search concludes nothing
  // (issue 15: `--max-boxes 1` listed an ultimate bound beside an inconclusive verdict).
  if (cert.verdict() != Verdict::kPassed) {
    cert.conclusions.clear();
    cert.scope.clear();
    cert.cover = {};
  }
  cert.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return cert;
}

}  // namespace shoal::proofs
