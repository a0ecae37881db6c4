#pragma once
// The `pinhole` RGB-D camera of world-format.md (the paper's RealSense D435 stand-in).

#include <optional>
#include <vector>

#include "travex/robot/Sensor.hpp"

namespace travex::robot {

/// A pinhole camera of width × height rays looking along the robot's yaw, tilted down by
/// pitch_deg, mounted mount_height above the ground under the robot's centre. Each ray returns
/// its first surface hit within `range` (Euclidean distance) with the colour of the hit pixel
/// (a vertical face takes its higher pixel's colour). Depth noise σ_z(d) = a + b (d − c)², with d
/// the depth along the optical axis, is applied along the ray. Points are ordered by pixel, row
/// by row; the cloud is unorganised (misses are dropped).
/// Pixel (u, v) looks along ((u + ½ − W/2)/f_x, (v + ½ − H/2)/f_y, 1) in the optical frame
/// (x right, y down, z forward), f_x = (W/2)/tan(hfov/2), f_y = (H/2)/tan(vfov/2).
/// Rays are cast in pixel order, 16 neighbouring pixels of a row per packet. Cost:
/// O(W·H·log triangles) per frame.
class RgbdCamera : public Sensor {
 public:
  /// @param stride cast only pixels (k·stride + ⌊(stride−1)/2⌋) of every such row (1 = all):
  ///        the same camera with fewer rays, a simulation speed knob (sim_camera_stride)
  /// @throws InvalidInput when the world's sensor is not a pinhole; InvalidConfig for stride < 1.
  RgbdCamera(std::shared_ptr<const World> world, std::shared_ptr<const TerrainScene> scene,
             std::uint64_t seed, int stride = 1);

  [[nodiscard]] perception::ColoredCloud sense(const Pose2& robot_pose, Seconds stamp) override;
  [[nodiscard]] std::size_t raysPerFrame() const override { return dirs_robot_.size(); }
  [[nodiscard]] int stride() const { return stride_; }

  /// Unit direction of pixel (u, v) in the robot frame (x forward, y left, z up).
  [[nodiscard]] Eigen::Vector3f pixelDirection(int u, int v) const;
  /// Projects a map-frame point seen from `robot_pose` to pixel coordinates (u, v) (continuous,
  /// pixel centres at +½); nullopt when it lies behind the camera.
  [[nodiscard]] std::optional<Eigen::Vector2d> project(const Pose2& robot_pose,
                                                       const Position3& p_map) const;

 private:
  int stride_ = 1;
  std::vector<Eigen::Vector3f> dirs_robot_;  // pixel v·W + u (of the cast pixels)
  std::vector<float> axis_cos_;              // cos(angle to the optical axis) per pixel
  // per-frame buffers
  std::vector<Eigen::Vector3f> dirs_map_;
  std::vector<RayHit> hits_;
};

}  // namespace travex::robot
