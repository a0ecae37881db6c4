#include <gtest/gtest.h>

#include <limits>

#include "LearningTestHelpers.hpp"
#include "travex/core/Error.hpp"
#include "travex/learning/DescriptorTable.hpp"

using travex::GridGeometry;
using travex::Layer;
using travex::Position2;
using travex::learning::DescriptorTable;
namespace lt = travex::learning::test;

TEST(DescriptorTable, GathersFullyDescribedCells) {
  const GridGeometry g{0.05, Position2::Zero(), 5, 4};
  std::vector<Layer> bins = lt::makeDescriptorLayers(g, [](int ix, int iy) -> Eigen::VectorXf {
    if (ix == 0) return Eigen::VectorXf();  // undescribed column
    return lt::pureBin((ix + iy) % 9);
  });
  bins[3](2, 1) = std::numeric_limits<float>::quiet_NaN();  // one NaN bin: not a descriptor
  const DescriptorTable t = DescriptorTable::fromLayers(g, bins);
  EXPECT_EQ(t.size(), 4u * 4u - 1u);
  EXPECT_EQ(t.dimension(), 9);
  EXPECT_FALSE(t.described(g.linear(0, 2)));
  EXPECT_FALSE(t.described(g.linear(2, 1)));
  EXPECT_EQ(t.columnOf(-1), -1);
  EXPECT_EQ(t.columnOf(g.size()), -1);
  const int col = t.columnOf(g.linear(3, 2));
  ASSERT_GE(col, 0);
  EXPECT_EQ(t.cells()[static_cast<std::size_t>(col)], g.linear(3, 2));
  EXPECT_EQ(t.descriptor(col), lt::pureBin(5).cast<double>());
  for (std::size_t i = 1; i < t.size(); ++i) EXPECT_LT(t.cells()[i - 1], t.cells()[i]);
}

TEST(DescriptorTable, WrongLayerCountOrSizeIsInvalidInput) {
  const GridGeometry g{0.05, Position2::Zero(), 5, 4};
  std::vector<Layer> bins = lt::makeDescriptorLayers(g, [](int, int) { return lt::pureBin(0); });
  std::vector<Layer> eight(bins.begin(), bins.begin() + 8);
  EXPECT_THROW(DescriptorTable::fromLayers(g, eight), travex::InvalidInput);
  bins[4] = Layer::Zero(4, 5);  // transposed
  try {
    (void)DescriptorTable::fromLayers(g, bins);
    ADD_FAILURE() << "no exception";
  } catch (const travex::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("descriptor_4"), std::string::npos) << e.what();
  }
}

TEST(DescriptorTable, AccessorOverloadAvoidsCopies) {
  const GridGeometry g{0.05, Position2::Zero(), 6, 3};
  const std::vector<Layer> bins =
      lt::makeDescriptorLayers(g, [](int ix, int) { return lt::pureBin(ix % 9); });
  const DescriptorTable a = DescriptorTable::fromLayers(g, bins);
  const DescriptorTable b = DescriptorTable::fromLayers(
      g, [&](int bin) -> const Layer& { return bins[static_cast<std::size_t>(bin)]; });
  EXPECT_EQ(a.cells(), b.cells());
  EXPECT_EQ(a.values(), b.values());
}
