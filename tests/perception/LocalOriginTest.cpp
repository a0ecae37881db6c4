#include <gtest/gtest.h>

#include <cmath>

#include "travex/perception/LocalOrigin.hpp"

namespace travex::perception {
namespace {

Eigen::AlignedBox3d box(Eigen::Vector3d a, Eigen::Vector3d b) { return Eigen::AlignedBox3d(a, b); }

TEST(LocalOrigin, OnlyLargeXOrYTriggersTheShift) {
  EXPECT_FALSE(needsLocalOrigin(box({-9999, -9999, -1e6}, {9999, 9999, 1e6})));  // z never counts
  EXPECT_TRUE(needsLocalOrigin(box({0, 0, 0}, {10001, 1, 1})));
  EXPECT_TRUE(needsLocalOrigin(box({0, -10001, 0}, {1, 1, 1})));
  EXPECT_FALSE(needsLocalOrigin(Eigen::AlignedBox3d()));  // empty
  const auto small = box({0, 0, 0}, {100, 100, 5});
  EXPECT_EQ(chooseLocalOrigin(small, small, 0.05), Eigen::Vector3d::Zero());
}

// The first input's centre, rounded to the cell, z = 0; triggered by any input.
TEST(LocalOrigin, FirstInputCentreRoundedToTheCell) {
  const auto first = box({636000.0, 848000.0, 400.0}, {638024.52, 850056.61, 450.0});
  const auto all = box({636000.0, 848000.0, 400.0}, {640000.0, 851000.0, 460.0});
  const Eigen::Vector3d o = chooseLocalOrigin(first, all, 0.05);
  EXPECT_NEAR(o.x(), 637012.25, 1e-9);  // centre 637012.26 → nearest multiple of 0.05
  EXPECT_NEAR(o.y(), 849028.30, 1e-9);  // centre 849028.305 → 849028.30 or .31 within rounding
  EXPECT_EQ(o.z(), 0.0);
  EXPECT_NEAR(std::remainder(o.x(), 0.05), 0.0, 1e-9);
  // A small first input still gets shifted when a later one is georeferenced.
  const auto near_zero = box({-5, -5, 0}, {5, 5, 1});
  const Eigen::Vector3d o2 = chooseLocalOrigin(near_zero, box({-5, -5, 0}, {6e5, 5, 1}), 0.1);
  EXPECT_EQ(o2, Eigen::Vector3d::Zero());  // the first input's centre (0, 0) rounded
  const Eigen::Vector3d o3 = chooseLocalOrigin(box({9e5, 9e5, 0}, {9e5 + 1, 9e5 + 3, 1}),
                                               box({0, 0, 0}, {1e6, 1e6, 1}), 1.0);
  EXPECT_EQ(o3, Eigen::Vector3d(9e5 + 1, 9e5 + 2, 0));  // halves round away from zero
  // The value is the double nearest the decimal, so it prints as written (warsaw_small.las's
  // 485159.55 printed as 485159.55000000005).
  const Eigen::Vector3d o4 =
      chooseLocalOrigin(box({485159.5, 674563.5, 0}, {485159.6, 674563.7, 1}),
                        box({485159.5, 674563.5, 0}, {485159.6, 674563.7, 1}), 0.05);
  EXPECT_EQ(o4.x(), 485159.55);
  EXPECT_EQ(o4.y(), 674563.6);
}

}  // namespace
}  // namespace travex::perception
