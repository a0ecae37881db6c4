#include <gtest/gtest.h>

#include <cmath>

#include "TestWorlds.hpp"
#include "travex/robot/Collision.hpp"

namespace travex::robot {
namespace {

/// 3 m × 2 m, a 0.5 m wall at x ∈ [2.0, 2.1) for y < 1.2 (obstacle cells: x ∈ [1.95, 2.15),
/// y < 1.25).
World wallWorld(double res = 0.05, double radius = 0.25) {
  WorldSpec s = test::exampleSpec();
  s.robot.footprint_radius = radius;
  const int W = static_cast<int>(std::lround(3.0 / res)),
            H = static_cast<int>(std::lround(2.0 / res));
  return test::makeWorld(s, W, H, res, [](const Position2& p) {
    return p.x() > 2.0 && p.x() < 2.1 && p.y() < 1.2 ? 0.5 : 0.0;
  });
}

TEST(FootprintCollision, ValidPositionsAndMovesBetweenThemNeverCollide) {
  for (const auto& [res, radius] :
       {std::pair{0.05, 0.25}, std::pair{0.10, 0.40}, std::pair{0.05, 0.12}}) {
    const World w = wallWorld(res, radius);
    const FootprintCollision col(w);
    EXPECT_LT(col.radius(), radius);
    EXPECT_GT(col.radius(), radius - 0.5 * res);
    const GridGeometry& g = w.geometry();
    int valid = 0, invalid_colliding = 0, invalid = 0;
    for (int iy = 0; iy < g.height; ++iy)
      for (int ix = 0; ix < g.width; ++ix) {
        const bool v = w.validPositions()(ix, iy) > 0.5f;
        if (!v) {
          ++invalid;
          invalid_colliding += col.collides(g.center(ix, iy));
          continue;
        }
        ++valid;
        EXPECT_FALSE(col.collides(g.center(ix, iy))) << ix << "," << iy;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            if (!g.contains(ix + dx, iy + dy) || w.validPositions()(ix + dx, iy + dy) < 0.5f)
              continue;
            EXPECT_DOUBLE_EQ(col.freeFraction(g.center(ix, iy), g.center(ix + dx, iy + dy)), 1.0);
          }
      }
    EXPECT_GT(valid, 100);
    // Invalid positions whose disc holds an obstacle centre well inside the collision radius
    // collide; only the thin tolerance band does not.
    EXPECT_GT(invalid_colliding, 0.8 * invalid) << res << " " << radius;
  }
}

TEST(FootprintCollision, StopsAtTheWallAndAtTheImageEdge) {
  const World w = wallWorld();
  const FootprintCollision col(w);
  // First obstacle cell centre of the wall's west side: x = 1.975 (the cell before the wall).
  const Position2 from(1.0, 0.825), to(2.6, 0.825);  // along a row of cell centres
  const double s = col.freeFraction(from, to);
  ASSERT_LT(s, 1.0);
  const double stop_x = from.x() + s * (to.x() - from.x());
  EXPECT_NEAR(stop_x, 1.975 - col.radius(), 1e-3);
  EXPECT_FALSE(col.collides(Position2(stop_x - 1e-4, 0.825)));
  EXPECT_TRUE(col.collides(Position2(stop_x + 2e-3, 0.825)));
  // Off a row of centres the contact comes later: the disc meets the rows at y ± 0.025.
  const double s2 = col.freeFraction(Position2(1.0, 0.8), Position2(2.6, 0.8));
  EXPECT_NEAR(1.0 + s2 * 1.6, 1.975 - std::sqrt(std::pow(col.radius(), 2) - 0.025 * 0.025), 1e-4);
  // Above the wall's end (obstacle rows up to y = 1.225) the way is free, 0.4 m from both sides.
  EXPECT_DOUBLE_EQ(col.freeFraction(Position2(1.0, 1.625), Position2(2.6, 1.625)), 1.0);
  // The image edge: the first cells outside have centres at y = −0.025.
  const double se = col.freeFraction(Position2(1.0, 0.8), Position2(1.0, -1.0));
  EXPECT_NEAR(0.8 + se * (-1.8), -0.025 + col.radius(), 1e-3);
  // A disc already in collision may leave, not go deeper.
  EXPECT_DOUBLE_EQ(col.freeFraction(Position2(1.9, 0.8), Position2(1.0, 0.8)), 1.0);
  EXPECT_DOUBLE_EQ(col.freeFraction(Position2(1.9, 0.8), Position2(2.0, 0.8)), 0.0);
  EXPECT_GE(col.boxCount(), 5u);
}

}  // namespace
}  // namespace travex::robot
