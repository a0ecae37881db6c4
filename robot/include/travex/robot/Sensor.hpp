#pragma once
// Simulated exteroceptive sensors: a common interface, and the factory that builds the sensor a
// world's `robot.sensor` describes (RgbdCamera for `pinhole`, RingSensor for `ring`).

#include <cstdint>
#include <memory>

#include "travex/core/Random.hpp"
#include "travex/core/Types.hpp"
#include "travex/perception/ColoredCloud.hpp"
#include "travex/robot/Terrain.hpp"
#include "travex/robot/World.hpp"

namespace travex::robot {

/// A sensor ray-casting the world's surface. Its output is a perception::ColoredCloud in the map
/// frame with `sensor_origin` and `stamp` set, coloured from color.png; misses (nothing within
/// range, or rays leaving the images) give no point. The same seed and the same sequence of
/// sense() calls give identical clouds. Not thread-safe (one noise stream per sensor).
class Sensor {
 public:
  /// @param world the ground truth (shared, immutable)
  /// @param scene Embree scene of `world`'s surface
  /// @param seed  run seed; the noise stream is makeRng(seed, "sensor")
  Sensor(std::shared_ptr<const World> world, std::shared_ptr<const TerrainScene> scene,
         std::uint64_t seed);
  virtual ~Sensor() = default;
  Sensor(const Sensor&) = delete;
  Sensor& operator=(const Sensor&) = delete;

  /// One frame taken from the robot's true planar pose at time `stamp` [s].
  [[nodiscard]] virtual perception::ColoredCloud sense(const Pose2& robot_pose, Seconds stamp) = 0;
  /// Rays cast per frame (for throughput figures).
  [[nodiscard]] virtual std::size_t raysPerFrame() const = 0;

  /// [m] the sensor's origin in the map frame: the robot's position at mount_height above the
  /// elevation of the cell under its centre.
  [[nodiscard]] Position3 origin(const Pose2& robot_pose) const;
  [[nodiscard]] const SensorSpec& spec() const { return world_->sensor(); }
  [[nodiscard]] const World& world() const { return *world_; }
  /// Batch mode handed to Embree (benchmarks compare them; results are identical).
  void setCastMode(CastMode mode) { mode_ = mode; }
  [[nodiscard]] CastMode castMode() const { return mode_; }

 protected:
  /// Adds depth noise along a ray: `depth` [m] is the noise model's d, the returned factor scales
  /// the ray length (1 without noise).
  [[nodiscard]] double noiseFactor(double depth);

  /// Starts a frame's noise: seeds the frame generator (xoshiro256**) from the sensor's stream,
  /// so frames stay reproducible while each draw costs a few nanoseconds.
  void beginFrame();
  /// A standard normal draw from the frame generator (Marsaglia & Tsang's ziggurat: exact, one
  /// generator call and a multiplication for ~99% of draws). Deterministic for a seed.
  [[nodiscard]] double normal();

  std::shared_ptr<const World> world_;
  std::shared_ptr<const TerrainScene> scene_;
  Rng rng_;
  std::uint64_t frame_state_[4] = {1, 2, 3, 4};
  CastMode mode_ = CastMode::Packet16;
};

/// The sensor of world.sensor().type. @param scene built from `world` when null.
/// @param camera_stride pinhole only: cast every k-th pixel of every k-th row (1 = all).
[[nodiscard]] std::unique_ptr<Sensor> makeSensor(
    std::shared_ptr<const World> world, std::uint64_t seed,
    std::shared_ptr<const TerrainScene> scene = nullptr, int camera_stride = 1);

}  // namespace travex::robot
