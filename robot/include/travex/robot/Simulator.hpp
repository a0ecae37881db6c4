#pragma once
// The simulator: a world, its Embree scene and sensor, the hexapod and a simulated clock in fixed
// control steps. Implements RobotInterface so that the explorer and tours drive it like a robot.

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "travex/core/Parameters.hpp"
#include "travex/core/Random.hpp"
#include "travex/robot/Hexapod.hpp"
#include "travex/robot/RobotInterface.hpp"
#include "travex/robot/Sensor.hpp"
#include "travex/robot/Terrain.hpp"
#include "travex/robot/World.hpp"

namespace travex::robot {

/// Operation frequencies of the paper's Table 4 [Hz], for the caller's schedule.
struct Rates {
  double elevation_mapping = 5.0;       ///< map update from sensor frames
  double spatial_goals = 0.33;          ///< spatial goal identification (Algorithm 2/3)
  double cost_measurement = 20.0;       ///< only while using the respective gait
  double cost_learning = 0.1;           ///< only if not already running
  double goal_identification = 0.1;     ///< cost-model goals (Algorithms 6–9)
  double goal_sequence_planning = 1.0;  ///< GTSP, only after a goal-set change or a goal reached
  double path_planning = 1.0;           ///< only after a goal-set change or a goal reached
};

/// A periodic event on a simulated clock: due(now) is true once per period (first at `start`).
class Ticker {
 public:
  explicit Ticker(double rate_hz, Seconds start = 0.0) : period_(1.0 / rate_hz), next_(start) {}
  /// True when `now` has reached the next tick; then schedules the following one (skipping
  /// ticks missed by more than a period, so a slow caller does not get bursts).
  bool due(Seconds now) {
    if (now + 1e-9 < next_) return false;
    next_ += period_;
    if (next_ + 1e-9 < now) next_ = now + period_;
    return true;
  }
  void reset(Seconds start) { next_ = start; }
  [[nodiscard]] Seconds period() const { return period_; }
  [[nodiscard]] Seconds next() const { return next_; }

 private:
  Seconds period_, next_;
};

/// Simulator settings beyond the world (Robot.inc parameters).
struct SimulatorOptions {
  double localization_noise = 0.0;      ///< [m] std of the position estimate per axis
  double localization_yaw_noise = 0.0;  ///< [rad] std of the yaw estimate
  int camera_stride = 1;  ///< pinhole: cast every k-th pixel of every k-th row (1 = full)
  /// Reads localization_noise, localization_yaw_noise and sim_camera_stride.
  static SimulatorOptions fromParameters(const Parameters& p);
};

/// The simulated robot on a world.
///
/// Time advances only in step(), by exactly kControlStep (0.05 s, the paper's 20 Hz cost
/// measurement rate); the clock is an integer step count, so it does not drift. The sensor is due
/// every 1/rate_hz seconds from t = 0. Randomness: speed noise (stream "hexapod"), depth noise
/// ("sensor") and localisation noise ("localization") from one seed, so the same seed and the same
/// calls give the same run. Localisation is the true pose plus optional independent Gaussian
/// noise per step (Options); sensor frames are cast from the true pose and expressed through the
/// estimated pose, as a real robot's mapping would see them.
class Simulator : public RobotInterface {
 public:
  static constexpr Seconds kControlStep = kControlPeriod;  ///< [s]

  using Options = SimulatorOptions;

  /// @param world ground truth; @param start initial pose (default: world.start())
  /// @throws InvalidInput when `start` is not a valid robot position.
  Simulator(std::shared_ptr<const World> world, std::uint64_t seed, Options options = {},
            std::optional<Pose2> start = std::nullopt,
            std::shared_ptr<const TerrainScene> scene = nullptr);

  /// Advances the clock by one control step and moves the robot.
  void step();

  // RobotInterface
  void advance() override { step(); }
  [[nodiscard]] Seconds now() const override { return hexapod_.time(); }
  [[nodiscard]] Pose2 pose() const override { return estimate_; }
  [[nodiscard]] const std::vector<Gait>& gaits() const override { return world_->gaits(); }
  [[nodiscard]] double footprintRadius() const override { return world_->robot().footprint_radius; }
  /// The world's elevation at the estimated position (0 outside the world's images).
  [[nodiscard]] double groundElevation() const override;
  void command(const std::vector<Position2>& path, GaitId gait) override;
  void setGait(GaitId gait) override { hexapod_.setGait(gait); }
  [[nodiscard]] GaitId gait() const override { return hexapod_.gait(); }
  [[nodiscard]] std::size_t remainingPathPoints() const override {
    return hexapod_.remainingPathPoints();
  }
  [[nodiscard]] MotionState motionState() const override { return hexapod_.state(); }
  [[nodiscard]] const MotionSample& lastMotion() const override { return last_; }
  /// The centres of the world's obstacle cells within r_robot + d_ν/2 of the true position and in
  /// front of the robot (less than 90° from its heading), when the last step was blocked;
  /// expressed through the localisation like sensor frames.
  [[nodiscard]] std::vector<Position2> contacts() const override;
  [[nodiscard]] bool sensorDue() const override;
  [[nodiscard]] perception::ColoredCloud sense() override;

  // Simulator-only access (ground truth, tests, benchmarks).
  [[nodiscard]] const Pose2& truePose() const { return hexapod_.pose(); }
  [[nodiscard]] const World& world() const { return *world_; }
  [[nodiscard]] std::shared_ptr<const World> worldPtr() const { return world_; }
  [[nodiscard]] Hexapod& hexapod() { return hexapod_; }
  [[nodiscard]] Sensor& sensor() { return *sensor_; }
  [[nodiscard]] const std::shared_ptr<const TerrainScene>& scene() const { return scene_; }
  [[nodiscard]] static Rates rates() { return Rates{}; }
  void turnInPlace(double angle) override { hexapod_.turnInPlace(angle); }
  [[nodiscard]] bool turningInPlace() const override { return hexapod_.pendingTurn() != 0.0; }
  /// Frames taken so far.
  [[nodiscard]] std::size_t framesTaken() const { return frames_; }

 private:
  void updateEstimate();

  std::shared_ptr<const World> world_;
  std::shared_ptr<const TerrainScene> scene_;
  std::unique_ptr<Sensor> sensor_;
  Hexapod hexapod_;
  Options options_;
  Rng loc_rng_;
  Pose2 estimate_;
  MotionSample last_;
  Seconds next_frame_ = 0.0;
  std::size_t frames_ = 0;
};

}  // namespace travex::robot
