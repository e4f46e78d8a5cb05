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

/// "r in [lo, hi], phi in [lo, hi], ..." with 17 digits.
std::string Describe(const std::vector<std::string>& dims, const std::vector<Interval>& box);

}  // namespace shoal::checker::detail
