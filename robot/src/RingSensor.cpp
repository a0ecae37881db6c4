#include "travex/robot/RingSensor.hpp"

#include <algorithm>
#include <cmath>

#include "travex/core/Error.hpp"

namespace travex::robot {
namespace {
/// [m] the occlusion ray stops this short of where it enters the target cell's column (float
/// precision at 100 m is ~10 µm).
constexpr double kShort = 1e-3;

/// Distance along the unit ray o + t·u to where it enters the vertical column over the square of
/// half-width `half` around `c` (0 when o is inside it).
double columnEntry(const Position3& o, const Eigen::Vector3d& u, const Position2& c, double half) {
  double t = 0.0;
  for (int a = 0; a < 2; ++a) {
    if (std::abs(u[a]) < 1e-12) continue;  // parallel to the slab: inside it (o is above c's row)
    const double t1 = (c[a] - half - o[a]) / u[a], t2 = (c[a] + half - o[a]) / u[a];
    t = std::max(t, std::min(t1, t2));
  }
  return t;
}
}  // namespace

RingSensor::RingSensor(std::shared_ptr<const World> world,
                       std::shared_ptr<const TerrainScene> scene, std::uint64_t seed)
    : Sensor(std::move(world), std::move(scene), seed) {
  if (spec().type != SensorType::Ring)
    throw InvalidInput("world " + world_->name() + ": RingSensor needs a ring sensor");
}

std::size_t RingSensor::raysPerFrame() const {
  const double r = spec().range / world_->geometry().resolution;
  return static_cast<std::size_t>(3.14159265358979323846 * r * r);
}

perception::ColoredCloud RingSensor::sense(const Pose2& robot_pose, Seconds stamp) {
  const GridGeometry& g = world_->geometry();
  const Layer& z = world_->elevation();
  const Position3 o = origin(robot_pose);
  const double range = spec().range;
  const CellIndex lo = g.cellOf(robot_pose.position - Position2::Constant(range));
  const CellIndex hi = g.cellOf(robot_pose.position + Position2::Constant(range));
  cells_.clear();
  dirs_.clear();
  dist_.clear();
  for (int iy = std::max(0, lo.y()); iy <= std::min(g.height - 1, hi.y()); ++iy)
    for (int ix = std::max(0, lo.x()); ix <= std::min(g.width - 1, hi.x()); ++ix) {
      const Position2 c = g.center(ix, iy);
      const Eigen::Vector3d d(c.x() - o.x(), c.y() - o.y(), z(ix, iy) - o.z());
      const double dist = d.norm();
      if (dist > range || dist <= kShort) continue;
      cells_.push_back(g.linear(ix, iy));
      if (z(ix, iy) > o.z()) {
        // Decision: a cell above the sensor cannot show its top, so it is seen by its side: the
        // horizontal ray at sensor height to the nearest point of its footprint must be clear.
        // A wall or box then shows every cell of its near face, at any angle, as the pinhole
        // camera's rays do; its second row and everything behind it stay hidden. Aimed at the
        // column entry (the rule below), a cell more than 45° off the wall's normal was entered
        // through its neighbour's face and stayed unseen, so a wall seen obliquely was never
        // mapped and the viewshed looked through it (docs/decisions/robot.md).
        const double half = 0.5 * g.resolution;
        const Eigen::Vector3d h(std::clamp(o.x(), c.x() - half, c.x() + half) - o.x(),
                                std::clamp(o.y(), c.y() - half, c.y() + half) - o.y(), 0.0);
        const double reach = h.norm();
        dirs_.push_back(reach > 1e-9 ? Eigen::Vector3f((h / reach).cast<float>())
                                     : Eigen::Vector3f::UnitX());
        dist_.push_back(static_cast<float>(std::max(reach - kShort, 1e-4)));
        continue;
      }
      // Decision (world-format.md: "no terrain between sensor and cell centre"): the occlusion
      // ray ends where it enters the cell's own column, so the cell's own side face does not hide
      // its top.
      const Eigen::Vector3d u = d / dist;
      const double entry = std::min(columnEntry(o, u, c, 0.5 * g.resolution), dist);
      dirs_.push_back(u.cast<float>());
      dist_.push_back(static_cast<float>(std::max(entry - kShort, 1e-4)));
    }
  scene_->occluded(o, dirs_, dist_, blocked_, mode_);

  beginFrame();
  perception::ColoredCloud cloud;
  std::size_t count = 0;
  for (auto b : blocked_) count += b ? 0 : 1;
  cloud.reserve(count, true);
  cloud.sensor_origin = o;
  cloud.stamp = stamp;
  cloud.frame = "map";
  const auto& colors = world_->colors();
  for (std::size_t i = 0; i < cells_.size(); ++i) {
    if (blocked_[i]) continue;
    const CellIndex c = g.fromLinear(cells_[i]);
    const Position3 p(g.center(c).x(), g.center(c).y(), z(c.x(), c.y()));
    const double dist = (p - o).norm();
    const double f = noiseFactor(dist);
    cloud.points.push_back(f == 1.0 ? p : Position3(o + f * (p - o)));
    cloud.colors.push_back(colors[static_cast<std::size_t>(cells_[i])]);
  }
  return cloud;
}

}  // namespace travex::robot
