#pragma once
/// @file
/// Small helpers shared by the certificates (internal to proofs/): conversions between the
/// stored Bounds and Interval, the verdict of a margin, and 2x2 symmetric eigenvalues.
/// Include after proofs/interval/interval.h.

#include <cmath>
#include <map>
#include <string>
#include <utility>

#include "core/common/validate.h"
#include "core/model/medusa_model.h"
#include "proofs/certificate.h"
#include "proofs/interval/interval.h"

namespace shoal::proofs::internal {

inline Interval ToInterval(const Bounds& b) { return Interval(b.lo, b.hi); }
inline Bounds ToBounds(const Interval& x) { return {x.lo(), x.hi()}; }

/// Passed when the margin is certainly > 0, failed when certainly <= 0, else inconclusive.
inline Verdict Decide(const Interval& margin) { return DecideMargin(ToBounds(margin)); }

/// Eigenvalues of the symmetric [[a, b], [b, c]]: (a + c)/2 -+ sqrt(((a - c)/2)^2 + b^2).
inline Interval LambdaMinSymmetric2(const Interval& a, const Interval& b, const Interval& c) {
  const Interval half_diff = (a - c) * 0.5;
  return (a + c) * 0.5 - sqrt(sqr(half_diff) + sqr(b));
}
inline Interval LambdaMaxSymmetric2(const Interval& a, const Interval& b, const Interval& c) {
  const Interval half_diff = (a - c) * 0.5;
  return (a + c) * 0.5 + sqrt(sqr(half_diff) + sqr(b));
}

/// Records a branch and bound's outcome on its obligation: failed at a counterexample (`worst` its
/// certain lower bound of the violated quantity, kept in `detail` by the caller), passed when no
/// box is left undecided (`worst` the largest upper bound over the decided boxes), else
/// inconclusive with the budget named. The margin is -worst (> 0 when it holds).
inline void RecordSearch(Obligation* o, bool counterexample, std::size_t undecided, double worst, long evaluated,
                         long budget) {
  if (counterexample) {
    o->verdict = Verdict::kFailed;
    o->margin = {-worst, -worst};
  } else if (undecided == 0 && evaluated > 0) {
    o->verdict = Verdict::kPassed;
    o->margin = {-worst, -worst};
    o->detail = std::to_string(evaluated) + " boxes";
  } else {
    // A search that evaluated nothing proves nothing, even with nothing left undecided.
    o->verdict = Verdict::kInconclusive;
    o->margin = {0.0, 0.0};
    o->detail = evaluated == 0 ? std::string("no box was searched")
                               : "budget of " + std::to_string(budget) + " boxes spent with " + std::to_string(undecided) +
                                     " undecided";
  }
}

/// A certificate's point inputs as its reader (recheck) needs them: each error names the file and
/// the key ("f.json: inputs.n: missing", "... must be a point", "... must be an integer in [lo, hi]").
class InputReader {
 public:
  InputReader(const Certificate& certificate, const std::string& source) : c_(certificate), source_(source) {}
  [[nodiscard]] bool Has(const std::string& key) const { return c_.inputs.count(key) != 0; }
  double Point(const std::string& key) const {
    const auto it = c_.inputs.find(key);
    if (it == c_.inputs.end()) throw CertificateError(source_ + ": inputs." + key + ": missing");
    if (it->second.lo != it->second.hi) {
      throw CertificateError(source_ + ": inputs." + key + ": " + ToString(it->second) + " must be a point");
    }
    return it->second.lo;
  }
  long Integer(const std::string& key, double lo, double hi) const {
    const double x = Point(key);
    if (!(x >= lo && x <= hi && x == std::floor(x))) {
      throw CertificateError(source_ + ": inputs." + key + ": " + FormatValue(x) + " must be an integer in [" + FormatValue(lo) +
                             ", " + FormatValue(hi) + "]");
    }
    return static_cast<long>(x);
  }

 private:
  const Certificate& c_;
  std::string source_;
};

/// "[lo, hi]" for messages.
inline std::string Show(const Bounds& b) { return ToString(b); }

/// The MEDUSA model's coefficients as a certificate's inputs, keyed "model.m", "model.Iz", ...:
/// the one list that the certificates of the closed loop (Prop. 4.6, the mission loop) write and read.
inline constexpr std::pair<const char*, double MedusaParameters<double>::*> kModelInputKeys[] = {
    {"model.m", &MedusaParameters<double>::m},         {"model.Iz", &MedusaParameters<double>::Iz},
    {"model.X_udot", &MedusaParameters<double>::X_udot}, {"model.Y_vdot", &MedusaParameters<double>::Y_vdot},
    {"model.N_rdot", &MedusaParameters<double>::N_rdot}, {"model.X_u", &MedusaParameters<double>::X_u},
    {"model.Y_v", &MedusaParameters<double>::Y_v},     {"model.N_r", &MedusaParameters<double>::N_r},
    {"model.X_uu", &MedusaParameters<double>::X_uu},   {"model.Y_vv", &MedusaParameters<double>::Y_vv},
    {"model.N_rr", &MedusaParameters<double>::N_rr}};

/// Adds the model's coefficients to a certificate's inputs (points).
inline void AddModelInputs(const MedusaParameters<double>& m, std::map<std::string, Bounds>* inputs) {
  for (const auto& [key, member] : kModelInputKeys) (*inputs)[key] = Bounds{m.*member, m.*member};
}

/// The model's coefficients from a certificate's inputs; `get(key)` returns a point input or throws.
template <typename Get>
MedusaParameters<double> ReadModelInputs(const Get& get) {
  MedusaParameters<double> m;
  for (const auto& [key, member] : kModelInputKeys) m.*member = get(key);
  return m;
}

}  // namespace shoal::proofs::internal
