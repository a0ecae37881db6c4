#pragma once
// What a robot that pushed against an obstacle its map does not show marks in that map
// (docs/decisions/explorer.md, "blocked footprint").

#include <vector>

#include "travex/core/Grid.hpp"
#include "travex/robot/RobotInterface.hpp"

namespace travex::robot {

/// The cells of `map` to mark as obstacles after `robot` was blocked: the cells holding its
/// contacts (RobotInterface::contacts), or, when it reports none, the cell just beyond its
/// footprint straight ahead (robot_radius + d_ν/2 along the heading). Cells outside `map` are
/// left out; each cell appears once.
[[nodiscard]] std::vector<CellIndex> bumpedCells(const RobotInterface& robot,
                                                 const GridGeometry& map, double robot_radius);

}  // namespace travex::robot
