#include "travex/robot/Simulator.hpp"

#include <cmath>

#include "travex/core/Error.hpp"
#include "travex/core/Format.hpp"

namespace travex::robot {

SimulatorOptions SimulatorOptions::fromParameters(const Parameters& p) {
  SimulatorOptions o;
  o.localization_noise = p.get("localization_noise");
  o.localization_yaw_noise = p.get("localization_yaw_noise");
  o.camera_stride = p.getInt("sim_camera_stride");
  return o;
}

namespace {
Pose2 checkedStart(const World& world, const std::optional<Pose2>& start) {
  const Pose2 s = start.value_or(world.start());
  if (!world.isValidRobotPosition(s.position))
    throw InvalidInput("world " + world.name() + ": start (" + formatNumber(s.position.x()) + ", " +
                       formatNumber(s.position.y()) + ") is not a valid robot position");
  return s;
}
}  // namespace

Simulator::Simulator(std::shared_ptr<const World> world, std::uint64_t seed, Options options,
                     std::optional<Pose2> start, std::shared_ptr<const TerrainScene> scene)
    : world_(std::move(world)),
      scene_(scene ? std::move(scene) : std::make_shared<const TerrainScene>(*world_)),
      sensor_(makeSensor(world_, seed, scene_, options.camera_stride)),
      hexapod_(world_, nullptr, checkedStart(*world_, start), seed, kControlStep),
      options_(options),
      loc_rng_(makeRng(seed, "localization")) {
  updateEstimate();
  last_.stamp = 0.0;
  last_.pose = estimate_;
  last_.gait = hexapod_.gait();
}

void Simulator::updateEstimate() {
  estimate_ = hexapod_.pose();
  if (options_.localization_noise > 0) {
    const double nx = standardNormal(loc_rng_), ny = standardNormal(loc_rng_);
    estimate_.position += options_.localization_noise * Position2(nx, ny);
  }
  if (options_.localization_yaw_noise > 0)
    estimate_.yaw =
        wrapAngle(estimate_.yaw + options_.localization_yaw_noise * standardNormal(loc_rng_));
}

void Simulator::step() {
  last_ = hexapod_.step();
  updateEstimate();
  last_.pose = estimate_;
}

void Simulator::command(const std::vector<Position2>& path, GaitId gait) {
  hexapod_.setGait(gait);
  if (path.empty())
    hexapod_.clearPath();
  else
    hexapod_.setPath(path);
}

namespace {
/// p_est = T_est · T_true⁻¹ · p (xy), with c, s the cosine and sine of est.yaw − truth.yaw.
Position2 throughEstimate(const Position2& p, const Pose2& truth, const Pose2& est, double c,
                          double s) {
  const double x = p.x() - truth.position.x(), y = p.y() - truth.position.y();
  return {est.position.x() + c * x - s * y, est.position.y() + s * x + c * y};
}
}  // namespace

std::vector<Position2> Simulator::contacts() const {
  std::vector<Position2> out;
  if (hexapod_.state() != MotionState::Blocked) return out;
  const GridGeometry& g = world_->geometry();
  const Pose2& truth = hexapod_.pose();
  const double reach = world_->robot().footprint_radius + 0.5 * g.resolution;
  const Position2 heading(std::cos(truth.yaw), std::sin(truth.yaw));
  const CellIndex lo = g.cellOf(truth.position - Position2::Constant(reach));
  const CellIndex hi = g.cellOf(truth.position + Position2::Constant(reach));
  const Layer& pass = world_->passability();
  const double dyaw = estimate_.yaw - truth.yaw, c = std::cos(dyaw), s = std::sin(dyaw);
  for (int iy = std::max(lo.y(), 0); iy <= std::min(hi.y(), g.height - 1); ++iy)
    for (int ix = std::max(lo.x(), 0); ix <= std::min(hi.x(), g.width - 1); ++ix) {
      if (pass(ix, iy) >= 0.5f) continue;
      const Position2 d = g.center(ix, iy) - truth.position;
      if (d.norm() > reach || d.dot(heading) <= 0.0) continue;
      out.push_back(throughEstimate(g.center(ix, iy), truth, estimate_, c, s));
    }
  return out;
}

double Simulator::groundElevation() const {
  return world_->elevationAt(estimate_.position).value_or(0.0);
}

bool Simulator::sensorDue() const { return now() + 1e-9 >= next_frame_; }

perception::ColoredCloud Simulator::sense() {
  const Pose2& truth = hexapod_.pose();
  perception::ColoredCloud cloud = sensor_->sense(truth, now());
  const double period = 1.0 / world_->sensor().rate_hz;
  next_frame_ += period;
  if (next_frame_ + 1e-9 < now()) next_frame_ = now() + period;
  ++frames_;
  // Express the frame through the localisation: p_est = T_est · T_true⁻¹ · p.
  const Pose2& est = estimate_;
  if (est.position != truth.position || est.yaw != truth.yaw) {
    const double dyaw = est.yaw - truth.yaw, c = std::cos(dyaw), s = std::sin(dyaw);
    auto map = [&](const Position3& p) {
      const Position2 q = throughEstimate(p.head<2>(), truth, est, c, s);
      return Position3(q.x(), q.y(), p.z());
    };
    for (auto& p : cloud.points) p = map(p);
    cloud.sensor_origin = map(cloud.sensor_origin);
  }
  return cloud;
}

}  // namespace travex::robot
