// The independent checker of Prop. 4.6 certificates (checker.h, proofs/prop46.md): V_dot of (4.29)
// written here from the thesis's equations on MPFI intervals, sharing nothing with the certifier
// (proofs/prop46.cc, core/control/closed_loop.h) but the file.
#include <mpfi.h>
#include <mpfr.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <regex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "proofs/checker/checker.h"
#include "proofs/checker/cover.h"
#include "proofs/checker/mpfi_interval.h"
#include "proofs/checker/saturation.h"

namespace shoal::checker {

namespace {

constexpr mpfr_prec_t kBits = 64;
// The search tries the centre of every undecided box up to this depth.
constexpr int kCentreDepth = 10;
using MI = detail::Mpfi<kBits>;
using detail::Abs;
using detail::Interval;
using detail::Sqr;
using detail::Sqrt;

// The numbers of the statement, as the file gives them (points).
struct Statement : detail::MedusaPoints, detail::GainPoints {
  double d_hat, d_hat_lateral, d_tilde, d_hat_dot, level, level_outer;
};

// The statement's constants as intervals (m_u = m - X_udot, ... (3.13)).
struct Constants {
  MI k11, k12, k22, n, delta, k_u, k_r;
  MI m_u, m_v, m_r, X_u, Y_v, N_r, X_uu, Y_vv, N_rr;
  MI sqrt_m_u, sqrt_m_v, sqrt_m_r;
  MI d_tilde, d_hat_dot;
  bool has_d_tilde, has_d_hat_dot;
  explicit Constants(const Statement& s)
      : k11(s.k11),
        k12(s.k12),
        k22(s.k22),
        n(s.n),
        delta(s.delta),
        k_u(s.k_u),
        k_r(s.k_r),
        m_u(MI(s.m) - MI(s.X_udot)),
        m_v(MI(s.m) - MI(s.Y_vdot)),
        m_r(MI(s.Iz) - MI(s.N_rdot)),
        X_u(s.X_u),
        Y_v(s.Y_v),
        N_r(s.N_r),
        X_uu(s.X_uu),
        Y_vv(s.Y_vv),
        N_rr(s.N_rr),
        sqrt_m_u(Sqrt(m_u)),
        sqrt_m_v(Sqrt(m_v)),
        sqrt_m_r(Sqrt(m_r)),
        d_tilde(s.d_tilde),
        d_hat_dot(s.d_hat_dot),
        has_d_tilde(s.d_tilde > 0.0),
        has_d_hat_dot(s.d_hat_dot > 0.0) {}
};

// g(s) = tanh(s) / s and h(s) = (sech^2 s - g(s)) / s^2 of the vector tanh (4.9), enclosed
// (saturation.h).
MI G(const MI& s) { return detail::SaturationRatio(s); }
MI H(const MI& s) { return detail::SaturationCurvature(s); }

// d = c - linear - quadratic |x|: a drag coefficient of (3.13) (d_u = -X_u - X_|u|u |u|, ...).
MI Drag(const MI& linear, const MI& quadratic, const MI& x) { return -linear - quadratic * Abs(x); }

// The worst V_dot over the linear inputs at (e', nu_tilde) and R^T d_hat = q:
//   V_dot_0 + |dV_dot/d d_tilde_B| bound.d_tilde + |dV_dot/d (R^T d_hat_dot)| bound.d_hat_dot.
// From (4.7), (4.11), (4.22), (3.13) with V = 1/2 e'^T e' + 1/2 nu_tilde^T M nu_tilde (4.29):
//   e'_dot = -K T + [u~, -delta r~] + [0, v] - S(r) e' - d~_B,  T = tanh(e'/n) (4.9),
//   [u_d, r_d] = Gamma^-1 (q - K T),  Gamma^-1 = diag(1, -1/delta)           (4.11)
//   M nu_dot = -Kd nu~ - D(nu) nu~ - C(nu) nu                              ((4.22) in (3.13))
//   d/dt [u_d, r_d] = Gamma^-1 (q_dot - K B(e'/n) e'_dot / n),  q_dot = -S(r) q + R^T d_hat_dot,
// so with a = [m_u u~, -m_r r~ / delta],
//   V_dot = -e'.K T + e'_x u~ + e'_y (v - delta r~) - e'.d~_B
//           - nu~^T (Kd + D(nu)) nu~ - nu~^T C(nu) nu_d - a.(q_dot - K B e'_dot / n),
// affine in d~_B (gradient -e' - B K a / n) and in R^T d_hat_dot (gradient -a).
MI WorstRate(const Constants& c, const MI& ex, const MI& ey, const MI& ut, const MI& v,
             const MI& rt, const MI& qx, const MI& qy) {
  const MI xx = ex / c.n, xy = ey / c.n;
  const MI s = Sqrt(Sqr(xx) + Sqr(xy));
  const MI g = G(s), h = H(s);
  const MI tx = g * xx, ty = g * xy;  // T = tanh(e'/n)
  const MI ktx = c.k11 * tx + c.k12 * ty, kty = c.k12 * tx + c.k22 * ty;
  const MI u_d = qx - ktx;
  const MI r_d = -(qy - kty) / c.delta;
  const MI u = u_d + ut, r = r_d + rt;
  // e'_dot without d~_B.
  const MI edx = -ktx + ut + r * ey;
  const MI edy = -kty - c.delta * rt + v - r * ex;
  // B(x) y = g y + h x (x . y), and K B e'_dot / n.
  const auto b_times = [&](const MI& yx, const MI& yy, MI* ox, MI* oy) {
    const MI dot = xx * yx + xy * yy;
    *ox = g * yx + h * xx * dot;
    *oy = g * yy + h * xy * dot;
  };
  MI bex, bey;
  b_times(edx, edy, &bex, &bey);
  const MI wx = r * qy - (c.k11 * bex + c.k12 * bey) / c.n;
  const MI wy = -(r * qx) - (c.k12 * bex + c.k22 * bey) / c.n;
  const MI ax = c.m_u * ut, ay = -(c.m_r * rt) / c.delta;
  const MI d_u = Drag(c.X_u, c.X_uu, u), d_v = Drag(c.Y_v, c.Y_vv, v), d_r = Drag(c.N_r, c.N_rr, r);
  // nu~^T C(nu) nu_d with nu_d = [u_d, 0, r_d], C(nu) = [[0, 0, -m_v v], [0, 0, m_u u],
  // [m_v v, -m_u u, 0]] (3.13).
  const MI coriolis = ut * (-(c.m_v * v * r_d)) + v * (c.m_u * u * r_d) + rt * (c.m_v * v * u_d);
  MI rate = -(ex * ktx + ey * kty) + ex * ut + ey * (v - c.delta * rt) -
            ((c.k_u + d_u) * Sqr(ut) + d_v * Sqr(v) + (c.k_r + d_r) * Sqr(rt)) - coriolis -
            (ax * wx + ay * wy);
  if (c.has_d_tilde) {
    MI kax = c.k11 * ax + c.k12 * ay, kay = c.k12 * ax + c.k22 * ay, bkx, bky;
    b_times(kax, kay, &bkx, &bky);
    const MI gx = -ex - bkx / c.n, gy = -ey - bky / c.n;
    rate = rate + Sqrt(Sqr(gx) + Sqr(gy)) * c.d_tilde;
  }
  if (c.has_d_hat_dot) rate = rate + Sqrt(Sqr(ax) + Sqr(ay)) * c.d_hat_dot;
  return rate;
}

// A box of the shell's cover: y on a face of the cube [-1, 1]^5 (y_axis = +-1), the radius rho,
// and q = R^T d_hat. z = rho y / |y| = [e', sqrt(M) nu~], V = |z|^2 / 2.
constexpr std::size_t kDims = 8;
using Box = std::array<Interval, kDims>;

MI Of(const Interval& i) { return MI(i.lo, i.hi); }

MI RateOnBox(const Constants& c, const Box& b, const MI* rho_override = nullptr) {
  std::array<MI, 5> y;
  MI norm2(0.0);
  for (std::size_t i = 0; i < 5; ++i) {
    y[i] = Of(b[i]);
    norm2 = norm2 + Sqr(y[i]);
  }
  const MI scale = (rho_override != nullptr ? *rho_override : Of(b[5])) / Sqrt(norm2);
  const MI ex = y[0] * scale, ey = y[1] * scale;
  const MI ut = y[2] * scale / c.sqrt_m_u, v = y[3] * scale / c.sqrt_m_v,
           rt = y[4] * scale / c.sqrt_m_r;
  return WorstRate(c, ex, ey, ut, v, rt, Of(b[6]), Of(b[7]));
}

std::string Text(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.17g", x);
  return buffer;
}

std::string Describe(const Box& b) {
  static const char* const kNames[kDims] = {"y0", "y1", "y2", "y3", "y4", "rho", "q_x", "q_y"};
  std::string out;
  for (std::size_t d = 0; d < kDims; ++d) {
    out += (d ? ", " : "") + std::string(kNames[d]) + " in [" + Text(b[d].lo) + ", " +
           Text(b[d].hi) + "]";
  }
  return out;
}

// The shell's radius range [sqrt(2 level), sqrt(2 level_outer)], enclosed outward.
MI ShellRadius(const Statement& s) {
  const MI lo = Sqrt(MI(2.0) * MI(s.level)), hi = Sqrt(MI(2.0) * MI(s.level_outer));
  return MI(lo.lo(), hi.hi());
}

// The inputs' disk |q| <= d_hat within the box |q_y| <= d_hat_lateral.
enum class Place { kOutside, kPartly };
Place InDisk(const Statement& s, const Box& b) {
  const MI q2 = Sqr(Of(b[6])) + Sqr(Of(b[7]));
  return q2.lo() > MI(s.d_hat).hi() * MI(s.d_hat).hi() * (1.0 + 1e-15) ? Place::kOutside
                                                                       : Place::kPartly;
}

// Whether the whole box's R^T d_hat lies in the disk |q| <= d_hat (proved: the box's largest
// |q|^2 below d_hat^2's lower enclosure).
bool InsideDisk(const Statement& s, const Box& b) {
  const MI q2 = Sqr(Of(b[6])) + Sqr(Of(b[7]));
  return q2.hi() <= Sqr(MI(s.d_hat)).lo();
}

// A passed file: V_dot < 0 on the whole shell for every admissible input, by this checker's own
// branch and bound (naive MPFI enclosures, the widest dimension relative to its range bisected).
void CheckPassed(const Statement& s, long max_boxes, CheckResult* out) {
  const Constants c(s);
  const MI rho = ShellRadius(s);
  std::vector<std::pair<Box, int>> stack;  // a box and its depth
  for (std::size_t axis = 0; axis < 5; ++axis) {
    for (const double sign : {-1.0, 1.0}) {
      Box b;
      for (std::size_t i = 0; i < 5; ++i)
        b[i] = i == axis ? Interval{sign, sign} : Interval{-1.0, 1.0};
      b[5] = {rho.lo(), rho.hi()};
      b[6] = {-s.d_hat, s.d_hat};
      b[7] = {-s.d_hat_lateral, s.d_hat_lateral};
      stack.emplace_back(b, 0);
    }
  }
  std::array<double, kDims> range{2.0, 2.0, 2.0,           2.0,
                                  2.0, 0.0, 2.0 * s.d_hat, 2.0 * s.d_hat_lateral};
  // The radius is split only when the shell has a width (level_outer > level); a one-level
  // shell's points are taken at the exact radius.
  range[5] = s.level_outer > s.level ? rho.hi() - rho.lo() : 0.0;
  const MI exact_radius = Sqrt(MI(2.0) * MI(s.level));
  while (!stack.empty()) {
    const auto [b, depth] = stack.back();
    stack.pop_back();
    if (InDisk(s, b) == Place::kOutside) continue;
    ++out->evaluations;
    const MI rate = RateOnBox(c, b);
    if (rate.hi() < 0.0) {
      ++out->leaves;
      continue;
    }
    if (out->evaluations >= max_boxes) {
      out->failures.push_back("lyapunov_decrease_on_shell_bnb: not confirmed within " +
                              std::to_string(max_boxes) + " boxes: V_dot <= " + Text(rate.hi()) +
                              " on " + Describe(b));
      return;
    }
    // A box on which the worst V_dot is >= 0 everywhere, or an admissible point of it where it
    // is, contradicts the file's claim. Centres are tried on the first levels of the search
    // (the faces' centres are where the certifier's counterexamples usually lie) and where the
    // enclosure is mostly positive.
    if (rate.lo() >= 0.0 && InsideDisk(s, b)) {
      out->failures.push_back(
          "lyapunov_decrease_on_shell_bnb: the file says passed, but V_dot >= " + Text(rate.lo()) +
          " on " + Describe(b));
      return;
    }
    if (depth <= kCentreDepth || rate.lo() > -rate.hi()) {
      Box centre = b;
      for (Interval& i : centre) i.lo = i.hi = 0.5 * (i.lo + i.hi);
      if (InsideDisk(s, centre)) {
        ++out->evaluations;
        const MI at = RateOnBox(c, centre, range[5] == 0.0 ? &exact_radius : nullptr);
        if (at.lo() >= 0.0) {
          out->failures.push_back(
              "lyapunov_decrease_on_shell_bnb: the file says passed, but V_dot "
              ">= " +
              Text(at.lo()) + " at " + Describe(centre) +
              (range[5] == 0.0 ? " (rho = sqrt(2 level) exactly)" : ""));
          return;
        }
      }
    }
    std::size_t widest = 0;
    double most = -1.0;
    for (std::size_t d = 0; d < kDims; ++d) {
      if (range[d] <= 0.0) continue;
      const double w = (b[d].hi - b[d].lo) / range[d];
      if (w > most) {
        most = w;
        widest = d;
      }
    }
    const double mid = 0.5 * (b[widest].lo + b[widest].hi);
    Box low = b, high = b;
    low[widest].hi = mid;
    high[widest].lo = mid;
    stack.emplace_back(high, depth + 1);
    stack.emplace_back(low, depth + 1);
  }
}

// A failed file: its certified point, read from the obligation's detail, is admissible and the
// worst V_dot there is >= 0. When the shell is one level, the point's radius is replaced by the
// enclosure of sqrt(2 level) (the stored radius is a double next to it), so the point checked is
// on the level set exactly.
void CheckFailed(const Statement& s, const std::string& detail, CheckResult* out) {
  static const std::regex kInterval(R"(\[([^,\]]+), ([^\]]+)\])");
  const std::size_t at = detail.find("(y, rho, dh) = (");
  if (at == std::string::npos) {
    out->failures.push_back(
        "obligations.lyapunov_decrease_on_shell_bnb.detail: names no point "
        "(y, rho, dh) = (...)");
    return;
  }
  std::vector<Interval> parts;
  const std::string rest = detail.substr(at);
  for (std::sregex_iterator it(rest.begin(), rest.end(), kInterval), end; it != end; ++it) {
    char* e1 = nullptr;
    char* e2 = nullptr;
    const std::string a = (*it)[1].str(), b = (*it)[2].str();
    const double lo = std::strtod(a.c_str(), &e1), hi = std::strtod(b.c_str(), &e2);
    if (e1 != a.c_str() + a.size() || e2 != b.c_str() + b.size() || !(lo <= hi)) {
      out->failures.push_back("obligations.lyapunov_decrease_on_shell_bnb.detail: \"" +
                              (*it)[0].str() + "\" is not an interval of numbers");
      return;
    }
    parts.push_back({lo, hi});
  }
  if (parts.size() != kDims) {
    out->failures.push_back("obligations.lyapunov_decrease_on_shell_bnb.detail: names " +
                            std::to_string(parts.size()) + " intervals, not the 8 of (y, rho, dh)");
    return;
  }
  Box b;
  std::copy(parts.begin(), parts.end(), b.begin());
  // On a face of the cube: every |y_i| <= 1 and one y_i = +-1.
  bool in_cube = true, on_face = false;
  for (std::size_t i = 0; i < 5; ++i) {
    if (b[i].lo < -1.0 || b[i].hi > 1.0) in_cube = false;
    if (b[i].lo == b[i].hi && std::fabs(b[i].lo) == 1.0) on_face = true;
  }
  on_face = on_face && in_cube;
  if (!on_face) {
    out->failures.push_back("the certified point's y is not on a face of the cube [-1, 1]^5: " +
                            Describe(b));
    return;
  }
  // V_dot >= 0 is shown on the whole box, so it is enough that the box meets the true shell
  // sqrt(2 level) <= rho <= sqrt(2 level_outer) (each side proved on the enclosures).
  const bool one_level = s.level_outer == s.level;
  if (!one_level && !(b[5].hi >= Sqrt(MI(2.0) * MI(s.level)).hi() &&
                      b[5].lo <= Sqrt(MI(2.0) * MI(s.level_outer)).lo())) {
    out->failures.push_back(
        "the certified point's rho does not meet the shell [sqrt(2 level), "
        "sqrt(2 level_outer)]: " +
        Describe(b));
    return;
  }
  if (!InsideDisk(s, b) || b[7].lo < -s.d_hat_lateral || b[7].hi > s.d_hat_lateral) {
    out->failures.push_back(
        "the certified point's R^T d_hat is not admissible (|q| <= bound.d_hat, "
        "|q_y| <= bound.d_hat_lateral): " +
        Describe(b));
    return;
  }
  const Constants c(s);
  const MI exact_radius = Sqrt(MI(2.0) * MI(s.level));
  const MI rate = RateOnBox(c, b, one_level ? &exact_radius : nullptr);
  ++out->evaluations;
  if (!(rate.lo() >= 0.0)) {
    out->failures.push_back(
        "the file says failed, but at its certified point the worst V_dot is "
        "not >= 0: it lies in [" +
        Text(rate.lo()) + ", " + Text(rate.hi()) + "] on " + Describe(b));
  }
}

// A passed file's conclusions (proofs/prop46.md): on {V <= level}, |e'| <= sqrt(2c),
// |e| <= sqrt(2c) + |delta|, |u~| <= sqrt(2c / m_u), |v| <= sqrt(2c / m_v), |r~| <= sqrt(2c /
// m_r), |nu~| <= sqrt(2c / min M_ii), and invariant_level = [c, c]. Each stated bound [lo, hi]
// must have lo <= 0 (the set holds the origin) and hi >= the true value, proved on 128-bit
// enclosures (a double hi either clears the enclosure or is below the value).
void CheckConclusions(const Statement& s, const nlohmann::json& root, CheckResult* out) {
  using MH = detail::Mpfi<128>;
  std::vector<std::string>& fail = out->failures;
  detail::Reader read(&fail);
  const MH two_c = MH(2.0) * MH(s.level);
  const MH m_u = MH(s.m) - MH(s.X_udot), m_v = MH(s.m) - MH(s.Y_vdot),
           m_r = MH(s.Iz) - MH(s.N_rdot);
  const MH e_prime = detail::Sqrt(two_c);
  const auto require = [&](const char* key, const std::vector<MH>& values) {
    const std::size_t before = fail.size();
    const Interval b = read.Bounds(root, "conclusions", key);
    if (fail.size() != before) return;
    if (!(b.lo <= 0.0)) {
      fail.push_back(std::string("conclusions.") + key + ": lower end " + Text(b.lo) +
                     " > 0, but the set holds the origin");
    }
    for (const MH& v : values) {
      if (!v.Within(-INFINITY, b.hi)) {
        fail.push_back(std::string("conclusions.") + key + ": " + Text(b.hi) +
                       " is below the bound's value, in [" + Text(v.lo()) + ", " + Text(v.hi()) +
                       "]");
      }
    }
  };
  require("bound.e_prime", {e_prime});
  require("bound.e", {e_prime + MH(-s.delta)});
  require("bound.u_tilde", {detail::Sqrt(two_c / m_u)});
  require("bound.v", {detail::Sqrt(two_c / m_v)});
  require("bound.r_tilde", {detail::Sqrt(two_c / m_r)});
  require("bound.nu_tilde",
          {detail::Sqrt(two_c / m_u), detail::Sqrt(two_c / m_v), detail::Sqrt(two_c / m_r)});
  const std::size_t before = fail.size();
  const Interval level = read.Bounds(root, "conclusions", "invariant_level");
  if (fail.size() == before && !(level.lo == s.level && level.hi == s.level)) {
    fail.push_back("conclusions.invariant_level: [" + Text(level.lo) + ", " + Text(level.hi) +
                   "], not the proved level " + Text(s.level));
  }
}

}  // namespace

CheckResult CheckProp46Certificate(const std::string& json_text, long max_boxes) {
  const auto start = std::chrono::steady_clock::now();
  CheckResult out;
  out.method = CheckerLibraryVersion() + ", " + std::to_string(kBits) +
               "-bit intervals; V_dot of (4.29) from the thesis's (3.13), (4.7), (4.9), (4.11), "
               "(4.22), its own branch and bound over the shell";
  std::vector<std::string>& fail = out.failures;
  const auto finish = [&] {
    out.ok = fail.empty();
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
  };
  nlohmann::json root;
  if (!detail::ReadRoot(json_text, "4.6", "Prop. 4.6 certificate", &root, &fail)) return finish();
  const std::string verdict = root.value("verdict", "");
  if (verdict != "passed" && verdict != "failed") {
    fail.push_back("verdict: \"" + verdict +
                   "\": the checker checks passed and failed certificates (an inconclusive one "
                   "claims nothing)");
    return finish();
  }
  detail::Reader read(&fail);
  auto point = [&](const std::string& key) { return detail::InputPoint(&read, root, key, &fail); };
  Statement s{};
  detail::ReadGainPoints(point, &s);
  std::vector<std::string> model_findings;
  detail::ReadMedusaPoints(point, &s, &model_findings);
  s.d_hat = point("bound.d_hat");
  s.d_hat_lateral = point("bound.d_hat_lateral");
  s.d_tilde = point("bound.d_tilde");
  s.d_hat_dot = point("bound.d_hat_dot");
  s.level = point("level");
  s.level_outer = point("level_outer");
  if (!fail.empty()) return finish();
  // What the statement needs: K > 0, n > 0, delta < 0, positive masses, dissipative drag,
  // bounds >= 0, 0 < level <= level_outer.
  if (!(s.k11 > 0.0 && s.k11 * s.k22 > s.k12 * s.k12))
    fail.push_back("inputs.K: not positive definite");
  if (!(s.n > 0.0)) fail.push_back("inputs.n: must be > 0");
  if (!(s.delta < 0.0)) fail.push_back("inputs.delta: must be < 0");
  if (!(s.k_u >= 0.0 && s.k_r >= 0.0)) fail.push_back("inputs.Kd: must be >= 0");
  fail.insert(fail.end(), model_findings.begin(), model_findings.end());
  if (!(s.X_u <= 0.0 && s.Y_v <= 0.0 && s.N_r <= 0.0 && s.X_uu <= 0.0 && s.Y_vv <= 0.0 &&
        s.N_rr <= 0.0))
    fail.push_back("inputs.model: a drag coefficient is not dissipative (<= 0)");
  if (!(s.d_hat >= 0.0 && s.d_hat_lateral >= 0.0 && s.d_hat_lateral <= s.d_hat &&
        s.d_tilde >= 0.0 && s.d_hat_dot >= 0.0))
    fail.push_back("inputs.bound: the input bounds must be >= 0, with d_hat_lateral <= d_hat");
  if (!(s.level > 0.0 && s.level_outer >= s.level))
    fail.push_back("inputs.level: must be > 0 and <= level_outer");
  if (!fail.empty()) return finish();
  const nlohmann::json& obligations = root.value("obligations", nlohmann::json::array());
  const nlohmann::json* bnb = nullptr;
  for (const nlohmann::json& o : obligations) {
    if (o.is_object() && o.value("name", "") == "lyapunov_decrease_on_shell_bnb") bnb = &o;
  }
  if (bnb == nullptr) {
    fail.push_back("obligations.lyapunov_decrease_on_shell_bnb: missing");
    return finish();
  }
  if (bnb->value("verdict", "") != verdict) {
    fail.push_back("obligations.lyapunov_decrease_on_shell_bnb.verdict: \"" +
                   bnb->value("verdict", "") + "\", not the file's \"" + verdict + "\"");
    return finish();
  }
  if (verdict == "passed") {
    CheckConclusions(s, root, &out);
    if (fail.empty()) CheckPassed(s, max_boxes, &out);
  } else {
    CheckFailed(s, bnb->value("detail", ""), &out);
  }
  return finish();
}

}  // namespace shoal::checker
