#pragma once
/// @file
/// The interval branch and bound shared by the certificates that prove "g < 0 on a region"
/// (Prop. 4.6's shell, the closed loop's shells): a depth-first search over boxes that keeps a
/// box when g's enclosure on it is certainly negative, stops at a certified counterexample, and
/// otherwise bisects the box along its widest dimension (relative to that dimension's range).
///
/// The search is sound when `enclose` is: for every box it returns an Interval that contains
/// g(x) for every admissible x of the box. A counterexample is a box that is wholly admissible
/// with g certainly >= 0 on it, or (unless turned off) the centre point of a box (a point box,
/// enclosed again) with g certainly >= 0 there. Deterministic: the order of the search is fixed by
/// the roots. Include after proofs/interval/interval.h.

#include <array>
#include <cmath>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "proofs/interval/interval.h"

namespace shoal::proofs {

template <int D>
using IntervalBox = std::array<Interval, static_cast<std::size_t>(D)>;

/// Where a box lies with respect to the admissible set (a disk of inputs, say).
enum class Admissibility { kOutside, kPartly, kInside };

/// Choices of the search that change its order or its counterexamples, not its soundness.
struct SearchRules {
  /// Whether an undecided box's centre is enclosed again in search of a counterexample (a
  /// certified point); without it only a whole box with g >= 0 is one.
  bool centre_witness{true};
  /// Which half of a split box is searched first (the certificates keep the order they always
  /// had, so that a stored cover or counterexample rechecks byte for byte).
  bool lower_half_first{true};
  /// Whether a whole box is a counterexample only when g > 0 on it (strict), not g >= 0: a box
  /// whose enclosure's lower end is exactly 0 is then split. Prop. 4.2's rule.
  bool strict_box_witness{false};
};

template <int D>
struct SearchOutcome {
  bool counterexample{false};
  std::size_t undecided{0};  ///< boxes left when the budget ran out
  long evaluated{0};         ///< boxes whose enclosure was computed
  /// Without a counterexample: the largest upper bound of g over the decided boxes (< 0 when it
  /// passed); with one: the certain lower bound of g at the witness (>= 0).
  double worst{-INFINITY};
  IntervalBox<D> witness{};  ///< the counterexample's box (a point for a centre witness)
};

/// Proves g < 0 on the union of `roots` (each box minus its inadmissible part). The last root is
/// searched first.
/// @param range the width against which each dimension's split is judged; INFINITY never splits.
/// @param enclose (const IntervalBox<D>&) -> Interval, an enclosure of g on the box.
/// @param admissible (const IntervalBox<D>&) -> Admissibility; kOutside boxes are dropped.
/// @param max_boxes the budget of enclosures (the centre test of an undecided box is not counted).
/// @param split (const IntervalBox<D>&, std::size_t widest) -> std::size_t, the dimension to bisect
/// an undecided box along; `widest` is the default rule's choice (widest relative to its range).
/// @param leaves when not null, every decided box is appended with its enclosure.
/// @param trace when not null, the search's split tree (SplitTree, proofs/certificate.h) is
/// appended: for every box taken from the stack, in order, '0' + d when it was bisected along
/// dimension d, 'L' when it was decided (g < 0) and 'O' when it was dropped as inadmissible. With
/// one root and a pass, it describes the whole search: the lower half of a split is taken first
/// (rules.lower_half_first), and the tree from the root needs nothing else.
template <int D, typename Enclose, typename Admissible, typename Split>
SearchOutcome<D> SearchNegative(std::vector<IntervalBox<D>> roots,
                                const std::array<double, static_cast<std::size_t>(D)>& range,
                                long max_boxes, const Enclose& enclose,
                                const Admissible& admissible, const Split& split_rule,
                                std::vector<std::pair<IntervalBox<D>, Interval>>* leaves = nullptr,
                                const SearchRules& rules = {}, std::string* trace = nullptr) {
  SearchOutcome<D> out;
  // Depth first: the roots are taken from the back.
  std::vector<IntervalBox<D>> stack = std::move(roots);
  while (!stack.empty() && out.evaluated < max_boxes) {
    IntervalBox<D> box = stack.back();
    stack.pop_back();
    const Admissibility where = admissible(box);
    if (where == Admissibility::kOutside) {
      if (trace != nullptr) trace->push_back('O');
      continue;
    }
    ++out.evaluated;
    const Interval g = enclose(box);
    if (g.hi() < 0.0) {
      out.worst = std::fmax(out.worst, g.hi());
      if (leaves != nullptr) leaves->emplace_back(box, g);
      if (trace != nullptr) trace->push_back('L');
      continue;
    }
    IntervalBox<D> centre = box;
    for (Interval& x : centre) x = Interval(x.mid());
    const bool box_positive = (rules.strict_box_witness ? g.lo() > 0.0 : g.lo() >= 0.0) &&
                              where == Admissibility::kInside;
    const Interval g_centre =
        rules.centre_witness && !box_positive && admissible(centre) == Admissibility::kInside
            ? enclose(centre)
            : Interval(-1.0);
    if (box_positive || g_centre.lo() >= 0.0) {
      out.counterexample = true;
      out.witness = box_positive ? box : centre;
      out.worst = box_positive ? g.lo() : g_centre.lo();
      stack.clear();
      break;
    }
    std::size_t split = 0;
    double widest = -1.0;
    for (std::size_t d = 0; d < static_cast<std::size_t>(D); ++d) {
      const double w = box[d].width() / range[d];
      if (w > widest) {
        widest = w;
        split = d;
      }
    }
    split = split_rule(box, split);
    if (trace != nullptr) trace->push_back(static_cast<char>('0' + split));
    IntervalBox<D> upper = box;
    const double mid = box[split].mid();
    box[split] = Interval(box[split].lo(), mid);
    upper[split] = Interval(mid, upper[split].hi());
    stack.push_back(rules.lower_half_first ? upper : box);
    stack.push_back(rules.lower_half_first ? box : upper);
  }
  out.undecided = stack.size();
  return out;
}

/// The default split rule: the dimension widest relative to its range.
template <int D, typename Enclose, typename Admissible>
SearchOutcome<D> SearchNegative(std::vector<IntervalBox<D>> roots,
                                const std::array<double, static_cast<std::size_t>(D)>& range,
                                long max_boxes, const Enclose& enclose,
                                const Admissible& admissible) {
  return SearchNegative<D>(std::move(roots), range, max_boxes, enclose, admissible,
                           [](const IntervalBox<D>&, std::size_t widest) { return widest; });
}

}  // namespace shoal::proofs
