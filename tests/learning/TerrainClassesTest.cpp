#include <gtest/gtest.h>

#include "LearningTestHelpers.hpp"
#include "travex/core/Error.hpp"
#include "travex/learning/TerrainClasses.hpp"

using travex::GridGeometry;
using travex::IntLayer;
using travex::Position2;
using travex::learning::DescriptorTable;
using travex::learning::kNoClass;
using travex::learning::TerrainClass;
using travex::learning::TerrainClasses;
namespace lt = travex::learning::test;

namespace {
constexpr int A = 3, B = 7;  // class ids
}

TEST(TerrainClasses, Eq17AssignsTheNearestPrototype) {
  const GridGeometry g{0.05, Position2::Zero(), 4, 1};
  Eigen::VectorXf mix = 0.3f * lt::pureBin(0) + 0.7f * lt::pureBin(2);
  const auto bins = lt::makeDescriptorLayers(g, [&](int ix, int) -> Eigen::VectorXf {
    if (ix == 0) return lt::pureBin(0);
    if (ix == 1) return lt::pureBin(2);
    if (ix == 2) return mix;
    return Eigen::VectorXf();  // undescribed
  });
  const DescriptorTable table = DescriptorTable::fromLayers(g, bins);
  std::vector<TerrainClass> classes(2);
  classes[0].id = A;
  classes[0].prototype = lt::pureBin(0).cast<double>();
  classes[1].id = B;
  classes[1].prototype = lt::pureBin(2).cast<double>();
  const IntLayer t = TerrainClasses::assign(table, classes);
  EXPECT_EQ(t(0, 0), A);
  EXPECT_EQ(t(1, 0), B);
  EXPECT_EQ(t(2, 0), B);  // closer to bin 2
  EXPECT_EQ(t(3, 0), kNoClass);
  classes[1].prototype = Eigen::VectorXd::Zero(3);
  EXPECT_THROW(TerrainClasses::assign(table, classes), travex::InvalidInput);
}

TEST(TerrainClasses, ErosionRemovesATwoCellWideStripe) {
  IntLayer labels = IntLayer::Constant(20, 16, A);
  labels.block(9, 0, 2, 16).setConstant(B);  // columns 9 and 10
  const IntLayer eroded = TerrainClasses::erode(labels, 2);
  EXPECT_EQ((eroded == B).count(), 0);
  // A survives only two cells away from B and from the grid border.
  for (int x = 0; x < 20; ++x)
    for (int y = 0; y < 16; ++y) {
      const bool interior = x >= 2 && x <= 17 && y >= 2 && y <= 13 && (x <= 6 || x >= 13);
      EXPECT_EQ(eroded(x, y), interior ? A : kNoClass) << x << "," << y;
    }
  // Dilation absorbs the stripe into its surroundings: everything is A again.
  const IntLayer described = IntLayer::Ones(20, 16);
  const IntLayer dilated = TerrainClasses::dilate(eroded, described, 3, 2, {{A, 1.0}, {B, 5.0}});
  EXPECT_EQ((dilated == A).count(), 20 * 16);
}

TEST(TerrainClasses, DilationRestoresBoundaries) {
  IntLayer labels = IntLayer::Constant(24, 12, A);
  labels.block(12, 0, 12, 12).setConstant(B);  // right half
  labels(5, 5) = kNoClass;                     // an undescribed cell stays ∅
  IntLayer described = IntLayer::Ones(24, 12);
  described(5, 5) = 0;
  const IntLayer eroded = TerrainClasses::erode(labels, 2);
  const IntLayer planning = TerrainClasses::dilate(eroded, described, 3, 2, {{A, 1.0}, {B, 5.0}});
  EXPECT_TRUE((planning == labels).all());
}

TEST(TerrainClasses, DilationTiesGoToTheHigherPredictedCost) {
  IntLayer labels(5, 1);
  labels << A, A, kNoClass, B, B;
  const IntLayer described = IntLayer::Ones(5, 1);
  EXPECT_EQ(TerrainClasses::dilate(labels, described, 1, 2, {{A, 1.0}, {B, 5.0}})(2, 0), B);
  EXPECT_EQ(TerrainClasses::dilate(labels, described, 1, 2, {{A, 6.0}, {B, 5.0}})(2, 0), A);
  // Equal costs: the lower id.
  EXPECT_EQ(TerrainClasses::dilate(labels, described, 1, 2, {{A, 2.0}, {B, 2.0}})(2, 0), A);
  // The majority beats the cost.
  labels << A, A, kNoClass, B, kNoClass;
  EXPECT_EQ(TerrainClasses::dilate(labels, described, 1, 2, {{A, 1.0}, {B, 5.0}})(2, 0), A);
}

TEST(TerrainClasses, UpdateComputesAssignedAndLearningLayers) {
  const GridGeometry g{0.05, Position2::Zero(), 30, 20};
  const auto bins = lt::makeDescriptorLayers(
      g, [&](int ix, int) { return ix < 15 ? lt::pureBin(0) : lt::pureBin(2); });
  const DescriptorTable table = DescriptorTable::fromLayers(g, bins);
  std::vector<TerrainClass> classes(2);
  classes[0].id = A;
  classes[0].prototype = lt::pureBin(0).cast<double>();
  classes[1].id = B;
  classes[1].prototype = lt::pureBin(2).cast<double>();
  TerrainClasses tc;  // Table 3: erode 2, dilate 3 × 5×5
  tc.update(table, classes);
  EXPECT_EQ((tc.assigned() == A).count(), 15 * 20);
  EXPECT_EQ(tc.learning()(14, 10), kNoClass);  // boundary eroded
  EXPECT_EQ(tc.learning()(12, 10), A);
  tc.dilate({{A, 1.0}, {B, 3.0}});
  EXPECT_TRUE((tc.planning() == tc.assigned()).all());
}
