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
///
/// What Explorer::step() calls, in order: sensorDue() and, when true, sense(); pose(), gait(),
/// turningInPlace(), remainingPathPoints() and motionState() around the slow modules' rounds
/// and the planning (command(), turnInPlace() at a reached goal); the path follower reads
/// lastMotion() and may call command() or setGait(); then advance(); then lastMotion() (the
/// cost measurement) and motionState()/contacts() (a blocked footprint). The
/// constructor already calls turnInPlace(2π) (the start's look-around) and pose(),
/// groundElevation() and gaits(). A driver for a real robot must also:
/// - see the ground right up to the footprint: unknown cells make a robot position invalid, so a
///   sensor blind beyond footprintRadius() around the robot leaves it no valid position to go;
/// - give its footprint, gaits and sensor range to the parameters (impliedParameters(), which
///   the Explorer constructor checks).
class RobotInterface {
 public:
  /// [s] the control period of advance(): the 20 Hz of the paper's Table 4 cost measurement.
  static constexpr Seconds kControlPeriod = 0.05;

  virtual ~RobotInterface() = default;

  /// Lets one control period pass: afterwards now(), pose(), motionState() and lastMotion()
  /// describe the robot at the period's end. The simulator moves the robot by exactly
  /// kControlPeriod; a real robot's driver blocks until its next 20 Hz tick.
  virtual void advance() = 0;

  /// [s] current time on the robot's clock (simulated seconds for the simulator), increasing;
  /// any origin (the explorer counts from its construction).
  [[nodiscard]] virtual Seconds now() const = 0;
  /// The localisation estimate (map frame): where map cells are placed, so not a drifting
  /// odometry.
  [[nodiscard]] virtual Pose2 pose() const = 0;
  /// The robot's gaits (index = GaitId; 0 is the default gait).
  [[nodiscard]] virtual const std::vector<Gait>& gaits() const = 0;
  /// [m] footprint radius r_robot.
  [[nodiscard]] virtual double footprintRadius() const = 0;
  /// [m] elevation (map frame) of the ground the robot stands on, from its localisation: the
  /// explorer's first map cells, under the footprint (method-notes §9).
  [[nodiscard]] virtual double groundElevation() const = 0;

  /// Follows `path` (cell centres in the map frame, in order) with `gait`, replacing any path.
  /// An empty path stops the robot. A goal counts as reached when the robot stands in the last
  /// point's cell, or when the path is done (remainingPathPoints() = 0, not Blocked) within the
  /// goal_tolerance parameter of the last point.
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
  /// The last control step's motion, for the cost measurement (Eq. 19) and the stuck reflex:
  /// `stamp` the robot's time at the period's end (increasing: the explorer refuses a stamp that
  /// is not after the previous one), `pose` the localisation then, `gait` the gait used, `state`
  /// Walking only while it walked (TurningInPlace while it turned: cost is measured only over
  /// walking), `walk_time` and `distance` the time walked [s] and distance walked [m] in the
  /// period (the path length and the stuck reflex use them), `relocalised` true when the
  /// localisation jumped during the period (the cost measurement then restarts; a jump of more
  /// than two map cells beyond `distance`, or 6·sqrt(2)·localization_noise when that is more, is
  /// taken as one even when the flag is not set).
  [[nodiscard]] virtual const MotionSample& lastMotion() const = 0;
  /// Where the footprint touches an obstacle [m, map frame], when motionState() is Blocked (the
  /// contact a legged robot's feet or a bumper report); empty otherwise.
  [[nodiscard]] virtual std::vector<Position2> contacts() const = 0;

  /// Whether a new sensor frame is due (the sensor's rate_hz on the robot's clock).
  [[nodiscard]] virtual bool sensorDue() const = 0;
  /// Takes a frame now and restarts the sensor period: points in the map frame (`frame` =
  /// "map", from the localised pose; perception::transformCloud converts a sensor-frame cloud),
  /// one colour per point (the descriptors need colour; the explorer refuses a frame without),
  /// `sensor_origin` the sensor's position in the map frame (the rays of the octree and the
  /// depth-noise variances start there) and `stamp` the robot's time.
  [[nodiscard]] virtual perception::ColoredCloud sense() = 0;
};

}  // namespace travex::robot
