#pragma once
// The robot's circular footprint on the grid (paper Section 3, Figure 2; Eq. 12) and where the
// robot's centre may stand (method-notes.md §9, world-format.md "valid robot position").
//
// Footprint disc δ(r, ν): the cells ν' whose centre lies within r of ν's centre, i.e. the integer
// offsets (dx, dy) with (dx² + dy²)·d_ν² ≤ r² (a 1e-9 relative slack absorbs rounding, so a radius
// of exactly k·d_ν includes the offsets at distance k). r = 0 gives the single centre cell.

#include <vector>

#include "travex/core/Grid.hpp"
#include "travex/core/Types.hpp"

namespace travex::planning {

/// Integer cell offsets of the footprint disc of radius `radius_m` on cells of size `resolution`.
/// @param radius_m   [m] disc radius, ≥ 0
/// @param resolution [m] cell size d_ν, > 0
/// @return offsets (dx, dy) with (dx² + dy²)·d² ≤ r², sorted by dy then dx; always contains (0, 0).
/// @throws InvalidConfig when radius_m < 0 or is not finite, or resolution ≤ 0.
[[nodiscard]] std::vector<CellIndex> discOffsets(double radius_m, double resolution);

/// Valid robot positions (method-notes §9): 1 where the footprint disc of radius r_robot around the
/// cell lies entirely inside the grid and covers no obstacle and no unknown cell, else 0.
///
/// A passability cell is passable when its value is ≥ 0.5 (π = 1); 0 (π = 0) is an obstacle and
/// NaN is unknown. The cells under the footprint disc at each of `known_footprint_centers` count as
/// known and passable: the robot stands on them even when its camera has not seen them. Centres
/// outside the grid are ignored (their in-grid disc cells still count as known).
///
/// Complexity: one binary dilation with a disc kernel (OpenCV), O(cells · disc) worst case; about
/// a millisecond on 200 × 250 cells with a 5-cell radius.
/// @param passability    π per cell, size (g.width, g.height)
/// @param g              geometry of the grid
/// @param robot_radius_m [m] r_robot ≥ 0
/// @param known_footprint_centers cells where the robot stands / has stood
/// @return Layer of 0/1, size (g.width, g.height).
/// @throws InvalidInput when the layer size does not match g; InvalidConfig for a bad radius.
[[nodiscard]] Layer validRobotPositions(const Layer& passability, const GridGeometry& g,
                                        double robot_radius_m,
                                        const std::vector<CellIndex>& known_footprint_centers = {});

/// Footprint maximum (Eq. 12): out(ν) = max over ν' ∈ δ(r, ν) ∩ grid of cost(ν'), a grayscale
/// dilation with a disc kernel.
///
/// NaN cells are ignored (they are not known to be costly); a disc with no known cell gives NaN.
/// Cells outside the grid are ignored as well, so border cells take the max over their in-grid
/// disc part (whether the robot may stand there is validRobotPositions' business).
/// @param cost     per-cell values, size (g.width, g.height)
/// @param g        geometry of the grid
/// @param radius_m [m] disc radius ≥ 0
/// @return Layer of the same size.
/// @throws InvalidInput when the layer size does not match g; InvalidConfig for a bad radius.
[[nodiscard]] Layer footprintMax(const Layer& cost, const GridGeometry& g, double radius_m);

}  // namespace travex::planning
