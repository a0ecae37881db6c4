#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <tuple>

#include "TestFiles.hpp"
#include "travex/core/Error.hpp"
#include "travex/core/Random.hpp"
#include "travex/perception/CloudSource.hpp"
#include "travex/perception/Filters.hpp"

namespace travex::perception {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

ColoredCloud cloudOf(std::vector<Eigen::Vector3d> pts, std::vector<Rgb8> colors = {}) {
  ColoredCloud c;
  c.points = std::move(pts);
  c.colors = std::move(colors);
  return c;
}

TEST(Filters, RemoveNonFiniteCountsEachNaNOrInf) {
  ColoredCloud c =
      cloudOf({{1, 2, 3}, {kNaN, 0, 0}, {0, INFINITY, 0}, {4, 5, 6}, {0, 0, -INFINITY}},
              {{1, 1, 1}, {2, 2, 2}, {3, 3, 3}, {4, 4, 4}, {5, 5, 5}});
  c.width = 5;
  c.height = 1;
  RejectCounts r;
  const ColoredCloud out = removeNonFinite(c, &r);
  EXPECT_EQ(r.nan, 3u);
  EXPECT_EQ(r.range + r.outlier + r.no_return, 0u);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out.points[1], Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(out.colors[1], (Rgb8{4, 4, 4}));
  EXPECT_FALSE(out.organized());
}

TEST(Filters, RangeCropMeasuresFromTheSensorOrigin) {
  // Points at distances 0.5, 1, 2, 3, 4 m from the origin (1, 1, 1) along different axes.
  ColoredCloud c =
      cloudOf({{1.5, 1, 1}, {1, 2, 1}, {1, 1, 3}, {-2, 1, 1}, {1, -3, 1}, {kNaN, 0, 0}});
  c.sensor_origin = Eigen::Vector3d(1, 1, 1);
  RejectCounts r;
  const ColoredCloud out = cropRange(c, 0.75, 2.5, &r);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out.points[0], Eigen::Vector3d(1, 2, 1));
  EXPECT_EQ(out.points[1], Eigen::Vector3d(1, 1, 3));
  EXPECT_EQ(r.range, 3u);
  EXPECT_EQ(r.nan, 1u);
  // max_range ≤ 0: no upper limit.
  EXPECT_EQ(cropRange(c, 0.0, 0.0).size(), 5u);
}

TEST(Filters, FieldOfViewCropUsesTheOpticalAxis) {
  // D435 depth: 87° x 58°. Points at 1 m depth at chosen angles from the axis.
  const FieldOfView fov{87.0 * M_PI / 180.0, 58.0 * M_PI / 180.0};
  const auto at = [](double h_deg, double v_deg) {
    return Eigen::Vector3d(std::tan(h_deg * M_PI / 180), std::tan(v_deg * M_PI / 180), 1.0);
  };
  ColoredCloud c = cloudOf({at(0, 0), at(43, 0), at(44, 0), at(-43, 28), at(0, -29.5),
                            Eigen::Vector3d(0, 0, -1), at(-44, 0)});
  RejectCounts r;
  ColoredCloud out = cropFieldOfView(c, fov, &r);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out.points[1], at(43, 0));
  EXPECT_EQ(r.range, 4u);  // 44° right, 29.5° up, behind, 44° left
  // The crop is judged in the sensor frame the cloud records: a camera turned to look along
  // map +x (optical z = map x, optical x = map −y, optical y = map −z).
  Eigen::Affine3d T = Eigen::Affine3d::Identity();
  T.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  T.translation() = Eigen::Vector3d(10, 0, 0);
  const ColoredCloud turned = transformCloud(c, T, "map");
  out = cropFieldOfView(turned, fov);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_TRUE(out.points[1].isApprox(T * at(43, 0)));
  // Unlimited field of view keeps everything, behind included.
  EXPECT_EQ(cropFieldOfView(c, FieldOfView{}).size(), c.size());
}

TEST(Filters, BoxCropIsInclusiveAndCountsRange) {
  const ColoredCloud c = cloudOf({{0, 0, 0}, {1, 1, 1}, {1.0001, 0, 0}, {-1, 0, 5}});
  RejectCounts r;
  const Eigen::AlignedBox3d box(Eigen::Vector3d(-1, -1, -INFINITY),
                                Eigen::Vector3d(1, 1, INFINITY));
  const ColoredCloud out = cropBox(c, box, &r);
  EXPECT_EQ(out.size(), 3u);
  EXPECT_EQ(r.range, 1u);
}

TEST(Filters, TransformMovesPointsOriginAndPose) {
  ColoredCloud c = cloudOf({{1, 0, 0}, {kNaN, 0, 0}});
  c.width = 2;
  c.height = 1;
  Eigen::Affine3d T(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  T.translation() = Eigen::Vector3d(0, 0, 1);
  const ColoredCloud out = transformCloud(c, T, "map");
  EXPECT_TRUE(out.points[0].isApprox(Eigen::Vector3d(0, 1, 1)));
  EXPECT_FALSE(out.points[1].allFinite());
  EXPECT_EQ(out.sensor_origin, Eigen::Vector3d(0, 0, 1));
  EXPECT_TRUE(out.T_frame_sensor.isApprox(T));
  EXPECT_EQ(out.width, 2);
  EXPECT_EQ(out.frame, "map");
}

// Voxels [i·leaf, (i+1)·leaf)³: centroids, mean colours (rounded) and counts computed by hand.
TEST(Filters, VoxelCentroidsColoursAndCounts) {
  const double leaf = 0.1;
  const ColoredCloud c = cloudOf(
      {{0.01, 0.01, 0.01},
       {0.09, 0.03, 0.05},
       {0.05, 0.08, 0.02},  // voxel (0,0,0)
       {0.15, 0.01, 0.01},  // voxel (1,0,0)
       {-0.01, 0.02, 0.03},
       {-0.09, 0.04, 0.05},  // voxel (-1,0,0)
       {kNaN, 0, 0}},
      {{10, 20, 30}, {20, 30, 41}, {30, 40, 50}, {1, 2, 3}, {0, 0, 0}, {255, 255, 1}, {9, 9, 9}});
  const VoxelCloud v = voxelDownsample(c, leaf);
  ASSERT_EQ(v.cloud.size(), 3u);
  ASSERT_EQ(v.counts, (std::vector<std::uint32_t>{3, 1, 2}));
  EXPECT_TRUE(v.cloud.points[0].isApprox(Eigen::Vector3d(0.05, 0.04, 0.08 / 3), 1e-12));
  EXPECT_TRUE(v.cloud.points[1].isApprox(Eigen::Vector3d(0.15, 0.01, 0.01), 1e-12));
  EXPECT_TRUE(v.cloud.points[2].isApprox(Eigen::Vector3d(-0.05, 0.03, 0.04), 1e-12));
  EXPECT_EQ(v.cloud.colors[0], (Rgb8{20, 30, 40}));   // 121/3 = 40.3 → 40
  EXPECT_EQ(v.cloud.colors[2], (Rgb8{128, 128, 1}));  // 127.5 → 128 (half up), 0.5 → 1
  // Colourless in, colourless out.
  ColoredCloud bare = c;
  bare.colors.clear();
  const VoxelCloud vb = voxelDownsample(bare, leaf);
  EXPECT_FALSE(vb.cloud.hasColor());
  EXPECT_EQ(vb.cloud.size(), 3u);
  EXPECT_THROW((void)voxelDownsample(c, 0.0), InvalidConfig);
  EXPECT_THROW((void)voxelDownsample(c, -1.0), InvalidConfig);
}

// Many points, many voxels: the hash table grows and every voxel's centroid equals a direct
// std::map reduction.
TEST(Filters, VoxelGridMatchesADirectReduction) {
  auto rng = makeRng(3, "voxel");
  ColoredCloud c;
  for (int i = 0; i < 200000; ++i)
    c.points.emplace_back(4 * uniform01(rng) - 2, 4 * uniform01(rng) - 2, uniform01(rng));
  const double leaf = 0.05;
  std::map<std::tuple<long, long, long>, std::pair<Eigen::Vector3d, int>> ref;
  for (const auto& p : c.points) {
    auto& e = ref[{std::lround(std::floor(p.x() / leaf)), std::lround(std::floor(p.y() / leaf)),
                   std::lround(std::floor(p.z() / leaf))}];
    if (e.second == 0) e.first.setZero();
    e.first += p;
    ++e.second;
  }
  const VoxelCloud v = voxelDownsample(c, leaf);
  ASSERT_EQ(v.cloud.size(), ref.size());
  std::size_t total = 0;
  for (std::size_t i = 0; i < v.cloud.size(); ++i) {
    const Eigen::Vector3d& p = v.cloud.points[i];
    const auto key = std::make_tuple(std::lround(std::floor(p.x() / leaf)),
                                     std::lround(std::floor(p.y() / leaf)),
                                     std::lround(std::floor(p.z() / leaf)));
    const auto it = ref.find(key);
    ASSERT_NE(it, ref.end());
    EXPECT_TRUE(p.isApprox(it->second.first / it->second.second, 1e-12));
    EXPECT_EQ(v.counts[i], static_cast<std::uint32_t>(it->second.second));
    total += v.counts[i];
  }
  EXPECT_EQ(total, c.size());
}

// On a real 640×480 frame the hash grid agrees with pcl::VoxelGrid voxel for voxel (PCL works
// in float, so points within float rounding of a voxel boundary may land differently).
TEST(Filters, VoxelGridAgreesWithPclVoxelGridOnARealFrame) {
  const std::string path = test::sharedData("/pcl_rgbd/milk_cartoon_all_small_clorox.pcd");
  TRAVEX_REQUIRE_FILE(path);
  const ColoredCloud frame = readCloud(path);
  // Kinect depths come in whole millimetres, so with a 25 mm leaf thousands of points sit exactly
  // on a voxel face, where float and double floor() part ways; an incommensurate leaf avoids that.
  const double leaf = 0.0237;
  const VoxelCloud ours = voxelDownsample(frame, leaf);
  const ColoredCloud pcl = voxelDownsamplePcl(frame, leaf);
  const double n = static_cast<double>(ours.cloud.size());
  EXPECT_GT(n, 5000);
  EXPECT_NEAR(static_cast<double>(pcl.size()), n, 0.002 * n);
  std::map<std::tuple<int, int, int>, std::size_t> index;
  for (std::size_t i = 0; i < ours.cloud.size(); ++i) {
    const auto& p = ours.cloud.points[i];
    index[{int(std::floor(p.x() / leaf)), int(std::floor(p.y() / leaf)),
           int(std::floor(p.z() / leaf))}] = i;
  }
  std::size_t matched = 0, close = 0, color_close = 0;
  for (std::size_t j = 0; j < pcl.size(); ++j) {
    const auto& q = pcl.points[j];
    const auto it = index.find({int(std::floor(q.x() / leaf)), int(std::floor(q.y() / leaf)),
                                int(std::floor(q.z() / leaf))});
    if (it == index.end()) continue;
    ++matched;
    close += (ours.cloud.points[it->second] - q).norm() < 1e-5;
    const Rgb8 a = ours.cloud.colors[it->second], b = pcl.colors[j];
    color_close += std::abs(a.r - b.r) <= 1 && std::abs(a.g - b.g) <= 1 && std::abs(a.b - b.b) <= 1;
  }
  EXPECT_GT(matched, 0.995 * n);
  EXPECT_GT(close, 0.99 * n);
  EXPECT_GT(color_close, 0.99 * n);
}

TEST(Filters, StatisticalOutliersFindFarPointsOffAPlane) {
  auto rng = makeRng(5, "sor");
  ColoredCloud c;
  for (int i = 0; i < 2000; ++i) c.points.emplace_back(uniform01(rng), uniform01(rng), 0.0);
  c.points.emplace_back(0.5, 0.5, 3.0);
  c.points.emplace_back(5.0, 5.0, 0.0);
  c.points.emplace_back(kNaN, 0, 0);
  const auto flags = statisticalOutliers(c, 8, 1.0);
  ASSERT_EQ(flags.size(), c.size());
  EXPECT_EQ(flags[2000], 1);
  EXPECT_EQ(flags[2001], 1);
  EXPECT_EQ(flags[2002], 1);  // non-finite
  std::size_t plane_flagged = 0;
  for (int i = 0; i < 2000; ++i) plane_flagged += flags[i];
  EXPECT_LT(plane_flagged, 400u);  // the 1-σ rule trims the plane's own tail only
  EXPECT_EQ(statisticalOutliers(c, 0, 1.0), std::vector<std::uint8_t>(c.size(), 0));
  const ColoredCloud kept = selectPoints(c, std::vector<std::uint8_t>(c.size(), 1));
  EXPECT_EQ(kept.size(), c.size());
}

}  // namespace
}  // namespace travex::perception
