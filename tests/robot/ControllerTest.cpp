#include <gtest/gtest.h>

#include <cmath>
#include <tuple>

#include "TestWorlds.hpp"
#include "travex/robot/Controller.hpp"
#include "travex/robot/Simulator.hpp"

namespace travex::robot {
namespace {

std::shared_ptr<const World> tiny() { return test::share(World::load(test::worldDir("tiny"))); }

Controller::Options smallOptions() {
  return Controller::Options::fromParameters(Parameters(Profile::Small));
}

/// A cost grid of 0.1 m cells, shifted from tiny's grid: fast 1 on pavement and 20 from x = 1.3 m
/// on (tiny's turf), tall 4 everywhere.
std::tuple<GridGeometry, Layer, Layer> turfCostGrid() {
  GridGeometry g;
  g.resolution = 0.1;
  g.origin = Position2(-0.2, -0.2);
  g.width = 30;
  g.height = 25;
  Layer fast = g.makeLayer(1.0f), tall = g.makeLayer(4.0f);
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix)
      if (g.center(ix, iy).x() >= 1.3) fast(ix, iy) = 20.0f;
  return {g, fast, tall};
}

/// One control cycle as the explorer runs it: decide, then advance the robot.
void cycle(Controller& c, Simulator& sim) {
  c.update();
  sim.step();
}

TEST(Controller, FastGaitGetsStuckOnTurfAndTheReflexSwitchesToTall) {
  const auto w = tiny();
  Simulator sim(w, 3, {}, Pose2{Position2(0.525, 1.025), 0.0});
  const Controller::Options o = smallOptions();
  Controller c(sim, o);
  c.useReactiveGaits();
  c.follow(straightLinePath(w->geometry(), {0.525, 1.025}, {2.175, 1.025}));
  std::vector<GaitId> gaits;
  std::vector<Seconds> switches;  // times of gait changes
  Seconds entered_turf = -1, first_stuck = -1;
  while (!c.pathFinished() && sim.now() < 2000) {
    const GaitId before = sim.gait();
    const int events = c.stuckEvents();
    c.update();
    if (c.stuckEvents() > events && first_stuck < 0) {
      first_stuck = sim.now();
      EXPECT_LT(c.stuckDetector().meanSpeed(), 0.05 / 20) << "reflex fired while not stuck";
    }
    if (sim.gait() != before) switches.push_back(sim.now());
    sim.step();
    gaits.push_back(sim.lastMotion().gait);
    if (entered_turf < 0 && sim.truePose().position.x() >= 1.3) entered_turf = sim.now();
  }
  ASSERT_TRUE(c.pathFinished());
  c.update();  // accounts the last step
  ASSERT_GT(entered_turf, 0);
  // Stuck only after a full window of (mostly) turf walking with the fast gait.
  EXPECT_GT(first_stuck, entered_turf + 0.5 * o.cost_window);
  EXPECT_GE(c.stuckEvents(), 2);
  // Gait changes alternate fast → tall → fast …; every tall spell lasts Δt_fallback (but the last,
  // which the end of the path may cut short).
  ASSERT_GE(switches.size(), 3u);
  for (std::size_t i = 0; i + 1 < switches.size(); i += 2)
    EXPECT_NEAR(switches[i + 1] - switches[i], o.fallback_duration, 1e-6);
  // Between tall spells the fast gait needs a full window again.
  for (std::size_t i = 1; i + 1 < switches.size(); i += 2)
    EXPECT_GE(switches[i + 1] - switches[i], o.cost_window - 1e-6);
  EXPECT_GT(c.gaitTimes()[1], 30.0);
  EXPECT_NEAR(c.gaitTimes()[0] + c.gaitTimes()[1], sim.now(), 0.05 + 1e-9);
  EXPECT_NEAR(c.pathLength(), 2.175 - 0.525, 1e-6);
}

TEST(Controller, ForwardSamplingHoldsItsGaitAndEnds) {
  const auto w = tiny();
  Simulator sim(w, 4, {}, Pose2{Position2(1.625, 1.025), 0.0});  // on turf, facing east
  const Controller::Options o = smallOptions();
  Controller c(sim, o);
  c.startForwardSampling(0, w->bounds());  // fast on turf: stuck, but enforced
  EXPECT_TRUE(c.samplingActive());
  EXPECT_EQ(c.enforcedGait(), 0);
  int steps = 0;
  while (c.samplingActive() && sim.now() < 100) {
    cycle(c, sim);
    if (c.samplingActive()) {
      EXPECT_EQ(sim.lastMotion().gait, 0);
    }
    ++steps;
  }
  EXPECT_FALSE(c.samplingActive());
  EXPECT_NEAR(sim.now(), o.sample_duration, 0.05 + 1e-9);
  EXPECT_EQ(c.stuckEvents(), 0);
  EXPECT_FALSE(c.enforcedGait().has_value());
  EXPECT_EQ(sim.remainingPathPoints(), 0u);  // stopped
  EXPECT_NEAR(sim.truePose().position.x() - 1.625, 30 * 0.05 * 0.03, 30 * 0.05 * 0.03 * 0.16);
  EXPECT_NEAR(sim.truePose().position.y(), 1.025, 1e-9);
}

TEST(Controller, ForwardSamplingStopsAtTheBounds) {
  const auto w = tiny();
  Simulator sim(w, 4, {}, Pose2{Position2(0.375, 1.025), 0.0});
  Controller c(sim, smallOptions());
  const Bounds b{0.25, 0.25, 1.0, 1.75};
  EXPECT_NEAR(c.startForwardSampling(0, b), 0.62, 1e-9);  // 2 cm path points up to x = 0.995
  while (c.samplingActive() && sim.now() < 100) cycle(c, sim);
  EXPECT_LT(sim.now(), 15.0);  // 0.625 m at 0.05 m/s, well before Δt_sample = 30 s
  EXPECT_LE(sim.truePose().position.x(), 1.0 + 1e-9);
  EXPECT_GE(sim.truePose().position.x(), 1.0 - 0.021);
  // An `allowed` predicate stops it too (e.g. the map's valid positions).
  c.startForwardSampling(0, w->bounds(), [](const Position2& p) { return p.x() < 0.9; });
  while (c.samplingActive() && sim.now() < 100) cycle(c, sim);
  EXPECT_LE(sim.truePose().position.x(), 1.0 + 1e-9);
}

TEST(Controller, ForwardSamplingTurnsToAHeadingWithRoom) {
  const auto w = tiny();
  // Facing the bounds 0.1 m ahead: east has no room for one observation (2Δt · 0.05 m/s =
  // 0.5 m), nor have ±22.5° .. ±67.5° (the top/bottom bounds are 0.725 m away but the side is
  // 0.1 m); north (+90°, tried before −90°) has 0.725 m.
  Simulator sim(w, 4, {}, Pose2{Position2(0.9, 1.025), 0.0});
  Controller c(sim, smallOptions());
  const Bounds b{0.25, 0.25, 1.0, 1.75};
  const Meters room = c.startForwardSampling(0, b);
  EXPECT_GE(room, 0.5);
  while (c.samplingActive() && sim.now() < 100) cycle(c, sim);
  EXPECT_NEAR(sim.truePose().position.x(), 0.9, 1e-6);
  EXPECT_GT(sim.truePose().position.y(), 1.025 + 0.5);
  EXPECT_LE(sim.truePose().position.y(), 1.75 + 1e-9);
  EXPECT_NEAR(sim.truePose().yaw, M_PI / 2, 1e-6);
  // Nowhere to go: nothing is commanded and the sampling ends at once.
  Simulator boxed(w, 4, {}, Pose2{Position2(0.5, 0.5), 0.0});
  Controller d(boxed, smallOptions());
  EXPECT_EQ(d.startForwardSampling(0, Bounds{0.49, 0.49, 0.51, 0.51}), 0.0);
  EXPECT_FALSE(d.samplingActive());
  EXPECT_FALSE(d.enforcedGait().has_value());
}

TEST(Controller, ForwardSamplingAfterAHeadingItWalksIntoLastsTheSampleDuration) {
  const auto w = tiny();
  // A box ahead leaves no room straight on nor at −22.5°; +22.5° (tried first) passes above it.
  // The hexapod walks straight into a heading change of at most 45° (no turn in place), so the
  // motion walks for Δt_sample from the first step, not Δt_sample + 22.5° / turn_rate.
  Simulator sim(w, 4, {}, Pose2{Position2(0.5, 1.025), 0.0});
  const Controller::Options o = smallOptions();
  Controller c(sim, o);
  const auto outside_box = [](const Position2& p) {
    return !(p.x() >= 0.52 && p.x() <= 0.6 && p.y() >= 0.99 && p.y() <= 1.03);
  };
  EXPECT_GE(c.startForwardSampling(0, w->bounds(), outside_box), 0.5);
  Seconds turned = 0.0;
  while (c.samplingActive() && sim.now() < 100) {
    cycle(c, sim);
    turned += sim.lastMotion().turn_time;
  }
  EXPECT_EQ(turned, 0.0);
  EXPECT_NEAR(sim.truePose().yaw, M_PI / 8, 1e-6);
  EXPECT_NEAR(sim.now(), o.sample_duration, 0.05 + 1e-9);
  // After a turn in place (90°; tall turns at 0.2 rad/s) the walk still lasts Δt_sample (tall
  // walks 0.375 m of the 0.725 m to the bounds in it).
  Simulator turning(w, 4, {}, Pose2{Position2(0.5, 1.025), 0.0});
  Controller d(turning, o);
  EXPECT_GE(d.startForwardSampling(1, w->bounds(), [](const Position2& p) { return p.x() < 0.52; }),
            0.5);
  Seconds walked = 0.0;
  while (d.samplingActive() && turning.now() < 100) {
    cycle(d, turning);
    walked += turning.lastMotion().walk_time;
  }
  EXPECT_NEAR(turning.truePose().yaw, M_PI / 2, 1e-6);
  EXPECT_NEAR(walked, o.sample_duration, 0.05 + 1e-9);
  // The turn ends inside a 0.05 s step, so the end is two steps' rounding from turn + walk.
  EXPECT_NEAR(turning.now(), o.sample_duration + (M_PI / 2) / 0.2, 0.1 + 1e-9);
}

TEST(Controller, CostModelPicksTheGaitOfTheCentreCellByDefault) {
  const auto w = tiny();
  Simulator sim(w, 5, {}, Pose2{Position2(0.525, 1.025), 0.0});
  Controller c(sim, smallOptions());  // gait_footprint_radius = 0 (small profile)
  auto [g, fast, tall] = turfCostGrid();
  c.useCostModel({fast, tall}, g);
  c.follow(straightLinePath(w->geometry(), {0.525, 1.025}, {2.175, 1.025}));
  double switch_x = -1;
  while (!c.pathFinished() && sim.now() < 1000) {
    cycle(c, sim);
    if (switch_x < 0 && sim.gait() == 1) switch_x = sim.truePose().position.x();
  }
  // The cost cell under the centre is turf (centre 1.35 m) from x = 1.3 m on.
  EXPECT_GE(switch_x, 1.3);
  EXPECT_LE(switch_x, 1.3 + 0.05 * 1.15 + 1e-9);
  EXPECT_EQ(sim.gait(), 1);
}

TEST(Controller, CostModelPicksTheGaitOfTheFootprintMax) {
  const auto w = tiny();
  Simulator sim(w, 5, {}, Pose2{Position2(0.525, 1.025), 0.0});
  Parameters paper(Profile::Small);
  paper.set("gait_footprint_radius", -1.0);  // r_robot, as the paper
  Controller c(sim, Controller::Options::fromParameters(paper));
  auto [g, fast, tall] = turfCostGrid();
  fast(0, 0) = kUnknown;  // NaN is ignored
  c.useCostModel({fast, tall}, g);
  EXPECT_EQ(c.policy(), Controller::Policy::CostModel);
  EXPECT_EQ(c.policyGait(), 0);
  c.follow(straightLinePath(w->geometry(), {0.525, 1.025}, {2.175, 1.025}));
  double switch_x = -1;
  while (!c.pathFinished() && sim.now() < 1000) {
    cycle(c, sim);
    if (switch_x < 0 && sim.gait() == 1) switch_x = sim.truePose().position.x();
  }
  // The disc (0.25 m: ±2 cells of 0.1 m) first holds a turf cost cell (centre 1.35 m, x ≥ 1.3)
  // when the robot's cost cell centre is ≥ 1.15 m, i.e. x ≥ 1.1 m.
  EXPECT_GE(switch_x, 1.1);
  EXPECT_LE(switch_x, 1.1 + 0.05 * 1.15 + 1e-9);
  EXPECT_EQ(c.stuckEvents(), 0);  // tall on turf is slow but not stuck
  EXPECT_EQ(sim.gait(), 1);
  // Sizes must match the robot's gaits and the geometry.
  EXPECT_THROW(c.useCostModel({fast}, g), InvalidInput);
  EXPECT_THROW(c.useCostModel({fast, Layer::Zero(3, 3)}, g), InvalidInput);
}

TEST(Controller, EnforcedGaitIsHeldWithoutReflex) {
  const auto w = tiny();
  Simulator sim(w, 6, {}, Pose2{Position2(1.625, 1.025), 0.0});
  Controller c(sim, smallOptions());
  c.enforceGait(0);
  c.follow(straightLinePath(w->geometry(), {1.625, 1.025}, {2.175, 1.025}));
  for (int i = 0; i < 2000; ++i) cycle(c, sim);  // 100 s on turf with the fast gait
  EXPECT_EQ(c.stuckEvents(), 0);
  EXPECT_EQ(sim.gait(), 0);
  c.enforceGait(std::nullopt);
  for (int i = 0; i < 120; ++i) cycle(c, sim);  // now the reflex may act
  EXPECT_EQ(c.stuckEvents(), 1);
  EXPECT_EQ(sim.gait(), 1);
}

}  // namespace
}  // namespace travex::robot
