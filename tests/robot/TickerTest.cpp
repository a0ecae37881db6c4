// Ticker (Simulator.hpp): the simulated-clock rate keeper, and the Table 4 rates it runs at.

#include <gtest/gtest.h>

#include "travex/robot/Simulator.hpp"

namespace travex::robot {
namespace {

TEST(Ticker, FiresOncePerPeriodAndTable4Rates) {
  Ticker t(5.0);
  int fired = 0;
  for (int i = 0; i < 200; ++i) fired += t.due(i * 0.05);  // 10 s of control steps
  EXPECT_EQ(fired, 50);
  Ticker slow(1.0);
  EXPECT_TRUE(slow.due(0.0));
  EXPECT_FALSE(slow.due(0.5));
  EXPECT_TRUE(slow.due(3.7));  // late: fires once, no burst
  EXPECT_FALSE(slow.due(3.8));
  EXPECT_TRUE(slow.due(4.7));
  const Rates r = Simulator::rates();
  EXPECT_DOUBLE_EQ(r.elevation_mapping, 5.0);
  EXPECT_DOUBLE_EQ(r.spatial_goals, 0.33);
  EXPECT_DOUBLE_EQ(r.cost_measurement, 20.0);
  EXPECT_DOUBLE_EQ(r.cost_learning, 0.1);
  EXPECT_DOUBLE_EQ(r.goal_identification, 0.1);
  EXPECT_DOUBLE_EQ(r.goal_sequence_planning, 1.0);
  EXPECT_DOUBLE_EQ(r.path_planning, 1.0);
}

}  // namespace
}  // namespace travex::robot
