#pragma once
// The simulated hexapod's body: gaits and terrain speeds from the world, path following cell to
// cell, turning in place, and footprint collisions (world-format.md "Motion").

#include <cstdint>
#include <memory>
#include <vector>

#include "travex/core/Random.hpp"
#include "travex/core/Types.hpp"
#include "travex/robot/Collision.hpp"
#include "travex/robot/World.hpp"

namespace travex::robot {

/// What the robot did during a control step.
enum class MotionState {
  Idle,     ///< no path left: standing
  Turning,  ///< turned in place only
  Walking,  ///< walked (possibly after turning); includes being stuck on a 0-speed terrain
  Blocked,  ///< walked into obstacle geometry and stopped there
};

/// One control step of motion: what a cost measurement (Eq. 19) and the stuck reflex need.
struct MotionSample {
  Seconds stamp = 0.0;  ///< [s] end of the step
  Pose2 pose;           ///< pose at the end of the step (the localisation estimate when
                        ///< it comes from a RobotInterface)
  GaitId gait = 0;      ///< gait used during the step
  MotionState state = MotionState::Idle;
  Seconds walk_time = 0.0;    ///< [s] part of the step spent walking (or pushing when blocked)
  Seconds turn_time = 0.0;    ///< [s] part of the step spent turning in place
  Meters distance = 0.0;      ///< [m] distance walked during the step (true motion)
  double speed_factor = 1.0;  ///< noise factor drawn for the step
  /// The localisation jumped during the step (a relocalisation, a loop closure): `pose` is not
  /// reached from the previous step's by walking. The explorer restarts the cost measurement
  /// (Eq. 19 measures the path between poses). The simulator never sets it.
  bool relocalised = false;
};

/// Kinematic hexapod on a world.
///
/// Motion per control step of `step_s` (default 0.05 s): the robot heads for the next path point;
/// when the heading to it differs from its yaw by more than 45° it turns in place at the gait's
/// turn_rate until aligned, otherwise it walks towards it with its yaw along the path. Walking
/// speed = gait.max_speed × terrains[id].speed[gait] for the terrain under its centre × a factor
/// drawn once per step from N(1, speed_noise) clamped to [1 − 3σ, 1 + 3σ] (stream "hexapod").
/// A step that reaches a path point carries its remaining time on to the next one. Moves are
/// checked against the FootprintCollision: the robot stops at contact (state Blocked) and keeps
/// pushing on later steps until the path is replaced. Gait changes are instantaneous.
/// Not thread-safe.
class Hexapod {
 public:
  /// @param world ground truth (gaits, terrain speeds, speed_noise)
  /// @param collision obstacle geometry; built from `world` when null
  /// @param start initial pose
  /// @param seed run seed
  /// @param step_s [s] control step
  Hexapod(std::shared_ptr<const World> world, std::shared_ptr<const FootprintCollision> collision,
          const Pose2& start, std::uint64_t seed, Seconds step_s = 0.05);

  /// Replaces the path: points (cell centres, map frame) to visit in order. Leading points that
  /// lie within the robot's own cell (closer than d/√2) are dropped, so a path that starts at the
  /// robot's cell does not make it turn back to the cell centre.
  void setPath(std::vector<Position2> path);
  /// Stops: drops the path (the robot stands from the next step on).
  void clearPath();
  /// Turns in place by `angle` [rad] (counter-clockwise when positive) at the gait's turn_rate,
  /// dropping any path; a later setPath() or clearPath() cancels what is left of the turn.
  void turnInPlace(double angle);
  /// [rad] what is left of a turnInPlace() (0 when none).
  [[nodiscard]] double pendingTurn() const { return pending_turn_; }
  /// Gait for the following steps (instantaneous). @throws InvalidConfig for an unknown id.
  void setGait(GaitId gait);

  /// Advances one control step. @return what happened during it.
  MotionSample step();

  [[nodiscard]] const Pose2& pose() const { return pose_; }
  [[nodiscard]] GaitId gait() const { return gait_; }
  [[nodiscard]] Seconds time() const { return static_cast<double>(steps_) * step_s_; }
  [[nodiscard]] Seconds stepDuration() const { return step_s_; }
  [[nodiscard]] MotionState state() const { return state_; }
  /// Path points left to visit (0 = the path is done).
  [[nodiscard]] std::size_t remainingPathPoints() const { return path_.size() - next_; }
  [[nodiscard]] const std::vector<Position2>& path() const { return path_; }
  [[nodiscard]] std::size_t nextPathIndex() const { return next_; }
  [[nodiscard]] const World& world() const { return *world_; }
  [[nodiscard]] const FootprintCollision& collision() const { return *collision_; }
  /// Teleports (tests, tour starts). Drops the path.
  void resetPose(const Pose2& pose);

 private:
  std::shared_ptr<const World> world_;
  std::shared_ptr<const FootprintCollision> collision_;
  Rng rng_;
  Seconds step_s_;
  std::int64_t steps_ = 0;
  Pose2 pose_;
  GaitId gait_ = 0;
  std::vector<Position2> path_;
  std::size_t next_ = 0;
  bool turning_ = false;
  double pending_turn_ = 0.0;  ///< [rad] left of a turnInPlace()
  MotionState state_ = MotionState::Idle;
};

/// Wraps an angle to (−π, π].
[[nodiscard]] double wrapAngle(double a);

}  // namespace travex::robot
