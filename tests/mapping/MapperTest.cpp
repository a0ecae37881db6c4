#include <gtest/gtest.h>

#include "travex/core/Error.hpp"
#include "travex/mapping/Mapper.hpp"

using travex::GridGeometry;
using travex::Parameters;
using travex::Position2;
using travex::Rgb8;
using travex::mapping::ColorQuantizer;
using travex::mapping::Mapper;
using travex::perception::ColoredCloud;

namespace {

/// Flat ground z = 0 over 2 m × 2 m with a 0.4 m box at [1.0, 1.3]², 4 points per 5 cm cell,
/// seen from (0.2, 0.2, 0.5); gray ground, red box.
ColoredCloud scene() {
  ColoredCloud c;
  c.sensor_origin = {0.2, 0.2, 0.5};
  c.stamp = 1.0;
  for (int i = 0; i < 80; ++i)
    for (int j = 0; j < 80; ++j) {
      const double x = 0.0125 + 0.025 * i, y = 0.0125 + 0.025 * j;
      const bool box = x >= 1.0 && x < 1.3 && y >= 1.0 && y < 1.3;
      c.points.emplace_back(x, y, box ? 0.4 : 0.0);
      c.colors.push_back(box ? Rgb8{170, 60, 50} : Rgb8{135, 135, 132});
    }
  return c;
}

}  // namespace

TEST(Mapper, IntegrateUpdatesGridAndOctree) {
  const GridGeometry g{0.05, Position2::Zero(), 40, 40};
  Parameters params;
  Mapper mapper(g, params, true);
  ASSERT_NE(mapper.octree(), nullptr);
  const auto cloud = scene();
  EXPECT_EQ(mapper.integrate(cloud, {}, -1.0), cloud.size());
  mapper.finish();
  const auto& grid = mapper.grid();
  EXPECT_EQ(grid.knownCount(), 1600u);
  EXPECT_NEAR(grid.elevation()(5, 5), 0.0f, 1e-6f);
  EXPECT_NEAR(grid.elevation()(22, 22), 0.4f, 1e-6f);
  // Constant scan variance 1.6e-5 over 4 points: 4e-6, clamped to the 9e-6 minimum.
  EXPECT_FLOAT_EQ(grid.elevationVariance()(5, 5), 9e-6f);
  EXPECT_EQ(grid.passability()(5, 5), 1.0f);
  EXPECT_EQ(grid.passability()(20, 20), 0.0f);  // box edge
  EXPECT_EQ(grid.passability()(19, 20), 0.0f);  // ground next to it
  EXPECT_EQ(grid.passability()(22, 22), 1.0f);  // box top
  const int gray = ColorQuantizer::quantize({135, 135, 132});
  EXPECT_FLOAT_EQ(grid.descriptor(gray)(5, 5), 1.0f);
  EXPECT_GT(mapper.octree()->nodeCount(), 0u);
  EXPECT_GT(*mapper.octree()->occupancy({1.1, 1.1, 0.41}), 0.5);
}

TEST(Mapper, MaxRangeAppliesToGridAndOctree) {
  const GridGeometry g{0.05, Position2::Zero(), 40, 40};
  Mapper mapper(g, Parameters(), true);
  const auto cloud = scene();
  const std::size_t inside = mapper.integrate(cloud, std::vector<float>(cloud.size(), 1e-4f), 1.0);
  EXPECT_LT(inside, cloud.size());
  EXPECT_GT(inside, 0u);
  mapper.finish();
  // (1.9, 1.9) is 2.4 m from the sensor: not in the grid, not occupied in the octree.
  EXPECT_FALSE(mapper.grid().isKnown(38, 38));
  EXPECT_TRUE(mapper.grid().isKnown(4, 4));
  EXPECT_FALSE(mapper.octree()->occupancy({1.9125, 1.9125, 0.0}).value_or(0.0) > 0.5);
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix)
      if (mapper.grid().isKnown(ix, iy)) {
        const auto p = g.center(ix, iy);
        EXPECT_LE(std::hypot(p.x() - 0.2, p.y() - 0.2), 1.0 + 0.05) << ix << "," << iy;
      }
}

TEST(Mapper, WithoutOctreeAndBadVariances) {
  const GridGeometry g{0.05, Position2::Zero(), 10, 10};
  Mapper mapper(g, Parameters(), false);
  EXPECT_EQ(mapper.octree(), nullptr);
  const auto cloud = scene();
  EXPECT_THROW(mapper.integrate(cloud, {1e-4f, 1e-4f}, -1.0), travex::InvalidInput);
  EXPECT_EQ(mapper.integrate(cloud, {}, -1.0), 400u);  // 10 × 10 cells of 4 points inside
  const Mapper copy = mapper;
  EXPECT_EQ(copy.grid().knownCount(), 100u);
}

TEST(Mapper, TheChunksOfOneScanGiveTheGridOfTheWholeScan) {
  // A reader delivers a big scan in chunks of 2^20 points. The end-of-cloud variance clamp
  // (method-notes §1) ran after every chunk, so a cell fused in two chunks came out different
  // from the same scan in one piece. Here: a cell gets two points (variance 8e-6, below the
  // 9e-6 minimum) in the first chunk and a third, 2 mm higher, in the second.
  const GridGeometry g{0.05, Position2::Zero(), 4, 4};
  const Parameters params;
  auto cloud = [](std::vector<double> z) {
    ColoredCloud c;
    c.sensor_origin = {0.1, 0.1, 1.0};
    c.stamp = 1.0;
    for (double h : z) c.points.emplace_back(0.06, 0.06, h);
    return c;
  };
  Mapper whole(g, params, false);
  (void)whole.integrate(cloud({0.0, 0.0, 0.002}), {}, -1.0);
  whole.finish();
  Mapper chunked(g, params, false);
  (void)chunked.integrate(cloud({0.0, 0.0}), {}, -1.0, std::size_t{0});
  (void)chunked.integrate(cloud({0.002}), {}, -1.0, std::size_t{0});
  chunked.finish();
  EXPECT_EQ(chunked.grid().elevation()(1, 1), whole.grid().elevation()(1, 1));
  EXPECT_EQ(chunked.grid().elevationVariance()(1, 1), whole.grid().elevationVariance()(1, 1));
  // Without a scan id every cloud is a whole scan, clamped at once: the old, different result.
  Mapper separate(g, params, false);
  (void)separate.integrate(cloud({0.0, 0.0}), {}, -1.0);
  (void)separate.integrate(cloud({0.002}), {}, -1.0);
  separate.finish();
  EXPECT_NE(separate.grid().elevation()(1, 1), whole.grid().elevation()(1, 1));
  // A new scan closes the previous one first.
  Mapper two(g, params, false);
  (void)two.integrate(cloud({0.0, 0.0}), {}, -1.0, std::size_t{0});
  (void)two.integrate(cloud({0.002}), {}, -1.0, std::size_t{1});
  two.finish();
  EXPECT_EQ(two.grid().elevation()(1, 1), separate.grid().elevation()(1, 1));
}
