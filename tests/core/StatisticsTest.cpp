#include <gtest/gtest.h>

#include "travex/core/Statistics.hpp"

using travex::mannWhitneyU;
using travex::summarize;

TEST(Statistics, SummaryUsesSampleStd) {
  const auto s = summarize({2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0});
  EXPECT_DOUBLE_EQ(s.mean, 5.0);
  EXPECT_NEAR(s.std, std::sqrt(32.0 / 7.0), 1e-12);
}

TEST(Statistics, MannWhitneyExactSmallSample) {
  // a entirely below b, 3 vs 3: U_a = 0 and P(U <= 0) = 1 / C(6,3) = 1/20.
  const auto r = mannWhitneyU({1, 2, 3}, {4, 5, 6});
  EXPECT_TRUE(r.exact);
  EXPECT_DOUBLE_EQ(r.U, 0.0);
  EXPECT_NEAR(r.p_less, 0.05, 1e-12);
  EXPECT_NEAR(r.p_two_sided, 0.10, 1e-12);
  // Reversed: a above b, the one-sided "less" alternative is not supported.
  const auto q = mannWhitneyU({4, 5, 6}, {1, 2, 3});
  EXPECT_DOUBLE_EQ(q.U, 9.0);
  EXPECT_NEAR(q.p_less, 1.0, 1e-12);
}

TEST(Statistics, MannWhitneyInterleavedIsNotSignificant) {
  const auto r = mannWhitneyU({1, 4, 5, 8}, {2, 3, 6, 7});
  EXPECT_DOUBLE_EQ(r.U, 8.0);  // 16 pairs, median U
  EXPECT_GT(r.p_two_sided, 0.5);
}

TEST(Statistics, MannWhitneyNormalApproximationWithTies) {
  std::vector<double> a, b;
  for (int i = 0; i < 30; ++i) {
    a.push_back(i % 10);
    b.push_back(i % 10 + 3);
  }
  const auto r = mannWhitneyU(a, b);
  EXPECT_FALSE(r.exact);
  EXPECT_LT(r.p_less, 1e-3);
  EXPECT_LT(r.p_two_sided, 2e-3);
}
