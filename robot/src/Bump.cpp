#include "travex/robot/Bump.hpp"

#include <algorithm>
#include <cmath>

namespace travex::robot {

std::vector<CellIndex> bumpedCells(const RobotInterface& robot, const GridGeometry& map,
                                   double robot_radius) {
  std::vector<CellIndex> out;
  auto add = [&](const Position2& p) {
    const auto c = map.cellAt(p);
    if (!c) return;
    if (std::none_of(out.begin(), out.end(), [&](const CellIndex& o) { return (o == *c).all(); }))
      out.push_back(*c);
  };
  for (const auto& p : robot.contacts()) add(p);
  if (out.empty()) {
    // A contact the robot cannot locate (none reported): assume it is straight ahead.
    const Pose2 q = robot.pose();
    const double ahead = robot_radius + 0.5 * map.resolution;
    add(q.position + ahead * Position2(std::cos(q.yaw), std::sin(q.yaw)));
  }
  return out;
}

}  // namespace travex::robot
