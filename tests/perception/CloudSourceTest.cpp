#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <tuple>

#include "TestFiles.hpp"
#include "travex/core/Error.hpp"
#include "travex/perception/CloudSource.hpp"

namespace travex::perception {
namespace {

using test::sharedData;
using test::TempDir;
using test::writeFile;

std::size_t finiteCount(const ColoredCloud& c) {
  std::size_t n = 0;
  for (const auto& p : c.points) n += p.allFinite();
  return n;
}

/// Expects InvalidInput whose message is one line naming `path`; returns the message.
std::string expectInvalid(const std::filesystem::path& path) {
  try {
    (void)readCloud(path);
  } catch (const InvalidInput& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path.string()), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    return msg;
  } catch (const std::exception& e) {
    ADD_FAILURE() << path << ": expected InvalidInput, got " << e.what();
    return "";
  }
  ADD_FAILURE() << path << ": expected InvalidInput, read fine";
  return "";
}

struct PcdCase {
  const char* file;
  std::size_t points, valid;
  int width, height;
  bool organized;
};

// Point counts as SOURCE.md of pcl_rgbd states them.
TEST(CloudSource, PclRgbdCloudsLoadWithTheirStatedCounts) {
  const PcdCase cases[] = {
      {"/pcl_rgbd/milk_cartoon_all_small_clorox.pcd", 307200, 241407, 640, 480, true},
      {"/pcl_rgbd/table_scene_mug_stereo_textured.pcd", 307200, 209280, 640, 480, true},
      {"/pcl_rgbd/office1.pcd", 307200, 254456, 640, 480, true},
      {"/pcl_rgbd/grabber_sequence/frame_20121214T142255.814212.pcd", 307200, 271575, 640, 480,
       true},
      {"/pcl_rgbd/grabber_sequence/frame_20121214T142256.068683.pcd", 307200, 271395, 640, 480,
       true},
      {"/pcl_rgbd/grabber_sequence/frame_20121214T142256.332395.pcd", 307200, 271328, 640, 480,
       true},
      {"/pcl_rgbd/milk_color.pcd", 13704, 13704, 0, 0, false},
      {"/pcl_rgbd/colored_cloud.pcd", 1000, 1000, 0, 0, false},  // WIDTH 1, HEIGHT 1000
  };
  for (const auto& c : cases) {
    const std::string path = sharedData(c.file);
    TRAVEX_REQUIRE_FILE(path);
    const CloudFile file = readCloudFile(path);
    ASSERT_EQ(file.scans.size(), 1u) << c.file;
    const ColoredCloud& cloud = file.scans[0];
    EXPECT_EQ(file.records, c.points) << c.file;
    EXPECT_EQ(cloud.size(), c.points) << c.file;  // NaN pixels kept: the image grid survives
    EXPECT_EQ(finiteCount(cloud), c.valid) << c.file;
    EXPECT_EQ(cloud.organized(), c.organized) << c.file;
    EXPECT_EQ(cloud.width, c.width) << c.file;
    EXPECT_EQ(cloud.height, c.height) << c.file;
    EXPECT_TRUE(cloud.hasColor()) << c.file;
    EXPECT_EQ(file.rejected.total(), 0u) << c.file;
  }
}

// SOURCE.md: milk_cartoon z 0.50–2.06 m; table_scene_mug has only 241 distinct colours.
TEST(CloudSource, RealFramesHaveTheirStatedRangesAndColours) {
  const std::string milk = sharedData("/pcl_rgbd/milk_cartoon_all_small_clorox.pcd");
  const std::string mug = sharedData("/pcl_rgbd/table_scene_mug_stereo_textured.pcd");
  TRAVEX_REQUIRE_FILE(milk);
  TRAVEX_REQUIRE_FILE(mug);
  const ColoredCloud m = readCloud(milk);
  double zmin = INFINITY, zmax = -INFINITY;
  for (const auto& p : m.points)
    if (p.allFinite()) {
      zmin = std::min(zmin, p.z());
      zmax = std::max(zmax, p.z());
    }
  EXPECT_NEAR(zmin, 0.50, 0.01);
  EXPECT_NEAR(zmax, 2.06, 0.01);
  const ColoredCloud t = readCloud(mug);
  std::set<std::tuple<int, int, int>> distinct;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t.points[i].allFinite()) distinct.insert({t.colors[i].r, t.colors[i].g, t.colors[i].b});
  EXPECT_EQ(distinct.size(), 241u);
}

// office1.pcd carries VIEWPOINT 0 0 0 0 1 0 0 (180° about x): the reader applies it and records it.
TEST(CloudSource, PcdViewpointIsTheDefaultSensorPose) {
  const std::string office = sharedData("/pcl_rgbd/office1.pcd");
  TRAVEX_REQUIRE_FILE(office);
  const ColoredCloud c = readCloud(office);
  const Eigen::Matrix3d flip = Eigen::Vector3d(1, -1, -1).asDiagonal();
  EXPECT_TRUE(c.T_frame_sensor.linear().isApprox(flip, 1e-12));
  // SOURCE.md: office1's depth runs 1.83–5.36 m; after the flip z is negative.
  double zmin = INFINITY, zmax = -INFINITY;
  for (const auto& p : c.points)
    if (p.allFinite()) {
      zmin = std::min(zmin, p.z());
      zmax = std::max(zmax, p.z());
    }
  EXPECT_NEAR(zmax, -1.83, 0.01);
  EXPECT_NEAR(zmin, -5.36, 0.01);
}

// A packed float `rgb` (0x00RRGGBB bits in a float) and a uint `rgba` (0xAARRGGBB), written
// byte for byte so the expected colours are exact.
TEST(CloudSource, PackedRgbAndRgbaDecode) {
  TempDir dir;
  const std::uint32_t bits[3] = {0x00C86432u, 0x000000FFu, 0x00FF0001u};
  const Rgb8 expected[3] = {{200, 100, 50}, {0, 0, 255}, {255, 0, 1}};
  std::string rgb = test::pcdHeader("x y z rgb", "4 4 4 4", "F F F F", 3, 1, "binary");
  std::string rgba = test::pcdHeader("x y z rgba", "4 4 4 4", "F F F U", 3, 1, "binary");
  for (int i = 0; i < 3; ++i) {
    for (std::string* s : {&rgb, &rgba}) {
      test::appendRaw(*s, float(i));
      test::appendRaw(*s, float(2 * i));
      test::appendRaw(*s, float(3 * i));
    }
    float f;
    std::memcpy(&f, &bits[i], 4);
    test::appendRaw(rgb, f);
    test::appendRaw(rgba, bits[i] | 0x7F000000u);  // an alpha that must not leak into r
  }
  writeFile(dir.file("rgb.pcd"), rgb);
  writeFile(dir.file("rgba.pcd"), rgba);
  for (const char* name : {"rgb.pcd", "rgba.pcd"}) {
    const ColoredCloud c = readCloud(dir.file(name));
    ASSERT_EQ(c.size(), 3u);
    ASSERT_TRUE(c.hasColor());
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(c.colors[i], expected[i]) << name << " point " << i;
      EXPECT_EQ(c.points[i], Eigen::Vector3d(i, 2 * i, 3 * i));
    }
  }
}

// FLOAT64 coordinates stay double (no float detour), intensity is read, a double VIEWPOINT at a
// georeferenced offset is applied exactly.
TEST(CloudSource, DoublePcdFieldsIntensityAndViewpoint) {
  TempDir dir;
  std::string pcd = test::pcdHeader("x y z intensity", "8 8 8 4", "F F F F", 2, 1, "binary",
                                    "600000.125 800000.25 10 1 0 0 0");
  for (double v : {37012.001, 49028.002, 15.003}) test::appendRaw(pcd, v);
  test::appendRaw(pcd, 0.25f);
  for (double v : {1.0, 2.0, 3.0}) test::appendRaw(pcd, v);
  test::appendRaw(pcd, 0.5f);
  writeFile(dir.file("double.pcd"), pcd);
  const ColoredCloud c = readCloud(dir.file("double.pcd"));
  ASSERT_EQ(c.size(), 2u);
  EXPECT_FALSE(c.hasColor());
  EXPECT_NEAR(c.points[0].x(), 637012.126, 1e-9);
  EXPECT_NEAR(c.points[0].y(), 849028.252, 1e-9);
  EXPECT_NEAR(c.points[0].z(), 25.003, 1e-9);
  EXPECT_EQ(c.sensor_origin, Eigen::Vector3d(600000.125, 800000.25, 10));
  ASSERT_EQ(c.intensities.size(), 2u);
  EXPECT_FLOAT_EQ(c.intensities[1], 0.5f);
}

TEST(CloudSource, CloudWithoutColourStaysColourless) {
  TempDir dir;
  writeFile(dir.file("xyz.pcd"),
            test::pcdHeader("x y z", "4 4 4", "F F F", 2, 1, "ascii") + "1 2 3\n4 5 6\n");
  writeFile(dir.file("xyz.ply"),
            "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
            "property float z\nend_header\n1 2 3\n4 5 6\n");
  for (const char* name : {"xyz.pcd", "xyz.ply"}) {
    const ColoredCloud c = readCloud(dir.file(name));
    EXPECT_EQ(c.size(), 2u) << name;
    EXPECT_FALSE(c.hasColor()) << name;
    EXPECT_EQ(c.points[1], Eigen::Vector3d(4, 5, 6)) << name;
  }
}

TEST(CloudSource, PlyColoursAndDoublePrecision) {
  TempDir dir;
  writeFile(dir.file("rgb.ply"),
            "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
            "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
            "end_header\n1 2 3 255 0 10\n4 5 6 0 128 7\n");
  writeFile(dir.file("rgba.ply"),
            "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
            "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
            "property uchar alpha\nend_header\n1 2 3 9 8 7 200\n");
  std::string bin =
      "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty double x\n"
      "property double y\nproperty double z\nend_header\n";
  test::appendRaw(bin, 637012.123456);
  test::appendRaw(bin, 849028.654321);
  test::appendRaw(bin, 431.001);
  writeFile(dir.file("double.ply"), bin);

  const ColoredCloud rgb = readCloud(dir.file("rgb.ply"));
  ASSERT_TRUE(rgb.hasColor());
  EXPECT_EQ(rgb.colors[0], (Rgb8{255, 0, 10}));
  EXPECT_EQ(rgb.colors[1], (Rgb8{0, 128, 7}));
  const ColoredCloud rgba = readCloud(dir.file("rgba.ply"));
  ASSERT_TRUE(rgba.hasColor());
  EXPECT_EQ(rgba.colors[0], (Rgb8{9, 8, 7}));
  const ColoredCloud d = readCloud(dir.file("double.ply"));
  EXPECT_FALSE(d.hasColor());
  EXPECT_DOUBLE_EQ(d.points[0].x(), 637012.123456);  // not squeezed through float
  EXPECT_DOUBLE_EQ(d.points[0].y(), 849028.654321);
}

TEST(CloudSource, OrganizedFramesStreamInWholeRows) {
  const std::string milk = sharedData("/pcl_rgbd/milk_cartoon_all_small_clorox.pcd");
  TRAVEX_REQUIRE_FILE(milk);
  auto source = openCloud(milk);
  ASSERT_EQ(source->recordsTotal(), std::optional<std::size_t>(307200));
  std::size_t n = 0, chunks = 0;
  while (auto chunk = source->next(10000)) {
    EXPECT_EQ(chunk->width, 640);
    EXPECT_EQ(chunk->size() % 640, 0u);
    EXPECT_LE(chunk->size(), 10000u);
    n += chunk->size();
    ++chunks;
  }
  EXPECT_EQ(n, 307200u);
  EXPECT_EQ(chunks, (480 + 14) / 15);  // 15 rows of 640 fit in 10000
  EXPECT_EQ(source->recordsRead(), 307200u);
  // A row wider than the chunk still comes whole.
  auto one = openCloud(milk)->next(1);
  ASSERT_TRUE(one);
  EXPECT_EQ(one->size(), 640u);
}

TEST(CloudSource, DispatchIsByCaseInsensitiveExtensionAndExtensible) {
  TempDir dir;
  writeFile(dir.file("upper.PCD"),
            test::pcdHeader("x y z", "4 4 4", "F F F", 1, 1, "ascii") + "1 2 3\n");
  EXPECT_EQ(readCloud(dir.file("upper.PCD")).size(), 1u);
  EXPECT_TRUE(isCloudFormat("a.ptx"));
  EXPECT_FALSE(isCloudFormat("a.xyz"));
  writeFile(dir.file("a.xyz"), "1 2 3\n");
  const std::string msg = expectInvalid(dir.file("a.xyz"));
  EXPECT_NE(msg.find("unknown point-cloud format"), std::string::npos) << msg;

  // A reader registered at run time is picked up by openCloud (and validated like the others).
  class OnePoint final : public CloudSource {
   public:
    std::optional<ColoredCloud> next(std::size_t) override {
      if (done_) return std::nullopt;
      done_ = true;
      ++records_read_;
      ColoredCloud c;
      c.points.emplace_back(7, 8, 9);
      return c;
    }

   private:
    bool done_ = false;
  };
  registerCloudFormat(".XYZ",
                      [](const std::filesystem::path&) { return std::make_unique<OnePoint>(); });
  EXPECT_TRUE(isCloudFormat("a.xyz"));
  const ColoredCloud c = readCloud(dir.file("a.xyz"));
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c.points[0], Eigen::Vector3d(7, 8, 9));
  const auto formats = cloudFormats();
  EXPECT_NE(std::find(formats.begin(), formats.end(), ".xyz"), formats.end());
}

TEST(CloudSource, BadFilesAreOneLineInvalidInput) {
  TempDir dir;
  const std::string ply_head =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n";
  writeFile(dir.file("garbage.pcd"), test::garbage(3000));
  writeFile(dir.file("garbage.ply"), test::garbage(3000, 8));
  writeFile(dir.file("garbage.ptx"), test::garbage(3000, 9));
  writeFile(dir.file("text.pcd"), "hello world\nthis is not a cloud\n");
  writeFile(dir.file("ascii-trunc.pcd"),
            test::pcdHeader("x y z", "4 4 4", "F F F", 3, 1, "ascii") + "1 2 3\n4 5\n");
  std::string bin = test::pcdHeader("x y z", "4 4 4", "F F F", 300, 1, "binary");
  bin += test::garbage(1000);  // 3600 bytes due
  writeFile(dir.file("binary-trunc.pcd"), bin);
  std::string lzf = test::pcdHeader("x y z", "4 4 4", "F F F", 300, 1, "binary_compressed");
  test::appendRaw(lzf, std::uint32_t{16});
  test::appendRaw(lzf, std::uint32_t{3600});
  lzf += test::garbage(16);  // sizes right, content not LZF
  writeFile(dir.file("lzf-garbage.pcd"), lzf);
  writeFile(dir.file("ply-trunc.ply"), ply_head + "1 2 3\n4 5 6\n");
  std::string plyb =
      "ply\nformat binary_little_endian 1.0\nelement vertex 100\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n";
  for (int i = 0; i < 30; ++i) test::appendRaw(plyb, float(i));
  writeFile(dir.file("ply-bin-trunc.ply"), plyb);
  writeFile(dir.file("noxyz.pcd"), test::pcdHeader("a b", "4 4", "F F", 1, 1, "ascii") + "1 2\n");
  writeFile(dir.file("noxyz.ply"),
            "ply\nformat ascii 1.0\nelement vertex 1\nproperty float a\nend_header\n1\n");
  writeFile(dir.file("nan.pcd"),
            test::pcdHeader("x y z", "4 4 4", "F F F", 2, 1, "ascii") + "nan nan nan\nnan 1 2\n");
  writeFile(dir.file("empty.pcd"), test::pcdHeader("x y z", "4 4 4", "F F F", 0, 1, "ascii"));
  writeFile(dir.file("empty.ply"),
            "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
            "property float z\nend_header\n");
  writeFile(dir.file("empty.ptx"), "");
  writeFile(dir.file("absurd.pcd"),
            test::pcdHeader("x y z", "4 4 4", "F F F", 2, 1, "ascii") + "1e30 0 0\n1 2 3\n");
  writeFile(dir.file("absurd.ply"), ply_head + "1 2 3\n0 0 1e30\n4 5 6\n");
  writeFile(dir.file("absurd.ptx"),
            "1\n1\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n1e30 2 3 0.5\n");
  writeFile(dir.file("bad-viewpoint.pcd"),
            test::pcdHeader("x y z", "4 4 4", "F F F", 1, 1, "ascii", "0 0 0 0 0 0 0") + "1 2 3\n");

  std::vector<std::string> names = {"garbage.pcd",       "garbage.ply",     "garbage.ptx",
                                    "text.pcd",          "ascii-trunc.pcd", "binary-trunc.pcd",
                                    "lzf-garbage.pcd",   "ply-trunc.ply",   "ply-bin-trunc.ply",
                                    "noxyz.pcd",         "noxyz.ply",       "nan.pcd",
                                    "empty.pcd",         "empty.ply",       "empty.ptx",
                                    "absurd.pcd",        "absurd.ply",      "absurd.ptx",
                                    "bad-viewpoint.pcd", "missing.pcd",     "missing.ptx"};
  for (const auto& name : names) {
    SCOPED_TRACE(name);
    expectInvalid(dir.file(name));
  }
  EXPECT_NE(expectInvalid(dir.file("noxyz.pcd")).find("no x/y/z"), std::string::npos);
  EXPECT_NE(expectInvalid(dir.file("nan.pcd")).find("no valid point"), std::string::npos);
  EXPECT_NE(expectInvalid(dir.file("absurd.ptx")).find("beyond"), std::string::npos);
  EXPECT_NE(expectInvalid(dir.file("missing.pcd")).find("no such file"), std::string::npos);
  expectInvalid(dir.path());  // a folder
}

// Real files cut short (the milk-carton frame is binary, colored_cloud.pcd ASCII) are invalid
// input too. Its own test, so that missing data is a visible skip rather than dropped cases.
TEST(CloudSource, TruncatedRealFilesAreOneLineInvalidInput) {
  TempDir dir;
  const std::string milk = sharedData("/pcl_rgbd/milk_cartoon_all_small_clorox.pcd");
  const std::string colored = sharedData("/pcl_rgbd/colored_cloud.pcd");
  TRAVEX_REQUIRE_FILE(milk);
  TRAVEX_REQUIRE_FILE(colored);
  writeFile(dir.file("milk-trunc.pcd"), test::slurp(milk).substr(0, 100000));
  writeFile(dir.file("colored-trunc.pcd"), test::slurp(colored).substr(0, 20000));
  for (const char* name : {"milk-trunc.pcd", "colored-trunc.pcd"}) {
    SCOPED_TRACE(name);
    expectInvalid(dir.file(name));
  }
}

}  // namespace
}  // namespace travex::perception
