#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "travex/core/Error.hpp"
#include "travex/mapping/ElevationGrid.hpp"

using travex::CellIndex;
using travex::GridGeometry;
using travex::Layer;
using travex::Position2;
using travex::Rgb8;
using travex::mapping::ColorMode;
using travex::mapping::ColorQuantizer;
using travex::mapping::ElevationGrid;
using travex::mapping::ElevationGridOptions;
using travex::perception::ColoredCloud;

namespace {

constexpr double kD = 0.05;

GridGeometry geometry(int w = 40, int h = 30) {
  return GridGeometry{kD, Position2(-1.0, -0.5), w, h};
}

/// A cloud sampling z = f(x, y) at `per_axis`² points per cell, stamped `stamp`.
ColoredCloud sampleSurface(const GridGeometry& g, const std::function<double(double, double)>& f,
                           int per_axis, double stamp, const Rgb8* color = nullptr) {
  ColoredCloud c;
  c.stamp = stamp;
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix)
      for (int a = 0; a < per_axis; ++a)
        for (int b = 0; b < per_axis; ++b) {
          const double x = g.origin.x() + (ix + (a + 0.5) / per_axis) * g.resolution;
          const double y = g.origin.y() + (iy + (b + 0.5) / per_axis) * g.resolution;
          c.points.emplace_back(x, y, f(x, y));
          if (color) c.colors.push_back(*color);
        }
  return c;
}

Eigen::Vector3d cellPoint(const GridGeometry& g, int ix, int iy, double z) {
  const Position2 p = g.center(ix, iy);
  return {p.x(), p.y(), z};
}

}  // namespace

TEST(ElevationGrid, OptionsFromParameters) {
  travex::Parameters p;
  const auto o = ElevationGridOptions::fromParameters(p);
  EXPECT_DOUBLE_EQ(o.gate, 2.5);
  EXPECT_DOUBLE_EQ(o.min_variance, 9e-6);
  EXPECT_DOUBLE_EQ(o.max_variance, 9e-4);
  EXPECT_DOUBLE_EQ(o.multi_height_noise, 9e-6);
  EXPECT_DOUBLE_EQ(o.scanning_duration, 1.0);
  EXPECT_EQ(o.color_mode, ColorMode::First);
  p.setFromString("color_mode", "mean");
  EXPECT_EQ(ElevationGridOptions::fromParameters(p).color_mode, ColorMode::Mean);
  p.set("elevation_min_variance", 1.0);
  EXPECT_THROW(ElevationGridOptions::fromParameters(p), travex::InvalidConfig);
}

TEST(ElevationGrid, StartsUnknown) {
  ElevationGrid grid(geometry(), {});
  EXPECT_EQ(grid.knownCount(), 0u);
  EXPECT_FALSE(grid.isKnown(3, 3));
  EXPECT_TRUE(std::isnan(grid.elevation()(3, 3)));
  EXPECT_EQ(grid.observations()(3, 3), 0.0f);
  grid.updatePassability(0.25);
  EXPECT_TRUE(std::isnan(grid.passability()(3, 3)));
  EXPECT_THROW(ElevationGrid(GridGeometry{0.05, Position2::Zero(), 0, 3}, {}),
               travex::InvalidConfig);
}

TEST(ElevationGrid, PlaneElevationAndVarianceShrinkage) {
  const auto g = geometry();
  ElevationGrid grid(g, {});
  const auto cloud = sampleSurface(
      g, [](double, double) { return 0.5; }, 2, 0.0);
  const std::vector<float> var(cloud.size(), 1e-4f);
  EXPECT_EQ(grid.addCloud(cloud, var), cloud.size());
  EXPECT_EQ(grid.knownCount(), static_cast<std::size_t>(g.size()));
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix) {
      EXPECT_NEAR(grid.elevation()(ix, iy), 0.5f, 1e-6f);
      // Four points of variance 1e-4 each: 1e-4 / 4.
      EXPECT_NEAR(grid.elevationVariance()(ix, iy), 2.5e-5f, 1e-10f);
      EXPECT_EQ(grid.observations()(ix, iy), 4.0f);
    }
  grid.updatePassability(0.25);
  EXPECT_EQ(grid.roughness()(5, 5), 0.0f);
  EXPECT_EQ(grid.passability()(5, 5), 1.0f);
  EXPECT_EQ(grid.passability().minCoeff(), 1.0f);
}

TEST(ElevationGrid, KalmanSequenceMatchesClosedForm) {
  const auto g = geometry();
  ElevationGrid grid(g, {});
  // Measurements within the gate of each other; the closed form of the sequential 1-D Kalman
  // filter (static state) is the inverse-variance weighted mean with variance 1/Σ(1/σ²).
  const double z[] = {0.100, 0.103, 0.098, 0.1015, 0.0995, 0.102};
  const double v[] = {4e-4, 2e-4, 5e-4, 1e-4, 3e-4, 2e-4};
  double wsum = 0, zsum = 0;
  for (int k = 0; k < 6; ++k) {
    ASSERT_TRUE(
        grid.addPoint(cellPoint(g, 7, 9, z[k]), static_cast<float>(v[k]), nullptr, 0.1 * k));
    wsum += 1.0 / v[k];
    zsum += z[k] / v[k];
    EXPECT_NEAR(grid.elevation()(7, 9), zsum / wsum, 1e-6) << "after " << k + 1;
    EXPECT_NEAR(grid.elevationVariance()(7, 9), 1.0 / wsum, 1e-9) << "after " << k + 1;
  }
  grid.endCloud();
  EXPECT_NEAR(grid.elevationVariance()(7, 9), 1.0 / wsum, 1e-9);  // inside [min, max]
  EXPECT_EQ(grid.observations()(7, 9), 6.0f);
}

TEST(ElevationGrid, VarianceIsClampedAfterTheCloud) {
  const auto g = geometry();
  ElevationGrid grid(g, {});
  for (int k = 0; k < 50; ++k) (void)grid.addPoint(cellPoint(g, 1, 1, 0.0), 1e-4f, nullptr, 0.0);
  EXPECT_NEAR(grid.elevationVariance()(1, 1), 2e-6f, 1e-9f);  // before the clamp
  grid.endCloud();
  EXPECT_FLOAT_EQ(grid.elevationVariance()(1, 1), 9e-6f);
  (void)grid.addPoint(cellPoint(g, 2, 2, 0.0), 1e-2f, nullptr, 0.0);
  grid.endCloud();
  EXPECT_FLOAT_EQ(grid.elevationVariance()(2, 2), 9e-4f);
}

TEST(ElevationGrid, GateRejectsAnOutlierAndAPersistentChangePasses) {
  const auto g = geometry();
  ElevationGridOptions opt;
  ElevationGrid grid(g, opt);
  for (int k = 0; k < 5; ++k) (void)grid.addPoint(cellPoint(g, 4, 4, 0.0), 1e-4f, nullptr, 0.0);
  grid.endCloud();
  const float var0 = grid.elevationVariance()(4, 4);
  EXPECT_NEAR(var0, 2e-5f, 1e-9f);
  // A later scan (beyond scanning_duration) with one outlier 1 m up: rejected by the gate, the
  // variance grows by multi_height_noise.
  (void)grid.addPoint(cellPoint(g, 4, 4, 1.0), 1e-4f, nullptr, 5.0);
  grid.endCloud();
  EXPECT_NEAR(grid.elevation()(4, 4), 0.0f, 1e-6f);
  EXPECT_NEAR(grid.elevationVariance()(4, 4), var0 + 9e-6f, 1e-9f);
  EXPECT_EQ(grid.observations()(4, 4), 5.0f);
  // The object stays: scan after scan the variance grows until it passes the maximum, and the
  // next measurement re-initialises the cell at the new surface.
  int scans = 0;
  for (; scans < 500 && std::abs(grid.elevation()(4, 4) - 0.3f) > 1e-3f; ++scans) {
    for (int k = 0; k < 4; ++k)
      (void)grid.addPoint(cellPoint(g, 4, 4, 0.3), 1e-4f, nullptr, 10.0 + 2.0 * scans);
    grid.endCloud();
  }
  EXPECT_LT(scans, 500);
  EXPECT_GT(scans, 5);  // not at once: (9e-4 − 2.9e-5) / (4 · 9e-6) ≈ 24 scans
  EXPECT_NEAR(grid.elevation()(4, 4), 0.3f, 1e-3f);
  // Number of scans for var0 + 9e-6 to exceed 9e-4 with 4 noisy points per scan.
  const int expected = static_cast<int>(std::ceil((9e-4 - (var0 + 9e-6)) / (4 * 9e-6))) + 1;
  EXPECT_NEAR(scans, expected, 1);
}

TEST(ElevationGrid, SameScanKeepsTheTopSurface) {
  const auto g = geometry();
  ElevationGrid grid(g, {});
  const Rgb8 ground{100, 100, 100}, top{200, 30, 30};
  // Lower first, then higher, then lower again, all in one scan.
  (void)grid.addPoint(cellPoint(g, 3, 3, 0.0), 1e-4f, &ground, 0.0);
  (void)grid.addPoint(cellPoint(g, 3, 3, 0.5), 1e-4f, &top, 0.1);
  (void)grid.addPoint(cellPoint(g, 3, 3, 0.0), 1e-4f, &ground, 0.2);
  // Higher first, then lower.
  (void)grid.addPoint(cellPoint(g, 5, 3, 0.5), 1e-4f, &top, 0.0);
  (void)grid.addPoint(cellPoint(g, 5, 3, 0.0), 1e-4f, &ground, 0.1);
  grid.endCloud();
  EXPECT_NEAR(grid.elevation()(3, 3), 0.5f, 1e-6f);
  EXPECT_NEAR(grid.elevation()(5, 3), 0.5f, 1e-6f);
  EXPECT_EQ(grid.colorR()(3, 3), 200.0f);  // the colour of the surface that is kept
  EXPECT_EQ(grid.colorR()(5, 3), 200.0f);
}

TEST(ElevationGrid, SlopeRoughness) {
  const auto g = geometry();
  ElevationGrid grid(g, {});
  const double slope = 0.2;  // [m/m] along x
  auto cloud = sampleSurface(
      g, [&](double x, double) { return slope * x; }, 1, 0.0);
  grid.addCloud(cloud, std::vector<float>(cloud.size(), 1e-4f));
  grid.updatePassability(0.25);
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix) {
      EXPECT_NEAR(grid.elevation()(ix, iy), slope * g.center(ix, iy).x(), 1e-6);
      EXPECT_NEAR(grid.roughness()(ix, iy), slope * kD, 1e-6);  // one cell of rise
      EXPECT_EQ(grid.passability()(ix, iy), 1.0f);
    }
  grid.updatePassability(0.5 * slope * kD);
  EXPECT_EQ(grid.passability().maxCoeff(), 0.0f);
}

TEST(ElevationGrid, StepAndBoxPassability) {
  const auto g = geometry();
  ElevationGrid grid(g, {});
  // A 0.30 m step at x = 0 and a 0.5 m box over cells [20, 24] × [10, 14] on the low side...
  const double x_step = 0.0;  // between cells 19 and 20
  auto cloud = sampleSurface(
      g, [&](double x, double) { return x >= x_step ? 0.3 : 0.0; }, 2, 0.0);
  grid.addCloud(cloud, std::vector<float>(cloud.size(), 1e-4f));
  // ...and a 0.5 m box on the low side, cells [4, 8] × [10, 14], from a later scan: a new object
  // would need scans to pass the gate, so this test builds it in the same scan instead.
  ElevationGrid boxed(g, {});
  auto box = sampleSurface(
      g,
      [&](double x, double y) {
        const auto c = g.cellOf(Position2(x, y));
        const bool in_box = c.x() >= 4 && c.x() <= 8 && c.y() >= 10 && c.y() <= 14;
        return (x >= x_step ? 0.3 : 0.0) + (in_box ? 0.5 : 0.0);
      },
      2, 0.0);
  boxed.addCloud(box, std::vector<float>(box.size(), 1e-4f));

  grid.updatePassability(0.25);
  boxed.updatePassability(0.25);
  ASSERT_EQ(g.cellOf(Position2(x_step, 0.0)).x(), 20);
  for (int iy = 0; iy < g.height; ++iy) {
    for (int ix = 0; ix < g.width; ++ix) {
      const bool at_step = ix == 19 || ix == 20;
      EXPECT_NEAR(grid.roughness()(ix, iy), at_step ? 0.3f : 0.0f, 1e-6f) << ix << "," << iy;
      EXPECT_EQ(grid.passability()(ix, iy), at_step ? 0.0f : 1.0f) << ix << "," << iy;
      const bool in_box = ix >= 4 && ix <= 8 && iy >= 10 && iy <= 14;
      const bool box_interior = ix >= 5 && ix <= 7 && iy >= 11 && iy <= 13;
      const bool around_box = !in_box && ix >= 3 && ix <= 9 && iy >= 9 && iy <= 15;
      const float expected = box_interior             ? 0.0f
                             : (in_box || around_box) ? 0.5f
                             : at_step                ? 0.3f
                                                      : 0.0f;
      EXPECT_NEAR(boxed.roughness()(ix, iy), expected, 1e-6f) << ix << "," << iy;
      EXPECT_NEAR(boxed.elevation()(ix, iy), (ix >= 20 ? 0.3f : 0.0f) + (in_box ? 0.5f : 0.0f),
                  1e-6f);
    }
  }
}

TEST(ElevationGrid, Stats) {
  const auto g = geometry(10, 10);
  ElevationGrid grid(g, {});
  EXPECT_EQ(grid.stats().cells_known, 0u);
  EXPECT_EQ(grid.stats().passable_fraction, 0.0);
  for (int ix = 0; ix < 4; ++ix)
    (void)grid.addPoint(cellPoint(g, ix, 0, ix == 3 ? 1.0 : -0.5), 1e-4f, nullptr, 0.0);
  grid.endCloud();
  grid.updatePassability(0.25);
  const auto st = grid.stats();
  EXPECT_EQ(st.cells_known, 4u);
  EXPECT_NEAR(st.area_known_m2, 4 * kD * kD, 1e-12);
  EXPECT_FLOAT_EQ(st.elevation_min, -0.5);
  EXPECT_FLOAT_EQ(st.elevation_max, 1.0);
  EXPECT_DOUBLE_EQ(st.passable_fraction, 0.5);  // cells 2 and 3 border the 1.5 m step
}

TEST(ElevationGrid, RoughnessUsesKnownNeighboursOnly) {
  const auto g = geometry(5, 5);
  ElevationGrid grid(g, {});
  (void)grid.addPoint(cellPoint(g, 2, 2, 1.0), 1e-4f, nullptr, 0.0);
  (void)grid.addPoint(cellPoint(g, 3, 2, 1.1), 1e-4f, nullptr, 0.0);
  grid.endCloud();
  grid.updatePassability(0.25);
  EXPECT_NEAR(grid.roughness()(2, 2), 0.1f, 1e-6f);
  EXPECT_EQ(grid.passability()(2, 2), 1.0f);
  EXPECT_TRUE(std::isnan(grid.roughness()(1, 1)));
  EXPECT_TRUE(std::isnan(grid.passability()(1, 1)));
  // A lone known cell has no step to any known neighbour.
  ElevationGrid lone(g, {});
  (void)lone.addPoint(cellPoint(g, 0, 0, 3.0), 1e-4f, nullptr, 0.0);
  lone.updatePassability(0.25);
  EXPECT_EQ(lone.roughness()(0, 0), 0.0f);
}

TEST(ElevationGrid, ColorFirstAndMean) {
  const auto g = geometry();
  ElevationGridOptions first, mean;
  mean.color_mode = ColorMode::Mean;
  ElevationGrid a(g, first), b(g, mean);
  const Rgb8 c1{100, 50, 0}, c2{200, 150, 100};
  for (auto* grid : {&a, &b}) {
    (void)grid->addPoint(cellPoint(g, 1, 1, 0.0), 1e-4f, &c1, 0.0);
    (void)grid->addPoint(cellPoint(g, 1, 1, 0.0), 1e-4f, nullptr, 0.0);  // colourless: no effect
    (void)grid->addPoint(cellPoint(g, 1, 1, 0.0), 1e-4f, &c2, 0.0);
    grid->endCloud();
  }
  EXPECT_EQ(a.colorR()(1, 1), 100.0f);
  EXPECT_EQ(a.colorG()(1, 1), 50.0f);
  EXPECT_EQ(a.colorB()(1, 1), 0.0f);
  EXPECT_FLOAT_EQ(b.colorR()(1, 1), 150.0f);
  EXPECT_FLOAT_EQ(b.colorG()(1, 1), 100.0f);
  EXPECT_FLOAT_EQ(b.colorB()(1, 1), 50.0f);
  EXPECT_EQ(a.observations()(1, 1), 3.0f);
}

TEST(ElevationGrid, WhiteIsAColourNotUnobserved) {
  const auto g = geometry();
  ElevationGrid grid(g, {});
  const Rgb8 white{255, 255, 255}, red{200, 20, 20};
  (void)grid.addPoint(cellPoint(g, 2, 2, 0.0), 1e-4f, &white, 0.0);
  (void)grid.addPoint(cellPoint(g, 2, 2, 0.0), 1e-4f, &red, 0.0);  // first mode: white stays
  (void)grid.addPoint(cellPoint(g, 3, 2, 0.0), 1e-4f, nullptr, 0.0);
  grid.endCloud();
  EXPECT_TRUE(grid.hasColor(2, 2));
  EXPECT_EQ(grid.colorR()(2, 2), 255.0f);
  EXPECT_EQ(grid.colorG()(2, 2), 255.0f);
  EXPECT_EQ(grid.colorB()(2, 2), 255.0f);
  EXPECT_FALSE(grid.hasColor(3, 2));
  EXPECT_TRUE(std::isnan(grid.colorR()(3, 2)));
  EXPECT_TRUE(grid.isKnown(3, 2));
  grid.updateDescriptors(0.0);
  EXPECT_EQ(grid.colorBin(2, 2), ColorQuantizer::quantize(white));
  EXPECT_EQ(grid.descriptor(ColorQuantizer::quantize(white))(2, 2), 1.0f);
  EXPECT_TRUE(std::isnan(grid.descriptor(0)(3, 2)));  // colourless, nothing coloured within 0 m
}

TEST(ElevationGrid, UniformPatchGivesOneHotDescriptor) {
  const auto g = geometry();
  ElevationGrid grid(g, {});
  const Rgb8 turf{80, 130, 50};
  const int bin = ColorQuantizer::quantize(turf);
  auto cloud = sampleSurface(
      g, [](double, double) { return 0.0; }, 1, 0.0, &turf);
  grid.addCloud(cloud, std::vector<float>(cloud.size(), 1e-4f));
  grid.updateDescriptors(0.25);
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix)
      for (int k = 0; k < travex::mapping::kDescriptorBins; ++k)
        ASSERT_EQ(grid.descriptor(k)(ix, iy), k == bin ? 1.0f : 0.0f);
}

TEST(ElevationGrid, DescriptorSharesMatchTheDisc) {
  // Two colours split at x = 0 (between cells 19 and 20), holes, r_hist = 2.2 cells: every share
  // equals the brute-force count over the cells with dx² + dy² ≤ 2.2².
  const auto g = geometry();
  ElevationGrid grid(g, {});
  const Rgb8 red{170, 60, 50}, gray{135, 135, 132};
  ColoredCloud cloud;
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix) {
      if ((ix + 2 * iy) % 7 == 3) continue;  // unknown holes
      cloud.points.push_back(cellPoint(g, ix, iy, 0.0));
      cloud.colors.push_back(ix < 20 ? red : gray);
    }
  grid.addCloud(cloud, std::vector<float>(cloud.size(), 1e-4f));
  // A colourless known cell (under the robot) gets a descriptor from its coloured neighbours.
  grid.assumeKnown(CellIndex(3, 0), 0.0f);
  const double r = 2.2 * kD;
  grid.updateDescriptors(r);
  const int red_bin = ColorQuantizer::quantize(red), gray_bin = ColorQuantizer::quantize(gray);
  ASSERT_NE(red_bin, gray_bin);
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix) {
      int n_red = 0, n_gray = 0;
      for (int y = 0; y < g.height; ++y)
        for (int x = 0; x < g.width; ++x) {
          if ((x - ix) * (x - ix) + (y - iy) * (y - iy) > 2.2 * 2.2) continue;
          if (!grid.hasColor(x, y)) continue;
          (x < 20 ? n_red : n_gray)++;
        }
      if (!grid.isKnown(ix, iy)) {
        EXPECT_TRUE(std::isnan(grid.descriptor(red_bin)(ix, iy)));
        continue;
      }
      ASSERT_GT(n_red + n_gray, 0);
      EXPECT_FLOAT_EQ(grid.descriptor(red_bin)(ix, iy), float(n_red) / float(n_red + n_gray));
      EXPECT_FLOAT_EQ(grid.descriptor(gray_bin)(ix, iy), float(n_gray) / float(n_red + n_gray));
    }
}

TEST(ElevationGrid, AssumeKnownAndFirstMeasurementReplacesIt) {
  const auto g = geometry();
  ElevationGrid grid(g, {});
  grid.assumeKnown(CellIndex(6, 6), 0.2f);
  EXPECT_TRUE(grid.isKnown(6, 6));
  EXPECT_EQ(grid.knownCount(), 1u);
  EXPECT_EQ(grid.observations()(6, 6), 0.0f);
  EXPECT_FALSE(grid.hasColor(6, 6));
  grid.assumeKnown(CellIndex(-1, 6), 0.2f);  // outside: ignored
  EXPECT_EQ(grid.knownCount(), 1u);
  (void)grid.addPoint(cellPoint(g, 6, 6, 0.5), 1e-4f, nullptr, 0.0);
  grid.endCloud();
  EXPECT_NEAR(grid.elevation()(6, 6), 0.5f, 1e-6f);
  EXPECT_EQ(grid.observations()(6, 6), 1.0f);
  EXPECT_EQ(grid.knownCount(), 1u);
  grid.assumeKnown(CellIndex(6, 6), 0.0f);  // known: untouched
  EXPECT_NEAR(grid.elevation()(6, 6), 0.5f, 1e-6f);
}

TEST(ElevationGrid, PointsOutsideAndBadVariances) {
  const auto g = geometry();
  ElevationGrid grid(g, {});
  EXPECT_FALSE(grid.addPoint({-5.0, 0.0, 0.0}, 1e-4f, nullptr, 0.0));
  EXPECT_FALSE(grid.addPoint({NAN, 0.0, 0.0}, 1e-4f, nullptr, 0.0));
  ColoredCloud c;
  c.points.push_back({0.0, 0.0, 0.0});
  EXPECT_THROW(grid.addCloud(c, {}), travex::InvalidInput);
  EXPECT_EQ(grid.knownCount(), 0u);
}

TEST(ElevationGrid, UnobservableMarks) {
  const auto g = geometry();
  ElevationGrid grid(g, {});
  EXPECT_EQ(grid.unobservable().sum(), 0.0f);
  grid.markUnobservable(CellIndex(2, 3));
  grid.markUnobservable(CellIndex(200, 3));
  EXPECT_EQ(grid.unobservable()(2, 3), 1.0f);
  EXPECT_EQ(grid.unobservable().sum(), 1.0f);
}

/// Expects two layers to be the same size and equal cell by cell, NaN matching NaN.
void expectSameLayer(const char* name, const Layer& a, const Layer& b) {
  SCOPED_TRACE(name);
  ASSERT_EQ(a.rows(), b.rows());
  ASSERT_EQ(a.cols(), b.cols());
  std::size_t finite = 0;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    const float x = a.data()[i], y = b.data()[i];
    if (std::isnan(x)) {
      ASSERT_TRUE(std::isnan(y)) << "cell " << i << ": " << y;
    } else {
      ASSERT_EQ(x, y) << "cell " << i;
      ++finite;
    }
  }
  EXPECT_GT(finite, 0u);  // something was compared
}

// fromLayers(layers()) rebuilds the grid exactly: the layers are float in memory and float32 in
// grid.tif, so no precision is lost anywhere and every layer must match bit for bit.
TEST(ElevationGrid, LayersRoundTrip) {
  const auto g = geometry();
  ElevationGrid grid(g, {});
  auto cloud = sampleSurface(
      g, [](double x, double y) { return x * y; }, 1, 0.0);
  cloud.points.resize(cloud.size() / 2);
  // Colours that vary across the grid, so that a swapped or dropped channel shows.
  for (std::size_t i = 0; i < cloud.points.size(); ++i)
    cloud.colors.push_back(Rgb8{static_cast<std::uint8_t>(7 * i % 256),
                                static_cast<std::uint8_t>(255 - 3 * i % 256),
                                static_cast<std::uint8_t>(40 + i % 100)});
  grid.addCloud(cloud, std::vector<float>(cloud.size(), 1e-4f));
  grid.markUnobservable(CellIndex(1, 29));
  grid.updatePassability(0.25);
  grid.updateDescriptors(0.1);
  const auto copy = ElevationGrid::fromLayers(g, {}, grid.layers());
  EXPECT_EQ(copy.knownCount(), grid.knownCount());
  expectSameLayer("elevation", copy.elevation(), grid.elevation());
  expectSameLayer("elevation_variance", copy.elevationVariance(), grid.elevationVariance());
  expectSameLayer("color_r", copy.colorR(), grid.colorR());
  expectSameLayer("color_g", copy.colorG(), grid.colorG());
  expectSameLayer("color_b", copy.colorB(), grid.colorB());
  expectSameLayer("observations", copy.observations(), grid.observations());
  expectSameLayer("roughness", copy.roughness(), grid.roughness());
  expectSameLayer("passability", copy.passability(), grid.passability());
  for (int k = 0; k < travex::mapping::kDescriptorBins; ++k)
    expectSameLayer(("descriptor_" + std::to_string(k)).c_str(), copy.descriptor(k),
                    grid.descriptor(k));
  expectSameLayer("color_count", copy.colorCountLayer(), grid.colorCountLayer());
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix) EXPECT_EQ(copy.hasColor(ix, iy), grid.hasColor(ix, iy));
  // The colours are the ones put in: cell (ix, iy) of the first half got point iy·w + ix.
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const int ix = static_cast<int>(i % static_cast<std::size_t>(g.width));
    const int iy = static_cast<int>(i / static_cast<std::size_t>(g.width));
    ASSERT_EQ(copy.colorR()(ix, iy), cloud.colors[i].r) << ix << "," << iy;
    ASSERT_EQ(copy.colorG()(ix, iy), cloud.colors[i].g) << ix << "," << iy;
    ASSERT_EQ(copy.colorB()(ix, iy), cloud.colors[i].b) << ix << "," << iy;
  }
  EXPECT_EQ(copy.unobservable()(1, 29), 1.0f);
  EXPECT_EQ(copy.unobservable().sum(), 1.0f);
  auto bad = grid.layers();
  bad.roughness = Layer::Zero(3, 3);
  EXPECT_THROW(ElevationGrid::fromLayers(g, {}, bad), travex::InvalidInput);
}
