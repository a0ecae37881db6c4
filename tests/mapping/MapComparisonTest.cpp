// MapComparison on hand-built grids: every figure is counted or computed by hand here.

#include <gtest/gtest.h>

#include <cmath>

#include "travex/core/Error.hpp"
#include "travex/mapping/MapComparison.hpp"

namespace travex::mapping {
namespace {

GridGeometry grid(int w, int h, double res, Position2 origin = Position2::Zero()) {
  GridGeometry g;
  g.resolution = res;
  g.origin = origin;
  g.width = w;
  g.height = h;
  return g;
}

/// A reference that knows every cell of `g` at elevation z(x, y), gray colour.
ReferenceLayers flatReference(const GridGeometry& g, float z = 0.0f) {
  ReferenceLayers r;
  r.name = "hand-made reference";
  r.geometry = g;
  r.elevation = g.makeLayer(z);
  r.color_r = g.makeLayer(100.0f);
  r.color_g = g.makeLayer(100.0f);
  r.color_b = g.makeLayer(100.0f);
  return r;
}

/// A map on `g` that knows nothing yet.
MapLayers emptyMap(const GridGeometry& g) {
  MapLayers m;
  m.geometry = g;
  m.elevation = g.makeLayer();
  m.color_r = g.makeLayer();
  m.color_g = g.makeLayer();
  m.color_b = g.makeLayer();
  m.passability = g.makeLayer();
  return m;
}

void know(MapLayers& m, int ix, int iy, float z, float passable = 1.0f) {
  m.elevation(ix, iy) = z;
  m.passability(ix, iy) = passable;
}

TEST(MapComparison, CoverageIsAHandCountOverTheFootprint) {
  const GridGeometry g = grid(10, 8, 0.1);
  ReferenceLayers ref = flatReference(g);
  // Footprint [0.2, 0.8] x [0.2, 0.6]: cell centres x 0.25…0.75 (ix 2..7, 6 cells), y 0.25…0.55
  // (iy 2..5, 4 cells) = 24 cells.
  ref.footprint_box = Eigen::AlignedBox2d(Eigen::Vector2d(0.2, 0.2), Eigen::Vector2d(0.8, 0.6));
  MapLayers map = emptyMap(g);
  for (int iy = 0; iy < 8; ++iy)
    for (int ix = 0; ix <= 4; ++ix) know(map, ix, iy, 0.0f);  // 40 known, 3 x 4 = 12 inside
  know(map, 9, 7, 0.0f);                                      // one more outside the footprint
  const MapComparison c = compareMaps(map, ref);
  EXPECT_EQ(c.footprint_cells, 24u);
  EXPECT_EQ(c.covered_cells, 12u);
  EXPECT_DOUBLE_EQ(c.coverage, 0.5);
  EXPECT_EQ(c.overlap_cells, 41u);
  EXPECT_EQ(c.resampling, Resampling::Nearest);
  // The unknown-cell layer marks exactly the 12 uncovered footprint cells.
  EXPECT_EQ((c.unknown == 1.0f).count(), 12);
  EXPECT_EQ((c.unknown == 0.0f).count(), 12);
}

TEST(MapComparison, ElevationStatisticsAreTheClosedForms) {
  const GridGeometry g = grid(20, 1, 0.1);
  const ReferenceLayers ref = flatReference(g, 1.0f);
  MapLayers map = emptyMap(g);
  // Errors +1 … +20 mm in random-looking order: mean 10.5 mm, RMSE sqrt(Σk²/20) mm, p95 (nearest
  // rank: the 19th of 20) 19 mm, max 20 mm.
  const int order[20] = {7, 3, 19, 1, 12, 20, 5, 9, 14, 2, 18, 6, 11, 16, 4, 13, 8, 17, 10, 15};
  for (int i = 0; i < 20; ++i) know(map, i, 0, 1.0f + 0.001f * order[i]);
  const MapComparison c = compareMaps(map, ref);
  double s2 = 0;
  for (int k = 1; k <= 20; ++k) s2 += k * k;
  EXPECT_EQ(c.elevation.cells, 20u);
  EXPECT_NEAR(c.elevation.mean, 0.0105, 1e-6);
  EXPECT_NEAR(c.elevation.rmse, 0.001 * std::sqrt(s2 / 20), 1e-6);
  EXPECT_NEAR(c.elevation.p95, 0.019, 1e-6);
  EXPECT_NEAR(c.elevation.max_abs, 0.020, 1e-6);
  EXPECT_NEAR(c.elevation_error(5, 0), 0.020, 1e-6);
}

TEST(MapComparison, ReferenceObstacleCellsAreLeftOutOfTheElevationError) {
  // A 0.5 m step between columns 4 and 5: both columns are obstacle cells of the reference.
  const GridGeometry g = grid(10, 3, 0.1);
  ReferenceLayers ref = flatReference(g);
  for (int iy = 0; iy < 3; ++iy)
    for (int ix = 5; ix < 10; ++ix) ref.elevation(ix, iy) = 0.5f;
  MapLayers map = emptyMap(g);
  for (int iy = 0; iy < 3; ++iy)
    for (int ix = 0; ix < 10; ++ix) know(map, ix, iy, ref.elevation(ix, iy) + 0.01f);
  // The map smears the step: its cells next to the edge are 0.25 m off, the rest 0.01 m.
  for (int iy = 0; iy < 3; ++iy) map.elevation(4, iy) = map.elevation(5, iy) = 0.25f;
  const MapComparison c = compareMaps(map, ref);
  EXPECT_EQ(c.overlap_cells, 30u);
  EXPECT_EQ(c.obstacle_cells, 6u);
  EXPECT_EQ(c.elevation.cells, 24u);
  EXPECT_NEAR(c.elevation.rmse, 0.01, 1e-6);
  EXPECT_TRUE(std::isnan(c.elevation_error(4, 1)));
}

TEST(MapComparison, PassabilityConfusionMatrixCountsEachCase) {
  const GridGeometry g = grid(4, 1, 0.1);
  ReferenceLayers ref = flatReference(g);
  ref.passability = g.makeLayer(1.0f);
  ref.passability(2, 0) = ref.passability(3, 0) = 0.0f;  // truth: P P O O
  MapLayers map = emptyMap(g);
  know(map, 0, 0, 0.0f, 1.0f);  // tp
  know(map, 1, 0, 0.0f, 0.0f);  // fn
  know(map, 2, 0, 0.0f, 1.0f);  // fp
  know(map, 3, 0, 0.0f, 0.0f);  // tn
  const MapComparison c = compareMaps(map, ref);
  EXPECT_EQ(c.passability.tp, 1u);
  EXPECT_EQ(c.passability.fn, 1u);
  EXPECT_EQ(c.passability.fp, 1u);
  EXPECT_EQ(c.passability.tn, 1u);
  EXPECT_DOUBLE_EQ(*c.passability.precision(), 0.5);
  EXPECT_DOUBLE_EQ(*c.passability.recall(), 0.5);
  EXPECT_EQ(c.passability_agreement(2, 0), static_cast<float>(kFalsePassable));
  EXPECT_EQ(c.passability_agreement(1, 0), static_cast<float>(kFalseObstacle));
  const auto j = comparisonJson(c);
  EXPECT_EQ(j["passability"]["tp"], 1);
  EXPECT_DOUBLE_EQ(j["passability"]["precision"].get<double>(), 0.5);
}

TEST(MapComparison, ColourErrorIsTheMeanEuclideanRgbDistance) {
  const GridGeometry g = grid(2, 1, 0.1);
  const ReferenceLayers ref = flatReference(g);
  MapLayers map = emptyMap(g);
  know(map, 0, 0, 0.0f);
  know(map, 1, 0, 0.0f);
  map.color_r(0, 0) = 103;  // (3, 4, 0) away: 5
  map.color_g(0, 0) = 104;
  map.color_b(0, 0) = 100;
  map.color_r(1, 0) = 100;  // (0, 0, 15) away: 15
  map.color_g(1, 0) = 100;
  map.color_b(1, 0) = 115;
  const MapComparison c = compareMaps(map, ref);
  EXPECT_EQ(c.color_cells, 2u);
  EXPECT_NEAR(*c.color_error_mean, 10.0, 1e-9);
}

TEST(MapComparison, ACoarserMapGetsTheMeanAndAFinerOneTheNearestCell) {
  // Reference z = x at 0.05 m; a 0.1 m map holding z = its cell centre's x matches the mean of
  // the four reference cells inside each of its cells exactly.
  const GridGeometry fine = grid(20, 10, 0.05);
  ReferenceLayers ref = flatReference(fine);
  for (int iy = 0; iy < 10; ++iy)
    for (int ix = 0; ix < 20; ++ix)
      ref.elevation(ix, iy) = static_cast<float>(fine.center(ix, iy).x());
  const GridGeometry coarse = grid(10, 5, 0.1);
  MapLayers map = emptyMap(coarse);
  for (int iy = 0; iy < 5; ++iy)
    for (int ix = 0; ix < 10; ++ix)
      know(map, ix, iy, static_cast<float>(coarse.center(ix, iy).x()));
  ComparisonOptions o;
  o.obstacle_roughness = 1.0;
  const MapComparison mean = compareMaps(map, ref, o);
  EXPECT_EQ(mean.resampling, Resampling::Mean);
  EXPECT_EQ(mean.overlap_cells, 50u);
  EXPECT_LT(mean.elevation.rmse, 1e-6);
  EXPECT_EQ(comparisonJson(mean)["resampling"], "mean");

  // A 0.025 m map of the same 0.05 m reference reads the containing reference cell.
  const GridGeometry finer = grid(40, 20, 0.025);
  MapLayers fmap = emptyMap(finer);
  for (int iy = 0; iy < 20; ++iy)
    for (int ix = 0; ix < 40; ++ix)
      know(fmap, ix, iy, static_cast<float>(fine.center(ix / 2, iy / 2).x()));
  const MapComparison nearest = compareMaps(fmap, ref, o);
  EXPECT_EQ(nearest.resampling, Resampling::Nearest);
  EXPECT_EQ(nearest.overlap_cells, 800u);
  EXPECT_LT(nearest.elevation.rmse, 1e-6);
}

TEST(MapComparison, AReferenceBeyondTheMapCountsItsOutsideCellsAsUncovered) {
  // Map 4 x 4 cells at the origin, fully known; the reference is 8 x 4 cells from x = 0: the
  // comparison grid grows to 8 x 4, the 16 cells beyond the map are footprint but unknown.
  const GridGeometry mg = grid(4, 4, 0.1);
  MapLayers map = emptyMap(mg);
  for (int iy = 0; iy < 4; ++iy)
    for (int ix = 0; ix < 4; ++ix) know(map, ix, iy, 0.0f);
  const ReferenceLayers ref = flatReference(grid(8, 4, 0.1));
  const MapComparison c = compareMaps(map, ref);
  EXPECT_EQ(c.geometry.width, 8);
  EXPECT_EQ(c.footprint_cells, 32u);
  EXPECT_EQ(c.covered_cells, 16u);
  EXPECT_DOUBLE_EQ(c.coverage, 0.5);
}

TEST(MapComparison, NoOverlapIsAnErrorNamingBoth) {
  const GridGeometry mg = grid(4, 4, 0.1);
  MapLayers map = emptyMap(mg);
  know(map, 0, 0, 0.0f);
  const ReferenceLayers far = flatReference(grid(4, 4, 0.1, Position2(10.0, 10.0)));
  try {
    (void)compareMaps(map, far);
    FAIL() << "no error";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("do not overlap"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("hand-made reference"), std::string::npos) << e.what();
  }
  // Known parts that do not meet (same grid, disjoint known cells) are no overlap either.
  ReferenceLayers part = flatReference(mg);
  part.elevation = mg.makeLayer();
  part.elevation(3, 3) = 0.0f;
  EXPECT_THROW((void)compareMaps(map, part), InvalidInput);
  EXPECT_THROW((void)compareMaps(emptyMap(mg), flatReference(mg)), InvalidInput);
}

TEST(MapComparison, KendallTauMatchesHandComputedValues) {
  EXPECT_DOUBLE_EQ(kendallTau({1, 2, 3, 4}, {10, 20, 30, 40}), 1.0);
  EXPECT_DOUBLE_EQ(kendallTau({1, 2, 3, 4}, {4, 3, 2, 1}), -1.0);
  // One swapped pair of six: (5 − 1) / 6.
  EXPECT_NEAR(kendallTau({1, 2, 3, 4}, {1, 3, 2, 4}), 4.0 / 6.0, 1e-12);
  // τ_b with a tie in a: 2 concordant of 3 pairs, sqrt((3 − 1)(3 − 0)).
  EXPECT_NEAR(kendallTau({1, 1, 2}, {1, 2, 3}), 2.0 / std::sqrt(6.0), 1e-12);
  // An infinite cost ranks above every finite one.
  EXPECT_DOUBLE_EQ(kendallTau({1, 5}, {2, INFINITY}), 1.0);
  EXPECT_TRUE(std::isnan(kendallTau({1}, {1})));
  EXPECT_TRUE(std::isnan(kendallTau({1, 1}, {1, 2})));
}

}  // namespace
}  // namespace travex::mapping
