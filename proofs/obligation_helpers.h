#pragma once
/// @file
/// Small helpers shared by the certificates (internal to proofs/): conversions between the
/// stored Bounds and Interval, the verdict of a margin, and 2x2 symmetric eigenvalues.
/// Include after proofs/interval/interval.h.

#include <cmath>
#include <map>
#include <string>
#include <utility>
#include <vector>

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
inline void RecordSearch(Obligation* o, bool counterexample, std::size_t undecided, double worst,
                         long evaluated, long budget) {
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
                               : "budget of " + std::to_string(budget) + " boxes spent with " +
                                     std::to_string(undecided) + " undecided";
  }
}

/// A certificate's point inputs as its reader (recheck) needs them: each error names the file and
/// the key ("f.json: inputs.n: missing", "... must be a point", "... must be an integer in [lo,
/// hi]").
class InputReader {
 public:
  InputReader(const Certificate& certificate, const std::string& source)
      : c_(certificate), source_(source) {}
  [[nodiscard]] bool Has(const std::string& key) const { return c_.inputs.count(key) != 0; }
  double Point(const std::string& key) const {
    const auto it = c_.inputs.find(key);
    if (it == c_.inputs.end()) throw CertificateError(source_ + ": inputs." + key + ": missing");
    if (it->second.lo != it->second.hi) {
      throw CertificateError(source_ + ": inputs." + key + ": " + ToString(it->second) +
                             " must be a point");
    }
    return it->second.lo;
  }
  long Integer(const std::string& key, double lo, double hi) const {
    const double x = Point(key);
    if (!(x >= lo && x <= hi && x == std::floor(x))) {
      throw CertificateError(source_ + ": inputs." + key + ": " + FormatValue(x) +
                             " must be an integer in [" + FormatValue(lo) + ", " + FormatValue(hi) +
                             "]");
    }
    return static_cast<long>(x);
  }
  /// Every input key must be one the certificate's reader accounts for (no stray mode or
  /// segment): `accounted` is the size of the input map rebuilt from what was read.
  void RequireAllRead(std::size_t accounted) const {
    if (accounted != c_.inputs.size()) {
      throw CertificateError(source_ + ": inputs: " + std::to_string(c_.inputs.size()) +
                             " entries, but its modes and segments account for " +
                             std::to_string(accounted) + " (a stray or missing key)");
    }
  }

 private:
  const Certificate& c_;
  std::string source_;
};

/// The keys of a mission certificate's modes and segments: "mode[m].field", "segment[k].field".
inline std::string ModeKey(std::size_t m, const std::string& field) {
  return "mode[" + std::to_string(m) + "]." + field;
}
inline std::string SegmentKey(std::size_t k, const std::string& field) {
  return "segment[" + std::to_string(k) + "]." + field;
}

/// A mode's centre and upper-triangular factor as inputs "mode[k].centre[i]", "mode[k].U[i][j]"
/// (j >= i), and back (the entries below the diagonal read as 0).
template <int N>
void AddModeShape(std::size_t k, const Eigen::Matrix<double, N, 1>& centre,
                  const Eigen::Matrix<double, N, N>& factor, std::map<std::string, Bounds>* out) {
  for (int i = 0; i < N; ++i) {
    (*out)[ModeKey(k, "centre[" + std::to_string(i) + "]")] = Bounds{centre(i), centre(i)};
    for (int j = i; j < N; ++j) {
      (*out)[ModeKey(k, "U[" + std::to_string(i) + "][" + std::to_string(j) + "]")] =
          Bounds{factor(i, j), factor(i, j)};
    }
  }
}
template <int N>
void ReadModeShape(const InputReader& reader, std::size_t k, Eigen::Matrix<double, N, 1>* centre,
                   Eigen::Matrix<double, N, N>* factor) {
  factor->setZero();
  for (int i = 0; i < N; ++i) {
    (*centre)(i) = reader.Point(ModeKey(k, "centre[" + std::to_string(i) + "]"));
    for (int j = i; j < N; ++j)
      (*factor)(i, j) =
          reader.Point(ModeKey(k, "U[" + std::to_string(i) + "][" + std::to_string(j) + "]"));
  }
}

/// Segments {mode, duration} as inputs "segment[k].mode", "segment[k].duration", and back (each
/// mode an integer naming one of `modes`).
template <typename Segment>
void AddSegments(const std::vector<Segment>& segments, std::map<std::string, Bounds>* out) {
  for (std::size_t k = 0; k < segments.size(); ++k) {
    const double mode = static_cast<double>(segments[k].mode);
    (*out)[SegmentKey(k, "mode")] = Bounds{mode, mode};
    (*out)[SegmentKey(k, "duration")] = Bounds{segments[k].duration, segments[k].duration};
  }
}
template <typename Segment>
std::vector<Segment> ReadSegments(const InputReader& reader, std::size_t modes) {
  std::vector<Segment> out;
  for (std::size_t k = 0; reader.Has(SegmentKey(k, "mode")); ++k) {
    Segment s;
    s.mode = static_cast<int>(reader.Integer(SegmentKey(k, "mode"), 0.0,
                                             std::fmax(0.0, static_cast<double>(modes) - 1.0)));
    s.duration = reader.Point(SegmentKey(k, "duration"));
    out.push_back(s);
  }
  return out;
}

/// "[lo, hi]" for messages.
inline std::string Show(const Bounds& b) { return ToString(b); }

/// The MEDUSA model's coefficients as a certificate's inputs, keyed "model.m", "model.Iz", ...:
/// the one list that the certificates of the closed loop (Prop. 4.6, the mission loop) write and
/// read.
inline constexpr std::pair<const char*, double MedusaParameters<double>::*> kModelInputKeys[] = {
    {"model.m", &MedusaParameters<double>::m},
    {"model.Iz", &MedusaParameters<double>::Iz},
    {"model.X_udot", &MedusaParameters<double>::X_udot},
    {"model.Y_vdot", &MedusaParameters<double>::Y_vdot},
    {"model.N_rdot", &MedusaParameters<double>::N_rdot},
    {"model.X_u", &MedusaParameters<double>::X_u},
    {"model.Y_v", &MedusaParameters<double>::Y_v},
    {"model.N_r", &MedusaParameters<double>::N_r},
    {"model.X_uu", &MedusaParameters<double>::X_uu},
    {"model.Y_vv", &MedusaParameters<double>::Y_vv},
    {"model.N_rr", &MedusaParameters<double>::N_rr}};

/// Adds the model's coefficients to a certificate's inputs (points).
inline void AddModelInputs(const MedusaParameters<double>& m,
                           std::map<std::string, Bounds>* inputs) {
  for (const auto& [key, member] : kModelInputKeys) (*inputs)[key] = Bounds{m.*member, m.*member};
}

/// The model's coefficients from a certificate's inputs; `get(key)` returns a point input or
/// throws.
template <typename Get>
MedusaParameters<double> ReadModelInputs(const Get& get) {
  MedusaParameters<double> m;
  for (const auto& [key, member] : kModelInputKeys) m.*member = get(key);
  return m;
}

}  // namespace shoal::proofs::internal
