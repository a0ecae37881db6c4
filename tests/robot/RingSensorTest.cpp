#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "TestWorlds.hpp"
#include "travex/robot/RingSensor.hpp"

namespace travex::robot {
namespace {

/// 4 m × 4 m flat ground with a wall of height `h` at x ∈ [2.0, 2.2) across the world; a ring of
/// range 3 m mounted 0.30 m high.
std::shared_ptr<const World> world(double h) {
  return test::share(
      test::makeWorld(test::exampleSpec(SensorType::Ring), 40, 40, 0.1,
                      [h](const Position2& p) { return p.x() > 2.0 && p.x() < 2.2 ? h : 0.0; }));
}

std::set<int> returnedCells(const World& w, const perception::ColoredCloud& c) {
  std::set<int> cells;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const CellIndex cell = w.geometry().cellOf(c.points[i].head<2>());
    // Each return is exactly a cell centre at the cell's elevation, with the cell's colour.
    EXPECT_LT((c.points[i].head<2>() - w.geometry().center(cell)).norm(), 1e-9);
    EXPECT_DOUBLE_EQ(c.points[i].z(), w.elevation()(cell.x(), cell.y()));
    EXPECT_EQ(c.colors[i], w.color(cell.x(), cell.y()));
    cells.insert(w.geometry().linear(cell));
  }
  EXPECT_EQ(cells.size(), c.size());  // one return per cell
  return cells;
}

TEST(RingSensor, ReturnsVisibleCellCentresOnlyBehindATallWall) {
  // Taller than the sensor: hides everything behind it and its own far column. Every cell of its
  // near column (x ∈ [2.0, 2.1)) within range is seen by its face, however obliquely: the pinhole
  // camera's rays see a wall's face at any angle, and so does the ring.
  const auto w = world(1.0);
  RingSensor ring(w, std::make_shared<const TerrainScene>(*w), 1);
  const Pose2 pose{Position2(0.55, 2.05), 1.0};
  const auto cloud = ring.sense(pose, 3.0);
  EXPECT_DOUBLE_EQ(cloud.stamp, 3.0);
  const Position3 o = ring.origin(pose);
  EXPECT_EQ(cloud.sensor_origin, o);
  std::set<int> got = returnedCells(*w, cloud);
  std::set<int> expected;
  const GridGeometry& g = w->geometry();
  int oblique = 0;  // near-face cells more than 45° off the wall's normal
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix) {
      const Position2 c = g.center(ix, iy);
      const Position3 p(c.x(), c.y(), w->elevation()(ix, iy));
      if ((p - o).norm() > 3.0 || c.x() > 2.1) continue;
      if (c.x() > 2.0 && std::abs(c.y() - o.y()) > c.x() - o.x()) ++oblique;
      expected.insert(g.linear(ix, iy));
    }
  EXPECT_GT(oblique, 0);
  EXPECT_EQ(got, expected);
  // Points are ordered by cell index.
  for (std::size_t i = 1; i < cloud.size(); ++i)
    EXPECT_LT(g.linear(g.cellOf(cloud.points[i - 1].head<2>())),
              g.linear(g.cellOf(cloud.points[i].head<2>())));
}

TEST(RingSensor, LowWallCastsTheAnalyticShadow) {
  const double h = 0.2;  // below the 0.30 m sensor
  const auto w = world(h);
  RingSensor ring(w, std::make_shared<const TerrainScene>(*w), 1);
  const Pose2 pose{Position2(0.55, 2.05), 0.0};
  const Position3 o = ring.origin(pose);
  const std::set<int> got = returnedCells(*w, ring.sense(pose, 0));
  const GridGeometry& g = w->geometry();
  int checked = 0, shadowed = 0;
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix) {
      const Position2 c = g.center(ix, iy);
      const Position3 p(c.x(), c.y(), w->elevation()(ix, iy));
      if ((p - o).norm() > 3.0) continue;
      // The segment o → p clears the wall when it is above h where it leaves the wall
      // (x = 2.2; heights fall monotonically along the segment); wall-top cells are visible.
      bool visible = true;
      double margin = 1.0;
      if (c.x() > 2.2) {
        const double s = (2.2 - o.x()) / (p.x() - o.x());
        const double z = o.z() + s * (p.z() - o.z());
        visible = z > h;
        margin = std::abs(z - h);
      }
      if (margin < 2e-3) continue;  // too close to call in float
      ++checked;
      shadowed += !visible;
      EXPECT_EQ(got.count(g.linear(ix, iy)) == 1, visible) << ix << "," << iy;
    }
  EXPECT_GT(checked, 1000);
  EXPECT_GT(shadowed, 50);
}

TEST(RingSensor, SameSeedSameCloud) {
  WorldSpec s = test::exampleSpec(SensorType::Ring);
  s.robot.sensor.depth_noise = DepthNoise{0.001, 0.002, 0.0};
  const auto w = test::share(test::makeWorld(s, 30, 30, 0.1, [](const Position2&) { return 0.0; }));
  auto scene = std::make_shared<const TerrainScene>(*w);
  RingSensor a(w, scene, 5), b(w, scene, 5), c(w, scene, 6);
  const Pose2 pose{Position2(1.5, 1.5), 0.0};
  const auto ca = a.sense(pose, 0), cb = b.sense(pose, 0), cc = c.sense(pose, 0);
  ASSERT_EQ(ca.size(), cb.size());
  EXPECT_EQ(ca.points, cb.points);
  EXPECT_NE(ca.points, cc.points);
  EXPECT_GT(ca.size(), 600u);
}

}  // namespace
}  // namespace travex::robot
