#include <gtest/gtest.h>

#include <cmath>

#include "TestWorlds.hpp"
#include "travex/robot/Bump.hpp"
#include "travex/robot/Simulator.hpp"

namespace travex::robot {
namespace {

/// A robot whose pose and contacts the test sets.
class FakeRobot : public RobotInterface {
 public:
  Pose2 pose_;
  std::vector<Position2> contacts_;
  std::vector<Gait> gaits_;
  MotionSample last_;
  void advance() override {}
  Seconds now() const override { return 0.0; }
  Pose2 pose() const override { return pose_; }
  const std::vector<Gait>& gaits() const override { return gaits_; }
  double footprintRadius() const override { return 0.25; }
  double groundElevation() const override { return 0.0; }
  void command(const std::vector<Position2>&, GaitId) override {}
  void setGait(GaitId) override {}
  void turnInPlace(double) override {}
  bool turningInPlace() const override { return false; }
  GaitId gait() const override { return 0; }
  std::size_t remainingPathPoints() const override { return 0; }
  MotionState motionState() const override { return MotionState::Blocked; }
  const MotionSample& lastMotion() const override { return last_; }
  std::vector<Position2> contacts() const override { return contacts_; }
  bool sensorDue() const override { return false; }
  perception::ColoredCloud sense() override { return {}; }
};

GridGeometry map10() {
  GridGeometry g;
  g.resolution = 0.1;
  g.width = 10;
  g.height = 10;
  return g;
}

TEST(BumpedCells, TheContactsCellsOnceEach) {
  FakeRobot r;
  r.pose_ = Pose2{Position2(0.55, 0.55), 0.0};
  // Two contacts in cell (8, 5), one in (7, 7), one outside the map.
  r.contacts_ = {Position2(0.85, 0.55), Position2(0.81, 0.59), Position2(0.75, 0.75),
                 Position2(1.25, 0.55)};
  const auto cells = bumpedCells(r, map10(), 0.25);
  ASSERT_EQ(cells.size(), 2u);
  EXPECT_TRUE((cells[0] == CellIndex(8, 5)).all());
  EXPECT_TRUE((cells[1] == CellIndex(7, 7)).all());
}

TEST(BumpedCells, WithoutContactsTheCellStraightAhead) {
  FakeRobot r;
  r.pose_ = Pose2{Position2(0.55, 0.55), M_PI / 2};  // facing +y
  const auto cells = bumpedCells(r, map10(), 0.25);  // 0.25 + 0.05 ahead: y = 0.85
  ASSERT_EQ(cells.size(), 1u);
  EXPECT_TRUE((cells[0] == CellIndex(5, 8)).all());
  r.pose_ = Pose2{Position2(0.95, 0.55), 0.0};  // ahead is outside the map: nothing
  EXPECT_TRUE(bumpedCells(r, map10(), 0.25).empty());
}

TEST(BumpedCells, ASimulatedWallCornerTouchedSidewaysIsMarked) {
  // A box of obstacle cells x, y ∈ [2.0, 2.4); the robot walks east along y = 1.85, so its
  // footprint (r = 0.25) grazes the box's lower-left corner off its heading.
  const auto w =
      test::share(test::makeWorld(test::exampleSpec(), 40, 40, 0.1, [](const Position2& p) {
        return p.x() > 2.0 && p.x() < 2.4 && p.y() > 2.0 && p.y() < 2.4 ? 0.5 : 0.0;
      }));
  Simulator sim(w, 1, {}, Pose2{Position2(1.05, 1.85), 0.0});
  sim.command({Position2(3.55, 1.85)}, 0);
  for (int i = 0; i < 1200 && sim.motionState() != MotionState::Blocked; ++i) sim.step();
  ASSERT_EQ(sim.motionState(), MotionState::Blocked);
  const auto cells = bumpedCells(sim, w->geometry(), w->robot().footprint_radius);
  ASSERT_FALSE(cells.empty());
  for (const auto& c : cells) EXPECT_LT(w->passability()(c.x(), c.y()), 0.5f) << c.transpose();
  // The cell straight ahead is free ground: the old rule would have marked the wrong cell.
  const Pose2 q = sim.truePose();
  const CellIndex ahead = w->geometry().cellOf(q.position + 0.3 * Position2(1.0, 0.0));
  EXPECT_GE(w->passability()(ahead.x(), ahead.y()), 0.5f);
}

}  // namespace
}  // namespace travex::robot
