#include "proofs/prop46.h"

#include <array>
#include <chrono>
#include <cmath>
#include <vector>

#include "core/comms/random.h"
#include "core/control/closed_loop.h"
#include "proofs/branch_and_bound.h"
#include "proofs/interval/interval.h"
#include "proofs/obligation_helpers.h"

namespace shoal::proofs {

// The conclusions' names in the file, the one place they are spelled.
constexpr std::pair<const char*, Bounds Prop46Conclusions::*> kConclusionKeys[] = {
    {"bound.e_prime", &Prop46Conclusions::e_prime},
    {"bound.e", &Prop46Conclusions::e},
    {"bound.u_tilde", &Prop46Conclusions::u_tilde},
    {"bound.v", &Prop46Conclusions::v},
    {"bound.r_tilde", &Prop46Conclusions::r_tilde},
    {"bound.nu_tilde", &Prop46Conclusions::nu_tilde},
    {"invariant_level", &Prop46Conclusions::invariant_level}};

namespace {

using I = Interval;
using internal::ToBounds;

constexpr int kStateDims = 5;

void Validate(const Prop46Inputs& in) {
  OuterLoopGains<double> outer;
  outer.K << in.k11, in.k12, in.k12, in.k22;
  outer.n = in.n;
  outer.delta = in.delta;
  ValidateOuterLoopGains(outer, "prop46");
  ValidateInnerLoopGains({in.k_u, in.k_r}, "prop46");
  ValidateMedusaParameters(in.model);
  RequireNonNegative("prop46.bound.d_hat", in.d_hat);
  RequireNonNegative("prop46.bound.d_hat_lateral", in.d_hat_lateral);
  RequireNonNegative("prop46.bound.d_tilde", in.d_tilde);
  RequireNonNegative("prop46.bound.d_hat_dot", in.d_hat_dot);
  if (!(in.d_hat_lateral <= in.d_hat)) {
    ThrowParameterError(
        "prop46.bound.d_hat_lateral", FormatValue(in.d_hat_lateral),
        "must be <= bound.d_hat = " + FormatValue(in.d_hat) + " (a lateral part of the disk)");
  }
  RequirePositive("prop46.level", in.level);
  if (!(std::isfinite(in.level_outer) && in.level_outer >= in.level)) {
    ThrowParameterError("prop46.level_outer", FormatValue(in.level_outer),
                        "must be finite and >= level = " + FormatValue(in.level));
  }
  if (!(in.max_boxes >= 1 && in.max_boxes <= 1000000000L)) {
    ThrowParameterError("prop46.search.max_boxes", std::to_string(in.max_boxes),
                        "must be in [1, 1e9]");
  }
}

OuterLoopGains<double> OuterGains(const Prop46Inputs& in) {
  OuterLoopGains<double> g;
  g.K << in.k11, in.k12, in.k12, in.k22;
  g.n = in.n;
  g.delta = in.delta;
  return g;
}

// A box of the branch and bound. The shell c <= V <= c_outer is, in the scaled coordinates
// z = [e', sqrt(M) nu_tilde] (V = |z|^2 / 2), the spherical shell sqrt(2c) <= |z| <=
// sqrt(2c_outer). It is covered by the central projection of the 10 faces of the cube [-1, 1]^5: z
// = rho y / |y| with y on face (axis, sign) (y_axis = sign, the others in [-1, 1]); every point of
// a box maps to a point of the shell, and the faces cover it. R^T d_hat = (dh_x, dh_y) lies in the
// box [-D, D] x [-D_lat, D_lat]; boxes entirely outside the disk |dh| <= D are dropped.
constexpr int kDims = kStateDims + 3;
using Box = IntervalBox<kDims>;
constexpr std::size_t kRho = kStateDims;
constexpr std::size_t kDhX = kStateDims + 1;
constexpr std::size_t kDhY = kStateDims + 2;

std::array<I, kStateDims> FacePoint(const Box& b) {
  std::array<I, kStateDims> y;
  for (std::size_t i = 0; i < kStateDims; ++i) y[i] = b[i];
  return y;
}

// The closed-loop evaluation shared by the certificate (T = Interval) and the sampler (double).
template <typename T>
struct Evaluator {
  OuterLoopController<T> outer;
  InnerLoopController<T> inner;
  T sqrt_m_u, sqrt_m_v, sqrt_m_r;
  T d_tilde, d_hat_dot;
  bool has_d_tilde, has_d_hat_dot;

  // sup over the linear inputs of V_dot at (z, dh): V_dot(0) + |dV/d d_tilde| D_tilde + |dV/d
  // d_hat_dot| D_dot.
  T WorstRate(const std::array<T, kStateDims>& z, const T& dh_x, const T& dh_y) const {
    using std::sqrt;
    const Vector2<T> e_prime(z[0], z[1]);
    const Vector3<T> nu_tilde(T(z[2] / sqrt_m_u), T(z[3] / sqrt_m_v), T(z[4] / sqrt_m_r));
    const ClosedLoopRates<T> r =
        CalcClosedLoopRates(outer, inner, e_prime, nu_tilde, Vector2<T>(dh_x, dh_y),
                            Vector2<T>(T(0.0), T(0.0)), Vector2<T>(T(0.0), T(0.0)));
    // A zero bound contributes nothing (and its gradient's norm, whose derivative is unbounded
    // where the gradient vanishes, is not evaluated).
    T out = r.lyapunov_rate;
    if (has_d_tilde) out += T(sqrt(r.lyapunov_rate_d_tilde.squaredNorm()) * d_tilde);
    if (has_d_hat_dot) out += T(sqrt(r.lyapunov_rate_d_hat_dot.squaredNorm()) * d_hat_dot);
    return out;
  }
};

template <typename T>
Evaluator<T> MakeEvaluator(const Prop46Inputs& in) {
  using std::sqrt;
  const OuterLoopGains<T> outer = OuterGains(in).template cast<T>();
  const MedusaParameters<T> model = in.model.template cast<T>();
  const InnerLoopGains<T> kd{T(in.k_u), T(in.k_r)};
  return Evaluator<T>{OuterLoopController<T>(outer),
                      InnerLoopController<T>(model, kd),
                      sqrt(model.m_u()),
                      sqrt(model.m_v()),
                      sqrt(model.m_r()),
                      T(in.d_tilde),
                      T(in.d_hat_dot),
                      in.d_tilde > 0.0,
                      in.d_hat_dot > 0.0};
}

// z = rho y / |y|: the point of the shell that y on a cube face maps to.
template <typename T>
std::array<T, kStateDims> ShellPoint(const std::array<T, kStateDims>& y, const T& rho) {
  using std::sqrt;
  T norm2(0.0);
  for (const T& yi : y) norm2 += sqr(yi);
  const T scale = rho / sqrt(norm2);
  std::array<T, kStateDims> z;
  for (std::size_t i = 0; i < kStateDims; ++i) z[i] = y[i] * scale;
  return z;
}

// The thesis-style constants of (4.34)-(4.36) and (4.43)-(4.47), with the norm bounds the proof
// uses, in interval arithmetic, for comparison with the branch-and-bound result on the same
// numbers. E = sqrt(2 c_outer) bounds |e'| on the certified set; epsilon of Young's inequality
// is chosen so that (4.35) holds on |e'| <= E (with room: up to 2E): epsilon = (theta lambda_min(K)
// - D_tilde) / E.
void AddThesisStyleConstants(const Prop46Inputs& in, Certificate* cert) {
  const I theta(0.5);  // theta_e' of (4.35)
  const I k11(in.k11), k12(in.k12), k22(in.k22), n(in.n);
  const I lambda = internal::LambdaMinSymmetric2(k11, k12, k22);
  const I K_norm = internal::LambdaMaxSymmetric2(k11, k12, k22);
  const I abs_delta(-in.delta);
  const I D_hat(in.d_hat), D_tilde(in.d_tilde), D_dot(in.d_hat_dot);
  const I E = sqrt(I(2.0) * I(in.level_outer));
  const I margin = theta * lambda - D_tilde;
  std::map<std::string, Bounds>& out = cert->conclusions;
  if (!(margin.lo() > 0.0)) {
    out["thesis_style.applicable"] = {0.0,
                                      0.0};  // (4.35) cannot hold: |d_tilde| >= theta lambda_min(K)
    return;
  }
  const I eps = margin / E;
  out["thesis_style.epsilon"] = ToBounds(eps);
  // (4.36): V_e' < 0 for r_e < |e'| < 2E, r_e the fixed point of r = n artanh((D + eps r / 2) /
  // (theta lambda)). g(r) = r - n artanh(...); an argument that may reach 1 means (4.35) fails at
  // r: g < 0.
  auto g = [&](double r) {
    const I arg = (D_tilde + eps * I(r) * 0.5) / (theta * lambda);
    return arg.hi() < 1.0 ? I(r) - n * atanh(arg) : I(-1.0);
  };
  double lo = 0.0, hi = E.hi();
  if (g(hi).lo() > 0.0) {
    for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
      const double mid = 0.5 * (lo + hi);
      (g(mid).lo() > 0.0 ? hi : lo) = mid;
    }
    out["thesis_style.e_prime_radius_4_36"] = {
        0.0, hi};  // g(hi), g(E) > 0, g concave: V_e' < 0 on (hi, E]
  }
  // (4.28), (4.43)-(4.47) for nu_tilde.
  const I gamma_inv = math::Max(I(1.0), I(1.0) / abs_delta);
  const I gamma23 = sqrt(I(1.0) + sqr(abs_delta));
  const I nu_d = gamma_inv * (D_hat + K_norm);  // (4.28)
  const MedusaParameters<I> m = in.model.cast<I>();
  const I m_u = m.m_u(), m_v = m.m_v(), m_r = m.m_r();
  const I MIG = math::Max(m_u, m_r / abs_delta);  // |M I32 Gamma^-1|
  const I alpha = math::Max(m_u, m_v);            // |C(nu)| <= alpha |[u, v]|
  const I c1 =
      MIG * K_norm * gamma23 / n + sqr(gamma23) / (I(2.0) * eps);  // (4.43) without Kd and drag
  const I lin = math::Min(math::Min(I(-in.model.X_u) + I(in.k_u), I(-in.model.Y_v)),
                          I(-in.model.N_r) + I(in.k_r));
  const I q_min = math::Min(math::Min(I(-in.model.X_uu), I(-in.model.Y_vv)), I(-in.model.N_rr));
  const I q_max = math::Max(math::Max(I(-in.model.X_uu), I(-in.model.Y_vv)), I(-in.model.N_rr));
  const I k_cubic = q_min / sqrt(I(3.0));  // (4.40)-(4.42): |x|_3^3 >= |x|^3 / sqrt(3)
  // (4.45)-(4.47) with eps1 = eps2 = 1 (4.26)-(4.27): |nu_tilde| |a| <= a1 |nu_tilde| + a2
  // |nu_tilde|^2.
  const I a1 = alpha * sqr(nu_d) +
               MIG * (nu_d * D_hat + D_dot + K_norm * (K_norm + D_tilde) / n + K_norm * nu_d);
  const I a2 = alpha * nu_d + MIG * (D_hat + K_norm);
  const I beta = lin - q_max * nu_d - c1 - a2;  // the |nu_tilde|^2 coefficient of -V_nu
  out["thesis_style.nu_quadratic_coefficient"] = ToBounds(beta);
  out["thesis_style.a1"] = ToBounds(a1);
  if (k_cubic.lo() > 0.0) {
    // V_nu < 0 for |nu_tilde| > R_nu, the positive root of k' s^2 + beta s - a1 = 0.
    const I R_nu = (sqrt(sqr(beta) + I(4.0) * k_cubic * a1) - beta) / (I(2.0) * k_cubic);
    out["thesis_style.nu_tilde_radius"] = {0.0, R_nu.hi()};
  }
}

}  // namespace

std::map<std::string, Bounds> ToInputMap(const Prop46Inputs& in) {
  auto point = [](double x) { return Bounds{x, x}; };
  std::map<std::string, Bounds> out = {
      {"K.k11", point(in.k11)},
      {"K.k12", point(in.k12)},
      {"K.k22", point(in.k22)},
      {"n", point(in.n)},
      {"delta", point(in.delta)},
      {"Kd.k_u", point(in.k_u)},
      {"Kd.k_r", point(in.k_r)},
      {"bound.d_hat", point(in.d_hat)},
      {"bound.d_hat_lateral", point(in.d_hat_lateral)},
      {"bound.d_tilde", point(in.d_tilde)},
      {"bound.d_hat_dot", point(in.d_hat_dot)},
      {"level", point(in.level)},
      {"level_outer", point(in.level_outer)},
      {"search.max_boxes", point(static_cast<double>(in.max_boxes))}};
  internal::AddModelInputs(in.model, &out);
  return out;
}

std::optional<Prop46Conclusions> Prop46ConclusionsOf(const Certificate& c) {
  if (c.proposition != Proposition::kProp46 || c.verdict() != Verdict::kPassed) return std::nullopt;
  Prop46Conclusions out;
  for (const auto& [key, member] : kConclusionKeys) out.*member = RequireConclusion(c, key);
  return out;
}

Prop46Inputs Prop46InputsFromCertificate(const Certificate& c, const std::string& source) {
  auto get = [&](const char* key) -> double {
    const auto it = c.inputs.find(key);
    if (it == c.inputs.end()) throw CertificateError(source + ": inputs." + key + ": missing");
    if (it->second.lo != it->second.hi) {
      throw CertificateError(source + ": inputs." + key + ": " + internal::Show(it->second) +
                             " must be a point (Prop. 4.6 takes point gains)");
    }
    return it->second.lo;
  };
  Prop46Inputs in;
  in.k11 = get("K.k11");
  in.k12 = get("K.k12");
  in.k22 = get("K.k22");
  in.n = get("n");
  in.delta = get("delta");
  in.k_u = get("Kd.k_u");
  in.k_r = get("Kd.k_r");
  in.model = internal::ReadModelInputs(get);
  in.d_hat = get("bound.d_hat");
  in.d_hat_lateral = get("bound.d_hat_lateral");
  in.d_tilde = get("bound.d_tilde");
  in.d_hat_dot = get("bound.d_hat_dot");
  in.level = get("level");
  in.level_outer = get("level_outer");
  const double boxes = get("search.max_boxes");
  if (!(boxes >= 1.0 && boxes <= 1e9 && boxes == std::floor(boxes))) {
    throw CertificateError(source + ": inputs.search.max_boxes: must be an integer in [1, 1e9]");
  }
  in.max_boxes = static_cast<long>(boxes);
  return in;
}

Certificate CertifyProp46(const Prop46Inputs& in) {
  RequireRoundToNearest("prop46");
  const auto start = std::chrono::steady_clock::now();
  Validate(in);
  Certificate cert;
  cert.proposition = Proposition::kProp46;
  cert.title =
      "Closed-loop boundedness (Prop. 4.6): a certified invariant sublevel set of V (4.29)";
  cert.inputs = ToInputMap(in);
  // NOLINTBEGIN(bugprone-suspicious-missing-comma): long assumptions split over lines
  cert.assumptions = {
      "vehicle model (3.11)-(3.13) with the given coefficients and a constant, uniform current",
      "outer loop (4.11) and inner loop (4.22), in continuous time, without actuator saturation",
      "errors x = (e', nu_tilde), nu_tilde = [u - u_d, v, r - r_d]; V = 1/2 e'^T e' + 1/2 "
      "nu_tilde^T M nu_tilde (4.29)",
      "inputs, in {B}, for all time: |R^T d_hat| <= bound.d_hat with |(R^T d_hat)_y| <= "
      "bound.d_hat_lateral, "
      "|R^T d_tilde| <= bound.d_tilde, |R^T d_hat_dot| <= bound.d_hat_dot (they are inputs: "
      "measured or assumed, "
      "not proved here)",
      "conclusions about |e'| and nu_tilde hold for trajectories that start in {V <= level} (or, "
      "with "
      "level_outer > level, in {V <= level_outer}, which then enter {V <= level})"};
  // NOLINTEND(bugprone-suspicious-missing-comma)
  const Evaluator<I> eval = MakeEvaluator<I>(in);
  const I rho_in = sqrt(I(2.0) * I(in.level));
  const I rho_out = sqrt(I(2.0) * I(in.level_outer));
  const I rho(rho_in.lo(), rho_out.hi());  // covers the shell (outward)
  const double D = in.d_hat, D_lat = in.d_hat_lateral;
  const I dh_x(-D, D), dh_y(-D_lat, D_lat);
  const I D2 = I(D) * I(D);

  std::vector<Box> roots;
  for (int axis = 0; axis < kStateDims; ++axis) {
    for (const double sign : {-1.0, 1.0}) {
      Box b;
      for (int i = 0; i < kStateDims; ++i)
        b[static_cast<std::size_t>(i)] = i == axis ? I(sign) : I(-1.0, 1.0);
      b[kRho] = rho;
      b[kDhX] = dh_x;
      b[kDhY] = dh_y;
      roots.push_back(b);
    }
  }
  // The split rule bisects the dimension widest relative to its full range; a radius that is a
  // single level (level_outer = level) is never split.
  std::array<double, kDims> range{};
  for (int d = 0; d < kStateDims; ++d) range[static_cast<std::size_t>(d)] = 2.0;
  range[kRho] = in.level_outer > in.level ? rho.width() : INFINITY;
  range[kDhX] = std::max(dh_x.width(), 1e-300);
  range[kDhY] = std::max(dh_y.width(), 1e-300);

  Obligation bnb{"lyapunov_decrease_on_shell_bnb",
                 "V_dot < 0 on level <= V <= level_outer for every admissible input (exact V_dot "
                 "of (4.7), (4.23), "
                 "(4.24) from the core's CalcClosedLoopRates on Interval)",
                 {0.0, 0.0},
                 {0.0, 0.0},
                 Verdict::kInconclusive,
                 ""};
  // The naive enclosure. (The centred form needs 1.6x fewer boxes here but costs about 8x more
  // per box, so the search is cheaper without it; proofs/prop46.md.)
  const auto enclose = [&](const Box& box) {
    return eval.WorstRate(ShellPoint(FacePoint(box), box[kRho]), box[kDhX], box[kDhY]);
  };
  // R^T d_hat lies in the disk |dh| <= D: boxes wholly outside it are dropped.
  const auto admissible = [&](const Box& box) {
    const I dh2 = sqr(box[kDhX]) + sqr(box[kDhY]);
    if (dh2.lo() > D2.hi()) return Admissibility::kOutside;
    return dh2.hi() <= D2.lo() ? Admissibility::kInside : Admissibility::kPartly;
  };
  const SearchOutcome<kDims> result =
      SearchNegative<kDims>(std::move(roots), range, in.max_boxes, enclose, admissible);
  if (result.counterexample) {
    std::string where;
    for (std::size_t d = 0; d < kDims; ++d)
      where += (d ? ", " : "") + internal::Show(ToBounds(result.witness[d]));
    bnb.detail = std::string("V_dot >= ") + FormatValue(result.worst) + " at (y, rho, dh) = (" +
                 where + "), x = rho y / |y| mapped to (e', sqrt(M) nu_tilde)";
  }
  bnb.enclosure = {in.level, in.level_outer};
  internal::RecordSearch(&bnb, result.counterexample, result.undecided, result.worst,
                         result.evaluated, in.max_boxes);
  cert.obligations.push_back(bnb);

  if (bnb.verdict == Verdict::kPassed) {
    const MedusaParameters<I> m = in.model.cast<I>();
    const I two_c = I(2.0) * I(in.level);
    const I e_bound = sqrt(two_c);
    auto up = [](const I& x) { return Bounds{0.0, x.hi()}; };
    const Prop46Conclusions concluded{
        .e_prime = up(e_bound),
        .e = up(e_bound + I(-in.delta)),
        .u_tilde = up(sqrt(two_c / m.m_u())),
        .v = up(sqrt(two_c / m.m_v())),
        .r_tilde = up(sqrt(two_c / m.m_r())),
        .nu_tilde = up(sqrt(two_c / math::Min(math::Min(m.m_u(), m.m_v()), m.m_r()))),
        .invariant_level = {in.level, in.level}};
    for (const auto& [key, member] : kConclusionKeys) cert.conclusions[key] = concluded.*member;
    cert.scope =
        "for a trajectory that starts in {V <= invariant_level} of (4.29) and along which the "
        "input bounds "
        "hold: it stays there for every t >= t0, so |e'|, |e|, |u_tilde|, |v|, |r_tilde| and "
        "|nu_tilde| stay "
        "within bound.*" +
        std::string(in.level_outer > in.level ? "; one from {V <= level_outer} enters it" : "") +
        "; it assumes the inner loop's tau (4.22) delivered as commanded (no thruster saturation)"
        "; thesis.* are enclosures of the constants of (4.34)-(4.36), for comparison";
  } else {
    cert.scope =
        "thesis.* only: enclosures of the constants of (4.34)-(4.36) for these numbers; no claim "
        "about "
        "trajectories (the search did not pass)";
  }
  AddThesisStyleConstants(in, &cert);
  cert.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return cert;
}

double SuggestProp46Level(const Prop46Inputs& in, double c_min, double c_max, int samples) {
  Validate(in);
  RequirePositive("prop46.suggest.c_min", c_min);
  if (!(c_max > c_min && std::isfinite(c_max))) {
    ThrowParameterError("prop46.suggest.c_max", FormatValue(c_max), "must be finite and > c_min");
  }
  if (samples < 1)
    ThrowParameterError("prop46.suggest.samples", std::to_string(samples), "must be >= 1");
  const Evaluator<double> eval = MakeEvaluator<double>(in);
  for (double c = c_min; c <= c_max; c *= 1.25) {
    // The project's generator: the same suggestion on any platform (<random>'s distributions
    // are the standard library's choice).
    Random rng(20140101);
    const auto normal = [](Random& r) { return r.Normal(); };
    const auto uniform = [](Random& r) { return 2.0 * r.Uniform() - 1.0; };
    bool negative = true;
    for (int k = 0; k < samples && negative; ++k) {
      std::array<double, kStateDims> z;
      double norm = 0.0;
      for (double& x : z) {
        x = normal(rng);
        norm += x * x;
      }
      norm = std::sqrt(norm);
      for (double& x : z) x *= std::sqrt(2.0 * c) / norm;
      double dh_x = in.d_hat * uniform(rng), dh_y = in.d_hat_lateral * uniform(rng);
      if (k % 4 == 0) {  // the rim of the input set, where the feedforward is largest
        const double scale = in.d_hat / std::max(std::hypot(dh_x, dh_y), 1e-300);
        dh_x *= scale;
        dh_y = std::clamp(dh_y * scale, -in.d_hat_lateral, in.d_hat_lateral);
      }
      negative = eval.WorstRate(z, dh_x, dh_y) < 0.0;
    }
    if (negative) return c;
  }
  return 0.0;
}

}  // namespace shoal::proofs
