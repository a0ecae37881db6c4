// gridClouds on an analytic cloud: a 1 m × 0.6 m step (z = 0.5 west of x = 0.5, 0.8 east),
// sampled every 2 cm, so every expected number is known exactly; and on a synthetic organised
// depth frame, gridded under one pose given as --pose or as evaluate's --transform.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "perception/TestFiles.hpp"
#include "travex/core/Error.hpp"
#include "travex/mapping/CloudGrid.hpp"

namespace travex::mapping {
namespace {

namespace fs = std::filesystem;
using perception::test::pcdHeader;
using perception::test::TempDir;
using perception::test::writeFile;

constexpr int kNx = 50, kNy = 30;  // points at (0.01 + 0.02 i, 0.01 + 0.02 j)

double stepHeight(double x) { return x < 0.5 ? 0.5 : 0.8; }

/// The defaults, with a 1 mm voxel leaf so that every 2 cm point is fused on its own (the
/// default leaf, half a cell, would average neighbours first).
Parameters params() {
  Parameters p;
  p.set("voxel_size", 0.001);
  return p;
}

/// The step as an ASCII PCD (unorganised: one scan, constant variance).
std::string stepCloud(const TempDir& dir) {
  std::ostringstream body;
  for (int j = 0; j < kNy; ++j)
    for (int i = 0; i < kNx; ++i) {
      const double x = 0.01 + 0.02 * i, y = 0.01 + 0.02 * j;
      body << x << " " << y << " " << stepHeight(x) << "\n";
    }
  const fs::path p = dir.path() / "step.pcd";
  writeFile(p, pcdHeader("x y z", "4 4 4", "F F F", kNx * kNy, 1, "ascii") + body.str());
  return p.string();
}

TEST(CloudGrid, GridsTheStepOnTheCellLattice) {
  TempDir dir("travex-cloudgrid");
  const std::string cloud = stepCloud(dir);
  CloudGridOptions o;
  o.cell_size = 0.1;
  const GriddedClouds g = gridClouds({cloud}, params(), o);
  EXPECT_EQ(g.records, static_cast<std::size_t>(kNx * kNy));
  EXPECT_EQ(g.points_used, g.records);
  EXPECT_EQ(g.points_in_grid, g.records);
  EXPECT_TRUE(g.local_origin.isZero());
  // Points span x 0.01…0.99, y 0.01…0.59: cells [0, 1) × [0, 0.6) at multiples of 0.1.
  const GridGeometry& geo = g.grid.geometry();
  EXPECT_EQ(geo.width, 10);
  EXPECT_EQ(geo.height, 6);
  EXPECT_NEAR(geo.origin.x(), 0.0, 1e-12);
  EXPECT_NEAR(geo.origin.y(), 0.0, 1e-12);
  // Every cell holds 25 points of one height; the Kalman fusion of equal heights is that height.
  for (int iy = 0; iy < geo.height; ++iy)
    for (int ix = 0; ix < geo.width; ++ix) {
      EXPECT_NEAR(g.grid.elevation()(ix, iy), stepHeight(0.1 * ix + 0.05), 1e-6) << ix << "," << iy;
      EXPECT_FLOAT_EQ(g.grid.observations()(ix, iy), 25.0f) << ix << "," << iy;
    }
}

TEST(CloudGrid, PoseBoundsAndLatticeMoveAndCropTheGrid) {
  TempDir dir("travex-cloudgrid-pose");
  const std::string cloud = stepCloud(dir);
  CloudGridOptions o;
  o.cell_size = 0.1;
  // --pose: the sensor frame 2 m east, 1 m north and 0.3 m up of the map frame.
  o.T_map_sensor = Eigen::Affine3d(Eigen::Translation3d(2.0, 1.0, 0.3));
  // Crop to x ≥ 2.5 (the upper step), with cell edges at 0.04 + k·0.1, between the points.
  o.bounds = Eigen::AlignedBox2d(Position2(2.5, 0.0), Position2(10.0, 10.0));
  o.lattice_origin = Position2(0.04, 0.04);
  const GriddedClouds g = gridClouds({cloud}, params(), o);
  const GridGeometry& geo = g.grid.geometry();
  EXPECT_NEAR(geo.origin.x(), 2.44, 1e-9);  // the lattice edge at or below the crop's 2.5
  EXPECT_NEAR(geo.origin.y(), 0.94, 1e-9);  // points start at y = 1.01
  EXPECT_EQ(geo.width, 6);                  // 2.44 … 3.04 holds x up to 2.99
  EXPECT_EQ(geo.height, 7);                 // 0.94 … 1.64 holds y 1.01 … 1.59
  // The crop shapes the grid and, as `travex map --bounds`, crops the points: x = 2.51 … 2.99,
  // i ≥ 25 (cell 0, x 2.44…2.54, holds only x = 2.51 and 2.53 of the upper step).
  EXPECT_EQ(g.points_in_grid, static_cast<std::size_t>(25 * kNy));
  EXPECT_EQ(g.points_used, g.points_in_grid);
  for (int iy = 0; iy < geo.height; ++iy)
    for (int ix = 0; ix < geo.width; ++ix)
      EXPECT_NEAR(g.grid.elevation()(ix, iy), 1.1, 1e-6) << ix << "," << iy;
}

/// An organised 64 × 48 depth frame in the optical frame (z forward, f = 120 px) of a wavy
/// surface 0.9–1.3 m away, coloured by pixel: several points of different depth (so different
/// depth-noise variances) and colour per voxel and per cell.
std::string organizedFrame(const TempDir& dir) {
  constexpr int kW = 64, kH = 48;
  std::ostringstream body;
  body.precision(9);
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u) {
      const double d = 1.1 + 0.15 * std::sin(0.3 * u) + 0.05 * std::cos(0.45 * v);
      const double x = d * (u - 31.5) / 120.0, y = d * (v - 23.5) / 120.0;
      const unsigned rgb = (static_cast<unsigned>(4 * u) << 16) |
                           (static_cast<unsigned>(5 * v) << 8) | static_cast<unsigned>(u * v % 256);
      body << x << " " << y << " " << d << " " << rgb << "\n";
    }
  const fs::path p = dir.path() / "frame.pcd";
  writeFile(p, pcdHeader("x y z rgb", "4 4 4 4", "F F F U", kW, kH, "ascii") + body.str());
  return p.string();
}

void expectSameLayer(const Layer& a, const Layer& b, const char* name) {
  ASSERT_EQ(a.rows(), b.rows()) << name;
  ASSERT_EQ(a.cols(), b.cols()) << name;
  std::size_t known = 0;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    const float x = a.data()[i], y = b.data()[i];
    ASSERT_EQ(std::isnan(x), std::isnan(y)) << name << " cell " << i;
    if (std::isnan(x)) continue;
    ++known;
    EXPECT_NEAR(x, y, 1e-6f * std::max(1.0f, std::abs(x))) << name << " cell " << i;
  }
  EXPECT_GT(known, 20u) << name;
}

// evaluate --transform T grids the reference as `travex map --pose T` maps it: the transform
// reaches the points before the voxel grid and the noise model, not after. A pitched pose
// (README's: 1 m up, pitched down 35°) rotates the voxel lattice and the depth axis, so gridding
// first and moving after gave other voxel centroids, another footprint and the height variance
// along the camera's axis.
TEST(CloudGrid, ATransformGridsAsThePoseDoes) {
  TempDir dir("travex-cloudgrid-transform");
  const std::string frame = organizedFrame(dir);
  const Eigen::Affine3d T_map_camera =
      Eigen::Translation3d(0.0, 0.0, 1.0) *
      Eigen::Quaterniond(0.326505576, -0.627211375, 0.627211375, -0.326505576).normalized();
  const Parameters p;  // the defaults: voxel leaf half a cell, auto noise (depth: organised)
  CloudGridOptions by_pose;
  by_pose.T_map_sensor = T_map_camera;  // travex map --pose, world --pose
  CloudGridOptions by_transform;
  by_transform.T_out_map = T_map_camera;  // evaluate --transform (the frame's own pose is I)
  // The same pose split in two: a translation as the sensor pose, the rotation after it.
  CloudGridOptions split;
  split.T_map_sensor = Eigen::Affine3d(Eigen::Translation3d(0.3, -0.2, 0.1));
  split.T_out_map = T_map_camera * split.T_map_sensor->inverse();
  const GriddedClouds a = gridClouds({frame}, p, by_pose);
  for (const CloudGridOptions* o : {&by_transform, &split}) {
    const GriddedClouds b = gridClouds({frame}, p, *o);
    EXPECT_EQ(b.noise_model, "depth");
    EXPECT_EQ(b.points_used, a.points_used);
    EXPECT_EQ(b.points_in_grid, a.points_in_grid);
    const GridGeometry& ga = a.grid.geometry();
    const GridGeometry& gb = b.grid.geometry();
    ASSERT_EQ(gb.width, ga.width);
    ASSERT_EQ(gb.height, ga.height);
    EXPECT_NEAR(gb.origin.x(), ga.origin.x(), 1e-12);
    EXPECT_NEAR(gb.origin.y(), ga.origin.y(), 1e-12);
    expectSameLayer(a.grid.elevation(), b.grid.elevation(), "elevation");
    expectSameLayer(a.grid.elevationVariance(), b.grid.elevationVariance(), "elevation_variance");
    expectSameLayer(a.grid.colorR(), b.grid.colorR(), "color_r");
    expectSameLayer(a.grid.observations(), b.grid.observations(), "observations");
  }
  EXPECT_EQ(a.noise_model, "depth");
  by_pose.noise_model = "constant";
  EXPECT_EQ(gridClouds({frame}, p, by_pose).noise_model, "constant");
}

TEST(CloudGrid, RefusesAnEmptyCropAndATooLargeGridNamingTheFlag) {
  TempDir dir("travex-cloudgrid-bad");
  const std::string cloud = stepCloud(dir);
  CloudGridOptions o;
  o.cell_size = 0.1;
  o.bounds = Eigen::AlignedBox2d(Position2(5.0, 5.0), Position2(6.0, 6.0));
  try {
    (void)gridClouds({cloud}, params(), o);
    FAIL() << "an empty crop should be refused";
  } catch (const InvalidConfig& e) {
    EXPECT_NE(std::string(e.what()).find("--bounds: no input point lies inside"), std::string::npos)
        << e.what();
  }
  o.bounds.reset();
  o.cell_size = 0.001;  // 1000 × 600 cells
  o.max_cells = 1e5;
  try {
    (void)gridClouds({cloud}, params(), o);
    FAIL() << "a grid above max_cells should be refused";
  } catch (const InvalidConfig& e) {
    EXPECT_NE(std::string(e.what()).find("--max-cells"), std::string::npos) << e.what();
  }
  o.cell_size = -1.0;
  EXPECT_THROW((void)gridClouds({cloud}, params(), o), InvalidConfig);
  o.cell_size = 0.1;
  o.max_cells = 2e7;
  o.noise_model = "gaussian";
  try {
    (void)gridClouds({cloud}, params(), o);
    FAIL() << "an unknown noise model should be refused";
  } catch (const InvalidConfig& e) {
    EXPECT_NE(std::string(e.what()).find("--noise-model"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace travex::mapping
