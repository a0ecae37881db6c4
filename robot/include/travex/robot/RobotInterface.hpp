#pragma once
// The narrow interface between the robot-side logic (Controller, Explorer) and a robot: the
// Simulator implements it, and a real robot's driver stands in for it (docs/architecture.md,
// "On a real robot").

#include <vector>

#include "travex/core/Types.hpp"
#include "travex/perception/ColoredCloud.hpp"
#include "travex/robot/Hexapod.hpp"
#include "travex/robot/World.hpp"

namespace travex::robot {

/// A walking robot with gaits, a localisation, a path follower and one exteroceptive sensor.
/// Time advances in advance(): the simulator simulates one control period, a real robot's driver
/// waits for its next control tick.
class RobotInterface {
 public:
  /// [s] the control period of advance(): the 20 Hz of the paper's Table 4 cost measurement.
  static constexpr Seconds kControlPeriod = 0.05;

  virtual ~RobotInterface() = default;

  /// Lets one control period pass: afterwards now(), pose(), motionState() and lastMotion()
  /// describe the robot at the period's end. The simulator moves the robot by exactly
  /// kControlPeriod; a real robot's driver blocks until its next 20 Hz tick.
  virtual void advance() = 0;

  /// [s] current time on the robot's clock (simulated seconds for the simulator).
  [[nodiscard]] virtual Seconds now() const = 0;
  /// The localisation estimate (map frame).
  [[nodiscard]] virtual Pose2 pose() const = 0;
  /// The robot's gaits (index = GaitId; 0 is the default gait).
  [[nodiscard]] virtual const std::vector<Gait>& gaits() const = 0;
  /// [m] footprint radius r_robot.
  [[nodiscard]] virtual double footprintRadius() const = 0;
  /// [m] elevation (map frame) of the ground the robot stands on, from its localisation: the
  /// explorer's first map cells, under the footprint (method-notes §9).
  [[nodiscard]] virtual double groundElevation() const = 0;

  /// Follows `path` (cell centres in the map frame, in order) with `gait`, replacing any path.
  /// An empty path stops the robot.
  virtual void command(const std::vector<Position2>& path, GaitId gait) = 0;
  /// Changes the gait without touching the path.
  virtual void setGait(GaitId gait) = 0;
  /// Turns in place by `angle` [rad] (counter-clockwise when positive) at the gait's turn rate,
  /// dropping any path (the look-around of Algorithm 1, method-notes §9).
  virtual void turnInPlace(double angle) = 0;
  /// Whether a turnInPlace() is still in progress.
  [[nodiscard]] virtual bool turningInPlace() const = 0;
  [[nodiscard]] virtual GaitId gait() const = 0;
  /// Path points not yet reached (0 when the path is done or there is none).
  [[nodiscard]] virtual std::size_t remainingPathPoints() const = 0;
  /// What the robot did during the last control step.
  [[nodiscard]] virtual MotionState motionState() const = 0;
  /// The last control step's motion (poses from the localisation), for cost measurement.
  [[nodiscard]] virtual const MotionSample& lastMotion() const = 0;
  /// Where the footprint touches an obstacle [m, map frame], when motionState() is Blocked (the
  /// contact a legged robot's feet or a bumper report); empty otherwise.
  [[nodiscard]] virtual std::vector<Position2> contacts() const = 0;

  /// Whether a new sensor frame is due (the sensor's rate_hz on the robot's clock).
  [[nodiscard]] virtual bool sensorDue() const = 0;
  /// Takes a frame now (map frame, from the localised pose) and restarts the sensor period.
  [[nodiscard]] virtual perception::ColoredCloud sense() = 0;
};

}  // namespace travex::robot
