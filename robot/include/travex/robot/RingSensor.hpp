#pragma once
// The `ring` omnidirectional sensor of world-format.md (the paper's large-scenario sensor, whose
// simulator sampled the colour map within range).

#include <vector>

#include "travex/robot/Sensor.hpp"

namespace travex::robot {

/// One return per world cell whose centre (at its elevation) lies within `range` (Euclidean) of
/// the sensor origin and is visible from it: no surface of another cell between the origin and
/// the cell centre, tested by an Embree occlusion ray that stops 1 mm before it enters the cell's
/// own column (so a raised cell's side face does not hide its top). The return is the cell
/// centre at its elevation, with the cell's colour and `depth_noise` (d = the distance) along the
/// ray if given. Points are ordered by cell linear index. Cost: O(cells in range · log triangles).
class RingSensor : public Sensor {
 public:
  /// @throws InvalidInput when the world's sensor is not a ring.
  RingSensor(std::shared_ptr<const World> world, std::shared_ptr<const TerrainScene> scene,
             std::uint64_t seed);

  [[nodiscard]] perception::ColoredCloud sense(const Pose2& robot_pose, Seconds stamp) override;
  /// Cells within range of a robot in the middle of an unbounded world (an upper bound).
  [[nodiscard]] std::size_t raysPerFrame() const override;
  /// Rays cast by the last sense() call.
  [[nodiscard]] std::size_t lastRayCount() const { return cells_.size(); }

 private:
  std::vector<int> cells_;
  std::vector<Eigen::Vector3f> dirs_;
  std::vector<float> dist_;  // occlusion ray lengths (to the target cell's column)
  std::vector<std::uint8_t> blocked_;
};

}  // namespace travex::robot
