#include <gtest/gtest.h>

#include <cstdint>
#include <set>

#include "travex/core/Random.hpp"

namespace travex {
namespace {

TEST(Random, SplitMix64MatchesTheReferenceFinaliser) {
  // Vigna's splitmix64.c: the first output of a generator seeded with 0 is the finaliser of
  // 0 + 0x9E3779B97F4A7C15 (the published first value of SplitMix64(0)).
  EXPECT_EQ(splitMix64(0), 0xE220A8397B1DCDAFull);
}

TEST(Random, StreamsAreGoldenAndIndependent) {
  // Expected values computed outside the C++ code (python3, from the definitions: FNV-1a 64 of
  // the stream name, SplitMix64, and MT19937-64 written out from Matsumoto & Nishimura, checked
  // against the standard's 10000th output 9981545732273789042 for seed 5489).
  Rng x1 = makeRng(1, "x");
  EXPECT_EQ(x1(), 0xE231719DF41FBB7Bull);
  EXPECT_EQ(x1(), 0x1E07A1B6A75FF23Eull);
  EXPECT_EQ(x1(), 0xA4C3F806AD57DB7Dull);
  Rng y1 = makeRng(1, "y");
  EXPECT_EQ(y1(), 0x3E23BB96B78956E5ull);
  Rng x2 = makeRng(2, "x");
  EXPECT_EQ(x2(), 0xF4AF96AF733DB128ull);
  // The standard generator itself (the C++ standard's required value).
  Rng std_seed(5489u);
  std_seed.discard(9999);
  EXPECT_EQ(std_seed(), 9981545732273789042ull);
  // The same seed and stream reproduce; other streams or seeds do not collide early.
  Rng a = makeRng(7, "camera"), b = makeRng(7, "camera"), c = makeRng(7, "gtsp"),
      d = makeRng(8, "camera");
  std::set<std::uint64_t> seen;
  for (int i = 0; i < 100; ++i) {
    const std::uint64_t va = a();
    EXPECT_EQ(va, b());
    seen.insert(va);
    seen.insert(c());
    seen.insert(d());
  }
  EXPECT_EQ(seen.size(), 300u);
}

TEST(Random, StandardNormalHasUnitMomentsAndUniformIndexStaysInRange) {
  Rng rng = makeRng(3, "normal");
  const int n = 100000;
  double sum = 0.0, sum2 = 0.0, sum4 = 0.0;
  for (int i = 0; i < n; ++i) {
    const double z = standardNormal(rng);
    ASSERT_TRUE(std::isfinite(z));
    sum += z;
    sum2 += z * z;
    sum4 += z * z * z * z;
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  // Standard errors: mean 1/√n = 0.0032, variance √(2/n) = 0.0045, 4th moment √(96/n) = 0.031;
  // bounds at about 5 standard errors (a wrong scale, e.g. σ = 1.1, fails all of them).
  EXPECT_NEAR(mean, 0.0, 0.016);
  EXPECT_NEAR(var, 1.0, 0.023);
  EXPECT_NEAR(sum4 / n, 3.0, 0.16);  // E z⁴ = 3: Gaussian tails, not a uniform of variance 1

  Rng u = makeRng(3, "index");
  std::vector<int> hist(7, 0);
  for (int i = 0; i < 70000; ++i) {
    const std::uint64_t k = uniformIndex(u, 7);
    ASSERT_LT(k, 7u);
    ++hist[k];
  }
  // Each bin expects 10000 ± 93 (binomial σ): every bin is drawn and none is favoured.
  for (int h : hist) EXPECT_NEAR(h, 10000, 500);
  for (int i = 0; i < 1000; ++i) EXPECT_EQ(uniformIndex(u, 1), 0u);
  for (int i = 0; i < 1000; ++i) {
    const double v = uniform01(u);
    ASSERT_GE(v, 0.0);
    ASSERT_LT(v, 1.0);
  }
}

}  // namespace
}  // namespace travex
