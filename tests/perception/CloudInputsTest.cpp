#include <gtest/gtest.h>

#include <limits>

#include "TestFiles.hpp"
#include "travex/core/Error.hpp"
#include "travex/perception/CloudInputs.hpp"

namespace travex::perception {
namespace {

using test::sharedData;

struct Collected {
  std::vector<FilteredFrame> frames;
  std::vector<FrameInfo> infos;
  RejectCounts rejected;
};

Collected collect(CloudInputs& in) {
  Collected c;
  c.rejected = in.forEachFrame([&](FilteredFrame& f, const FrameInfo& info) {
    c.frames.push_back(f);
    c.infos.push_back(info);
  });
  return c;
}

// Georeferenced PTX (x ≈ 6.4·10⁵, y ≈ 8.5·10⁵): shifted by the first input's rounded centre;
// every record is accounted for; stamps separate the two scans.
TEST(CloudInputs, GeoreferencedScansAreShiftedAndCounted) {
  const std::string multi = sharedData("/ptx_samples/multiple-and-transform.ptx");
  const std::string color = sharedData("/ptx_samples/1.2-with-color.ptx");
  TRAVEX_REQUIRE_FILE(multi);
  TRAVEX_REQUIRE_FILE(color);
  CloudInputs::Options o;
  o.cell_size = 0.1;
  o.scan_period = 2.0;
  CloudInputs in({multi, color}, o);
  EXPECT_EQ(in.records(), 8u + 1065u);
  EXPECT_EQ(in.scans(), 3u);
  // The first input's points span x 636699.38–637012.24, y 848991.01–849106.66.
  const Eigen::Vector3d lo = in.localOrigin();
  EXPECT_NEAR(lo.x(), 636855.8, 1e-6);  // centre 636855.81 rounded to 0.1
  EXPECT_NEAR(lo.y(), 849048.8, 1e-6);  // centre 849048.835 → 849048.8
  EXPECT_EQ(lo.z(), 0.0);
  EXPECT_LT(in.bounds().max().head<2>().cwiseAbs().maxCoeff(), 1e4);  // was ~8.5·10⁵
  EXPECT_GT(in.unshiftedBounds().max().x(), 6e5);
  EXPECT_EQ(in.unshiftedBounds().max().z(), in.bounds().max().z());  // z is never shifted
  // Scan origins: (600000, 800000, 400) and (0, 0, 0), shifted.
  EXPECT_TRUE(in.originBounds().min().isApprox(Eigen::Vector3d(-lo.x(), -lo.y(), 0.0)));
  EXPECT_TRUE(in.originBounds().max().isApprox(Eigen::Vector3d(600000, 800000, 400) - lo));

  const Collected c = collect(in);
  ASSERT_EQ(c.frames.size(), 3u);
  EXPECT_EQ(c.infos[0].global_scan, 0u);
  EXPECT_EQ(c.infos[1].global_scan, 1u);
  EXPECT_EQ(c.infos[2].global_scan, 2u);
  EXPECT_EQ(c.infos[2].input, 1u);
  EXPECT_DOUBLE_EQ(c.frames[1].cloud.stamp, 2.0);
  EXPECT_DOUBLE_EQ(c.frames[2].cloud.stamp, 4.0);
  std::size_t used = 0;
  for (const auto& f : c.frames) used += f.used;
  EXPECT_EQ(used + c.rejected.total() + in.readerRejected().total(), in.records());
  // Scan 0's sensor origin (600000, 800000, 400) lands shifted.
  EXPECT_TRUE(c.frames[0].cloud.sensor_origin.isApprox(Eigen::Vector3d(600000, 800000, 400) - lo));
  // Shifted points keep the file's decimals (cm values of the PTX text) exactly enough.
  const Eigen::Vector3d p0 = c.frames[1].cloud.points[0] + lo;
  EXPECT_NEAR(p0.x(), 637012.24, 1e-6);
  EXPECT_NEAR(p0.y(), 849028.31, 1e-6);
}

/// A camera pose that turns the optical frame (z ahead, y down) to z up, the camera at `at`.
Eigen::Affine3d opticalToZUpAt(const Eigen::Vector3d& at) {
  Eigen::Affine3d pose = Eigen::Affine3d::Identity();
  pose.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  pose.translation() = at;
  return pose;
}

// --pose replaces the file's own pose: office1.pcd's VIEWPOINT (180° about x) is undone and
// the given pose applied to the raw sensor coordinates.
TEST(CloudInputs, PoseReplacesTheFilesOwnPose) {
  const std::string office = sharedData("/pcl_rgbd/office1.pcd");
  TRAVEX_REQUIRE_FILE(office);
  const ColoredCloud file = readCloud(office);
  const Eigen::Affine3d pose = opticalToZUpAt(Eigen::Vector3d(1, 2, 1.5));
  CloudInputs::Options o;
  o.pose = pose;  // no voxel grid: points stay one to one
  CloudInputs in({office}, o);
  const Collected c = collect(in);
  ASSERT_EQ(c.frames.size(), 1u);
  EXPECT_TRUE(c.infos[0].organized);
  const ColoredCloud& m = c.frames[0].cloud;
  ASSERT_EQ(m.size(), 254456u);
  std::size_t k = 0;
  for (std::size_t i = 0; i < file.size(); ++i) {
    if (!file.points[i].allFinite()) continue;
    const Eigen::Vector3d raw = file.T_frame_sensor.inverse(Eigen::Affine) * file.points[i];
    ASSERT_TRUE(m.points[k].isApprox(pose * raw, 1e-12)) << i;
    ++k;
  }
  EXPECT_TRUE(m.sensor_origin.isApprox(Eigen::Vector3d(1, 2, 1.5)));
  EXPECT_TRUE(m.T_frame_sensor.isApprox(pose));
  // Optical depth 1.83–5.36 m becomes map x 2.83–6.36 m.
  EXPECT_NEAR(in.bounds().min().x(), 2.83, 0.01);
  EXPECT_NEAR(in.bounds().max().x(), 6.36, 0.01);
}

// A further transform (evaluate --transform) follows the pose and comes before every crop: the
// delivered frame, its sensor pose, the bounds and a box crop are all in the output frame, and a
// given local origin replaces cli.md's choice.
TEST(CloudInputs, ATransformFollowsThePoseAndPrecedesTheCrops) {
  const std::string office = sharedData("/pcl_rgbd/office1.pcd");
  TRAVEX_REQUIRE_FILE(office);
  const ColoredCloud file = readCloud(office);
  const Eigen::Affine3d pose = opticalToZUpAt(Eigen::Vector3d(1, 2, 1.5));
  const Eigen::Affine3d T_out_map =
      Eigen::Translation3d(20000.0, -3.0, 0.5) * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY());
  const Eigen::Vector3d lo(20000.0, 0.0, 0.0);
  CloudInputs::Options o;
  o.pose = pose;
  o.transform = T_out_map;
  o.local_origin = lo;  // 2·10⁴ m would be shifted by the first input's centre otherwise
  const double inf = std::numeric_limits<double>::infinity();
  o.filter.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-inf, -inf, 1.0),
                                        Eigen::Vector3d(inf, inf, inf));  // output z ≥ 1 m
  CloudInputs in({office}, o);
  EXPECT_TRUE(in.localOrigin().isApprox(lo));
  const Collected c = collect(in);
  ASSERT_EQ(c.frames.size(), 1u);
  const ColoredCloud& m = c.frames[0].cloud;
  std::size_t k = 0, above = 0;
  for (std::size_t i = 0; i < file.size(); ++i) {
    if (!file.points[i].allFinite()) continue;
    const Eigen::Vector3d raw = file.T_frame_sensor.inverse(Eigen::Affine) * file.points[i];
    const Eigen::Vector3d expected = T_out_map * (pose * raw) - lo;
    if (expected.z() < 1.0) continue;
    ++above;
    ASSERT_LT(k, m.size());
    ASSERT_TRUE(m.points[k].isApprox(expected, 1e-9)) << i;
    ++k;
  }
  EXPECT_EQ(m.size(), above);
  EXPECT_GT(above, 1000u);
  EXPECT_LT(above, 254456u);  // the crop, in the output frame, took some
  Eigen::Affine3d T_out_sensor = T_out_map * pose;
  T_out_sensor.translation() -= lo;
  EXPECT_TRUE(m.T_frame_sensor.isApprox(T_out_sensor, 1e-12));
  EXPECT_TRUE(m.sensor_origin.isApprox(T_out_sensor.translation(), 1e-9));
  // The first pass ignores the box crop: its bounds hold every point, in the output frame.
  EXPECT_LT(in.bounds().min().z(), 1.0);
}

TEST(CloudInputs, RereadingGivesWhatTheCacheGives) {
  const std::string milk = sharedData("/pcl_rgbd/milk_cartoon_all_small_clorox.pcd");
  TRAVEX_REQUIRE_FILE(milk);
  CloudInputs::Options o;
  o.filter.voxel_size = 0.025;
  o.filter.max_range = 1.5;
  o.chunk_points = 50000;
  CloudInputs cached({milk}, o);
  o.cache_points = 0;
  CloudInputs streamed({milk}, o);
  const Collected a = collect(cached), b = collect(streamed);
  ASSERT_EQ(a.frames.size(), b.frames.size());
  ASSERT_GT(a.frames.size(), 1u);  // several chunks of whole rows
  for (std::size_t i = 0; i < a.frames.size(); ++i) {
    EXPECT_EQ(a.frames[i].cloud.points, b.frames[i].cloud.points);
    EXPECT_EQ(a.frames[i].weights, b.frames[i].weights);
  }
  EXPECT_EQ(a.rejected.range, b.rejected.range);
  EXPECT_GT(a.rejected.range, 0u);
  EXPECT_EQ(a.rejected.nan, 307200u - 241407u);
}

TEST(CloudInputs, EveryInputIsCheckedBeforeAnyIsRead) {
  test::TempDir dir;
  EXPECT_THROW(CloudInputs({}, CloudInputs::Options{}), InvalidInput);
  // Range crop that leaves nothing.
  test::writeFile(dir.file("far.pcd"),
                  test::pcdHeader("x y z", "4 4 4", "F F F", 1, 1, "ascii") + "100 0 0\n");
  CloudInputs::Options o;
  o.filter.max_range = 5.0;
  EXPECT_THROW(CloudInputs({dir.file("far.pcd")}, o), InvalidInput);
  // A good first input followed by a missing one: the missing one is named, before the first
  // is read. The good one is the real milk-carton frame, so this part needs the data.
  const std::string milk = sharedData("/pcl_rgbd/milk_cartoon_all_small_clorox.pcd");
  TRAVEX_REQUIRE_FILE(milk);
  const std::filesystem::path missing = dir.file("nope.pcd");
  try {
    CloudInputs in({milk, missing.string()}, CloudInputs::Options{});
    FAIL() << "accepted a missing input";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace travex::perception
