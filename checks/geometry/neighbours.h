#pragma once
/// @file
/// Candidate pairs for the pairwise checks, from a CGAL kd-tree (neighbours.cc), so that a
/// step costs O(N log N + pairs) instead of O(N^2).

#include <span>
#include <utility>
#include <vector>

#include "core/math/scalar.h"

namespace shoal::geometry {

/// Added to every search radius (m): far above the rounding error of the double arithmetic of
/// the filter (|c| below 1e6 m), so that no pair the caller must see is left out.
inline constexpr double kNeighbourSlack = 1e-6;

/// Appends to `pairs` (cleared first) every pair (i, j), i < j, of discs with centres c and
/// radii s for which |c_i - c_j| <= s_i + s_j + gap (+ kNeighbourSlack): the pairs whose discs
/// may come within `gap` of each other. Discs further apart are never reported. Uses a kd-tree
/// of the centres and one fuzzy-sphere range query per disc.
/// @pre centres.size() == radii.size(); radii and gap finite and >= 0.
void FindNeighbourPairs(std::span<const Vector2<double>> centres, std::span<const double> radii,
                        double gap, std::vector<std::pair<int, int>>* pairs);

}  // namespace shoal::geometry
