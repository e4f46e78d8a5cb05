// One of the two translation units that include CGAL (with exact.cc): the kd-tree.
#include "checks/geometry/neighbours.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Fuzzy_sphere.h>
#include <CGAL/Kd_tree.h>
#include <CGAL/Search_traits_2.h>
#include <CGAL/Search_traits_adapter.h>
#include <CGAL/property_map.h>

#include <algorithm>
#include <boost/iterator/counting_iterator.hpp>

namespace shoal::geometry {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_2;
using BaseTraits = CGAL::Search_traits_2<Kernel>;
// The tree stores vehicle indices; the property map gives their points.
using PointMap = CGAL::Pointer_property_map<Point>::type;
using Traits = CGAL::Search_traits_adapter<std::size_t, PointMap, BaseTraits>;
using Tree = CGAL::Kd_tree<Traits>;
using Sphere = CGAL::Fuzzy_sphere<Traits>;

}  // namespace

void FindNeighbourPairs(std::span<const Vector2<double>> centres, std::span<const double> radii,
                        double gap, std::vector<std::pair<int, int>>* pairs) {
  pairs->clear();
  const std::size_t n = centres.size();
  if (n < 2) return;
  std::vector<Point> points;
  points.reserve(n);
  for (const Vector2<double>& c : centres) points.emplace_back(c(0), c(1));
  const double max_radius = *std::max_element(radii.begin(), radii.end());
  PointMap map = CGAL::make_property_map(points);
  Tree tree(boost::counting_iterator<std::size_t>(0), boost::counting_iterator<std::size_t>(n),
            Tree::Splitter(), Traits(map));
  tree.build();
  std::vector<std::size_t> found;
  for (std::size_t i = 0; i < n; ++i) {
    found.clear();
    const double reach = radii[i] + max_radius + gap + kNeighbourSlack;
    tree.search(std::back_inserter(found), Sphere(points[i], reach, 0.0, Traits(map)));
    for (std::size_t j : found) {
      if (j <= i) continue;
      const double limit = radii[i] + radii[j] + gap + kNeighbourSlack;
      if ((centres[i] - centres[j]).squaredNorm() <= limit * limit) {
        pairs->emplace_back(static_cast<int>(i), static_cast<int>(j));
      }
    }
  }
  std::sort(pairs->begin(), pairs->end());
}

}  // namespace shoal::geometry
