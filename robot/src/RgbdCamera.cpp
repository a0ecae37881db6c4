#include "travex/robot/RgbdCamera.hpp"

#include <cmath>

#include "travex/core/Error.hpp"

namespace travex::robot {
namespace {
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
}

RgbdCamera::RgbdCamera(std::shared_ptr<const World> world,
                       std::shared_ptr<const TerrainScene> scene, std::uint64_t seed, int stride)
    : Sensor(std::move(world), std::move(scene), seed), stride_(stride) {
  if (stride < 1)
    throw InvalidConfig("sim_camera_stride must be >= 1, got " + std::to_string(stride));
  const SensorSpec& s = spec();
  if (s.type != SensorType::Pinhole)
    throw InvalidInput("world " + world_->name() + ": RgbdCamera needs a pinhole sensor");
  const int W = s.width, H = s.height;
  dirs_robot_.reserve(static_cast<std::size_t>(W) * H);
  axis_cos_.reserve(dirs_robot_.capacity());
  const double fx = 0.5 * W / std::tan(0.5 * s.hfov_deg * kDegToRad);
  const double fy = 0.5 * H / std::tan(0.5 * s.vfov_deg * kDegToRad);
  // Pixel order, row by row: a 16-ray packet is 16 neighbouring pixels of one row.
  const int first = (stride - 1) / 2;
  for (int v = first; v < H; v += stride)
    for (int u = first; u < W; u += stride) {
      dirs_robot_.push_back(pixelDirection(u, v));
      // cos of the angle to the optical axis = 1 / |(x_n, y_n, 1)|
      const double xn = (u + 0.5 - 0.5 * W) / fx, yn = (v + 0.5 - 0.5 * H) / fy;
      axis_cos_.push_back(static_cast<float>(1.0 / std::sqrt(xn * xn + yn * yn + 1.0)));
    }
}

Eigen::Vector3f RgbdCamera::pixelDirection(int u, int v) const {
  const SensorSpec& s = spec();
  const double fx = 0.5 * s.width / std::tan(0.5 * s.hfov_deg * kDegToRad);
  const double fy = 0.5 * s.height / std::tan(0.5 * s.vfov_deg * kDegToRad);
  const double xn = (u + 0.5 - 0.5 * s.width) / fx, yn = (v + 0.5 - 0.5 * s.height) / fy;
  // Optical frame (x right, y down, z forward) → robot frame (x forward, y left, z up), then the
  // downward pitch θ about the robot's y axis: forward (cos θ, 0, −sin θ), down (−sin θ, 0, −cos
  // θ).
  const double th = s.pitch_deg * kDegToRad, c = std::cos(th), sn = std::sin(th);
  const Eigen::Vector3d fwd(c, 0, -sn), right(0, -1, 0), down(-sn, 0, -c);
  return (fwd + xn * right + yn * down).normalized().cast<float>();
}

std::optional<Eigen::Vector2d> RgbdCamera::project(const Pose2& robot_pose,
                                                   const Position3& p_map) const {
  const SensorSpec& s = spec();
  const Position3 o = origin(robot_pose);
  const double cy = std::cos(robot_pose.yaw), sy = std::sin(robot_pose.yaw);
  const Eigen::Vector3d d = p_map - o;
  const Eigen::Vector3d r(cy * d.x() + sy * d.y(), -sy * d.x() + cy * d.y(), d.z());  // robot frame
  const double th = s.pitch_deg * kDegToRad, c = std::cos(th), sn = std::sin(th);
  const Eigen::Vector3d fwd(c, 0, -sn), right(0, -1, 0), down(-sn, 0, -c);
  const double zc = r.dot(fwd);
  if (zc <= 0) return std::nullopt;
  const double fx = 0.5 * s.width / std::tan(0.5 * s.hfov_deg * kDegToRad);
  const double fy = 0.5 * s.height / std::tan(0.5 * s.vfov_deg * kDegToRad);
  return Eigen::Vector2d(r.dot(right) / zc * fx + 0.5 * s.width,
                         r.dot(down) / zc * fy + 0.5 * s.height);
}

perception::ColoredCloud RgbdCamera::sense(const Pose2& robot_pose, Seconds stamp) {
  const SensorSpec& s = spec();
  const Position3 o = origin(robot_pose);
  const float cy = static_cast<float>(std::cos(robot_pose.yaw));
  const float sy = static_cast<float>(std::sin(robot_pose.yaw));
  const std::size_t n = dirs_robot_.size();
  dirs_map_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f& d = dirs_robot_[i];
    dirs_map_[i] = Eigen::Vector3f(cy * d.x() - sy * d.y(), sy * d.x() + cy * d.y(), d.z());
  }
  scene_->intersect(o, dirs_map_, {static_cast<float>(s.range)}, hits_, mode_);

  std::size_t count = 0;
  for (const RayHit& h : hits_) count += h.hit() ? 1 : 0;
  beginFrame();
  perception::ColoredCloud cloud;
  cloud.reserve(count, true);
  cloud.sensor_origin = o;
  cloud.stamp = stamp;
  cloud.frame = "map";
  const auto& colors = world_->colors();
  for (std::size_t i = 0; i < n; ++i) {
    const RayHit& h = hits_[i];
    if (!h.hit()) continue;
    const double t = h.distance;
    const double f = noiseFactor(t * axis_cos_[i]);  // d = depth along the optical axis
    cloud.points.push_back(o + (t * f) * dirs_map_[i].cast<double>());
    cloud.colors.push_back(colors[static_cast<std::size_t>(h.cell)]);
  }
  return cloud;
}

}  // namespace travex::robot
