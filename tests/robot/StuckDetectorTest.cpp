// StuckDetector (Controller.hpp): the mean walking speed over the cost window.

#include <gtest/gtest.h>

#include "travex/robot/Controller.hpp"

namespace travex::robot {
namespace {

TEST(StuckDetector, MeanWalkingSpeedOverTheWindowWithTurningPaused) {
  StuckDetector d(1.0, 0.01);
  MotionSample walk;
  walk.walk_time = 0.05;
  walk.distance = 0.0001;  // 0.002 m/s
  for (int i = 0; i < 19; ++i) d.add(walk);
  EXPECT_FALSE(d.full());
  EXPECT_FALSE(d.stuck());
  MotionSample turn;
  turn.turn_time = 0.05;
  for (int i = 0; i < 100; ++i) d.add(turn);  // turning pauses the window
  EXPECT_FALSE(d.full());
  d.add(walk);
  EXPECT_TRUE(d.full());
  EXPECT_NEAR(d.meanSpeed(), 0.002, 1e-12);
  EXPECT_TRUE(d.stuck());
  MotionSample fast = walk;
  fast.distance = 0.05 * 0.05;
  for (int i = 0; i < 20; ++i) d.add(fast);  // the old steps leave the window
  EXPECT_NEAR(d.meanSpeed(), 0.05, 1e-12);
  EXPECT_FALSE(d.stuck());
  d.reset();
  EXPECT_FALSE(d.full());
}

}  // namespace
}  // namespace travex::robot
