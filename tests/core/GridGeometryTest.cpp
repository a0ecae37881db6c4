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
