#include <gtest/gtest.h>

#include "travex/core/Grid.hpp"

using travex::CellIndex;
using travex::GridGeometry;
using travex::Position2;

TEST(GridGeometry, CellAndCentreRoundTrip) {
  GridGeometry g{0.05, Position2(1.0, -2.0), 40, 20};
  const auto c = g.cellAt(Position2(1.0 + 0.05 * 3.5, -2.0 + 0.05 * 7.2));
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->x(), 3);
  EXPECT_EQ(c->y(), 7);
  EXPECT_NEAR(g.center(*c).x(), 1.0 + 0.175, 1e-12);
  EXPECT_FALSE(g.cellAt(Position2(0.99, 0.0)).has_value());
  EXPECT_EQ(g.linear(3, 7), 7 * 40 + 3);
  EXPECT_TRUE((g.fromLinear(g.linear(3, 7)) == CellIndex(3, 7)).all());
}

TEST(GridGeometry, CoverIntervalKeepsPointsOnCellEdgesInside) {
  // Decimal coordinates on cell edges: -0.5 … 0.3 in steps of 0.05 m with 0.05 m cells. Sized
  // as floor(hi/d) − floor(lo/d) + 1, the grid lost the x = 0.3 column (cellAt gave index W).
  for (const double lattice : {0.0, 0.04}) {
    const travex::LatticeCover c = travex::coverInterval(-0.5, 0.3, 0.05, lattice);
    travex::GridGeometry g;
    g.resolution = 0.05;
    g.origin = travex::Position2(c.origin, c.origin);
    g.width = g.height = static_cast<int>(c.count);
    for (int k = 0; k <= 16; ++k) {
      const double v = -0.5 + 0.05 * k;
      EXPECT_TRUE(g.cellAt(travex::Position2(v, v)).has_value()) << v << " lattice " << lattice;
    }
    // The origin stays on the lattice and the cover is tight (at most one spare cell per end).
    const double steps = (c.origin - lattice) / 0.05;
    EXPECT_NEAR(steps, std::round(steps), 1e-9);
    EXPECT_LE(c.count, 18.0);
  }
  const travex::LatticeCover one = travex::coverInterval(0.3, 0.3, 0.05);
  EXPECT_EQ(one.count, 1.0);
}
