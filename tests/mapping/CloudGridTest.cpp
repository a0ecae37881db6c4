// gridClouds on an analytic cloud: a 1 m × 0.6 m step (z = 0.5 west of x = 0.5, 0.8 east),
// sampled every 2 cm, so every expected number is known exactly.

#include <gtest/gtest.h>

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
  o.pose = Eigen::Affine3d(Eigen::Translation3d(2.0, 1.0, 0.3));
  // Crop to x ≥ 2.5 (the upper step), with cell edges at 0.04 + k·0.1, between the points.
  o.bounds = Eigen::AlignedBox2d(Position2(2.5, 0.0), Position2(10.0, 10.0));
  o.lattice_origin = Position2(0.04, 0.04);
  const GriddedClouds g = gridClouds({cloud}, params(), o);
  const GridGeometry& geo = g.grid.geometry();
  EXPECT_NEAR(geo.origin.x(), 2.44, 1e-9);  // the lattice edge at or below the crop's 2.5
  EXPECT_NEAR(geo.origin.y(), 0.94, 1e-9);  // points start at y = 1.01
  EXPECT_EQ(geo.width, 6);                  // 2.44 … 3.04 holds x up to 2.99
  EXPECT_EQ(geo.height, 7);                 // 0.94 … 1.64 holds y 1.01 … 1.59
  // The crop shapes the grid; the points in its cells are fused: x = 2.45 … 2.99, i ≥ 22.
  EXPECT_EQ(g.points_in_grid, static_cast<std::size_t>(28 * kNy));
  for (int iy = 0; iy < geo.height; ++iy)
    for (int ix = 0; ix < geo.width; ++ix)
      // Cell 0 (x 2.44…2.54) straddles the step: within one scan the filter keeps the top
      // surface, 0.8 + 0.3 m, as everywhere else.
      EXPECT_NEAR(g.grid.elevation()(ix, iy), 1.1, 1e-6) << ix << "," << iy;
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
}

}  // namespace
}  // namespace travex::mapping
