#include <gtest/gtest.h>

#include <cmath>

#include "TestFiles.hpp"
#include "travex/perception/CloudSource.hpp"
#include "travex/perception/FrameFilter.hpp"

namespace travex::perception {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Optical frame (x right, y down, z forward) → z-up map (x forward, y left, z up), camera 1 m up.
Eigen::Affine3d cameraPose() {
  Eigen::Affine3d T = Eigen::Affine3d::Identity();
  T.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  T.translation() = Eigen::Vector3d(0, 0, 1);
  return T;
}

// The fused pass equals the stand-alone filters composed in the documented order, counts
// included, on a real frame.
TEST(FrameFilter, FusedPassEqualsComposedFilters) {
  const std::string path = test::sharedData("/pcl_rgbd/milk_cartoon_all_small_clorox.pcd");
  TRAVEX_REQUIRE_FILE(path);
  const ColoredCloud frame = readCloud(path);
  const Eigen::Affine3d T = cameraPose();
  FrameFilter::Options o;
  o.max_range = 1.5;
  o.fov = FieldOfView{60.0 * M_PI / 180.0, 0.0};
  o.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-INFINITY, -0.4, -INFINITY),
                                 Eigen::Vector3d(INFINITY, 0.4, INFINITY));
  o.voxel_size = 0.025;
  FrameFilter filter(o);
  const FilteredFrame f = filter.process(frame, T);

  RejectCounts r;
  ColoredCloud c = removeNonFinite(frame, &r);
  c = transformCloud(c, T, "map");  // records T·T_frame_sensor, so the FOV sees sensor coords
  c = cropRange(c, 0.0, 1.5, &r);
  c = cropFieldOfView(c, o.fov, &r);
  c = cropBox(c, *o.bounds, &r);
  const VoxelCloud v = voxelDownsample(c, 0.025);

  EXPECT_EQ(f.rejected.nan, r.nan);
  EXPECT_EQ(f.rejected.range, r.range);
  EXPECT_GT(r.range, 10000u);
  EXPECT_EQ(f.used + f.rejected.total(), frame.size());
  ASSERT_EQ(f.cloud.size(), v.cloud.size());
  EXPECT_EQ(f.weights, v.counts);
  for (std::size_t i = 0; i < v.cloud.size(); ++i) {
    ASSERT_TRUE(f.cloud.points[i].isApprox(v.cloud.points[i], 1e-12)) << i;
    ASSERT_EQ(f.cloud.colors[i], v.cloud.colors[i]) << i;
  }
  EXPECT_TRUE(f.cloud.sensor_origin.isApprox(Eigen::Vector3d(0, 0, 1)));
  EXPECT_TRUE(f.cloud.T_frame_sensor.isApprox(T));
  EXPECT_EQ(f.cloud.frame, "map");

  // The filter keeps its hash table between frames: the same frame again gives the same result.
  const FilteredFrame again = filter.process(frame, T);
  EXPECT_EQ(again.cloud.points, f.cloud.points);
  EXPECT_EQ(again.weights, f.weights);
}

TEST(FrameFilter, OutliersAreCountedByTheRecordsTheyCarry) {
  ColoredCloud c;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j) c.points.emplace_back(0.01 * i, 0.01 * j, 0.0);
  // A tight cluster of 5 records far away: one voxel, one outlier carrying 5 records.
  for (int k = 0; k < 5; ++k) c.points.emplace_back(3.0 + 0.001 * k, 3.0, 2.0);
  c.points.emplace_back(kNaN, 0, 0);
  FrameFilter::Options o;
  o.voxel_size = 0.02;
  o.outlier_neighbors = 8;
  o.outlier_std = 1.0;
  FrameFilter filter(o);
  const FilteredFrame f = filter.process(c);
  EXPECT_EQ(f.rejected.nan, 1u);
  EXPECT_GE(f.rejected.outlier, 5u);
  EXPECT_EQ(f.used + f.rejected.total(), c.size());
  for (const auto& p : f.cloud.points) EXPECT_LT(p.z(), 1.0);
}

TEST(FrameFilter, DepthLimitsAndRayOriginOverride) {
  ColoredCloud c;
  for (double d : {0.1, 0.3, 1.0, 3.0, 3.5}) c.points.emplace_back(0.0, 0.0, d);
  FrameFilter::Options o;
  o.min_depth = 0.2;
  o.max_depth = 3.25;
  FrameFilter filter(o);
  const FilteredFrame f =
      filter.process(c, cameraPose(), Eigen::Vector3d::Zero(), Position3(5, 6, 7));
  EXPECT_EQ(f.rejected.range, 2u);
  EXPECT_EQ(f.cloud.size(), 3u);
  EXPECT_EQ(f.cloud.sensor_origin, Eigen::Vector3d(5, 6, 7));
  EXPECT_TRUE(f.cloud.points[0].isApprox(Eigen::Vector3d(0.3, 0, 1)));
}

TEST(FrameFilter, OptionsFromParametersHalveTheCellByDefault) {
  Parameters p;
  auto o = FrameFilter::Options::fromParameters(p);
  EXPECT_DOUBLE_EQ(o.voxel_size, 0.025);
  EXPECT_EQ(o.outlier_neighbors, 0);
  EXPECT_EQ(o.max_range, 0.0);  // recordings are not range-cropped
  p.set("voxel_size", 0.01);
  p.set("outlier_neighbors", 12);
  o = FrameFilter::Options::fromParameters(p);
  EXPECT_DOUBLE_EQ(o.voxel_size, 0.01);
  EXPECT_EQ(o.outlier_neighbors, 12);
}

// Georeferenced coordinates (10⁵–10⁶ m) with millimetre detail: shifted by the local origin in
// double before voxelling and before any float, the detail survives; in float it would not.
TEST(FrameFilter, LocalOriginShiftKeepsSubMillimetrePrecision) {
  const Eigen::Vector3d base(637012.25, 849028.30, 431.0);
  ColoredCloud c;
  for (int i = 0; i < 10; ++i)
    c.points.push_back(base + Eigen::Vector3d(0.001 * i, 0.0007 * i, 0.0003 * i));
  const Eigen::Vector3d origin(637012.25, 849028.30, 0.0);
  FrameFilter filter;  // no voxel grid: every point passes
  const FilteredFrame f = filter.process(c, Eigen::Affine3d::Identity(), origin);
  ASSERT_EQ(f.cloud.size(), 10u);
  double worst_shifted = 0.0, worst_unshifted = 0.0;
  for (int i = 0; i < 10; ++i) {
    const Eigen::Vector3d want(0.001 * i, 0.0007 * i, 431.0 + 0.0003 * i);
    const Eigen::Vector3f as_float = f.cloud.points[i].cast<float>();
    worst_shifted = std::max(worst_shifted, (as_float.cast<double>() - want).norm());
    const Eigen::Vector3f unshifted = c.points[i].cast<float>();
    worst_unshifted = std::max(worst_unshifted, (unshifted.cast<double>() - c.points[i]).norm());
  }
  EXPECT_LT(worst_shifted, 1e-4);    // float at 431 m: ~3e-5 m steps
  EXPECT_GT(worst_unshifted, 1e-3);  // what the shift avoids
  EXPECT_EQ(f.cloud.sensor_origin, Eigen::Vector3d(-637012.25, -849028.30, 0.0));
}

}  // namespace
}  // namespace travex::perception
