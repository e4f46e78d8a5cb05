// The shared branch and bound (proofs/branch_and_bound.h) on functions whose answer is known:
// it passes where g < 0, finds a certified counterexample where g >= 0 somewhere, leaves boxes
// undecided when the budget runs out, drops inadmissible boxes, and covers the region with the
// leaves it reports in either order of the halves.
#include <algorithm>
#include <array>
#include <cmath>
#include <utility>
#include <vector>

#include <catch2/catch.hpp>

#include "proofs/branch_and_bound.h"
#include "proofs/interval/interval.h"

namespace shoal::proofs {
namespace {

using Box2 = IntervalBox<2>;

// g = x^2 + y^2 - c, enclosed naively.
auto Disk(double c) {
  return [c](const Box2& b) { return sqr(b[0]) + sqr(b[1]) - Interval(c); };
}
// g = x (1 - x) + y (1 - y) - c: its maximum on [0, 1]^2 is 0.5 - c, and the naive enclosure
// takes x and 1 - x as independent, so a search must split to decide it.
auto Bowl(double c) {
  return [c](const Box2& b) {
    return b[0] * (Interval(1.0) - b[0]) + b[1] * (Interval(1.0) - b[1]) - Interval(c);
  };
}
const auto kEverywhere = [](const Box2&) { return Admissibility::kInside; };
const Box2 kUnitSquare{Interval(0.0, 1.0), Interval(0.0, 1.0)};
const std::array<double, 2> kUnitRange{1.0, 1.0};

double Area(const std::vector<std::pair<Box2, Interval>>& leaves) {
  double area = 0.0;
  for (const auto& [box, g] : leaves) area += box[0].width() * box[1].width();
  return area;
}

TEST_CASE("SearchNegative passes where g < 0 and its leaves cover the region", "[proofs][bnb]") {
  // g <= -0.1 on the square; the naive enclosure on the root is [-0.6, 1.4].
  std::vector<std::pair<Box2, Interval>> leaves;
  const SearchOutcome<2> r = SearchNegative<2>(
      {kUnitSquare}, kUnitRange, 100000, Bowl(0.6), kEverywhere,
      [](const Box2&, std::size_t widest) { return widest; }, &leaves);
  REQUIRE_FALSE(r.counterexample);
  REQUIRE(r.undecided == 0);
  REQUIRE(r.evaluated > 1);
  REQUIRE(r.worst < 0.0);
  REQUIRE(r.worst >= -0.1 - 1e-12);  // the largest upper bound is at least the true maximum
  REQUIRE(Area(leaves) == Approx(1.0).epsilon(1e-12));
  for (const auto& [box, value] : leaves) REQUIRE(value.hi() < 0.0);
}

TEST_CASE("SearchNegative finds a certified counterexample where g >= 0 at some point",
          "[proofs][bnb]") {
  // g = x^2 + y^2 - 1 on [0, 2]^2: positive near (2, 2).
  const SearchOutcome<2> r = SearchNegative<2>({{Interval(0.0, 2.0), Interval(0.0, 2.0)}},
                                               kUnitRange, 100000, Disk(1.0), kEverywhere);
  REQUIRE(r.counterexample);
  REQUIRE(r.worst >= 0.0);
  // The witness is a point or box where g is certainly >= 0.
  REQUIRE(Disk(1.0)(r.witness).lo() >= 0.0);
}

TEST_CASE("SearchNegative without the centre test reports only whole boxes", "[proofs][bnb]") {
  // g = x - 0.5 is >= 0 on the whole upper half of the square, which is searched first.
  const auto g = [](const Box2& b) { return b[0] - Interval(0.5); };
  const SearchOutcome<2> r =
      SearchNegative<2>({kUnitSquare}, kUnitRange, 100, g, kEverywhere,
                        [](const Box2&, std::size_t widest) { return widest; }, nullptr,
                        {.centre_witness = false, .lower_half_first = false});
  REQUIRE(r.counterexample);
  REQUIRE(r.witness[0].width() > 0.0);  // a box, not the centre point
  REQUIRE(g(r.witness).lo() >= 0.0);
  REQUIRE(r.evaluated == 2);  // the root, then its upper half
}

TEST_CASE("SearchNegative's strict box rule splits a box whose enclosure only touches 0",
          "[proofs][bnb]") {
  // g = x - 0.5 on [0.5, 1] x [0, 0.25]: the root's enclosure is [0, 0.5]; x is the widest.
  const auto g = [](const Box2& b) { return b[0] - Interval(0.5); };
  const Box2 root{Interval(0.5, 1.0), Interval(0.0, 0.25)};
  const auto widest = [](const Box2&, std::size_t w) { return w; };
  const SearchOutcome<2> loose =
      SearchNegative<2>({root}, kUnitRange, 100, g, kEverywhere, widest, nullptr,
                        {.centre_witness = false, .lower_half_first = false});
  REQUIRE(loose.counterexample);
  REQUIRE(loose.evaluated == 1);  // g >= 0 on the root itself
  const SearchOutcome<2> strict = SearchNegative<2>(
      {root}, kUnitRange, 100, g, kEverywhere, widest, nullptr,
      {.centre_witness = false, .lower_half_first = false, .strict_box_witness = true});
  REQUIRE(strict.counterexample);
  REQUIRE(strict.evaluated == 2);  // the root is split; its upper half has g >= 0.25 > 0
  REQUIRE(g(strict.witness).lo() > 0.0);
}

TEST_CASE("SearchNegative stops at its budget with boxes undecided", "[proofs][bnb]") {
  // The maximum is -1e-9: deciding it takes boxes far smaller than 5 evaluations reach.
  const SearchOutcome<2> r =
      SearchNegative<2>({kUnitSquare}, kUnitRange, 5, Bowl(0.5 + 1e-9), kEverywhere);
  REQUIRE_FALSE(r.counterexample);
  REQUIRE(r.evaluated == 5);
  REQUIRE(r.undecided > 0);
}

TEST_CASE("SearchNegative drops inadmissible boxes and finds no counterexample there",
          "[proofs][bnb]") {
  // g = x^2 + y^2 - 1 >= 0 outside the unit disk, but only the disk of radius 0.9 is admissible.
  const auto in_disk = [](const Box2& b) {
    const Interval r2 = sqr(b[0]) + sqr(b[1]);
    if (r2.lo() > 0.81) return Admissibility::kOutside;
    return r2.hi() <= 0.81 ? Admissibility::kInside : Admissibility::kPartly;
  };
  const SearchOutcome<2> r = SearchNegative<2>({{Interval(-1.5, 1.5), Interval(-1.5, 1.5)}},
                                               kUnitRange, 1000000, Disk(1.0), in_disk);
  REQUIRE_FALSE(r.counterexample);
  REQUIRE(r.undecided == 0);
  // Without the restriction the same search fails.
  const SearchOutcome<2> open = SearchNegative<2>({{Interval(-1.5, 1.5), Interval(-1.5, 1.5)}},
                                                  kUnitRange, 1000000, Disk(1.0), kEverywhere);
  REQUIRE(open.counterexample);
}

TEST_CASE("SearchNegative's order of halves changes the order of the leaves, not their set",
          "[proofs][bnb]") {
  std::vector<std::pair<Box2, Interval>> lower, upper;
  const auto widest = [](const Box2&, std::size_t w) { return w; };
  const SearchOutcome<2> a =
      SearchNegative<2>({kUnitSquare}, kUnitRange, 100000, Bowl(0.6), kEverywhere, widest, &lower);
  const SearchOutcome<2> b =
      SearchNegative<2>({kUnitSquare}, kUnitRange, 100000, Bowl(0.6), kEverywhere, widest, &upper,
                        {.centre_witness = true, .lower_half_first = false});
  REQUIRE(a.evaluated == b.evaluated);
  REQUIRE(a.worst == b.worst);
  REQUIRE(lower.size() == upper.size());
  REQUIRE(lower.size() > 1);
  REQUIRE(lower.front().first[0].lo() == 0.0);  // the lower half first
  REQUIRE(upper.front().first[0].hi() == 1.0);  // the upper half first
  const auto key = [](const std::pair<Box2, Interval>& leaf) {
    return std::pair{leaf.first[0].lo(), leaf.first[1].lo()};
  };
  std::vector<std::pair<double, double>> ka, kb;
  for (const auto& leaf : lower) ka.push_back(key(leaf));
  for (const auto& leaf : upper) kb.push_back(key(leaf));
  std::sort(ka.begin(), ka.end());
  std::sort(kb.begin(), kb.end());
  REQUIRE(ka == kb);
}

}  // namespace
}  // namespace shoal::proofs
