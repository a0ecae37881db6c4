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
  EXPECT_TRUE(r.exact);
  // Of the C(8,4) = 70 equally likely rank sets of a, 39 have U ≤ 8 (the null distribution of
  // 4 vs 4 is symmetric about 8 and 8 of the 70 sets have U = 8: (70 + 8) / 2; enumerated in
  // python3). Two-sided: min(1, 2 · 39/70) = 1.
  EXPECT_NEAR(r.p_less, 39.0 / 70.0, 1e-12);
  EXPECT_DOUBLE_EQ(r.p_two_sided, 1.0);
}

TEST(Statistics, MannWhitneyNormalApproximationWithTies) {
  std::vector<double> a, b;
  for (int i = 0; i < 30; ++i) {
    a.push_back(i % 10);
    b.push_back(i % 10 + 3);
  }
  const auto r = mannWhitneyU(a, b);
  EXPECT_FALSE(r.exact);
  // By hand: U_a>b = 220.5 of 900 pairs (μ = 450). 60 values in 13 tie groups (0–2 and 10–12
  // three times, 3–9 six times): Σ(t³ − t) = 6·24 + 7·210 = 1614, σ² = 900/12 · (61 − 1614/3540)
  // = 4540.805, z = (220.5 − 450 + ½)/σ = −3.3984, Φ(z) = 3.3896e-4; two-sided 2Φ(z). Without
  // the tie correction (σ² = 4575) p_less would be 3.5507e-4, outside the bound below.
  EXPECT_DOUBLE_EQ(r.U, 220.5);
  EXPECT_NEAR(r.p_less, 3.38959e-4, 2e-9);
  EXPECT_NEAR(r.p_two_sided, 6.77918e-4, 4e-9);
}
