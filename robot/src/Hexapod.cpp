#include "travex/robot/Hexapod.hpp"

#include <algorithm>
#include <cmath>

#include "travex/core/Error.hpp"

namespace travex::robot {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kTurnThreshold = kPi / 4.0;  // 45° (world-format.md)
constexpr double kEps = 1e-9;
}  // namespace

double wrapAngle(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0) a += 2.0 * kPi;
  return a - kPi;
}

Hexapod::Hexapod(std::shared_ptr<const World> world,
                 std::shared_ptr<const FootprintCollision> collision, const Pose2& start,
                 std::uint64_t seed, Seconds step_s)
    : world_(std::move(world)),
      collision_(collision ? std::move(collision)
                           : std::make_shared<const FootprintCollision>(*world_)),
      rng_(makeRng(seed, "hexapod")),
      step_s_(step_s),
      pose_(start) {}

void Hexapod::setPath(std::vector<Position2> path) {
  const double own = world_->geometry().resolution / std::sqrt(2.0);
  std::size_t first = 0;
  while (first < path.size() && (path[first] - pose_.position).norm() < own) ++first;
  // Keep the last point even when it is in the robot's own cell: the robot then walks to it.
  if (first == path.size() && !path.empty()) first = path.size() - 1;
  path_.assign(path.begin() + static_cast<std::ptrdiff_t>(first), path.end());
  pending_turn_ = 0.0;
  next_ = 0;
  turning_ = false;
}

void Hexapod::clearPath() {
  path_.clear();
  next_ = 0;
  turning_ = false;
  pending_turn_ = 0.0;
}

void Hexapod::turnInPlace(double angle) {
  clearPath();
  pending_turn_ = std::isfinite(angle) ? angle : 0.0;
}

void Hexapod::setGait(GaitId gait) {
  if (gait < 0 || gait >= static_cast<GaitId>(world_->gaits().size()))
    throw InvalidConfig("gait id " + std::to_string(gait) + " does not exist in world " +
                        world_->name());
  gait_ = gait;
}

void Hexapod::resetPose(const Pose2& pose) {
  pose_ = pose;
  clearPath();
  state_ = MotionState::Idle;
}

MotionSample Hexapod::step() {
  const double sigma = world_->speedNoise();
  // One noise factor per control step, drawn whether or not the robot walks (so the stream does
  // not depend on what the robot does).
  const double factor =
      std::clamp(1.0 + sigma * standardNormal(rng_), 1.0 - 3.0 * sigma, 1.0 + 3.0 * sigma);
  const Gait& gait = world_->gaits()[static_cast<std::size_t>(gait_)];
  MotionSample s;
  s.gait = gait_;
  s.speed_factor = factor;
  bool blocked = false;
  double remaining = step_s_;
  if (pending_turn_ != 0.0) {
    const double turn = std::min(std::abs(pending_turn_), gait.turn_rate * remaining);
    const double dir = pending_turn_ > 0 ? 1.0 : -1.0;
    pose_.yaw = wrapAngle(pose_.yaw + dir * turn);
    pending_turn_ -= dir * turn;
    if (std::abs(pending_turn_) < 1e-9) pending_turn_ = 0.0;
    s.turn_time += turn / gait.turn_rate;
    remaining -= turn / gait.turn_rate;
  }
  while (remaining > kEps && next_ < path_.size()) {
    const Position2 target = path_[next_];
    const Position2 delta = target - pose_.position;
    const double dist = delta.norm();
    if (dist < kEps) {
      ++next_;
      continue;
    }
    const double heading = std::atan2(delta.y(), delta.x());
    const double diff = wrapAngle(heading - pose_.yaw);
    if (turning_ || std::abs(diff) > kTurnThreshold) {
      // Turn in place at the gait's turn rate until aligned with the next point.
      turning_ = true;
      const double need = std::abs(diff) / gait.turn_rate;
      if (need <= remaining) {
        pose_.yaw = heading;
        remaining -= need;
        s.turn_time += need;
        turning_ = false;
      } else {
        pose_.yaw = wrapAngle(pose_.yaw + (diff > 0 ? 1.0 : -1.0) * gait.turn_rate * remaining);
        s.turn_time += remaining;
        remaining = 0;
      }
      continue;
    }
    pose_.yaw = heading;  // heading along the path
    const double v = world_->speedAt(gait_, pose_.position) * factor;
    if (v <= 0.0) {  // a terrain this gait cannot move on: walking in place
      s.walk_time += remaining;
      remaining = 0;
      break;
    }
    const double reach = v * remaining;
    const Position2 to =
        reach >= dist ? target : Position2(pose_.position + delta * (reach / dist));
    const double moved = reach >= dist ? dist : reach;
    const double free = collision_->freeFraction(pose_.position, to);
    if (free < 1.0) {
      pose_.position += free * (to - pose_.position);
      s.distance += free * moved;
      s.walk_time += remaining;  // the rest of the step is spent pushing against the obstacle
      remaining = 0;
      blocked = true;
      break;
    }
    pose_.position = to;
    s.distance += moved;
    const double used = moved / v;
    s.walk_time += std::min(used, remaining);
    remaining -= used;
    if (reach >= dist) ++next_;
  }
  ++steps_;
  s.stamp = time();
  s.pose = pose_;
  if (blocked)
    state_ = MotionState::Blocked;
  else if (s.walk_time > kEps)
    state_ = MotionState::Walking;
  else if (s.turn_time > kEps)
    state_ = MotionState::Turning;
  else
    state_ = MotionState::Idle;
  s.state = state_;
  return s;
}

}  // namespace travex::robot
