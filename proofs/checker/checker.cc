#include "proofs/checker/checker.h"

#include "proofs/checker/cover.h"
#include "proofs/checker/mpfi_interval.h"

#include <mpfi.h>
#include <mpfr.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

namespace shoal::checker {

namespace {

constexpr mpfr_prec_t kPrecision = 80;
// Bisections of one leaf the checker may make (2^12 sub-boxes at most) before it fails it.
constexpr int kMaxDepth = 12;

using MI = detail::Mpfi<kPrecision>;
using detail::Atanh;
using detail::Cos;
using detail::Intersect;
using detail::Sin;
using detail::Sqr;
using detail::Sqrt;
using detail::Tanh;
MI Pi() { return detail::Pi<kPrecision>(); }

using detail::Interval;

// The constants of f: theta and W as intervals.
struct Constants {
  MI theta, W;
};

// A point or box of (r, phi, k11, k12, k22, n).
using Box = std::array<Interval, 6>;

// f and its gradient over a box (mean-value form), Prop. 4.2's slack (see checker.h), written
// from the statement. With the vector saturation (4.9), tanh(x) = x tanh(|x|)/|x|, and
// e' = r [cos phi, sin phi]: e'^T K tanh(e'/n) = r q(phi) tanh(r/n) with
// q = k11 cos^2 + 2 k12 cos sin + k22 sin^2, and e'^T K e' tanh(|e'|/n)/|e'| is the same, so
//   f = -r q T + r W + (1 - theta) r q T = r (W - theta q T),  T = tanh(r/n).
struct Slack {
  MI f;
  std::array<MI, 6> gradient;
};

Slack EvaluateSlack(const std::array<MI, 6>& x, const Constants& c) {
  const MI& r = x[0];
  const MI& phi = x[1];
  const MI& k11 = x[2];
  const MI& k12 = x[3];
  const MI& k22 = x[4];
  const MI& n = x[5];
  const MI one(1.0);
  const MI co = Cos(phi), si = Sin(phi);
  const MI T = Tanh(r / n);
  const MI q = k11 * Sqr(co) + 2.0 * k12 * co * si + k22 * Sqr(si);
  Slack s;
  s.f = r * (c.W - c.theta * q * T);
  // dT/dr = (1 - T^2)/n, dT/dn = -(1 - T^2) r / n^2.
  const MI dT = (one - Sqr(T)) / n;
  const MI q_phi = 2.0 * (k22 - k11) * co * si + 2.0 * k12 * (Sqr(co) - Sqr(si));
  const MI theta_r_T = c.theta * r * T;
  s.gradient[0] = c.W - c.theta * q * (T + r * dT);
  s.gradient[1] = -(theta_r_T * q_phi);
  s.gradient[2] = -(theta_r_T * Sqr(co));
  s.gradient[3] = -(theta_r_T * (2.0 * co * si));
  s.gradient[4] = -(theta_r_T * Sqr(si));
  s.gradient[5] = c.theta * Sqr(r) * q * dT / n;
  return s;
}

// An enclosure of f on the box: the naive one intersected with the mean-value form.
MI Enclose(const Box& box, const Constants& c) {
  std::array<MI, 6> x, centre;
  for (std::size_t k = 0; k < 6; ++k) {
    x[k] = MI(box[k].lo, box[k].hi);
    centre[k] = MI(box[k].lo == box[k].hi ? box[k].lo : 0.5 * box[k].lo + 0.5 * box[k].hi);
  }
  const Slack over = EvaluateSlack(x, c);
  MI mean_value = EvaluateSlack(centre, c).f;
  for (std::size_t k = 0; k < 6; ++k) {
    if (box[k].lo == box[k].hi) continue;
    mean_value = mean_value + over.gradient[k] * (x[k] - centre[k]);
  }
  return Intersect(over.f, mean_value);
}

// f < 0 on the box, bisecting the widest dimension (relative to its magnitude; phi absolute)
// while undecided, up to kMaxDepth levels.
bool DecideNegative(const Box& box, const Constants& c, int depth, long* evaluations) {
  ++*evaluations;
  const MI f = Enclose(box, c);
  if (f.hi() < 0.0) return true;
  if (f.lo() >= 0.0 || depth >= kMaxDepth) return false;
  std::size_t widest = 0;
  double best = -1.0;
  for (std::size_t k = 0; k < 6; ++k) {
    const double w = box[k].hi - box[k].lo;
    const double rel = k == 1 ? w : w / std::max(std::abs(0.5 * (box[k].lo + box[k].hi)), 1e-300);
    if (rel > best) best = rel, widest = k;
  }
  const double mid = 0.5 * box[widest].lo + 0.5 * box[widest].hi;
  Box a = box, b = box;
  a[widest].hi = mid;
  b[widest].lo = mid;
  return DecideNegative(a, c, depth + 1, evaluations) &&
         DecideNegative(b, c, depth + 1, evaluations);
}

}  // namespace

std::string CheckerLibraryVersion() {
  return std::string("MPFI ") + mpfi_get_version() + " (MPFR " + mpfr_get_version() + ")";
}

CheckResult CheckProp42Certificate(const std::string& json_text) {
  const auto start = std::chrono::steady_clock::now();
  CheckResult out;
  out.method =
      CheckerLibraryVersion() + ", " + std::to_string(kPrecision) +
      "-bit endpoints; f from Prop. 4.2's statement, naive and mean-value enclosures, up to 2^" +
      std::to_string(kMaxDepth) + " sub-boxes per leaf";
  std::vector<std::string>& fail = out.failures;
  detail::Prop42File file;
  if (!detail::ReadProp42File(json_text, &file, &fail)) return out;
  const Interval k11 = file.k11, k12 = file.k12, k22 = file.k22, n = file.n, theta = file.theta,
                 delta = file.delta;
  const Interval u_tilde = file.u_tilde, v = file.v, d_tilde = file.d_tilde, w = file.w;
  const std::vector<std::string>& dims = file.dims;
  const std::vector<Interval>& region = file.region;
  const bool point_gains = file.point_gains;
  // Findings of the reading (the region's form, a leaf's size) are reported with the rest.
  const std::size_t read_findings = fail.size();

  // lambda_min(K) over the box, and the input restriction (4.16).
  const MI K11(k11.lo, k11.hi), K12(k12.lo, k12.hi), K22(k22.lo, k22.hi);
  const MI lambda = 0.5 * (K11 + K22) - Sqrt(Sqr(0.5 * (K11 - K22)) + Sqr(K12));
  if (!(lambda.lo() > 0.0))
    fail.push_back("K_positive_definite: lambda_min(K) is not certainly > 0");
  const double gamma = std::max(1.0, -delta.lo);
  const MI W = w.lo >= 0.0 ? MI(w.lo, w.hi)
                           : MI(gamma) * MI(u_tilde.lo, u_tilde.hi) + MI(v.lo, v.hi) +
                                 MI(d_tilde.lo, d_tilde.hi);
  const MI Theta(theta.lo, theta.hi);
  const MI restriction = Theta * lambda - W;
  if (!(restriction.lo() > 0.0))
    fail.push_back("input_restriction_4_16: W < theta lambda_min(K) does not hold");
  if (fail.size() != read_findings) return out;
  // (4.17), against the file's enclosure.
  const MI rho = MI(n.lo, n.hi) * Atanh(W / (Theta * lambda));
  if (rho.hi() < file.rho.lo || file.rho.hi < rho.lo()) {
    fail.push_back(
        "conclusions.decrease_radius: the file's enclosure is disjoint from the checker's");
  }

  // Every heading: the reader checked the region's other sides.
  const Interval r_region = region[0];
  if (!(region[1].hi >= (2.0 * Pi()).hi()))
    fail.push_back("cover.region: phi does not span [0, 2 pi]");
  // The conclusions follow from the decrease on the annulus.
  if (!(file.ub_e_prime.hi >= r_region.lo))
    fail.push_back("conclusions.ultimate_bound_e_prime: below the cover's inner radius");
  if (!(file.ub_e.hi >= (MI(r_region.lo) + MI(-delta.lo)).hi())) {
    fail.push_back("conclusions.ultimate_bound_e: below the cover's inner radius + max |delta|");
  }

  // Every leaf: f < 0, and the file's enclosure meets the checker's.
  const Constants constants{Theta, W};
  const std::array<Interval, 4> gains = {k11, k12, k22, n};
  for (std::size_t i = 0; i < file.leaves.size(); ++i) {
    const std::string field = "cover.leaves[" + std::to_string(file.index[i]) + "]";
    const std::vector<Interval>& leaf = file.leaves[i];
    const Interval stored = file.stored[i];
    Box box;
    box[0] = leaf[0];
    box[1] = leaf[1];
    for (std::size_t k = 0; k < 4; ++k) box[2 + k] = point_gains ? gains[k] : leaf[2 + k];
    ++out.evaluations;
    const MI f = Enclose(box, constants);
    if (f.hi() < stored.lo || stored.hi < f.lo()) {
      fail.push_back(field + ": the file's enclosure [" + std::to_string(stored.lo) + ", " +
                     std::to_string(stored.hi) + "] is disjoint from the checker's [" +
                     std::to_string(f.lo()) + ", " + std::to_string(f.hi()) + "]");
    }
    if (!(f.hi() < 0.0)) {
      ++out.subdivided;
      --out.evaluations;
      if (!DecideNegative(box, constants, 0, &out.evaluations)) {
        fail.push_back(field + ": f < 0 is not established on " + detail::Describe(dims, leaf));
      }
    }
  }
  const std::vector<std::vector<Interval>>& leaves = file.leaves;
  out.leaves = static_cast<long>(leaves.size());
  std::vector<Interval> hole;
  if (!detail::BuildCover(region, leaves, nullptr, &hole)) {
    fail.push_back("cover: the leaves leave a hole at " + detail::Describe(dims, hole));
  }
  out.ok = fail.empty();
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace shoal::checker
