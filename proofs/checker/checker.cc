#include "proofs/checker/checker.h"

#include <mpfi.h>
#include <mpfr.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace shoal::checker {

namespace {

constexpr mpfr_prec_t kPrecision = 80;
// Bisections of one leaf the checker may make (2^12 sub-boxes at most) before it fails it.
constexpr int kMaxDepth = 12;

// An MPFI interval with value semantics. Every operation rounds outward (MPFI's contract).
class MI {
 public:
  MI() { mpfi_init2(v_, kPrecision); }
  explicit MI(double x) : MI() { mpfi_set_d(v_, x); }
  MI(double lo, double hi) : MI() { mpfi_interv_d(v_, lo, hi); }
  MI(const MI& o) : MI() { mpfi_set(v_, o.v_); }
  MI& operator=(const MI& o) {
    if (this != &o) mpfi_set(v_, o.v_);
    return *this;
  }
  ~MI() { mpfi_clear(v_); }
  [[nodiscard]] double lo() const { return End(true); }
  [[nodiscard]] double hi() const { return End(false); }
  mpfi_ptr get() { return v_; }
  [[nodiscard]] mpfi_srcptr get() const { return v_; }

 private:
  // The endpoint rounded outward to a double.
  [[nodiscard]] double End(bool left) const {
    mpfr_t x;
    mpfr_init2(x, kPrecision);
    if (left) mpfi_get_left(x, v_);
    else mpfi_get_right(x, v_);
    const double d = mpfr_get_d(x, left ? MPFR_RNDD : MPFR_RNDU);
    mpfr_clear(x);
    return d;
  }
  mpfi_t v_;
};

template <int (*F)(mpfi_ptr, mpfi_srcptr, mpfi_srcptr)>
MI Binary(const MI& a, const MI& b) {
  MI r;
  F(r.get(), a.get(), b.get());
  return r;
}
template <int (*F)(mpfi_ptr, mpfi_srcptr)>
MI Unary(const MI& a) {
  MI r;
  F(r.get(), a.get());
  return r;
}
MI operator+(const MI& a, const MI& b) { return Binary<mpfi_add>(a, b); }
MI operator-(const MI& a, const MI& b) { return Binary<mpfi_sub>(a, b); }
MI operator*(const MI& a, const MI& b) { return Binary<mpfi_mul>(a, b); }
MI operator/(const MI& a, const MI& b) { return Binary<mpfi_div>(a, b); }
MI operator-(const MI& a) { return Unary<mpfi_neg>(a); }
MI operator*(double a, const MI& b) { return MI(a) * b; }
MI Sin(const MI& a) { return Unary<mpfi_sin>(a); }
MI Cos(const MI& a) { return Unary<mpfi_cos>(a); }
MI Tanh(const MI& a) { return Unary<mpfi_tanh>(a); }
MI Atanh(const MI& a) { return Unary<mpfi_atanh>(a); }
MI Sqrt(const MI& a) { return Unary<mpfi_sqrt>(a); }
MI Sqr(const MI& a) { return Unary<mpfi_sqr>(a); }
MI Intersect(const MI& a, const MI& b) { return Binary<mpfi_intersect>(a, b); }
MI Pi() {
  MI r;
  mpfi_const_pi(r.get());
  return r;
}

struct Interval {
  double lo{0.0}, hi{0.0};
};

// The file's own reading: hex floats as strtod reads them, exactly.
class Reader {
 public:
  explicit Reader(std::vector<std::string>* failures) : failures_(failures) {}
  double Number(const nlohmann::json& j, const std::string& field) {
    if (!j.is_string()) return Fail(field, "is not a hex-float string");
    const std::string text = j.get<std::string>();
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(v)) return Fail(field, "\"" + text + "\" is not a finite number");
    return v;
  }
  Interval Bounds(const nlohmann::json& root, const std::string& group, const std::string& key) {
    const std::string field = group + "." + key;
    if (!root.contains(group) || !root[group].is_object() || !root[group].contains(key) || !root[group][key].is_object()) {
      Fail(field, "is missing");
      return {NAN, NAN};
    }
    const nlohmann::json& b = root[group][key];
    if (!b.contains("lo") || !b.contains("hi")) {
      Fail(field, "needs lo and hi");
      return {NAN, NAN};
    }
    Interval out{Number(b["lo"], field + ".lo"), Number(b["hi"], field + ".hi")};
    if (!(out.lo <= out.hi)) Fail(field, "lo > hi");
    return out;
  }
  // "lo hi lo hi ...".
  std::vector<Interval> Intervals(const nlohmann::json& j, const std::string& field) {
    std::vector<Interval> out;
    if (!j.is_string()) {
      Fail(field, "is not a string of hex floats");
      return out;
    }
    std::istringstream in(j.get<std::string>());
    std::string a, b;
    while (in >> a) {
      if (!(in >> b)) {
        Fail(field, "has an odd number of values");
        return {};
      }
      out.push_back({Number(nlohmann::json(a), field), Number(nlohmann::json(b), field)});
      if (!(out.back().lo <= out.back().hi)) Fail(field, "lo > hi");
    }
    return out;
  }
  double Fail(const std::string& field, const std::string& what) {
    failures_->push_back(field + ": " + what);
    return NAN;
  }

 private:
  std::vector<std::string>* failures_;
};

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
  return DecideNegative(a, c, depth + 1, evaluations) && DecideNegative(b, c, depth + 1, evaluations);
}

bool Contains(const std::vector<Interval>& outer, const std::vector<Interval>& inner) {
  for (std::size_t k = 0; k < outer.size(); ++k) {
    if (!(outer[k].lo <= inner[k].lo && inner[k].hi <= outer[k].hi)) return false;
  }
  return true;
}

// Whether a leaf meets the region in a set that can matter: with positive width in every
// dimension where the region has width, and containing the region's value where it is a point.
bool Overlaps(const std::vector<Interval>& leaf, const std::vector<Interval>& region) {
  for (std::size_t k = 0; k < leaf.size(); ++k) {
    const bool point = region[k].lo == region[k].hi;
    if (point ? !(leaf[k].lo <= region[k].lo && region[k].hi <= leaf[k].hi)
              : !(leaf[k].lo < region[k].hi && region[k].lo < leaf[k].hi)) {
      return false;
    }
  }
  return true;
}

std::string Describe(const std::vector<std::string>& dims, const std::vector<Interval>& box) {
  std::ostringstream os;
  os.precision(17);
  for (std::size_t k = 0; k < box.size(); ++k) os << (k ? ", " : "") << dims[k] << " in [" << box[k].lo << ", " << box[k].hi << "]";
  return os.str();
}

// Whether the union of the leaves (closed boxes) contains `region`: split the region at a leaf
// edge inside it until each piece lies in one leaf; a piece that meets no leaf is a hole.
bool Covered(const std::vector<Interval>& region, const std::vector<const std::vector<Interval>*>& leaves,
             std::vector<Interval>* hole) {
  std::vector<const std::vector<Interval>*> near;
  for (const auto* leaf : leaves) {
    if (Contains(*leaf, region)) return true;
    if (Overlaps(*leaf, region)) near.push_back(leaf);
  }
  if (near.empty()) {
    *hole = region;
    return false;
  }
  // The leaf edge strictly inside the region nearest to the middle of its widest dimension.
  std::size_t dim = 0;
  double cut = NAN, best = INFINITY;
  for (std::size_t k = 0; k < region.size(); ++k) {
    const double mid = 0.5 * region[k].lo + 0.5 * region[k].hi;
    const double width = region[k].hi - region[k].lo;
    for (const auto* leaf : near) {
      for (const double edge : {(*leaf)[k].lo, (*leaf)[k].hi}) {
        if (edge > region[k].lo && edge < region[k].hi) {
          const double score = std::abs(edge - mid) / width;
          if (score < best) best = score, dim = k, cut = edge;
        }
      }
    }
  }
  if (std::isnan(cut)) {
    // Every near leaf spans the region in each dimension it overlaps, yet none contains it:
    // impossible for closed boxes that overlap; treat as a hole to be safe.
    *hole = region;
    return false;
  }
  std::vector<Interval> a = region, b = region;
  a[dim].hi = cut;
  b[dim].lo = cut;
  return Covered(a, near, hole) && Covered(b, near, hole);
}

}  // namespace

std::string CheckerLibraryVersion() {
  return std::string("MPFI ") + mpfi_get_version() + " (MPFR " + mpfr_get_version() + ")";
}

CheckResult CheckProp42Certificate(const std::string& json_text) {
  const auto start = std::chrono::steady_clock::now();
  CheckResult out;
  out.method = CheckerLibraryVersion() + ", " + std::to_string(kPrecision) +
               "-bit endpoints; f from Prop. 4.2's statement, naive and mean-value enclosures, up to 2^" +
               std::to_string(kMaxDepth) + " sub-boxes per leaf";
  std::vector<std::string>& fail = out.failures;
  Reader read(&fail);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(json_text);
  } catch (const nlohmann::json::exception& e) {
    fail.push_back(std::string("(file): not valid JSON: ") + e.what());
    return out;
  }
  if (!j.is_object() || j.value("proposition", "") != "4.2") {
    fail.push_back("proposition: not a Prop. 4.2 certificate");
    return out;
  }
  if (!j.contains("cover") || !j["cover"].is_object()) {
    fail.push_back("cover: missing (only a passed search writes one)");
    return out;
  }
  const Interval k11 = read.Bounds(j, "inputs", "K.k11"), k12 = read.Bounds(j, "inputs", "K.k12");
  const Interval k22 = read.Bounds(j, "inputs", "K.k22"), n = read.Bounds(j, "inputs", "n");
  const Interval theta = read.Bounds(j, "inputs", "theta"), delta = read.Bounds(j, "inputs", "delta");
  const Interval u_tilde = read.Bounds(j, "inputs", "bound.u_tilde"), v = read.Bounds(j, "inputs", "bound.v");
  const Interval d_tilde = read.Bounds(j, "inputs", "bound.d_tilde"), w = read.Bounds(j, "inputs", "bound.w");
  const Interval outer = read.Bounds(j, "inputs", "search.outer_radius");
  const Interval ub_e_prime = read.Bounds(j, "conclusions", "ultimate_bound_e_prime");
  const Interval ub_e = read.Bounds(j, "conclusions", "ultimate_bound_e");
  const Interval rho_file = read.Bounds(j, "conclusions", "decrease_radius");
  if (!fail.empty()) return out;
  if (j.value("verdict", "") != "passed") fail.push_back("verdict: the file does not claim a passed certificate");
  if (!(outer.lo == outer.hi)) fail.push_back("inputs.search.outer_radius: not a single radius");
  if (w.lo < 0.0 && !(u_tilde.lo >= 0.0 && v.lo >= 0.0 && d_tilde.lo >= 0.0)) {
    fail.push_back("inputs.bound.*: a component bound is negative");
  }
  if (w.lo < 0.0 && w.hi != -1.0) fail.push_back("inputs.bound.w: negative but not -1 (not given)");
  if (!(theta.lo > 0.0 && theta.hi < 1.0)) fail.push_back("inputs.theta: not inside (0, 1)");
  if (!(n.lo > 0.0)) fail.push_back("inputs.n: not > 0");
  if (!(delta.hi < 0.0)) fail.push_back("inputs.delta: not < 0");
  if (!fail.empty()) return out;

  // lambda_min(K) over the box, and the input restriction (4.16).
  const MI K11(k11.lo, k11.hi), K12(k12.lo, k12.hi), K22(k22.lo, k22.hi);
  const MI lambda = 0.5 * (K11 + K22) - Sqrt(Sqr(0.5 * (K11 - K22)) + Sqr(K12));
  if (!(lambda.lo() > 0.0)) fail.push_back("K_positive_definite: lambda_min(K) is not certainly > 0");
  const double gamma = std::max(1.0, -delta.lo);
  const MI W = w.lo >= 0.0 ? MI(w.lo, w.hi) : MI(gamma) * MI(u_tilde.lo, u_tilde.hi) + MI(v.lo, v.hi) + MI(d_tilde.lo, d_tilde.hi);
  const MI Theta(theta.lo, theta.hi);
  const MI restriction = Theta * lambda - W;
  if (!(restriction.lo() > 0.0)) fail.push_back("input_restriction_4_16: W < theta lambda_min(K) does not hold");
  if (!fail.empty()) return out;
  // (4.17), against the file's enclosure.
  const MI rho = MI(n.lo, n.hi) * Atanh(W / (Theta * lambda));
  if (rho.hi() < rho_file.lo || rho_file.hi < rho.lo()) {
    fail.push_back("conclusions.decrease_radius: the file's enclosure is disjoint from the checker's");
  }

  // The cover and its region.
  const nlohmann::json& cover = j["cover"];
  if (cover.value("obligation", "") != "lyapunov_decrease_bnb") fail.push_back("cover.obligation: not lyapunov_decrease_bnb");
  std::vector<std::string> dims;
  if (cover.contains("dims") && cover["dims"].is_array()) {
    for (const auto& d : cover["dims"]) dims.push_back(d.is_string() ? d.get<std::string>() : "?");
  }
  const bool point_gains = dims == std::vector<std::string>{"r", "phi"};
  if (!point_gains && dims != std::vector<std::string>{"r", "phi", "k11", "k12", "k22", "n"}) {
    fail.push_back("cover.dims: expected [r, phi] or [r, phi, k11, k12, k22, n]");
    return out;
  }
  if (point_gains && !(k11.lo == k11.hi && k12.lo == k12.hi && k22.lo == k22.hi && n.lo == n.hi)) {
    fail.push_back("cover.dims: [r, phi] but the gains are a box");
    return out;
  }
  const std::size_t nd = dims.size();
  std::vector<Interval> region;
  if (cover.contains("region") && cover["region"].is_array() && cover["region"].size() == nd) {
    for (std::size_t k = 0; k < nd; ++k) {
      const std::vector<Interval> r = read.Intervals(cover["region"][k], "cover.region[" + std::to_string(k) + "]");
      if (r.size() == 1) region.push_back(r[0]);
    }
  }
  if (region.size() != nd) {
    fail.push_back("cover.region: one \"lo hi\" per dim expected");
    return out;
  }
  // The region is what the claim needs: the annulus from an inner radius > 0 out to the search's
  // outer radius, every heading, the whole gain box.
  const Interval r_region = region[0];
  if (!(r_region.lo > 0.0)) fail.push_back("cover.region: the inner radius must be > 0");
  if (r_region.hi != outer.hi) fail.push_back("cover.region: the outer radius is not inputs.search.outer_radius");
  if (!(region[1].lo <= 0.0 && region[1].hi >= (2.0 * Pi()).hi())) fail.push_back("cover.region: phi does not span [0, 2 pi]");
  if (!point_gains) {
    const std::array<Interval, 4> gains = {k11, k12, k22, n};
    for (std::size_t k = 0; k < 4; ++k) {
      if (!(region[2 + k].lo <= gains[k].lo && gains[k].hi <= region[2 + k].hi)) {
        fail.push_back("cover.region: does not contain the input box of " + dims[2 + k]);
      }
    }
  }
  // The conclusions follow from the decrease on the annulus.
  if (!(ub_e_prime.hi >= r_region.lo)) fail.push_back("conclusions.ultimate_bound_e_prime: below the cover's inner radius");
  if (!(ub_e.hi >= (MI(r_region.lo) + MI(-delta.lo)).hi())) {
    fail.push_back("conclusions.ultimate_bound_e: below the cover's inner radius + max |delta|");
  }

  // Every leaf: f < 0, and the file's enclosure meets the checker's.
  std::vector<std::vector<Interval>> leaves;
  if (!cover.contains("leaves") || !cover["leaves"].is_array() || cover["leaves"].empty()) {
    fail.push_back("cover.leaves: missing or empty");
    return out;
  }
  const Constants constants{Theta, W};
  for (std::size_t i = 0; i < cover["leaves"].size(); ++i) {
    const std::string field = "cover.leaves[" + std::to_string(i) + "]";
    std::vector<Interval> all = read.Intervals(cover["leaves"][i], field);
    if (all.size() != nd + 1) {
      fail.push_back(field + ": expected " + std::to_string(nd + 1) + " intervals");
      continue;
    }
    const Interval stored = all.back();
    all.pop_back();
    Box box;
    box[0] = all[0];
    box[1] = all[1];
    const std::array<Interval, 4> gains = {k11, k12, k22, n};
    for (std::size_t k = 0; k < 4; ++k) box[2 + k] = point_gains ? gains[k] : all[2 + k];
    ++out.evaluations;
    const MI f = Enclose(box, constants);
    if (f.hi() < stored.lo || stored.hi < f.lo()) {
      fail.push_back(field + ": the file's enclosure [" + std::to_string(stored.lo) + ", " + std::to_string(stored.hi) +
                     "] is disjoint from the checker's [" + std::to_string(f.lo()) + ", " + std::to_string(f.hi()) + "]");
    }
    if (!(f.hi() < 0.0)) {
      ++out.subdivided;
      --out.evaluations;
      if (!DecideNegative(box, constants, 0, &out.evaluations)) {
        fail.push_back(field + ": f < 0 is not established on " + Describe(dims, all));
      }
    }
    leaves.push_back(std::move(all));
  }
  out.leaves = static_cast<long>(leaves.size());
  std::vector<const std::vector<Interval>*> pointers;
  pointers.reserve(leaves.size());
  for (const auto& leaf : leaves) pointers.push_back(&leaf);
  std::vector<Interval> hole;
  if (!Covered(region, pointers, &hole)) fail.push_back("cover: the leaves leave a hole at " + Describe(dims, hole));
  out.ok = fail.empty();
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace shoal::checker
