#include "travex/robot/Sensor.hpp"

#include "travex/robot/RgbdCamera.hpp"
#include "travex/robot/RingSensor.hpp"

namespace travex::robot {

Sensor::Sensor(std::shared_ptr<const World> world, std::shared_ptr<const TerrainScene> scene,
               std::uint64_t seed)
    : world_(std::move(world)), scene_(std::move(scene)), rng_(makeRng(seed, "sensor")) {}

Position3 Sensor::origin(const Pose2& robot_pose) const {
  const double ground = world_->elevationAt(robot_pose.position).value_or(0.0);
  return Position3(robot_pose.position.x(), robot_pose.position.y(),
                   ground + world_->sensor().mount_height);
}

double Sensor::noiseFactor(double depth) {
  const auto& noise = world_->sensor().depth_noise;
  if (!noise || depth <= 0.0) return 1.0;
  const double noisy = depth + noise->sigma(depth) * standardNormal(rng_);
  // A draw that would put the point behind the sensor (far tail at tiny depths) is clamped.
  return std::max(noisy, 1e-3) / depth;
}

std::unique_ptr<Sensor> makeSensor(std::shared_ptr<const World> world, std::uint64_t seed,
                                   std::shared_ptr<const TerrainScene> scene) {
  if (!scene) scene = std::make_shared<const TerrainScene>(*world);
  if (world->sensor().type == SensorType::Pinhole)
    return std::make_unique<RgbdCamera>(std::move(world), std::move(scene), seed);
  return std::make_unique<RingSensor>(std::move(world), std::move(scene), seed);
}

}  // namespace travex::robot
