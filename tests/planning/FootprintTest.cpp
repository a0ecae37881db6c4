#include <gtest/gtest.h>

#include <cmath>

#include "travex/core/Error.hpp"
#include "travex/core/Random.hpp"
#include "travex/planning/Footprint.hpp"

using travex::CellIndex;
using travex::GridGeometry;
using travex::Layer;
using namespace travex::planning;

namespace {

GridGeometry grid(int w, int h, double d = 0.05) {
  GridGeometry g;
  g.resolution = d;
  g.width = w;
  g.height = h;
  return g;
}

// Brute force of the definition: the disc lies inside the grid and covers only passable cells.
Layer bruteValid(const Layer& pass, const GridGeometry& g, double r) {
  Layer out = g.makeLayer(0.0f);
  const int R = static_cast<int>(std::ceil(r / g.resolution)) + 1;
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix) {
      bool ok = true;
      for (int dy = -R; dy <= R && ok; ++dy)
        for (int dx = -R; dx <= R && ok; ++dx) {
          if (std::hypot(dx, dy) * g.resolution > r + 1e-9) continue;
          if (!g.contains(ix + dx, iy + dy)) {
            ok = false;
            continue;
          }
          const float p = pass(ix + dx, iy + dy);
          if (std::isnan(p) || p < 0.5f) ok = false;
        }
      out(ix, iy) = ok ? 1.0f : 0.0f;
    }
  return out;
}

}  // namespace

TEST(Footprint, DiscOffsetsCounts) {
  EXPECT_EQ(discOffsets(0.0, 0.05).size(), 1u);
  EXPECT_EQ(discOffsets(0.049, 0.05).size(), 1u);
  EXPECT_EQ(discOffsets(0.05, 0.05).size(), 5u);  // radius exactly one cell
  EXPECT_EQ(discOffsets(0.05 * std::sqrt(2.0), 0.05).size(), 9u);
  EXPECT_EQ(discOffsets(0.10, 0.05).size(), 13u);
  // r_robot = 0.25 m on 5 cm cells: lattice points in a circle of radius 5 (Gauss circle N(5)).
  EXPECT_EQ(discOffsets(0.25, 0.05).size(), 81u);
  for (const CellIndex& o : discOffsets(0.25, 0.05))
    EXPECT_LE(std::hypot(o.x(), o.y()), 5.0 + 1e-9);
  EXPECT_THROW(discOffsets(-0.1, 0.05), travex::InvalidConfig);
  EXPECT_THROW(discOffsets(0.1, 0.0), travex::InvalidConfig);
}

TEST(Footprint, ValidNearObstacleUnknownAndBorder) {
  const GridGeometry g = grid(21, 21);
  Layer pass = g.makeLayer(1.0f);
  pass(10, 10) = 0.0f;                                     // obstacle
  pass(3, 17) = travex::kUnknown;                          // unknown
  const Layer v = validRobotPositions(pass, g, 0.10, {});  // 2-cell radius
  EXPECT_EQ(v(10, 10), 0.0f);
  EXPECT_EQ(v(12, 10), 0.0f);  // distance 2 = radius: touches
  EXPECT_EQ(v(13, 10), 1.0f);
  EXPECT_EQ(v(11, 11), 0.0f);  // √2 < 2
  EXPECT_EQ(v(12, 11), 1.0f);  // √5 > 2
  EXPECT_EQ(v(3, 15), 0.0f);   // unknown counts like an obstacle
  EXPECT_EQ(v(3, 14), 1.0f);
  // Border: the disc must lie inside the grid.
  EXPECT_EQ(v(1, 5), 0.0f);
  EXPECT_EQ(v(2, 5), 1.0f);
  EXPECT_EQ(v(18, 5), 1.0f);
  EXPECT_EQ(v(19, 5), 0.0f);
  EXPECT_EQ(v(5, 0), 0.0f);
  EXPECT_EQ(v(5, 2), 1.0f);
}

TEST(Footprint, ValidMatchesBruteForceOnRandomGrid) {
  const GridGeometry g = grid(40, 30);
  auto rng = travex::makeRng(7, "footprint-test");
  Layer pass(g.width, g.height);
  for (int i = 0; i < g.size(); ++i) {
    const double u = travex::uniform01(rng);
    pass(i) = u < 0.03 ? 0.0f : (u < 0.05 ? travex::kUnknown : 1.0f);
  }
  for (double r : {0.0, 0.05, 0.07, 0.12, 0.25}) {
    const Layer v = validRobotPositions(pass, g, r);
    const Layer b = bruteValid(pass, g, r);
    for (int i = 0; i < g.size(); ++i) ASSERT_EQ(v(i), b(i)) << "r=" << r << " cell " << i;
  }
}

TEST(Footprint, OwnFootprintCountsAsKnown) {
  const GridGeometry g = grid(30, 30);
  const Layer unknown = g.makeLayer(travex::kUnknown);
  EXPECT_EQ(validRobotPositions(unknown, g, 0.25).sum(), 0.0f);
  const Layer v = validRobotPositions(unknown, g, 0.25, {CellIndex(15, 15)});
  EXPECT_EQ(v(15, 15), 1.0f);
  EXPECT_EQ(v.sum(), 1.0f);  // any other centre's disc reaches an unseen cell
  // Two centres one cell apart: only they are valid.
  const Layer v2 = validRobotPositions(unknown, g, 0.25, {CellIndex(15, 15), CellIndex(16, 15)});
  EXPECT_EQ(v2(16, 15), 1.0f);
  EXPECT_EQ(v2.sum(), 2.0f);
  // The own footprint also clears obstacle cells under the robot (it stands on them).
  Layer pass = g.makeLayer(1.0f);
  pass(15, 17) = 0.0f;
  EXPECT_EQ(validRobotPositions(pass, g, 0.25)(15, 15), 0.0f);
  EXPECT_EQ(validRobotPositions(pass, g, 0.25, {CellIndex(15, 15)})(15, 15), 1.0f);
}

TEST(Footprint, SizeMismatchThrows) {
  const GridGeometry g = grid(10, 12);
  EXPECT_THROW(validRobotPositions(Layer::Ones(12, 10), g, 0.1), travex::InvalidInput);
  EXPECT_THROW(footprintMax(Layer::Ones(12, 10), g, 0.1), travex::InvalidInput);
}

TEST(Footprint, MaxNextToCostlyCell) {
  const GridGeometry g = grid(15, 15);
  Layer c = g.makeLayer(1.0f);
  c(7, 7) = 5.0f;
  const Layer m = footprintMax(c, g, 0.10);  // 2-cell radius
  EXPECT_EQ(m(7, 7), 5.0f);
  EXPECT_EQ(m(9, 7), 5.0f);
  EXPECT_EQ(m(10, 7), 1.0f);
  EXPECT_EQ(m(8, 8), 5.0f);
  EXPECT_EQ(m(9, 8), 1.0f);  // √5 > 2
  EXPECT_EQ(m(0, 0), 1.0f);  // border: max over its in-grid part
}

TEST(Footprint, MaxIgnoresUnknownCells) {
  const GridGeometry g = grid(9, 9);
  Layer c = g.makeLayer(travex::kUnknown);
  c(4, 4) = 2.0f;
  c(6, 4) = 3.0f;
  const Layer m = footprintMax(c, g, 0.05);
  EXPECT_EQ(m(4, 4), 2.0f);
  EXPECT_EQ(m(5, 4), 3.0f);
  EXPECT_EQ(m(4, 5), 2.0f);
  EXPECT_TRUE(std::isnan(m(0, 0)));  // nothing known in its disc
  // Brute force on a random layer with NaNs.
  auto rng = travex::makeRng(3, "footprint-max");
  const GridGeometry g2 = grid(25, 20);
  Layer r(g2.width, g2.height);
  for (int i = 0; i < g2.size(); ++i)
    r(i) = travex::uniform01(rng) < 0.2 ? travex::kUnknown
                                        : static_cast<float>(10.0 * travex::uniform01(rng));
  const Layer mr = footprintMax(r, g2, 0.12);
  for (int iy = 0; iy < g2.height; ++iy)
    for (int ix = 0; ix < g2.width; ++ix) {
      float best = -1.0f;
      for (int dy = -3; dy <= 3; ++dy)
        for (int dx = -3; dx <= 3; ++dx)
          if (std::hypot(dx, dy) * 0.05 <= 0.12 && g2.contains(ix + dx, iy + dy) &&
              !std::isnan(r(ix + dx, iy + dy)))
            best = std::max(best, r(ix + dx, iy + dy));
      if (best < 0.0f)
        EXPECT_TRUE(std::isnan(mr(ix, iy)));
      else
        EXPECT_EQ(mr(ix, iy), best);
    }
}
