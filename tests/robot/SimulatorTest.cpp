#include <gtest/gtest.h>

#include <cmath>

#include "TestWorlds.hpp"
#include "travex/robot/Controller.hpp"
#include "travex/robot/Simulator.hpp"

namespace travex::robot {
namespace {

std::shared_ptr<const World> tiny() { return test::share(World::load(test::worldDir("tiny"))); }

struct Trace {
  std::vector<Pose2> poses;
  std::vector<perception::ColoredCloud> clouds;
};

Trace run(std::uint64_t seed, Seconds duration, SimulatorOptions opt = {}) {
  const auto w = tiny();
  Simulator sim(w, seed, opt);
  Controller c(sim, Controller::Options::fromParameters(Parameters(Profile::Small)));
  const Tour& t = w->tour("tour1");
  c.follow(straightLinePath(w->geometry(), sim.pose().position, t.points[1]));
  Trace tr;
  while (sim.now() < duration - 1e-9) {
    if (sim.sensorDue()) tr.clouds.push_back(sim.sense());
    c.update();
    sim.step();
    tr.poses.push_back(sim.truePose());
  }
  return tr;
}

TEST(Simulator, SameSeedSameRun) {
  const Trace a = run(7, 6.0), b = run(7, 6.0), c = run(8, 6.0);
  ASSERT_EQ(a.poses.size(), 120u);
  ASSERT_EQ(a.clouds.size(), b.clouds.size());
  for (std::size_t i = 0; i < a.poses.size(); ++i) {
    EXPECT_EQ(a.poses[i].position, b.poses[i].position);
    EXPECT_EQ(a.poses[i].yaw, b.poses[i].yaw);
  }
  for (std::size_t i = 0; i < a.clouds.size(); ++i) {
    EXPECT_EQ(a.clouds[i].points, b.clouds[i].points);
    EXPECT_EQ(a.clouds[i].stamp, b.clouds[i].stamp);
  }
  EXPECT_NE(a.poses.back().position, c.poses.back().position);  // speed noise differs
}

TEST(Simulator, SensorRunsAtItsRateOnTheSimulatedClock) {
  const Trace t = run(1, 10.0);
  ASSERT_EQ(t.clouds.size(), 50u);  // 5 Hz over 10 s, first frame at t = 0
  for (std::size_t i = 0; i < t.clouds.size(); ++i) {
    EXPECT_NEAR(t.clouds[i].stamp, 0.2 * static_cast<double>(i), 1e-9);
    EXPECT_GT(t.clouds[i].size(), 5000u);
    EXPECT_TRUE(t.clouds[i].hasColor());
  }
  EXPECT_DOUBLE_EQ(Simulator::kControlStep, 0.05);
}

TEST(Simulator, LocalisationNoiseMovesTheEstimateAndTheCloudTogether) {
  SimulatorOptions o;
  o.localization_noise = 0.01;
  o.localization_yaw_noise = 0.02;
  const auto w = tiny();
  Simulator sim(w, 2, o);
  double sx = 0, sxx = 0;
  const int n = 400;
  for (int i = 0; i < n; ++i) {
    sim.step();
    const double e = sim.pose().position.x() - sim.truePose().position.x();
    sx += e;
    sxx += e * e;
  }
  EXPECT_NEAR(std::sqrt(sxx / n - (sx / n) * (sx / n)), 0.01, 0.0015);
  const perception::ColoredCloud cloud = sim.sense();
  // The sensor origin sits above the estimated position, not the true one.
  EXPECT_NEAR((cloud.sensor_origin.head<2>() - sim.pose().position).norm(), 0.0, 1e-9);
  // Without noise the estimate is the truth.
  Simulator exact(w, 2);
  exact.step();
  EXPECT_EQ(exact.pose().position, exact.truePose().position);
  EXPECT_NEAR(Simulator::Options::fromParameters(Parameters()).localization_noise, 0.0, 0.0);
}

TEST(Simulator, CommandsAndStartValidation) {
  const auto w = tiny();
  Simulator sim(w, 1);
  EXPECT_EQ(sim.truePose().position, w->start().position);
  sim.command(straightLinePath(w->geometry(), sim.pose().position, {1.0, 0.525}), 1);
  EXPECT_EQ(sim.gait(), 1);
  sim.step();
  EXPECT_EQ(sim.motionState(), MotionState::Walking);
  EXPECT_GT(sim.remainingPathPoints(), 0u);
  sim.command({}, 0);
  sim.step();
  EXPECT_EQ(sim.motionState(), MotionState::Idle);
  EXPECT_EQ(sim.remainingPathPoints(), 0u);
  EXPECT_THROW(Simulator(w, 1, {}, Pose2{Position2(0.05, 0.05), 0.0}), InvalidInput);
}

TEST(Simulator, ContactsAreTheObstacleCellsAheadOfABlockedRobot) {
  // Flat 4 m × 2 m ground with a wall of cells x ∈ [2.0, 2.2) (obstacle by the world's step
  // rule); the robot walks east into it.
  const auto w =
      test::share(test::makeWorld(test::exampleSpec(), 40, 20, 0.1, [](const Position2& p) {
        return p.x() > 2.0 && p.x() < 2.2 ? 0.5 : 0.0;
      }));
  Simulator sim(w, 1, {}, Pose2{Position2(1.05, 1.05), 0.0});
  EXPECT_TRUE(sim.contacts().empty());
  sim.command({Position2(3.05, 1.05)}, 0);
  for (int i = 0; i < 600 && sim.motionState() != MotionState::Blocked; ++i) sim.step();
  ASSERT_EQ(sim.motionState(), MotionState::Blocked);
  const auto contacts = sim.contacts();
  ASSERT_FALSE(contacts.empty());
  const GridGeometry& g = w->geometry();
  const double reach = w->robot().footprint_radius + 0.5 * g.resolution;
  bool straight_ahead = false;
  for (const auto& c : contacts) {
    const CellIndex cell = g.cellOf(c);
    EXPECT_LT(w->passability()(cell.x(), cell.y()), 0.5f);  // an obstacle cell of the world
    EXPECT_LT((c - g.center(cell)).norm(), 1e-9);           // at its centre
    EXPECT_LE((c - sim.truePose().position).norm(), reach + 1e-9);
    EXPECT_GT(c.x(), sim.truePose().position.x());  // in front
    straight_ahead |= std::abs(c.y() - 1.05) < 1e-9;
  }
  EXPECT_TRUE(straight_ahead);
  // Walking away clears them.
  sim.command({Position2(1.05, 1.05)}, 0);
  for (int i = 0; i < 40; ++i) sim.step();
  EXPECT_NE(sim.motionState(), MotionState::Blocked);
  EXPECT_TRUE(sim.contacts().empty());
}

}  // namespace
}  // namespace travex::robot
