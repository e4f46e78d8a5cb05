#include "proofs/checker/cover.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

namespace shoal::checker::detail {

bool ReadRoot(const std::string& json_text, const std::string& proposition, const std::string& what,
              nlohmann::json* root, std::vector<std::string>* failures) {
  try {
    *root = nlohmann::json::parse(json_text);
  } catch (const nlohmann::json::exception& e) {
    failures->push_back(std::string("the file is not JSON: ") + e.what());
    return false;
  }
  if (!root->is_object() || root->value("proposition", "") != proposition) {
    failures->push_back("proposition: not a " + what);
    return false;
  }
  return true;
}

double InputPoint(Reader* read, const nlohmann::json& root, const std::string& key,
                  std::vector<std::string>* failures) {
  const std::size_t before = failures->size();
  const Interval b = read->Bounds(root, "inputs", key);
  if (failures->size() == before && b.lo != b.hi) read->Fail("inputs." + key, "must be a point");
  return b.lo;
}

double Reader::Number(const nlohmann::json& j, const std::string& field) {
  if (!j.is_string()) return Fail(field, "is not a hex-float string");
  const std::string text = j.get<std::string>();
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(v)) {
    return Fail(field, "\"" + text + "\" is not a finite number");
  }
  return v;
}

Interval Reader::Bounds(const nlohmann::json& root, const std::string& group,
                        const std::string& key) {
  const std::string field = group + "." + key;
  if (!root.contains(group) || !root[group].is_object() || !root[group].contains(key) ||
      !root[group][key].is_object()) {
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

std::vector<Interval> Reader::Intervals(const nlohmann::json& j, const std::string& field) {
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

double Reader::Fail(const std::string& field, const std::string& what) {
  failures_->push_back(field + ": " + what);
  return NAN;
}

bool ReadProp42File(const std::string& json_text, Prop42File* f,
                    std::vector<std::string>* failures) {
  std::vector<std::string>& fail = *failures;
  const std::size_t before = fail.size();
  Reader read(failures);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(json_text);
  } catch (const nlohmann::json::exception& e) {
    fail.push_back(std::string("(file): not valid JSON: ") + e.what());
    return false;
  }
  if (!j.is_object() || j.value("proposition", "") != "4.2") {
    fail.push_back("proposition: not a Prop. 4.2 certificate");
    return false;
  }
  if (!j.contains("cover") || !j["cover"].is_object()) {
    fail.push_back("cover: missing (only a passed search writes one)");
    return false;
  }
  f->k11 = read.Bounds(j, "inputs", "K.k11"), f->k12 = read.Bounds(j, "inputs", "K.k12");
  f->k22 = read.Bounds(j, "inputs", "K.k22"), f->n = read.Bounds(j, "inputs", "n");
  f->theta = read.Bounds(j, "inputs", "theta"), f->delta = read.Bounds(j, "inputs", "delta");
  f->u_tilde = read.Bounds(j, "inputs", "bound.u_tilde"),
  f->v = read.Bounds(j, "inputs", "bound.v");
  f->d_tilde = read.Bounds(j, "inputs", "bound.d_tilde"),
  f->w = read.Bounds(j, "inputs", "bound.w");
  f->outer = read.Bounds(j, "inputs", "search.outer_radius");
  f->ub_e_prime = read.Bounds(j, "conclusions", "ultimate_bound_e_prime");
  f->ub_e = read.Bounds(j, "conclusions", "ultimate_bound_e");
  f->rho = read.Bounds(j, "conclusions", "decrease_radius");
  if (fail.size() != before) return false;
  if (j.value("verdict", "") != "passed")
    fail.push_back("verdict: the file does not claim a passed certificate");
  if (!(f->outer.lo == f->outer.hi))
    fail.push_back("inputs.search.outer_radius: not a single radius");
  if (f->w.lo < 0.0 && !(f->u_tilde.lo >= 0.0 && f->v.lo >= 0.0 && f->d_tilde.lo >= 0.0)) {
    fail.push_back("inputs.bound.*: a component bound is negative");
  }
  if (f->w.lo < 0.0 && f->w.hi != -1.0)
    fail.push_back("inputs.bound.w: negative but not -1 (not given)");
  if (!(f->theta.lo > 0.0 && f->theta.hi < 1.0)) fail.push_back("inputs.theta: not inside (0, 1)");
  if (!(f->n.lo > 0.0)) fail.push_back("inputs.n: not > 0");
  if (!(f->delta.hi < 0.0)) fail.push_back("inputs.delta: not < 0");
  if (fail.size() != before) return false;

  f->standing = j.contains("standing") && j["standing"].is_string()
                    ? j["standing"].get<std::string>()
                    : "unstated";
  if (j.contains("rests_on") && j["rests_on"].is_array() && !j["rests_on"].empty()) {
    std::string list;
    for (const auto& r : j["rests_on"])
      list += (list.empty() ? "" : ", ") + (r.is_string() ? r.get<std::string>() : "?");
    f->standing += ": rests on " + list;
  }
  const nlohmann::json& cover = j["cover"];
  if (cover.value("obligation", "") != "lyapunov_decrease_bnb")
    fail.push_back("cover.obligation: not lyapunov_decrease_bnb");
  f->dims.clear();
  if (cover.contains("dims") && cover["dims"].is_array()) {
    for (const auto& d : cover["dims"])
      f->dims.push_back(d.is_string() ? d.get<std::string>() : "?");
  }
  f->point_gains = f->dims == std::vector<std::string>{"r", "phi"};
  if (!f->point_gains &&
      f->dims != std::vector<std::string>{"r", "phi", "k11", "k12", "k22", "n"}) {
    fail.push_back("cover.dims: expected [r, phi] or [r, phi, k11, k12, k22, n]");
    return false;
  }
  const std::array<Interval, 4> gains = {f->k11, f->k12, f->k22, f->n};
  if (f->point_gains && !(gains[0].lo == gains[0].hi && gains[1].lo == gains[1].hi &&
                          gains[2].lo == gains[2].hi && gains[3].lo == gains[3].hi)) {
    fail.push_back("cover.dims: [r, phi] but the gains are a box");
    return false;
  }
  const std::size_t nd = f->dims.size();
  f->region.clear();
  if (cover.contains("region") && cover["region"].is_array() && cover["region"].size() == nd) {
    for (std::size_t k = 0; k < nd; ++k) {
      const std::vector<Interval> r =
          read.Intervals(cover["region"][k], "cover.region[" + std::to_string(k) + "]");
      if (r.size() == 1) f->region.push_back(r[0]);
    }
  }
  if (f->region.size() != nd) {
    fail.push_back("cover.region: one \"lo hi\" per dim expected");
    return false;
  }
  // The region is what the claim needs: the annulus from an inner radius > 0 out to the search's
  // outer radius, every heading (the caller's check), the whole gain box.
  if (!(f->region[0].lo > 0.0)) fail.push_back("cover.region: the inner radius must be > 0");
  if (f->region[0].hi != f->outer.hi)
    fail.push_back("cover.region: the outer radius is not inputs.search.outer_radius");
  if (!(f->region[1].lo <= 0.0)) fail.push_back("cover.region: phi does not start at or below 0");
  if (!f->point_gains) {
    for (std::size_t k = 0; k < 4; ++k) {
      if (!(f->region[2 + k].lo <= gains[k].lo && gains[k].hi <= f->region[2 + k].hi)) {
        fail.push_back("cover.region: does not contain the input box of " + f->dims[2 + k]);
      }
    }
  }
  f->leaves.clear();
  f->stored.clear();
  f->index.clear();
  if (!cover.contains("leaves") || !cover["leaves"].is_array() || cover["leaves"].empty()) {
    fail.push_back("cover.leaves: missing or empty");
    return false;
  }
  for (std::size_t i = 0; i < cover["leaves"].size(); ++i) {
    const std::string field = "cover.leaves[" + std::to_string(i) + "]";
    std::vector<Interval> all = read.Intervals(cover["leaves"][i], field);
    if (all.size() != nd + 1) {
      fail.push_back(field + ": expected " + std::to_string(nd + 1) + " intervals");
      continue;
    }
    f->stored.push_back(all.back());
    all.pop_back();
    f->leaves.push_back(std::move(all));
    f->index.push_back(i);
  }
  return true;
}

namespace {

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

// Fills node `at` (its box set) from the leaves in `candidates`.
bool Split(int at, const std::vector<std::vector<Interval>>& leaves,
           const std::vector<int>& candidates, CoverTree* tree, std::vector<Interval>* hole) {
  const std::vector<Interval> region = tree->nodes[static_cast<std::size_t>(at)].box;
  std::vector<int> near;
  for (const int i : candidates) {
    const auto& leaf = leaves[static_cast<std::size_t>(i)];
    if (Contains(leaf, region)) {
      tree->nodes[static_cast<std::size_t>(at)].leaf = i;
      return true;
    }
    if (Overlaps(leaf, region)) near.push_back(i);
  }
  if (near.empty()) {
    *hole = region;
    return false;
  }
  // In each dimension, the leaf edge strictly inside the region nearest to its middle. Of these,
  // the nearest to the middle (relative to the width) that no leaf straddles, so that a cover
  // made by bisection is split as it was made; if every one is straddled, the nearest.
  std::vector<std::pair<double, std::size_t>> order;  // (score, dim)
  std::vector<double> edge_of(region.size(), NAN);
  for (std::size_t k = 0; k < region.size(); ++k) {
    const double mid = 0.5 * region[k].lo + 0.5 * region[k].hi;
    const double width = region[k].hi - region[k].lo;
    double best = INFINITY;
    for (const int i : near) {
      const auto& leaf = leaves[static_cast<std::size_t>(i)];
      for (const double edge : {leaf[k].lo, leaf[k].hi}) {
        if (edge > region[k].lo && edge < region[k].hi) {
          const double score = std::abs(edge - mid) / width;
          if (score < best) best = score, edge_of[k] = edge;
        }
      }
    }
    if (!std::isnan(edge_of[k])) order.emplace_back(best, k);
  }
  std::sort(order.begin(), order.end());
  std::size_t dim = order.empty() ? 0 : order.front().second;
  double cut = order.empty() ? NAN : edge_of[dim];
  for (const auto& [score, k] : order) {
    bool straddled = false;
    for (const int i : near) {
      const auto& leaf = leaves[static_cast<std::size_t>(i)];
      if (leaf[k].lo < edge_of[k] && edge_of[k] < leaf[k].hi) {
        straddled = true;
        break;
      }
    }
    if (!straddled) {
      dim = k;
      cut = edge_of[k];
      break;
    }
  }
  if (std::isnan(cut)) {
    // Every near leaf spans the region in each dimension it overlaps, yet none contains it:
    // impossible for closed boxes that overlap; treat as a hole to be safe.
    *hole = region;
    return false;
  }
  CoverTree::Node below, above;
  below.box = region;
  above.box = region;
  below.box[dim].hi = cut;
  above.box[dim].lo = cut;
  const int b = static_cast<int>(tree->nodes.size());
  tree->nodes.push_back(std::move(below));
  tree->nodes.push_back(std::move(above));
  CoverTree::Node& node = tree->nodes[static_cast<std::size_t>(at)];
  node.dim = static_cast<int>(dim);
  node.cut = cut;
  node.below = b;
  node.above = b + 1;
  return Split(b, leaves, near, tree, hole) && Split(b + 1, leaves, near, tree, hole);
}

}  // namespace

bool BuildCover(const std::vector<Interval>& region,
                const std::vector<std::vector<Interval>>& leaves, CoverTree* tree,
                std::vector<Interval>* hole) {
  CoverTree local;
  CoverTree& t = tree != nullptr ? *tree : local;
  t.nodes.clear();
  t.nodes.push_back(CoverTree::Node{region});
  std::vector<int> all(leaves.size());
  for (std::size_t i = 0; i < leaves.size(); ++i) all[i] = static_cast<int>(i);
  return Split(0, leaves, all, &t, hole);
}

std::string Describe(const std::vector<std::string>& dims, const std::vector<Interval>& box) {
  std::ostringstream os;
  os.precision(17);
  for (std::size_t k = 0; k < box.size(); ++k)
    os << (k ? ", " : "") << dims[k] << " in [" << box[k].lo << ", " << box[k].hi << "]";
  return os.str();
}

}  // namespace shoal::checker::detail
