#pragma once
/// @file
/// Internal to shoal::checker (not installed): the pieces the independent checker
/// (checker.cc) and the Coq export (coq_export.cc) share. Nothing here is shared with the
/// certifier: the certificate is read with this reader, not with proofs/certificate.cc.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace shoal::checker::detail {

/// A closed interval [lo, hi] of doubles as the file states it.
struct Interval {
  double lo{0.0}, hi{0.0};
};

/// The file's own reading: hex floats as strtod reads them, exactly. Each problem is appended
/// to `failures` with the field named; a number that cannot be read is NaN.
class Reader {
 public:
  explicit Reader(std::vector<std::string>* failures) : failures_(failures) {}
  double Number(const nlohmann::json& j, const std::string& field);
  /// root[group][key] = {"lo": hex, "hi": hex}.
  Interval Bounds(const nlohmann::json& root, const std::string& group, const std::string& key);
  /// "lo hi lo hi ...".
  std::vector<Interval> Intervals(const nlohmann::json& j, const std::string& field);
  double Fail(const std::string& field, const std::string& what);

 private:
  std::vector<std::string>* failures_;
};

/// What a Prop. 4.2 certificate file states, as far as the checker and the Coq export use it.
struct Prop42File {
  Interval k11, k12, k22, n, theta, delta, u_tilde, v, d_tilde, w, outer;
  Interval ub_e_prime, ub_e, rho;
  std::vector<std::string> dims;  ///< [r, phi] or [r, phi, k11, k12, k22, n]
  bool point_gains{true};         ///< dims are [r, phi]: the gains are the inputs' points
  std::vector<Interval> region;   ///< one interval per dim
  /// Each leaf's box, one interval per dim, and the file's enclosure of f on it.
  std::vector<std::vector<Interval>> leaves;
  std::vector<Interval> stored;
  std::vector<std::size_t> index;  ///< each leaf's index in the file's cover.leaves
  /// The file's standing of its input bounds: "proved", or "conditional: rests on a, b" (its
  /// `standing` and `rests_on`); "unstated" when the file has no standing.
  std::string standing;
};

/// Reads and checks the form of a Prop. 4.2 certificate with a cover: a passed verdict, theta in
/// (0, 1), n > 0, delta < 0, non-negative component bounds, a single outer radius, the dims, a
/// region with an inner radius > 0 out to the outer radius, containing the gain box, and leaves of
/// the dims' size. What the region must contain in phi ([0, 2 pi]) is left to the caller, who has
/// pi. Each problem is appended to `failures`, the field named. Returns whether the file could be
/// read far enough for its leaves to be checked (findings about the region or a leaf's size do not
/// stop that; a malformed input, a verdict other than passed or bad dims do).
bool ReadProp42File(const std::string& json_text, Prop42File* file,
                    std::vector<std::string>* failures);

/// How the closed boxes of a cover fill a region: a tree of cuts at the leaves' edges whose
/// every end piece lies inside one leaf. nodes[0] is the region. A node with dim >= 0 is cut at
/// `cut` in that dimension into `below` (x <= cut) and `above` (x >= cut); otherwise it lies in
/// the leaf `leaf`.
struct CoverTree {
  struct Node {
    std::vector<Interval> box;
    int dim{-1};
    double cut{0.0};
    int below{-1}, above{-1};
    int leaf{-1};
  };
  std::vector<Node> nodes;
};

/// Whether the union of `leaves` (closed boxes, each as many intervals as the region) contains
/// `region`. The region is split at a leaf edge inside it, nearest the middle of its widest
/// dimension, until each piece lies in one leaf; a piece that meets no leaf is a hole, returned in
/// `hole`. With `tree`, the splits are recorded there.
bool BuildCover(const std::vector<Interval>& region,
                const std::vector<std::vector<Interval>>& leaves, CoverTree* tree,
                std::vector<Interval>* hole);

/// The file's JSON, if it parses and names `proposition` ("4.6", "closed-loop"); else false, with
/// "the file is not JSON: ..." or "proposition: not a <what>" appended to `failures`.
bool ReadRoot(const std::string& json_text, const std::string& proposition, const std::string& what,
              nlohmann::json* root, std::vector<std::string>* failures);

/// root.inputs[key] as a point (its lo), with a finding in `failures` when it is missing or not a
/// point.
double InputPoint(Reader* read, const nlohmann::json& root, const std::string& key,
                  std::vector<std::string>* failures);

/// The gains of (4.11) and (4.22) as a file states them (inputs "K.k11", ..., "Kd.k_r").
struct GainPoints {
  double k11{0.0}, k12{0.0}, k22{0.0}, n{0.0}, delta{0.0}, k_u{0.0}, k_r{0.0};
};
template <typename Point>
void ReadGainPoints(const Point& point, GainPoints* g) {
  g->k11 = point("K.k11");
  g->k12 = point("K.k12");
  g->k22 = point("K.k22");
  g->n = point("n");
  g->delta = point("delta");
  g->k_u = point("Kd.k_u");
  g->k_r = point("Kd.k_r");
}

/// The MEDUSA model's coefficients of (3.13) as a file states them (inputs "model.m", ...).
struct MedusaPoints {
  double m{0.0}, Iz{0.0}, X_udot{0.0}, Y_vdot{0.0}, N_rdot{0.0}, X_u{0.0}, Y_v{0.0}, N_r{0.0},
      X_uu{0.0}, Y_vv{0.0}, N_rr{0.0};
};
/// Reads them with `point` (key -> double), and appends to `failures` what (3.13) needs of them
/// and they lack: positive masses m_u = m - X_udot, m_v = m - Y_vdot, m_r = Iz - N_rdot.
template <typename Point>
void ReadMedusaPoints(const Point& point, MedusaPoints* p, std::vector<std::string>* failures) {
  p->m = point("model.m");
  p->Iz = point("model.Iz");
  p->X_udot = point("model.X_udot");
  p->Y_vdot = point("model.Y_vdot");
  p->N_rdot = point("model.N_rdot");
  p->X_u = point("model.X_u");
  p->Y_v = point("model.Y_v");
  p->N_r = point("model.N_r");
  p->X_uu = point("model.X_uu");
  p->Y_vv = point("model.Y_vv");
  p->N_rr = point("model.N_rr");
  if (!(p->m - p->X_udot > 0.0 && p->m - p->Y_vdot > 0.0 && p->Iz - p->N_rdot > 0.0))
    failures->push_back("inputs.model: a mass m_u, m_v or m_r is not positive");
}

/// "r in [lo, hi], phi in [lo, hi], ..." with 17 digits.
std::string Describe(const std::vector<std::string>& dims, const std::vector<Interval>& box);

}  // namespace shoal::checker::detail
