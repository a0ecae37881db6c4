#include <gtest/gtest.h>

#include <cmath>

#include "TestWorlds.hpp"
#include "travex/robot/Controller.hpp"
#include "travex/robot/Hexapod.hpp"

namespace travex::robot {
namespace {

/// 6 m × 2 m: pavement (id 0) for x < 3, turf (id 1) for x ≥ 3; optional wall at x ∈ [4.5, 4.6).
std::shared_ptr<const World> world(double speed_noise, bool wall = false) {
  WorldSpec s = test::exampleSpec();
  s.speed_noise = speed_noise;
  return test::share(test::makeWorld(
      s, 120, 40, 0.05,
      [wall](const Position2& p) { return wall && p.x() > 4.5 && p.x() < 4.6 ? 0.6 : 0.0; },
      [](const Position2& p) { return p.x() >= 3.0 ? 1 : 0; }));
}

struct WalkRun {
  Seconds time = 0;
  Meters length = 0;
  std::vector<MotionSample> samples;
};

/// Walks `path` with `gait` until the path is done (or max_time).
WalkRun walk(Hexapod& h, const std::vector<Position2>& path, GaitId gait, Seconds max_time = 1e5) {
  h.setGait(gait);
  h.setPath(path);
  WalkRun r;
  const Seconds t0 = h.time();
  while (h.remainingPathPoints() > 0 && h.time() - t0 < max_time) {
    r.samples.push_back(h.step());
    r.length += r.samples.back().distance;
  }
  r.time = h.time() - t0;
  return r;
}

TEST(Hexapod, SpeedOverEachTerrainAndGaitMatchesTheWorldWithinTheNoise) {
  const double sigma = 0.05;
  const auto w = world(sigma);
  for (GaitId gait : {0, 1})
    for (const auto& [x0, x1, terrain] :
         {std::tuple{0.525, 2.525, 0}, std::tuple{3.325, 3.825, 1}}) {
      Hexapod h(w, nullptr, Pose2{Position2(x0, 1.025), 0.0}, 11 + gait);
      const WalkRun r = walk(h, straightLinePath(w->geometry(), {x0, 1.025}, {x1, 1.025}), gait);
      const double v = w->gaits()[gait].max_speed * w->terrains()[terrain].speed[gait];
      double walked = 0, walk_time = 0;
      for (const MotionSample& s : r.samples) {
        EXPECT_EQ(s.state, MotionState::Walking);
        EXPECT_EQ(s.turn_time, 0.0);
        EXPECT_GE(s.speed_factor, 1 - 3 * sigma - 1e-12);
        EXPECT_LE(s.speed_factor, 1 + 3 * sigma + 1e-12);
        if (s.walk_time > 0.049) {  // full walking steps: speed = v × the step's factor
          EXPECT_NEAR(s.distance / s.walk_time, v * s.speed_factor, 1e-9);
        }
        walked += s.distance;
        walk_time += s.walk_time;
      }
      EXPECT_NEAR(walked, x1 - x0, 1e-9);
      // The mean speed is v within ~4 standard errors of the clamped noise.
      const double se = v * sigma / std::sqrt(static_cast<double>(r.samples.size()));
      EXPECT_NEAR(walked / walk_time, v, 4 * se + 1e-12)
          << "gait " << gait << " terrain " << terrain;
      // No run is faster than its length over the clamped maximum speed.
      EXPECT_GE(r.time, (x1 - x0) / (v * (1 + 3 * sigma)) - 1e-9);
    }
}

TEST(Hexapod, NoNoiseGivesTheExactTime) {
  const auto w = world(0.0);
  Hexapod h(w, nullptr, Pose2{Position2(0.525, 1.025), 0.0}, 1);
  const WalkRun r = walk(h, straightLinePath(w->geometry(), {0.525, 1.025}, {2.525, 1.025}), 0);
  EXPECT_NEAR(r.time, 2.0 / 0.05, 0.05 + 1e-9);  // rounded up to the control step
  EXPECT_NEAR(r.length, 2.0, 1e-9);
}

TEST(Hexapod, TurnsInPlaceAtTheGaitsTurnRate) {
  const auto w = world(0.0);
  for (GaitId gait : {0, 1}) {
    Hexapod h(w, nullptr, Pose2{Position2(1.025, 0.525), 0.0}, 1);
    // A path north: the heading differs by 90° > 45°, so the robot first turns in place.
    const WalkRun r =
        walk(h, straightLinePath(w->geometry(), {1.025, 0.525}, {1.025, 1.525}), gait);
    const double rate = w->gaits()[gait].turn_rate;
    double turn = 0;
    for (const MotionSample& s : r.samples) {
      turn += s.turn_time;
      if (s.state == MotionState::Turning) {
        EXPECT_EQ(s.distance, 0.0);
      }
    }
    EXPECT_NEAR(turn, (M_PI / 2) / rate, 1e-9);
    EXPECT_NEAR(h.pose().yaw, M_PI / 2, 1e-12);
    // The position does not change while turning.
    EXPECT_EQ(r.samples.front().state, MotionState::Turning);
    EXPECT_EQ(r.samples.front().pose.position, Position2(1.025, 0.525));
    const double v = w->gaits()[gait].max_speed;
    EXPECT_NEAR(r.time, (M_PI / 2) / rate + 1.0 / v, 0.05 + 1e-9);
  }
  // A heading change of at most 45° needs no turning: the yaw follows the path.
  Hexapod h(w, nullptr, Pose2{Position2(1.025, 0.525), 0.0}, 1);
  const WalkRun r = walk(h, straightLinePath(w->geometry(), {1.025, 0.525}, {2.025, 1.525}), 0);
  for (const MotionSample& s : r.samples) EXPECT_EQ(s.turn_time, 0.0);
  EXPECT_NEAR(h.pose().yaw, M_PI / 4, 1e-12);
}

TEST(Hexapod, FootprintCollisionStopsTheRobotAtAWall) {
  const auto w = world(0.0, true);
  Hexapod h(w, nullptr, Pose2{Position2(3.525, 1.025), 0.0}, 1);
  // Walk east into the wall with the tall gait (turf), then keep pushing.
  const WalkRun r =
      walk(h, straightLinePath(w->geometry(), {3.525, 1.025}, {5.525, 1.025}), 1, 200);
  EXPECT_EQ(h.state(), MotionState::Blocked);
  EXPECT_GT(h.remainingPathPoints(), 0u);
  // The wall's first obstacle cells (x = 4.475, next to it) stay outside the collision disc.
  EXPECT_NEAR(h.pose().position.x(), 4.475 - h.collision().radius(), 2e-3);
  for (const MotionSample& s : r.samples)
    EXPECT_LT(s.pose.position.x(), 4.475 - h.collision().radius() + 1e-9);
  // A new path away from the wall frees it.
  walk(h, straightLinePath(w->geometry(), h.pose().position, {3.525, 1.025}), 1, 200);
  EXPECT_NE(h.state(), MotionState::Blocked);
}

TEST(Hexapod, SameSeedSameTrajectoryAndInstantGaitChange) {
  const auto w = world(0.05);
  const auto path = straightLinePath(w->geometry(), {0.525, 1.025}, {2.525, 1.025});
  Hexapod a(w, nullptr, Pose2{Position2(0.525, 1.025), 0.0}, 9);
  Hexapod b(w, nullptr, Pose2{Position2(0.525, 1.025), 0.0}, 9);
  Hexapod c(w, nullptr, Pose2{Position2(0.525, 1.025), 0.0}, 10);
  for (Hexapod* h : {&a, &b, &c}) h->setPath(path);
  for (int i = 0; i < 200; ++i) {
    const MotionSample sa = a.step(), sb = b.step(), sc = c.step();
    EXPECT_EQ(sa.pose.position, sb.pose.position);
    EXPECT_EQ(sa.speed_factor, sb.speed_factor);
    if (i == 10) {
      EXPECT_NE(sa.speed_factor, sc.speed_factor);
    }
  }
  // Switching to tall takes effect in the next step.
  a.setGait(1);
  const MotionSample s = a.step();
  EXPECT_EQ(s.gait, 1);
  EXPECT_NEAR(s.distance / s.walk_time, 0.0125 * s.speed_factor, 1e-12);
  EXPECT_THROW(a.setGait(2), InvalidConfig);
}

TEST(Hexapod, PathStartingInTheRobotsCellDoesNotTurnBack) {
  const auto w = world(0.0);
  // The robot stands off its cell centre, facing east; the path starts at its own cell, behind it.
  Hexapod h(w, nullptr, Pose2{Position2(1.04, 1.04), 0.0}, 1);
  const WalkRun r = walk(h, straightLinePath(w->geometry(), {1.04, 1.04}, {2.025, 1.025}), 0);
  for (const MotionSample& s : r.samples) EXPECT_EQ(s.turn_time, 0.0);
  EXPECT_NEAR((h.pose().position - Position2(2.025, 1.025)).norm(), 0.0, 1e-12);
}

}  // namespace
}  // namespace travex::robot
