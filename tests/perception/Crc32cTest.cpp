#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "travex/core/Random.hpp"
#include "travex/perception/Crc32c.hpp"

using travex::perception::crc32c;
using travex::perception::crc32cHardwareAvailable;
using travex::perception::crc32cPortable;

namespace {

std::uint32_t bitwiseReference(const std::vector<unsigned char>& data) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (unsigned char b : data) {
    c ^= b;
    for (int i = 0; i < 8; ++i) c = (c & 1u) ? (c >> 1) ^ 0x82F63B78u : c >> 1;
  }
  return ~c;
}

}  // namespace

TEST(Crc32c, CheckValue) {
  const std::string s = "123456789";
  EXPECT_EQ(crc32c(s.data(), s.size()), 0xE3069283u);
  EXPECT_EQ(crc32cPortable(s.data(), s.size()), 0xE3069283u);
  EXPECT_EQ(crc32c(nullptr, 0), 0u);
}

TEST(Crc32c, Rfc3720Vectors) {
  // RFC 3720 appendix B.4 (iSCSI) test patterns.
  std::vector<unsigned char> zeros(32, 0x00), ones(32, 0xFF), up(32), down(32);
  for (int i = 0; i < 32; ++i) {
    up[i] = static_cast<unsigned char>(i);
    down[i] = static_cast<unsigned char>(31 - i);
  }
  for (auto f : {crc32c, crc32cPortable}) {
    EXPECT_EQ(f(zeros.data(), zeros.size(), 0), 0x8A9136AAu);
    EXPECT_EQ(f(ones.data(), ones.size(), 0), 0x62A8AB43u);
    EXPECT_EQ(f(up.data(), up.size(), 0), 0x46DD794Eu);
    EXPECT_EQ(f(down.data(), down.size(), 0), 0x113FDB5Cu);
  }
}

TEST(Crc32c, ImplementationsAgreeWithBitwiseDefinitionAndChain) {
  auto rng = travex::makeRng(7, "crc32c");
  for (std::size_t n : {1u, 3u, 7u, 8u, 9u, 15u, 64u, 1020u, 4099u}) {
    std::vector<unsigned char> data(n);
    for (auto& b : data) b = static_cast<unsigned char>(travex::uniformIndex(rng, 256));
    const std::uint32_t want = bitwiseReference(data);
    EXPECT_EQ(crc32cPortable(data.data(), n), want) << n;
    EXPECT_EQ(crc32c(data.data(), n), want) << n << (crc32cHardwareAvailable() ? " (SSE4.2)" : "");
    const std::size_t cut = n / 3;
    EXPECT_EQ(crc32c(data.data() + cut, n - cut, crc32c(data.data(), cut)), want) << n;
    EXPECT_EQ(crc32cPortable(data.data() + cut, n - cut, crc32cPortable(data.data(), cut)), want);
  }
}
