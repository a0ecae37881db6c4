// formatNumber: the numbers of error messages.

#include <gtest/gtest.h>

#include <limits>

#include "travex/core/Format.hpp"

using travex::formatNumber;

TEST(FormatNumber, ShortestReadableForm) {
  EXPECT_EQ(formatNumber(1.0), "1");
  EXPECT_EQ(formatNumber(0.25), "0.25");
  EXPECT_EQ(formatNumber(-3.5), "-3.5");
  EXPECT_EQ(formatNumber(2e7), "2e+07");
  EXPECT_EQ(formatNumber(1.0 / 3.0), "0.333333");
  EXPECT_EQ(formatNumber(1.0 / 3.0, 12), "0.333333333333");
  EXPECT_EQ(formatNumber(std::numeric_limits<double>::infinity()), "inf");
}
